#!/usr/bin/env python3
"""Mutation testing for rdkbook: do the unit tests catch plausible one-line bugs, and by name?

Each entry of :data:`MUTATIONS` is one small bug of the kind a real change could bring in (a sign
flipped, a cache key too short, a factor lost), written as *file, exact original text, replacement,
the behaviour it breaks*.  The script copies the repository into a scratch directory (the real tree
is never touched), applies the mutations **one at a time** there, runs the unit tests

    python -m pytest tests/<wing>/test_contracts_<module>.py tests -o addopts="" -x -q -p no:cacheprovider --timeout=T

(the direct tests of the mutated module first, then the whole suite; ``--no-focus`` keeps pytest's
order) under an overall time limit, and prints a table: each mutation, whether it was **caught** (and by
which test — the first that failed), **survived** (every test passed), or was **not applied** (its
original text is no longer in the file, or is there more than once: the code changed since the
mutation was written; update or drop the entry).  A mutation caught only by a *golden-file* test
(one that compares with a shipped table: :data:`GOLDEN_TESTS`) or only by a *timeout* is reported
as such: the suite noticed *that* something changed, not *what* broke — write a direct test.

Usage (from the repository root, in the project's environment)::

    python tools/mutate.py --list              # the mutations and what each breaks
    python tools/mutate.py                     # all of them (20-40 min on 2 cores)
    python tools/mutate.py --jobs 2            # two at a time, each in its own scratch copy
    python tools/mutate.py --only search-eps-never-decreases --only planner-heuristic-cache-by-goal
    python tools/mutate.py --strict            # exit 1 unless every applied mutation is caught by name

The unmutated suite is run first in the scratch copy (``--no-baseline`` skips it): if it fails,
nothing can be learnt from the mutations and the script stops with exit status 1.  Otherwise the
exit status is 0 whatever the table says, unless ``--strict`` is given (then 1 if any applied
mutation survived, was caught only by a golden file or a timeout, or broke the test run itself).
Bad options: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Mutation:
    """One plausible one-line bug.

    Attributes
    ----------
    name : str
        Short identifier (``--only NAME``).
    path : str
        File relative to the repository root.
    original : str
        Exact text in the file (it must occur exactly once).
    replacement : str
        What it becomes.
    breaks : str
        The behaviour the bug breaks, i.e. what the test that catches it should be named after.
    alternatives : tuple of (str, str)
        Other ``(original, replacement)`` pairs for the same bug in other versions of the code
        (the first pair whose original occurs exactly once is applied).
    """

    name: str
    path: str
    original: str
    replacement: str
    breaks: str
    alternatives: tuple[tuple[str, str], ...] = ()

    def edit(self, source: str) -> tuple[str | None, str]:
        """The mutated source, or ``None`` and why it cannot be applied."""
        counts = []
        for original, replacement in ((self.original, self.replacement), *self.alternatives):
            count = source.count(original)
            if count == 1:
                return source.replace(original, replacement), ""
            counts.append(count)
        if not any(counts):
            return None, "original text not found"
        return None, f"original text occurs {max(counts)} times"


MUTATIONS: tuple[Mutation, ...] = (
    # ---------------------------------------------------------------- gait (§III-B)
    Mutation("gait-tripods-swapped", "rdkbook/robot/gait.py",
             "offset = 0.0 if TRIPOD_A[leg] else 0.5", "offset = 0.5 if TRIPOD_A[leg] else 0.0",
             "tripod A (LF, RM, LR) is in stance at phase 0"),
    Mutation("gait-delta-ts-sides-swapped", "rdkbook/robot/gait.py",
             "return gait.stance_time + delta_ts, gait.stance_time - delta_ts",
             "return gait.stance_time - delta_ts, gait.stance_time + delta_ts",
             "a positive Δts lengthens the left legs' stance (and turns left)"),
    Mutation("gait-turn-in-place-sides-swapped", "rdkbook/robot/gait.py",
             "return tuple(-self.direction if left else self.direction for left in LEFT_LEGS)",
             "return tuple(self.direction if left else -self.direction for left in LEFT_LEGS)",
             "turning in place left runs the left legs backward"),
    # ---------------------------------------------------------------- controller (§III-C, eq. 2)
    Mutation("controller-eq2-sign", "rdkbook/robot/controller.py",
             "- (self.kp / (self.eta * self.speed)) * e", "+ (self.kp / (self.eta * self.speed)) * e",
             "eq. 2 steers back towards the line"),
    Mutation("controller-kd-sqrt-kp", "rdkbook/robot/controller.py",
             "return 2.0 * math.sqrt(self.kp)", "return math.sqrt(self.kp)",
             "kd = 2√kp (critically damped error dynamics)"),
    Mutation("controller-kp-rise-time", "rdkbook/robot/controller.py",
             "return (3.3 / self.rise_time) ** 2", "return 3.3 / self.rise_time ** 2",
             "kp = (3.3 / t_r)²"),
    Mutation("controller-theta-max-doubled", "rdkbook/robot/controller.py",
             "if abs(theta_error) > self.max_heading_error:", "if abs(theta_error) > 2 * self.max_heading_error:",
             "the controller turns in place above θ_max"),
    Mutation("controller-turn-away-from-line", "rdkbook/robot/controller.py",
             "-1 if theta_error > 0 else 1)", "1 if theta_error > 0 else -1)",
             "turning in place turns towards the line's heading"),
    Mutation("controller-segment-ends-at-corner", "rdkbook/robot/controller.py",
             "end_tolerance=half_step, landing=landing)", "end_tolerance=0.0, landing=landing)",
             "the follower ends a segment half a step before its corner"),
    Mutation("controller-plan-without-localisation", "rdkbook/robot/controller.py",
             "estimator = Localisation(localisation_sigma, pose_rng) if localisation_sigma > 0 else None",
             "estimator = None",
             "follow_segments uses the localisation error it is given"),
    # ---------------------------------------------------------------- execution (§V-D)
    Mutation("execute-without-localisation", "rdkbook/execution/execute.py",
             "result = follow_segments(robot, segments, localisation_sigma=localisation_sigma, pose_rng=pose,",
             "result = follow_segments(robot, segments, localisation_sigma=0.0, pose_rng=pose,",
             "execution with localisation error differs from execution without"),
    Mutation("lines-merge-across-controllers", "rdkbook/planning/lines.py",
             "if joined and prev_ctrl == s.controller and abs(", "if joined and abs(",
             "plan_segments keeps a change of controller as a new line"),
    # ---------------------------------------------------------------- trials (§III-D, Table II)
    Mutation("trials-speed-from-rest", "rdkbook/risk/trials.py",
             "per_run.append((along[-1] - along[k]) / (time[-1] - time[k]))",
             "per_run.append((along[-1] - along[0]) / (time[-1] - time[0]))",
             "the speed of a run that starts from rest is its steady speed"),
    # ---------------------------------------------------------------- vehicle (§II noise)
    Mutation("vehicle-rocky-noise-from-carpet", "rdkbook/robot/vehicle.py",
             "e_lat = ground.noise * scale * z_lat + ground.drift * scale * self._drift",
             "e_lat = CARPET.noise * scale * z_lat + CARPET.drift * scale * self._drift",
             "rocky noise differs from carpet noise (footfall noise of the terrain under the foot)"),
    Mutation("vehicle-noise-switch-ignored", "rdkbook/robot/vehicle.py",
             "scale = speed * speed if self.noise else 0.0", "scale = speed * speed",
             "noise=False gives the same walk for every seed"),
    # ---------------------------------------------------------------- success model (eqs. 7–9)
    Mutation("success-eq8-exponent-inverted", "rdkbook/risk/success.py",
             "(length / self.length) * logp)", "(self.length / length) * logp)",
             "eq. 8: P(S̃(l)) = P(S̃(L))^(l/L)"),
    Mutation("success-eq9-risk-sign", "rdkbook/risk/success.py",
             "cost = time - mu * logp if mu > 0", "cost = time + mu * logp if mu > 0",
             "eq. 9: J = t − μ log P, risk only adds"),
    Mutation("success-negative-mu-accepted", "rdkbook/risk/success.py",
             "if not math.isfinite(value) or value < 0:", "if not math.isfinite(value):",
             "μ must be a finite number ≥ 0"),
    Mutation("success-fit-zero-below-first-success", "rdkbook/risk/success.py",
             "p[:first] = p[first] * delta[:first] / delta[first]", "p[:first] = 0.0",
             "the fitted curve falls linearly to 0 at δ = 0 below the first success"),
    # ---------------------------------------------------------------- lattice (§IV)
    Mutation("lattice-turns-free-when-charged", "rdkbook/planning/lattice.py",
             "cost[~straight] = turn_time if self.params.charge_turns else 0.0", "cost[~straight] = 0.0",
             "charged turns are not free",
             # the corner model (a turn in place beyond θ_max and an exit segment)
             (("extra = self.params.corner_time(self.class_turn[sel]) if is_corner else 0.0", "extra = 0.0"),)),
    Mutation("lattice-clearance-without-half-cell", "rdkbook/planning/lattice.py",
             "(np.sqrt(distance2) - 0.5) * resolution", "np.sqrt(distance2) * resolution",
             "clearance is the distance to the nearest collision cell less half a cell"),
    # ---------------------------------------------------------------- heuristic (§IV-A)
    Mutation("heuristic-scaled-1.3", "rdkbook/planning/heuristic.py",
             "return dijkstra(graph, directed=True, indices=row * nx + col).reshape(ny, nx)",
             "return 1.3 * dijkstra(graph, directed=True, indices=row * nx + col).reshape(ny, nx)",
             "the heuristic is admissible (and tight where the robot drives straight)"),
    Mutation("heuristic-8-connected", "rdkbook/planning/heuristic.py",
             "mu: float = 0.0, neighbours=NEIGHBOURS_16)", "mu: float = 0.0, neighbours=NEIGHBOURS_8)",
             "the heuristic is admissible along every lattice direction (16-connected)"),
    # ---------------------------------------------------------------- ARA* (§IV-A)
    Mutation("search-incons-dropped", "rdkbook/planning/search.py",
             "incons[s2] = None    # 12–13", "pass    # 12–13",
             "INCONS is not dropped: ARA*'s final cost equals Dijkstra's (generic implementation)"),
    Mutation("search-incons-dropped-ids", "rdkbook/planning/search.py",
             "incons.append(t)", "pass",
             "INCONS is not dropped: ARA*'s final cost equals Dijkstra's (integer implementation)"),
    Mutation("search-eps-never-decreases", "rdkbook/planning/search.py",
             "return max(1.0, round(eps - eps_step, 12))", "return eps",
             "ε actually decreases to 1 (and a broken decrease cannot hang)"),
    Mutation("search-loop-bound-too-tight", "rdkbook/planning/search.py",
             "return eps, eps_step, time_budget, math.ceil(decreases) + 2",
             "return eps, eps_step, time_budget, math.ceil(decreases)",
             "the bound on line 07' lets every search of an allowed schedule run"),
    Mutation("search-closed-not-cleared", "rdkbook/planning/search.py",
             "closed.clear()                       # 11'", "pass                       # 11'",
             "each search re-opens the states it needs (CLOSED emptied, line 11')"),
    Mutation("search-bound-is-eps", "rdkbook/planning/search.py",
             "return max(1.0, min(eps, g_goal / lower))", "return max(1.0, eps)",
             "the bound ε' is g(goal) / min(g + h) over OPEN ∪ INCONS"),
    Mutation("search-heuristic-not-inflated", "rdkbook/planning/search.py",
             "heapq.heappush(heap, (g[s] + eps * hs, hs, counter, s))",
             "heapq.heappush(heap, (g[s] + hs, hs, counter, s))",
             "fvalue = g + ε h (both implementations expand the same states)"),
    # ---------------------------------------------------------------- planner (§IV, §V-B)
    Mutation("planner-heuristic-cache-by-goal", "rdkbook/planning/planner.py",
             "key = (goal, mu)", "key = goal",
             "replanning with a new μ on one Planner equals a fresh Planner (heuristic cache keyed by goal and μ)"),
    Mutation("planner-costs-cache-ignores-mu", "rdkbook/planning/planner.py",
             "if self._costs is None or self._costs.mu != mu:", "if self._costs is None:",
             "replanning with a new μ on one Planner equals a fresh Planner (edge costs follow μ)"),
    Mutation("planner-p-success-skips-first-segment", "rdkbook/planning/planner.py",
             "else -math.inf for seg in segments)", "else -math.inf for seg in segments[1:])",
             "eq. 7: a plan's P is the product of its segments' P"),
)

#: Tests that compare with shipped files (golden files): a second net, not the one that should
#: catch a bug first.  Matched as prefixes of the test id.
GOLDEN_TESTS: tuple[str, ...] = (
    "tests/course/test_reproduce_and_cli.py::test_readme_table_is_what_reproduce_prints",
    "tests/course/test_reproduce_and_cli.py::test_docs_table_is_what_reproduce_prints",
    "tests/risk/test_success.py::test_shipped_success_table_is_the_one_the_trials_give",
)

#: What the copy leaves out when the repository is not a git checkout.
_IGNORE = shutil.ignore_patterns(".git", "__pycache__", "*.pyc", ".hypothesis", ".pytest_cache", ".venv*",
                                 "venv", "build", "dist", "*.egg-info", ".ipynb_checkpoints")


@dataclass(frozen=True)
class Result:
    mutation: Mutation | None  # None: the baseline
    status: str                # caught, golden, timeout, survived, not-applied, error
    test: str                  # the first failing test, or why it was not applied
    seconds: float


# ---------------------------------------------------------------------- the scratch copy
def _repo_files(root: Path) -> list[Path] | None:
    """Tracked and untracked-but-not-ignored files and symbolic links (git), or None when git cannot say."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=root,
                             capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return [Path(p) for p in out.decode().split("\0") if p and ((root / p).is_file() or (root / p).is_symlink())]


