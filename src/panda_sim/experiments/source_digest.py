"""What a run's figures depend on, as a digest, and whether the tree still matches it (no ROS).

A run (``reproduce``'s ``run.json``, ``make bench``'s ``result.json``, a robustness sweep's
result) records :func:`source_stamp` under :data:`STAMP_KEY`: the commit it ran at and a
digest per file of :data:`SOURCE_PATHS` plus the tools the run calls. A Python file is hashed
as its syntax tree without docstrings, so an edit of a comment, a docstring or the layout
changes nothing; any other file by its bytes. :func:`changes` compares a stamp with the tree
as it is now and names every file changed, added or removed; :func:`stale_note` says it in
one line. The module imports nothing else of panda_sim.

A new kind of run (a robustness sweep) records ``{STAMP_KEY: source_stamp(root, tools=...)}``
in its result JSON, with the tools it calls, and its committed JSON joins
``results_docs.COMMITTED_RUNS`` (``make check-fresh``); its docs block shows
:func:`stale_note`.
"""
import ast
import hashlib
import os
import subprocess

#: Where a run's recorded stamp lives in its JSON.
STAMP_KEY = "source"
#: What determines every run's figures (relative to the repository root); a run adds the
#: tools it calls.
SOURCE_PATHS = ("src", "launch", "config", "scripts", "msg", "srv", "action",
                "requirements.txt")
#: Characters of a file's sha256 kept in a stamp.
FILE_DIGEST_CHARS = 16
#: Changed files named in a stale note before "and N more".
NAMED_CHANGES = 8
_SKIPPED_DIRS = ("__pycache__",)
_SKIPPED_SUFFIXES = (".pyc", ".pyo")


def _is_python(rel, data):
    return rel.endswith(".py") or (data.startswith(b"#!") and b"python" in data.split(b"\n")[0])


def _strip_docstrings(tree):
    """``tree`` without the docstring of its module, classes and functions."""
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                node.body = body[1:]
    return tree


def content_digest(rel, data):
    """The digest of a file named ``rel`` holding ``data`` (bytes): a Python file's syntax tree
    without docstrings (its bytes when it does not parse), any other file's bytes."""
    if _is_python(rel, data):
        try:
            tree = _strip_docstrings(ast.parse(data, filename=rel))
        except (SyntaxError, ValueError):
            pass
        else:
            data = b"python-ast\0" + ast.dump(tree, include_attributes=False).encode()
    return hashlib.sha256(data).hexdigest()[:FILE_DIGEST_CHARS]


def _listed(root, paths):
    """The files under ``paths`` (relative to ``root``): git's tracked and not-ignored ones in a
    checkout, else every file but byte-code."""
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others",
                              "--exclude-standard", "--", *paths], check=True,
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout
        return sorted({p for p in out.decode().split("\0")
                       if p and os.path.isfile(os.path.join(root, p))})
    except (OSError, subprocess.CalledProcessError):
        pass
    found = []
    for path in paths:
        full = os.path.join(root, path)
        if os.path.isfile(full):
            found.append(path)
        for top, dirs, files in os.walk(full):
            dirs[:] = sorted(d for d in dirs if d not in _SKIPPED_DIRS)
            found += [os.path.relpath(os.path.join(top, f), root) for f in files
                      if not f.endswith(_SKIPPED_SUFFIXES)]
    return sorted(found)


def file_digests(root, paths):
    """{path relative to ``root``: its :func:`content_digest`} of every file under ``paths``."""
    out = {}
    for rel in _listed(root, paths):
        with open(os.path.join(root, rel), "rb") as f:
            out[rel] = content_digest(rel, f.read())
    return out


def combined_digest(files):
    """One digest of a ``{path: digest}`` mapping."""
    text = "".join(f"{rel}\0{d}\n" for rel, d in sorted(files.items()))
    return hashlib.sha256(text.encode()).hexdigest()


def git_commit(root):
    """(commit, clean) of the checkout at ``root``; (None, False) outside one."""
    try:
        def git(*args):
            return subprocess.run(["git", "-C", root, *args], check=True,
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                  text=True).stdout.strip()
        commit = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.CalledProcessError):
        return None, False
    return commit, not dirty


def source_stamp(root, tools=()):
    """What a run records of the tree it ran on: commit, whether it was clean, the paths
    hashed (:data:`SOURCE_PATHS` plus ``tools``), each file's digest and their combined one."""
    paths = list(SOURCE_PATHS) + [t for t in tools if t not in SOURCE_PATHS]
    files = file_digests(root, paths)
    commit, clean = git_commit(root)
    return dict(commit=commit, clean=clean, paths=paths, digest=combined_digest(files),
                files=files)


def changes(root, stamp):
    """[(path, 'changed' | 'added' | 'removed')] between ``stamp`` and the tree at ``root``, in
    path order; empty when the tree still gives the run's figures."""
    now = file_digests(root, stamp["paths"])
    then = stamp["files"]
    out = [(rel, "changed") for rel in now if rel in then and now[rel] != then[rel]]
    out += [(rel, "added") for rel in now if rel not in then]
    out += [(rel, "removed") for rel in then if rel not in now]
    return sorted(out)


def short_commit(stamp_or_commit):
    commit = (stamp_or_commit.get("commit") if isinstance(stamp_or_commit, dict)
              else stamp_or_commit)
    return (commit or "unknown")[:12]


def stale_note(root, run):
    """'' while the tree gives ``run``'s figures (a run's JSON dict with its stamp under
    :data:`STAMP_KEY`), else one line naming why not: the files changed since its commit, or
    that it recorded no digest."""
    stamp = run.get(STAMP_KEY)
    if not stamp or "files" not in stamp:
        return "stale: the run recorded no source digest, so nothing says it is the code's: rerun it"
    found = changes(root, stamp)
    if not found:
        return ""
    named = ", ".join(f"{rel} ({how})" if how != "changed" else rel
                      for rel, how in found[:NAMED_CHANGES])
    more = f" and {len(found) - NAMED_CHANGES} more" if len(found) > NAMED_CHANGES else ""
    return (f"stale since {short_commit(stamp)}: {len(found)} file"
            f"{'s' if len(found) != 1 else ''} changed ({named}{more})")
