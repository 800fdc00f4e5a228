"""Per-test time limits that fit each kind of test, the order the files go to the xdist workers in, and
the expensive shared results (the documentation site, the examples' sweeps, the shipped success
tables) computed once per run for both workers (:func:`once_per_run`).

Every test gets the global limit (pytest-timeout, ``timeout`` in pyproject.toml), except the
real-browser tests: each one starts JupyterLab and Chromium and runs a whole notebook, and has its
own, more informative deadlines for every stage (``tests/test_browser.py``: server 120 s, page 120 s,
"Run All" 300 s, replan 120 s).  Their pytest-timeout limit sits above the sum of those, so that a
stage that stalls fails with its own message rather than with a bare timeout.

``docs_site`` builds ``docs/`` the way CI does (``sphinx-build -W --keep-going -b html``) into a
temporary folder, once per run (shared by the xdist workers) for ``tests/test_docs.py`` and the
browser test that opens its pages.
"""

from __future__ import annotations

import dataclasses
import hashlib
import pickle
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: pytest-timeout limit [s] of a real-browser test: above the sum of its own stage deadlines.
BROWSER_TIMEOUT = 900

T = TypeVar("T")


#: The files that take longest, longest first (measured with ``pytest -n 0 --durations=0``, each
#: file's setup, call and teardown times summed, and the longest files' CPU seconds each alone; issue 26).  ``--dist loadfile`` with
#: ``--no-loadscope-reorder`` (pyproject.toml) hands whole files to the two workers in collection
#: order, the next one to whichever worker is free: starting the long files first leaves the many
#: short ones to fill the end, so neither worker is left running a long file alone while the other
#: idles (xdist's own order, files with the most tests first, put the browser tests last, and the
#: ``rdkbook reproduce`` fixture in the middle).  The list only orders files: a file missing from it,
#: or listed and gone, changes how long the run takes, never what it tests.
LONGEST_FIRST = (
    "tests/course/test_reproduce_and_cli.py",        # the `rdkbook reproduce` fixture, one test's setup
    "tests/test_browser.py",
    "tests/test_plan_process.py",                    # numba's first compile and two ahead-of-time builds
    "tests/execution/test_localisation_study.py",    # the shipped buffer study, every plan planned afresh
    "notebooks/10-localisation-that-depends-on-where-you-are.ipynb",
    "notebooks/04-from-trials-to-probabilities.ipynb",
    "tests/test_docs.py",
    "notebooks/09-does-the-model-generalise.ipynb",
    "tests/planning/test_promise.py",                # the first to ask for the shipped estimate
    "notebooks/solutions/09-does-the-model-generalise-solutions.ipynb",
    "notebooks/08-example-3-execution.ipynb",
    "tests/risk/test_success.py",
    "tests/execution/test_honest_predictions.py",
    "tests/risk/test_trials.py",
    "tests/test_own_data.py",
    "notebooks/solutions/08-example-3-execution-solutions.ipynb",
    "tests/planning/test_localisation_error.py",
    "tests/execution/test_sensitivity.py",
    "notebooks/07-example-2.ipynb",
    "notebooks/05-planning-with-ara-star.ipynb",
    "tests/planning/test_heuristic.py",
    "notebooks/solutions/10-localisation-that-depends-on-where-you-are-solutions.ipynb",
    "notebooks/solutions/04-from-trials-to-probabilities-solutions.ipynb",
    "tests/planning/test_examples.py",
    "tests/execution/test_batched.py",
    "notebooks/solutions/03-line-following-and-characterisation-solutions.ipynb",
)


def _file_of(item: pytest.Item) -> str:
    return item.nodeid.split("::", 1)[0]


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.name == "test_browser.py" and item.get_closest_marker("timeout") is None:
            item.add_marker(pytest.mark.timeout(BROWSER_TIMEOUT))
    # the long files first (LONGEST_FIRST), then the others, most tests first (xdist's own order);
    # each file's tests stay together and in their order (a stable sort on the file alone)
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    count: dict[str, int] = {}
    for item in items:
        count[_file_of(item)] = count.get(_file_of(item), 0) + 1
    items.sort(key=lambda item: (rank.get(_file_of(item), len(rank)), -count[_file_of(item)]))


