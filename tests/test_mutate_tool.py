"""tools/mutate.py, the mutation-testing script: its bookkeeping (not a mutation run: that takes minutes)."""

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def mutate():
    spec = importlib.util.spec_from_file_location("rdkbook_mutate_tool", ROOT / "tools" / "mutate.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


def test_at_least_twenty_distinct_mutations_each_saying_what_it_breaks(mutate):
    names = [m.name for m in mutate.MUTATIONS]
    assert len(names) >= 20 and len(set(names)) == len(names)
    for m in mutate.MUTATIONS:
        assert m.original != m.replacement and m.breaks and (ROOT / m.path).suffix == ".py"


def test_a_mutation_applies_only_where_its_text_occurs_exactly_once(mutate):
    m = mutate.Mutation("x", "f.py", "a + b", "a - b", "adds", (("c * d", "c / d"),))
    assert m.edit("y = a + b\n") == ("y = a - b\n", "")
    assert m.edit("y = c * d\n") == ("y = c / d\n", "")          # the alternative
    assert m.edit("y = a + b + (a + b)\n") == (None, "original text occurs 2 times")
    assert m.edit("y = 0\n") == (None, "original text not found")


def test_first_failure_is_read_from_the_junit_report(mutate, tmp_path):
    xml = tmp_path / "r.xml"
    xml.write_text('<testsuites><testsuite><testcase classname="tests.robot.test_gait" name="test_ok"/>'
                   '<testcase classname="tests.robot.test_gait" name="test_bad[1]"><failure message="Failed: Timeout &gt;3s">'
                   'trace</failure></testcase></testsuite></testsuites>')
    test, message = mutate._first_failure(xml)
    assert test == "tests/robot/test_gait.py::test_bad[1]" and message.startswith("Failed: Timeout")
    assert mutate._first_failure(tmp_path / "missing.xml") is None


def test_command_line_lists_and_rejects_bad_options_in_one_line():
    run = lambda *a: subprocess.run([sys.executable, str(ROOT / "tools" / "mutate.py"), *a], capture_output=True, text=True)
    listed = run("--list", "--only", "gait-tripods-swapped")
    assert listed.returncode == 0 and listed.stdout.startswith("gait-tripods-swapped") and "breaks:" in listed.stdout
    for bad in (["--only", "no-such-mutation"], ["--jobs", "0"], ["--frobnicate"]):
        out = run(*bad)
        assert out.returncode == 2 and out.stdout == "" and len(out.stderr.strip().splitlines()) == 1, bad


def _tree_with_a_link(root: Path) -> None:
    (root / "notebooks").mkdir(parents=True)
    (root / "notebooks" / "01.ipynb").write_text("{}")
    (root / "docs").mkdir()
    (root / "docs" / "notebooks").symlink_to(Path("..") / "notebooks")


@pytest.mark.parametrize("git", [True, False], ids=["git-checkout", "plain-folder"])
def test_the_scratch_copy_keeps_symbolic_links_pointing_into_the_copy(mutate, tmp_path, git):
    root = tmp_path / "repo"
    _tree_with_a_link(root)
    if git:
        subprocess.run(["git", "init", "-q", str(root)], check=True)
        subprocess.run(["git", "-C", str(root), "add", "."], check=True)
    assert (mutate._repo_files(root) is None) is not git
    scratch = mutate.make_scratch(root)
    try:
        link = scratch / "docs" / "notebooks"
        assert link.is_symlink() and link.resolve() == (scratch / "notebooks").resolve()
        assert (link / "01.ipynb").read_text() == "{}"
    finally:
        shutil.rmtree(scratch)
