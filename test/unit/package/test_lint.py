"""pyflakes over the project's Python (src/, scripts/, tools/, test/): no unused imports, no
undefined names, no other pyflakes message.

pyflakes finds the files as its command line does: ``*.py`` and the files whose first line is a
Python shebang (the node scripts). A deliberate exception carries flake8's marker on the line
pyflakes names: ``# noqa: F401`` (an import kept for its side effect) silences only the
messages of the codes it lists (:data:`CODES`); a bare ``# noqa`` silences every message of its
line. A re-export is declared in the module's ``__all__`` instead.
"""
import re
from pathlib import Path

import pytest
from pyflakes import api, messages

ROOT = Path(__file__).resolve().parents[3]
TREES = ("src", "scripts", "tools", "test")
#: flake8's codes of the pyflakes messages a ``# noqa: CODE`` may name
CODES = {
    messages.UnusedImport: "F401",
    messages.ImportStarUsed: "F403",
    messages.ImportStarUsage: "F405",
    messages.RedefinedWhileUnused: "F811",
    messages.UndefinedName: "F821",
    messages.UndefinedExport: "F822",
    messages.UndefinedLocal: "F823",
    messages.UnusedVariable: "F841",
}
NOQA = re.compile(r"#\s*noqa(?::\s*(?P<codes>[A-Z]+[0-9]+(?:[,\s]+[A-Z]+[0-9]+)*))?", re.I)


class _Collected:
    """A pyflakes reporter that keeps what it is told."""

    def __init__(self):
        self.flakes = []     # pyflakes.messages.Message
        self.errors = []     # lines: files pyflakes could not parse or read

    def flake(self, message):
        self.flakes.append(message)

    def syntaxError(self, filename, msg, lineno, offset, text):
        self.errors.append(f"{filename}:{lineno}: syntax error: {msg}")

    def unexpectedError(self, filename, msg):
        self.errors.append(f"{filename}: {msg}")


def silenced(message, lines):
    """Whether the ``# noqa`` of the message's line covers it (``lines``: the file's lines)."""
    line = lines[message.lineno - 1] if 0 < message.lineno <= len(lines) else ""
    m = NOQA.search(line)
    if m is None:
        return False
    if not m.group("codes"):
        return True
    listed = {c.upper() for c in re.split(r"[,\s]+", m.group("codes"))}
    return CODES.get(type(message)) in listed


def lint(source, name):
    """The messages (``name:line: text``) pyflakes gives for ``source`` that no noqa covers."""
    found = _Collected()
    api.check(source, name, found)
    lines = source.splitlines()
    return found.errors + [f"{m.filename}:{m.lineno}: {m.message % m.message_args}"
                           for m in found.flakes if not silenced(m, lines)]


def python_files(tree):
    """The Python files below ``ROOT/tree`` as pyflakes' command line finds them."""
    return sorted(Path(p) for p in api.iterSourceCode([str(ROOT / tree)])
                  if "__pycache__" not in Path(p).parts)


@pytest.mark.parametrize("tree", TREES)
def test_pyflakes_finds_nothing(tree):
    files = python_files(tree)
    assert files, f"no Python file found under {tree}/"
    problems = []
    for path in files:
        problems += lint(path.read_text(encoding="utf-8"), str(path.relative_to(ROOT)))
    assert not problems, f"pyflakes, {len(problems)} message(s):\n" + "\n".join(problems)


def test_the_node_scripts_are_linted_too():
    names = {p.name for p in python_files("scripts")}
    assert {"panda_simulator", "panda_controller"} <= names, sorted(names)


def test_it_reports_unused_imports_and_undefined_names():
    problems = lint("import os\nimport sys\n\nprint(sys.argv, undefined_thing)\n", "sample.py")
    assert problems == ["sample.py:1: 'os' imported but unused",
                        "sample.py:4: undefined name 'undefined_thing'"], problems


def test_noqa_silences_only_the_codes_it_names():
    source = ("import os  # noqa: F401 (kept for its side effect)\n"
              "import re  # noqa: E402\n"
              "import sys  # noqa\n"
              "import json  # noqa: F821\n")
    assert lint(source, "sample.py") == ["sample.py:2: 're' imported but unused",
                                        "sample.py:4: 'json' imported but unused"]


def test_a_syntax_error_is_a_message():
    assert lint("def broken(:\n", "sample.py")[0].startswith("sample.py:1: syntax error")