def make_scratch(root: Path = ROOT) -> Path:
    """A fresh copy of the repository in a temporary directory (symbolic links stay links, e.g.
    ``docs/notebooks`` → ``../notebooks``, so that they point into the copy)."""
    scratch = Path(tempfile.mkdtemp(prefix="rdkbook-mutate-"))
    files = _repo_files(root)
    if files is None:
        shutil.copytree(root, scratch, ignore=_IGNORE, dirs_exist_ok=True, symlinks=True)
    else:
        for rel in files:
            (scratch / rel).parent.mkdir(parents=True, exist_ok=True)
            if (root / rel).is_symlink():
                os.symlink(os.readlink(root / rel), scratch / rel)
            else:
                shutil.copy2(root / rel, scratch / rel)
    return scratch


def _clean(scratch: Path) -> None:
    """Drop what a test run leaves behind that could carry over to the next run."""
    for cache in list(scratch.rglob("__pycache__")):
        shutil.rmtree(cache, ignore_errors=True)
    shutil.rmtree(scratch / ".hypothesis", ignore_errors=True)


# ---------------------------------------------------------------------- one run
def _first_failure(xml: Path) -> tuple[str, str] | None:
    """``(test id, message)`` of the first failed or erroring test case of a JUnit XML report."""
    try:
        tree = ET.parse(xml)
    except (OSError, ET.ParseError):
        return None
    for case in tree.iter("testcase"):
        for child in case:
            if child.tag in ("failure", "error"):
                classname, name = case.get("classname", ""), case.get("name", "")
                parts = classname.split(".")
                # "tests.test_x" or "tests.test_x.TestClass" → tests/test_x.py[::TestClass]::name
                for i in range(len(parts), 0, -1):
                    module = Path(*parts[:i]).with_suffix(".py")
                    if (ROOT / module).exists() or i == 1:
                        rest = parts[i:]
                        break
                test_id = "::".join([module.as_posix(), *rest, name])
                return test_id, (child.get("message") or "") + "\n" + (child.text or "")
    return None