def _fingerprint(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (links not followed; Python's byte-code caches left out) with its
    bytes' hash."""
    return {str(f.relative_to(folder)): hashlib.sha256(f.read_bytes()).hexdigest()
            for f in sorted(folder.rglob("*")) if f.is_file() and "__pycache__" not in f.parts}


@dataclasses.dataclass(frozen=True)
class DocsBuild:
    """One build of the documentation site."""

    html: Path            # the site
    returncode: int       # sphinx-build's exit status
    output: str           # what it printed (with -q: its warnings and errors only)
    seconds: float        # wall-clock time of the build
    sources_before: dict  # docs/ and notebooks/, file by file, before the build ...
    sources_after: dict   # ... and after it


def _build_docs(html: Path) -> DocsBuild:
    sources = {name: _fingerprint(ROOT / name) for name in ("docs", "notebooks")}
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-q", "-W", "--keep-going", "-b", "html",
                           str(ROOT / "docs"), str(html)], capture_output=True, text=True, timeout=280)
    seconds = time.perf_counter() - start
    after = {name: _fingerprint(ROOT / name) for name in ("docs", "notebooks")}
    return DocsBuild(html, proc.returncode, proc.stdout + proc.stderr, seconds, sources, after)


def once_per_run(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory, name: str,
                 compute: Callable[[Path], T]) -> T:
    """``compute(folder)`` once for the whole run, whichever xdist worker asks first.

    ``--dist loadfile`` may send the files that need one expensive, immutable result to both workers.
    The first to ask computes it into this run's shared temporary folder (above every worker's own,
    so it lives as long as the run and no longer: nothing outlives the session to go stale), under
    an advisory lock, and pickles it there; the other waits for the lock and unpickles it.  Without
    xdist, or without advisory locks (Windows), each process computes its own."""
    worker = getattr(request.config, "workerinput", {}).get("workerid")
    try:
        import fcntl
    except ImportError:
        fcntl = None
    if worker is None or fcntl is None:
        return compute(tmp_path_factory.mktemp(name))
    shared = tmp_path_factory.getbasetemp().parent  # this run's folder, above every worker's own
    record = shared / f"{name}.pickle"
    with open(shared / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not record.is_file():
            folder = shared / name
            folder.mkdir(exist_ok=True)
            value = compute(folder)
            temporary = record.with_suffix(f".{worker}.tmp")
            temporary.write_bytes(pickle.dumps(value))
            temporary.replace(record)
            return value
        return pickle.loads(record.read_bytes())


@pytest.fixture(scope="session")
def docs_site(tmp_path_factory, request) -> DocsBuild:
    """The site of ``docs/``, built with warnings as errors into a temporary folder (nothing is
    written into the checkout; the notebooks are rendered as committed, never executed).

    Under pytest-xdist the site is built once for the whole run, not once per worker
    (:func:`once_per_run`): ``--dist loadfile`` may send ``test_docs.py`` and ``test_browser.py`` to
    different workers, and the first to ask builds it while the other waits and reads the record of
    that build."""
    return once_per_run(request, tmp_path_factory, "docs-build", lambda folder: _build_docs(folder / "html"))


# ---------------------------------------------------------------------- shared, expensive, immutable
# The μ sweeps of Examples 1 and 3 (the planner over the whole sweep, a few seconds each): several
# test modules on either worker read them, and nothing can change them (ExamplePlans and its plans are
# frozen), so the run computes each once (:func:`once_per_run`).
def _sweep(example: str):
    from rdkbook.execution.results import example_plans
    from rdkbook.planning import examples

    return example_plans(getattr(examples, example)())


@pytest.fixture(scope="session")
def example_1_plans(request, tmp_path_factory):
    return once_per_run(request, tmp_path_factory, "example_1_plans", lambda _: _sweep("example_1"))


@pytest.fixture(scope="session")
def example_3_plans(request, tmp_path_factory):
    return once_per_run(request, tmp_path_factory, "example_3_plans", lambda _: _sweep("example_3"))


# The success tables estimated from the shipped trials (estimate_success(read_trials()), about 5 s):
# several tests of one module, and modules on either worker, read it; none changes it (they filter
# its tables into new frames and build models from it).
def _shipped_estimate():
    from rdkbook.risk.success import estimate_success
    from rdkbook.risk.trials import read_trials

    return estimate_success(read_trials())


@pytest.fixture(scope="session")
def shipped_estimate(request, tmp_path_factory):
    return once_per_run(request, tmp_path_factory, "shipped_estimate", lambda _: _shipped_estimate())
