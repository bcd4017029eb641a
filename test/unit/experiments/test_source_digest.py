"""The digest of what a run's figures depend on: a comment, docstring or layout edit of Python
keeps it, a code edit changes it; the changed files are named (panda_sim.experiments.source_digest)."""
import os

from panda_sim.experiments import source_digest as sd

CODE = '''"""A module."""
import math


class Arm:
    """An arm."""

    def reach_m(self, x):
        """How far."""
        return math.hypot(x, 1.0)  # the hypotenuse
'''


def digest(text, rel="src/pkg/mod.py"):
    return sd.content_digest(rel, text.encode())


def test_a_comment_edit_keeps_the_digest():
    edited = CODE.replace("# the hypotenuse", "# a longer comment, said differently")
    edited = edited.replace("import math\n", "import math  # the standard library\n\n")
    assert edited != CODE
    assert digest(edited) == digest(CODE)


def test_a_docstring_edit_keeps_the_digest():
    for old, new in (('"""A module."""', '"""A module, described at length."""'),
                     ('"""An arm."""', '"""An arm,\n    over two lines."""'),
                     ('"""How far."""', "'''How far it reaches.'''"),
                     ('        """How far."""\n', "")):
        edited = CODE.replace(old, new)
        assert edited != CODE
        assert digest(edited) == digest(CODE), new


def test_a_code_edit_changes_the_digest():
    for old, new in (("1.0", "2.0"), ("math.hypot(x, 1.0)", "math.hypot(1.0, x)"),
                     ("reach_m", "reach_mm"), ("return", "return -")):
        assert digest(CODE.replace(old, new)) != digest(CODE), new


def test_a_string_that_is_not_a_docstring_counts():
    base = CODE.replace("        return", '        x = "value"\n        return')
    assert digest(base.replace('"value"', '"other"')) != digest(base)


def test_other_files_count_by_their_bytes():
    yaml = "rate_hz: 1000.0  # the loop\n"
    assert (sd.content_digest("config/a.yaml", yaml.replace("loop", "LOOP").encode())
            != sd.content_digest("config/a.yaml", yaml.encode()))


def test_a_python_script_without_suffix_is_hashed_as_python():
    script = "#!/usr/bin/env python3\n" + CODE
    commented = script.replace("# the hypotenuse", "# other")
    assert (sd.content_digest("scripts/run", commented.encode())
            == sd.content_digest("scripts/run", script.encode()))


def test_unparsable_python_counts_by_its_bytes():
    bad = "def (:\n  # one\n"
    assert digest(bad) != digest(bad.replace("one", "two"))


def _tree(root, files):
    for rel, text in files.items():
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)


def test_changes_name_every_changed_added_and_removed_file(tmp_path):
    root = str(tmp_path)
    _tree(root, {"src/pkg/mod.py": CODE, "src/pkg/other.py": "X = 1\n",
                 "launch/a.launch": "<launch/>\n", "tools/t.py": "Y = 2\n",
                 "docs/x.md": "not hashed\n"})
    stamp = sd.source_stamp(root, tools=("tools/t.py",))
    run = {sd.STAMP_KEY: stamp}
    assert "docs/x.md" not in stamp["files"] and "tools/t.py" in stamp["files"]
    assert sd.changes(root, stamp) == [] and sd.stale_note(root, run) == ""

    _tree(root, {"src/pkg/mod.py": CODE.replace("# the hypotenuse", "# edited"),
                 "docs/x.md": "edited\n",
                 "src/pkg/__pycache__/mod.cpython-311.pyc": "bytes"})
    assert sd.stale_note(root, run) == "", "a comment, a doc outside the paths, byte-code"

    _tree(root, {"src/pkg/mod.py": CODE.replace("1.0", "3.0"), "config/new.yaml": "a: 1\n",
                 "tools/t.py": "Y = 3\n"})
    os.remove(os.path.join(root, "launch/a.launch"))
    assert sd.changes(root, stamp) == [("config/new.yaml", "added"),
                                       ("launch/a.launch", "removed"),
                                       ("src/pkg/mod.py", "changed"), ("tools/t.py", "changed")]
    note = sd.stale_note(root, run)
    assert note.startswith(f"stale since {sd.short_commit(stamp)}: 4 files changed")
    for name in ("config/new.yaml (added)", "launch/a.launch (removed)", "src/pkg/mod.py",
                 "tools/t.py"):
        assert name in note


def test_many_changes_are_counted_and_the_first_named(tmp_path):
    root = str(tmp_path)
    _tree(root, {f"src/m{k:02d}.py": f"X = {k}\n" for k in range(12)})
    run = {sd.STAMP_KEY: sd.source_stamp(root)}
    _tree(root, {f"src/m{k:02d}.py": f"X = {k + 1}\n" for k in range(12)})
    note = sd.stale_note(root, run)
    assert ": 12 files changed" in note and "src/m00.py" in note
    assert f"and {12 - sd.NAMED_CHANGES} more" in note and "src/m11.py" not in note


def test_a_run_without_a_digest_is_stale_and_says_why(tmp_path):
    for run in ({}, {"commit": "abc"}, {sd.STAMP_KEY: {"commit": "abc"}}):
        note = sd.stale_note(str(tmp_path), run)
        assert note.startswith("stale") and "no source digest" in note


def test_this_checkout_is_hashed_from_git_and_matches_itself():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    stamp = sd.source_stamp(root)
    assert stamp["commit"] and len(stamp["commit"]) == 40
    assert "src/panda_sim/experiments/source_digest.py" in stamp["files"]
    assert not any("__pycache__" in rel for rel in stamp["files"])
    assert sd.changes(root, stamp) == []