def run_tests(scratch: Path, args: argparse.Namespace, first: str | None = None) -> tuple[str, str]:
    """Run the unit tests in ``scratch`` (``first``, a test file, before the others); return
    ``(status, first failing test)``."""
    _clean(scratch)
    xml = scratch / ".mutate-junit.xml"
    xml.unlink(missing_ok=True)
    paths = list(args.tests)
    if first and (scratch / first).exists() and paths == ["tests"]:
        # the files one by one, ``first`` in front (pytest keeps the order of files it is given, but
        # runs a file that is also inside a directory it is given in the directory's order)
        others = sorted(p.relative_to(scratch).as_posix() for p in (scratch / "tests").glob("test_*.py"))
        paths = [first] + [p for p in others if p != first]
    cmd = [sys.executable, "-m", "pytest", *paths, "-o", "addopts=", "-x", "-q", "-p", "no:cacheprovider",
           f"--timeout={args.timeout:g}", "--hypothesis-seed=0", f"--junitxml={xml}", *args.pytest_args]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(scratch), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep),
               PYTHONDONTWRITEBYTECODE="1")
    proc = subprocess.Popen(cmd, cwd=scratch, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        output, _ = proc.communicate(timeout=args.run_timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return "timeout", f"(the whole run passed --run-timeout={args.run_timeout:g} s)"
    text = output.decode(errors="replace")
    if proc.returncode == 0:
        return "survived", ""
    failure = _first_failure(xml)
    if proc.returncode == 1 and failure is not None:
        test, message = failure
        if "Timeout" in message.split("\n", 1)[0]:
            return "timeout", test
        if test.startswith(GOLDEN_TESTS):
            return "golden", test
        return "caught", test
    last = [line for line in text.strip().splitlines() if line.strip()][-1:] or ["no output"]
    where = failure[0] if failure else last[0]
    return "error", f"pytest exit {proc.returncode}: {where}"[:200]


def apply_and_run(mutation: Mutation, scratch: Path, args: argparse.Namespace) -> Result:
    t0 = time.perf_counter()
    path = scratch / mutation.path
    if not path.exists():
        return Result(mutation, "not-applied", f"{mutation.path} does not exist", 0.0)
    source = path.read_text(encoding="utf-8")
    mutated, why = mutation.edit(source)
    if mutated is None:
        return Result(mutation, "not-applied", why, 0.0)
    try:
        path.write_text(mutated, encoding="utf-8")
        first = None if args.no_focus else f"tests/{Path(mutation.path).parent.name}/test_contracts_{Path(mutation.path).stem}.py"
        status, test = run_tests(scratch, args, first)
    finally:
        path.write_text(source, encoding="utf-8")
    return Result(mutation, status, test, time.perf_counter() - t0)


# ---------------------------------------------------------------------- the table
def print_table(results: list[Result], out=sys.stdout) -> None:
    width = max(len(r.mutation.name) for r in results)
    print(f"{'mutation':<{width}}  {'result':<11}  first failing test / note", file=out)
    print(f"{'-' * width}  {'-' * 11}  {'-' * 40}", file=out)
    for r in results:
        print(f"{r.mutation.name:<{width}}  {r.status:<11}  {r.test}", file=out)
    counts = {s: sum(r.status == s for r in results)
              for s in ("caught", "golden", "timeout", "survived", "error", "not-applied")}
    applied = len(results) - counts["not-applied"]
    print(f"\nscore: {counts['caught']}/{applied} applied mutations caught by a direct test; "
          + ", ".join(f"{n} {s}" for s, n in counts.items() if s != "caught"), file=out)


def _parser() -> argparse.ArgumentParser:
    class Parser(argparse.ArgumentParser):
        def error(self, message: str):  # one line, exit status 2 (the project's rule for bad input)
            print(f"mutate.py: error: {message}", file=sys.stderr)
            raise SystemExit(2)

    p = Parser(description="Apply plausible one-line bugs to a scratch copy, one at a time, and see which "
                           "unit test catches each.")
    p.add_argument("--list", action="store_true", help="list the mutations and what each breaks, and exit")
    p.add_argument("--only", action="append", metavar="NAME", default=[], help="run only this mutation (repeatable)")
    p.add_argument("--jobs", type=int, default=1, help="mutations run at the same time, each in its own copy (default 1)")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 unless every applied mutation is caught by a direct (non-golden) test")
    p.add_argument("--timeout", type=float, default=300.0, help="pytest-timeout limit per test [s] (default 300)")
    p.add_argument("--run-timeout", type=float, default=1800.0,
                   help="limit for one whole test run [s] (default 1800)")
    p.add_argument("--tests", nargs="+", default=["tests"], metavar="PATH",
                   help="what pytest runs (default: tests)")
    p.add_argument("--pytest-args", default="", metavar="ARGS", help="extra pytest arguments, one string")
    p.add_argument("--no-focus", action="store_true",
                   help="run the tests in pytest's order only (default: the mutated module's "
                        "tests/<wing>/test_contracts_<module>.py first)")
    p.add_argument("--no-baseline", action="store_true", help="skip the check that the unmutated suite passes")
    p.add_argument("--keep", action="store_true", help="keep the scratch copies (their paths are printed)")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    names = [m.name for m in MUTATIONS]
    assert len(set(names)) == len(names), "mutation names must be unique"
    unknown = [n for n in args.only if n not in names]
    if unknown:
        parser.error(f"unknown mutation {unknown[0]!r}; `--list` shows the {len(names)} names")
    if args.jobs < 1:
        parser.error(f"--jobs={args.jobs} must be at least 1")
    if not (args.timeout > 0 and args.run_timeout > 0):
        parser.error("--timeout and --run-timeout must be positive numbers of seconds")
    try:
        args.pytest_args = shlex.split(args.pytest_args)
    except ValueError as exc:
        parser.error(f"--pytest-args {args.pytest_args!r}: {exc}")
    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    if args.list:
        for m in chosen:
            path = ROOT / m.path
            why = m.edit(path.read_text(encoding="utf-8"))[1] if path.exists() else f"{m.path} does not exist"
            note = f"  [not applicable here: {why}]" if why else ""
            print(f"{m.name}{note}\n    {m.path}: {m.original!r}\n    → {m.replacement!r}\n    breaks: {m.breaks}")
        return 0

    scratches = [make_scratch() for _ in range(min(args.jobs, len(chosen)))]
    print(f"scratch copies: {', '.join(map(str, scratches))}", file=sys.stderr)
    try:
        if not args.no_baseline:
            t0 = time.perf_counter()
            status, test = run_tests(scratches[0], args)
            print(f"baseline (no mutation): {'passes' if status == 'survived' else status + ' ' + test} "
                  f"({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
            if status != "survived":
                print(f"mutate.py: the unmutated suite does not pass ({status}: {test}); fix that first",
                      file=sys.stderr)
                return 1
        free = list(scratches)
        lock = threading.Lock()

        def task(m: Mutation) -> Result:
            with lock:
                scratch = free.pop()
            try:
                r = apply_and_run(m, scratch, args)
            finally:
                with lock:
                    free.append(scratch)
            print(f"  {m.name}: {r.status} {r.test} ({r.seconds:.0f} s)", file=sys.stderr, flush=True)
            return r

        with ThreadPoolExecutor(max_workers=len(scratches)) as pool:
            results = list(pool.map(task, chosen))
    finally:
        if not args.keep:
            for s in scratches:
                shutil.rmtree(s, ignore_errors=True)
    print_table(results)
    bad = [r for r in results if r.status in ("survived", "golden", "timeout", "error")]
    return 1 if args.strict and bad else 0


if __name__ == "__main__":
    sys.exit(main())
