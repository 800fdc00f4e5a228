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


def test_every_mutation_applies_and_names_existing_non_golden_tests(mutate):
    """The bookkeeping the run checks before it starts: each mutation's text is in its file exactly
    once, and the tests that must catch it exist and are not golden."""
    assert mutate.check_mutations(mutate.MUTATIONS) == []
    for m in mutate.MUTATIONS:
        assert m.edit((ROOT / m.path).read_text(encoding="utf-8"))[1] == "", m.name
    assert mutate.check_mutations([mutate.Mutation("x", "f.py", "a", "b", "c", ())]) == ["x: names no test"]
    golden = mutate.GOLDEN_TESTS[0]
    assert mutate.check_mutations([mutate.Mutation("x", "f.py", "a", "b", "c", (golden,))]) == [f"x: {golden} is golden"]
    missing = "tests/test_mutate_tool.py::test_no_such_test"
    assert mutate.check_mutations([mutate.Mutation("x", "f.py", "a", "b", "c", (missing,))]) == [f"x: no test {missing}"]


def test_the_default_engine_validation_caching_maps_and_the_studies_are_mutated(mutate):
    mutated = {m.path for m in mutate.MUTATIONS}
    for module in ("planning/_kernels.py", "planning/fastsearch.py", "planning/lazy.py", "planning/maps.py",
                   "execution/validation.py", "execution/results.py", "execution/sensitivity.py"):
        assert f"rdkbook/{module}" in mutated, module


def test_only_a_failed_test_of_the_mutation_s_own_counts_as_caught(mutate, tmp_path):
    """A failing assertion in one of the mutation's tests is "caught"; a broken fixture there is an
    "error"; a failure only in another test is "elsewhere"."""
    import argparse

    tests = tmp_path / "tests"
    tests.mkdir()
    (tests / "test_own.py").write_text(
        "import pytest\n\n@pytest.fixture\ndef broken():\n    raise RuntimeError('fixture')\n\n"
        "def test_fails():\n    assert 1 == 2\n\ndef test_errors(broken):\n    pass\n\ndef test_passes():\n    pass\n")
    (tests / "test_other.py").write_text("def test_other_fails():\n    assert False\n")
    args = argparse.Namespace(timeout=60.0, run_timeout=120.0, pytest_args=[], tests=["tests"])
    own = "tests/test_own.py::"

    def result(*names):
        return mutate.run_tests(tmp_path, args, mutate.Mutation("m", "f.py", "a", "b", "c", tuple(own + n for n in names)))

    assert result("test_fails") == ("caught", own + "test_fails")
    assert result("test_errors")[0] == "error"
    assert result("test_passes") == ("elsewhere", "tests/test_other.py::test_other_fails")


def test_a_mutation_that_no_longer_applies_fails_the_run(mutate, monkeypatch, capsys):
    stale = mutate.Mutation("stale", "tools/mutate.py", "text that is nowhere " * 3, "x", "nothing",
                            ("tests/test_mutate_tool.py::test_a_mutation_that_no_longer_applies_fails_the_run",))
    monkeypatch.setattr(mutate, "MUTATIONS", (stale,))
    assert mutate.main(["--no-baseline"]) == 1
    captured = capsys.readouterr()
    assert "stale  not-applied" in captured.out and "no longer apply" in captured.err


def test_a_mutation_applies_only_where_its_text_occurs_exactly_once(mutate):
    m = mutate.Mutation("x", "f.py", "a + b", "a - b", "adds", ("t",), (("c * d", "c / d"),))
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
