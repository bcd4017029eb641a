"""JUnit result files as tools/test_summary.py reads them: the test cases of rosunit's,
rostest's and pytest's files counted (passed, failed, skipped), the files they came from and
the first line of each failure; a missing, empty, unparsable or empty-handed file is an error.

Standard library only.
"""
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Counts:
    passed: int = 0
    failed: int = 0
    skipped: int = 0

    def add(self, other):
        self.passed += other.passed
        self.failed += other.failed
        self.skipped += other.skipped

    @property
    def total(self):
        return self.passed + self.failed + self.skipped


@dataclass
class Junit:
    """One JUnit file: its test cases' counts, the files they came from, the failure texts."""
    counts: Counts = field(default_factory=Counts)
    files: set = field(default_factory=set)
    failures: list = field(default_factory=list)   # "name: first line of the message"


class JunitError(Exception):
    """A result file that is missing, empty, unparsable or holds no test case."""


def first_line(element):
    text = (element.get("message") or element.text or element.get("type") or "").strip()
    return text.splitlines()[0] if text else "(no message)"


def read_junit(path):
    """The test cases of a JUnit file (rosunit's, rostest's or pytest's); :class:`JunitError`
    when it is missing, empty, unparsable or holds none."""
    path = Path(path)
    if not path.is_file():
        raise JunitError(f"{path.name} is missing")
    if path.stat().st_size == 0 or not path.read_bytes().strip():
        raise JunitError(f"{path.name} is empty")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise JunitError(f"{path.name} is not valid XML ({e})") from None
    if root.tag not in ("testsuite", "testsuites"):
        raise JunitError(f"{path.name} holds no testsuite (root element <{root.tag}>)")
    out = Junit()
    for case in root.iter("testcase"):
        bad = [c for c in case if c.tag in ("failure", "error")]
        if bad:
            out.counts.failed += 1
            out.failures.append(f"{case.get('name', '?')}: {first_line(bad[0])}")
        elif any(c.tag == "skipped" for c in case):
            out.counts.skipped += 1
        else:
            out.counts.passed += 1
        if case.get("file"):
            out.files.add(case.get("file"))
        elif case.get("classname"):   # pytest without the file attribute: test.unit.sim.test_x
            out.files.add(case.get("classname"))
    if out.counts.total == 0:
        raise JunitError(f"{path.name} holds no test case")
    return out


def file_seen(test_file, seen):
    """Whether ``test_file`` (test/unit/sim/test_x.py) shows up in a JUnit file's test cases."""
    module = test_file[:-3].replace("/", ".") if test_file.endswith(".py") else test_file
    return any(s == test_file or s == module or s.startswith(module + ".") for s in seen)
