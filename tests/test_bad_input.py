"""Every bad input is one line on stderr naming the culprit, exit status 2, and leaves no file behind
(issue 10).  The table covers maps, trials, poses, μ, options and files.

All the cases run through ``rdkbook.cli.main`` in the test process (capturing each case's stdout,
stderr, exit status and any escaping traceback, and checking after each case that the shipped data
and the working directory are unchanged), so the table stays cheap; a few cases (the one-line error
of ``python -m rdkbook``, broken pipe, Ctrl-C, ``--version``) run end to end as real processes.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import signal
import subprocess
import sys
import time
import traceback
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rdkbook.cli import main

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data"

TINY_MAP = """resolution 0.05
legend # obstacle
legend . carpet
legend r rocky
grid
....................
....................
.....##.............
.....##....rrrr.....
...........rrrr.....
....................
"""
GOOD = ["--map", "tiny.map", "--start", "0.05,0.05,0", "--goal", "0.9,0.25,0", "--mu", "1", "--robot", "point"]


def plan(*changes: str, drop: tuple[str, ...] = ()) -> list[str]:
    """The good ``plan`` command line with options replaced (``--opt value`` pairs) or dropped."""
    argv = list(GOOD)
    pairs = dict(zip(argv[::2], argv[1::2]))
    for opt in drop:
        pairs.pop(opt)
    i = 0
    extra: list[str] = []
    while i < len(changes):
        opt = changes[i]
        if i + 1 < len(changes) and not changes[i + 1].startswith("--"):
            if opt in pairs:
                pairs[opt] = changes[i + 1]
            else:
                extra += [opt, changes[i + 1]]
            i += 2
        else:
            extra.append(opt)
            i += 1
    return ["plan", *[x for kv in pairs.items() for x in kv], *extra]


# (id, argv, culprit: a substring the one stderr line must contain)
CASES: list[tuple[str, list[str], str]] = [
    # ------------------------------------------------------------------ maps
    ("map-directory", plan("--map", "adir"), "adir is a directory"),
    ("map-binary", plan("--map", "binary.bin"), "binary.bin is a binary file"),
    ("map-latin1", plan("--map", "latin1.map"), "latin1.map is not UTF-8"),
    ("map-misspelt-shipped", plan("--map", "exampel_4x4"), "shipped maps: example_4x4, field_20x20"),
    ("map-missing-file", plan("--map", "missing.map"), "'missing.map'"),
    ("map-unknown-char", plan("--map", "char.map"), "char.map line 5, column 2: unknown character '?'"),
    ("map-no-resolution", plan("--map", "nores.map"), "no 'resolution' line"),
    ("map-bad-resolution", plan("--map", "badres.map"), "resolution '-1' is not a positive number"),
    ("map-ragged-rows", plan("--map", "ragged.map"), "row has 3 characters, expected 2"),
    ("map-terrain-not-a-word", plan("--map", "word.map"), "means 'wet!'"),
    ("map-terrain-not-in-table", plan("--map", "grass.map"), "no data for terrain(s) grass"),
    ("map-empty-file", plan("--map", "empty.map"), "empty.map: no 'resolution' line"),
    ("map-duplicate-legend", plan("--map", "dup.map"), "character '.' is already in the legend"),
    ("map-no-grid-rows", plan("--map", "norows.map"), "the map is empty"),
    # ------------------------------------------------------------------ poses
    ("start-semicolons", plan("--start", "0.4;0.8"), "start '0.4;0.8' must be 'x,y,θ'"),
    ("start-two-numbers", plan("--start", "0.4,0.8"), "start '0.4,0.8' must be 'x,y,θ'"),
    ("start-words", plan("--start", "a,b,c"), "start 'a,b,c' must be 'x,y,θ'"),
    ("start-nan", plan("--start", "nan,0.1,0"), "start 'nan,0.1,0' must be finite"),
    ("start-off-map", plan("--start", "9,9,0"), "start (x, y) = (9, 9) m lies off the map"),
    ("start-negative-spaced", plan("--start", "-1,0,0"), "start (x, y) = (-1, 0) m lies off the map"),
    ("goal-negative-equals", [*plan(drop=("--goal",)), "--goal=-0.5,0.1,0"], "goal (x, y) = (-0.5, 0.1) m"),
    ("start-in-collision", plan("--start", "0.275,0.175,0"), "start (0.275, 0.175) m at 0.0° is in collision"),
    ("goal-in-collision", plan("--goal", "0.275,0.175,90"), "goal (0.275, 0.175) m at 90.0° is in collision"),
    ("start-missing", plan(drop=("--start",)), "the following arguments are required: --start"),
    ("goal-off-map-y", plan("--goal", "0.5,0.35,0"), "goal (x, y) = (0.5, 0.35) m lies off the map"),
    # ------------------------------------------------------------------ μ
    ("mu-negative", plan("--mu", "-2"), "μ=-2.0"),
    ("mu-word", plan("--mu", "abc"), "argument --mu: invalid float value: 'abc'"),
    ("mu-nan", plan("--mu", "nan"), "μ=nan"),
    ("mu-inf", plan("--mu", "inf"), "μ=inf"),
    ("mu-missing", plan(drop=("--mu",)), "the following arguments are required: --mu"),
    # ------------------------------------------------------------------ options
    ("footprint-one-number", plan("--footprint", "0.5", drop=("--robot",)), "argument --footprint: '0.5'"),
    ("footprint-zero", plan("--footprint", "0x0.4", drop=("--robot",)), "argument --footprint: '0x0.4'"),
    ("footprint-centimetres", plan("--footprint", "50x40", drop=("--robot",)), "the footprint 50 × 40 m fits on map 'tiny'"),
    ("footprint-and-robot", plan("--footprint", "0.5x0.4"), "give --footprint or --robot, not both"),
    ("robot-unknown", plan("--robot", "rhex"), "argument --robot: invalid choice: 'rhex'"),
    ("turn-rate-zero", plan("--turn-rate", "0"), "argument --turn-rate: '0' must be a number > 0"),
    ("turn-rate-negative", plan("--turn-rate", "-1"), "argument --turn-rate: '-1' must be a number > 0"),
    ("margin-negative", plan("--margin", "-0.1"), "argument --margin: '-0.1' must be a number ≥ 0"),
    ("turn-margin-negative", plan("--turn-margin", "-0.05"), "argument --turn-margin: '-0.05' must be a number ≥ 0"),
    ("turn-margin-nan", plan("--turn-margin", "nan"), "argument --turn-margin: 'nan'"),
    ("eps-below-one", plan("--eps", "0.5"), "eps=0.5 must be a finite number ≥ 1"),
    ("eps-step-zero", plan("--eps-step", "0"), "argument --eps-step: '0' must be a number > 0"),
    ("time-budget-zero", plan("--time-budget", "0"), "argument --time-budget: '0' must be a number > 0"),
    ("plot-directory", plan("--plot", "adir"), "--plot adir is a directory"),
    ("plot-extension", plan("--plot", "plan.txt"), "--plot plan.txt: expected a file ending in .png"),
    ("plot-no-folder", plan("--plot", "nowhere/plan.png"), "does not exist"),
    ("terrain-order-incomplete", plan("--terrain-order", "carpet"), "leaves out terrain(s) rocky"),
    ("terrain-order-empty", plan("--terrain-order", ""), "argument --terrain-order: '' must be comma-separated"),
    ("unknown-option", plan("--speed", "3"), "unrecognized arguments: --speed 3"),
    ("unknown-command", ["plna"], "invalid choice: 'plna'"),
    ("gaits-seed-negative", ["gaits", "--seed", "-1"], "argument --seed: '-1' must be an integer ≥ 0"),
    ("gaits-seed-word", ["gaits", "--seed", "x"], "argument --seed: invalid int value: 'x'"),
    ("characterize-seed-negative", ["characterize", "--seed", "-1"], "argument --seed: '-1' must be an integer"),
    ("characterize-runs-zero", ["characterize", "--runs", "0"], "argument --runs: '0' must be an integer ≥ 1"),
    ("characterize-jobs-zero", ["characterize", "--jobs", "0"], "argument --jobs: '0' must be an integer ≥ 1"),
    ("characterize-terrains-empty", ["characterize", "--terrains", ""], "argument --terrains: ''"),
    ("characterize-terrains-gap", ["characterize", "--terrains", "carpet,,rocky"], "'carpet,,rocky'"),
    ("characterize-terrain-unknown", ["characterize", "--runs", "1", "--terrains", "lava"], "unknown terrain 'lava'"),
    ("characterize-out-directory", ["characterize", "--out", "adir"], "--out adir is a directory"),
    ("success-out-directory", ["success", "--trials", "trials.csv", "--out", "adir"], "--out adir is a directory"),
    ("success-out-empty", ["success", "--trials", "trials.csv", "--out", ""], "--out '' names no file"),
    ("success-length-zero", ["success", "--length", "0"], "argument --length: '0' must be a number > 0"),
    ("success-length-too-long", ["success", "--trials", "trials.csv", "--length", "5", "--out", "s.csv"],
     "no run reaches the characteristic length L=5.0 m"),
    ("reproduce-out-file", ["reproduce", "--out", "trials.csv"], "--out trials.csv is a file"),
    ("reproduce-seed-negative", ["reproduce", "--seed", "-3"], "argument --seed: '-3'"),
    # ------------------------------------------------------------------ trial tables
    ("trials-directory", ["success", "--trials", "adir", "--out", "s.csv"], "adir is a directory"),
    ("trials-binary", ["success", "--trials", "binary.bin", "--out", "s.csv"], "binary.bin is a binary file"),
    ("trials-missing", ["success", "--trials", "none.csv", "--out", "s.csv"], "no trial table at none.csv"),
    ("trials-empty", ["success", "--trials", "empty.csv", "--out", "s.csv"], "empty.csv: the file is empty"),
    ("trials-semicolons", ["success", "--trials", "semicolon.csv", "--out", "s.csv"], "separated by ';', not commas"),
    ("trials-tabs", ["success", "--trials", "tab.csv", "--out", "s.csv"], "separated by tab, not commas"),
    ("trials-nan", ["success", "--trials", "nan.csv", "--out", "s.csv"],
     "column 'x_m' has a missing or non-numeric value nan at line 7"),
    ("trials-text-in-number", ["success", "--trials", "text.csv", "--out", "s.csv"], "value 'soon' at line 5"),
    ("trials-centimetres", ["success", "--trials", "cm.csv", "--out", "s.csv"], "is along_m in cm? expected metres"),
    ("trials-millimetres", ["success", "--trials", "mm.csv", "--out", "s.csv"], "is along_m in mm? expected metres"),
    ("trials-cross-track-cm", ["success", "--trials", "xt.csv", "--out", "s.csv"], "cross_track_m reaches"),
    ("trials-degrees", ["success", "--trials", "degrees.csv", "--out", "s.csv"], "is it in degrees? expected radians"),
    ("trials-missing-column", ["success", "--trials", "nocol.csv", "--out", "s.csv"], "missing column(s) cross_track_m"),
    ("trials-wrong-unit", ["success", "--trials", "unit.csv", "--out", "s.csv"], "'x_cm' has the wrong unit"),
    ("trials-time-backwards", ["success", "--trials", "backwards.csv", "--out", "s.csv"], "not strictly increasing"),
    ("trials-run-not-integer", ["success", "--trials", "runfloat.csv", "--out", "s.csv"],
     "column 'run' must hold integers, found 0.5 at line 2"),
    ("trials-latin1", ["success", "--trials", "latin1.map", "--out", "s.csv"], "latin1.map is not UTF-8"),
    # ------------------------------------------------------------------ success tables
    ("success-directory", plan("--success", "adir"), "adir is a directory"),
    ("success-binary", plan("--success", "binary.bin"), "binary.bin is a binary file"),
    ("success-missing", plan("--success", "none.csv"), "no success table at none.csv"),
    ("success-missing-columns", plan("--success", "trials.csv"), "trials.csv: missing column(s) length_m"),
    ("success-semicolons", plan("--success", "success_semicolon.csv"), "separated by ';'"),
    ("success-p-above-one", plan("--success", "success_p2.csv"), "success_p2.csv: P for (slow, carpet) must lie in [0, 1]"),
    ("success-lacks-map-terrain", plan("--success", "success_carpet.csv"), "no data for terrain(s) rocky"),
]


def _write_inputs(folder: Path) -> None:
    """The tiny files the cases name, in the cases' working directory."""
    (folder / "adir").mkdir()
    (folder / "tiny.map").write_text(TINY_MAP)
    (folder / "binary.bin").write_bytes(bytes(range(256)) * 4)
    (folder / "latin1.map").write_bytes("resolution 0.05\nlegend . caf\xe9\ngrid\n.\n".encode("latin-1"))
    (folder / "char.map").write_text("resolution 0.05\nlegend . carpet\ngrid\n..\n.?\n")
    (folder / "nores.map").write_text("legend . carpet\ngrid\n..\n")
    (folder / "badres.map").write_text("resolution -1\nlegend . carpet\ngrid\n..\n")
    (folder / "ragged.map").write_text("resolution 0.05\nlegend . carpet\ngrid\n..\n...\n")
    (folder / "word.map").write_text("resolution 0.05\nlegend . wet!\ngrid\n..\n")
    (folder / "grass.map").write_text(TINY_MAP.replace("legend r rocky", "legend r grass"))
    (folder / "empty.map").write_text("")
    (folder / "dup.map").write_text("resolution 0.05\nlegend . carpet\nlegend . rocky\ngrid\n..\n")
    (folder / "norows.map").write_text("resolution 0.05\nlegend . carpet\ngrid\n\n")
    (folder / "empty.csv").write_text("")

    shipped = pd.read_csv(DATA / "trials.csv")
    trials = shipped[(shipped.controller == "slow") & (shipped.terrain == "carpet") & (shipped.run < 2)]
    trials = trials.reset_index(drop=True)
    trials.to_csv(folder / "trials.csv", index=False)
    trials.to_csv(folder / "semicolon.csv", index=False, sep=";")
    trials.to_csv(folder / "tab.csv", index=False, sep="\t")
    nan = trials.astype({"x_m": object})
    nan.loc[5, "x_m"] = np.nan                       # data row 5 is line 7 (header = line 1)
    nan.to_csv(folder / "nan.csv", index=False)
    text = trials.astype({"time_s": object})
    text.loc[3, "time_s"] = "soon"
    text.to_csv(folder / "text.csv", index=False)
    for name, factor in (("cm", 100), ("mm", 1000)):
        scaled = trials.copy()
        for col in ("x_m", "y_m", "along_m", "cross_track_m"):
            scaled[col] *= factor
        scaled.to_csv(folder / f"{name}.csv", index=False)
    trials.assign(cross_track_m=trials.cross_track_m * 100).to_csv(folder / "xt.csv", index=False)
    trials.assign(heading_error_rad=np.degrees(trials.heading_error_rad) + 200).to_csv(
        folder / "degrees.csv", index=False)
    trials.drop(columns=["cross_track_m"]).to_csv(folder / "nocol.csv", index=False)
    trials.rename(columns={"x_m": "x_cm"}).to_csv(folder / "unit.csv", index=False)
    trials.iloc[::-1].to_csv(folder / "backwards.csv", index=False)
    trials.assign(run=trials.run + 0.5).to_csv(folder / "runfloat.csv", index=False)

    success = pd.read_csv(DATA / "success.csv")
    success.to_csv(folder / "success_semicolon.csv", index=False, sep=";")
    p2 = success.copy()
    p2.loc[0, "p_model"] = 2.0
    p2.to_csv(folder / "success_p2.csv", index=False)
    success[success.terrain == "carpet"].to_csv(folder / "success_carpet.csv", index=False)


def _snapshot(folder: Path) -> dict[str, object]:
    """Every file under ``folder`` by its size and modification time (and every directory)."""
    return {str(p): (p.stat().st_size, p.stat().st_mtime_ns) if p.is_file() else "dir" for p in sorted(folder.rglob("*"))}


def _digest(folder: Path) -> dict[str, str]:
    return {str(p): hashlib.sha1(p.read_bytes()).hexdigest() for p in sorted(folder.rglob("*")) if p.is_file()}


def _git_status_data() -> str | None:
    try:
        return subprocess.run(["git", "status", "--porcelain", "--", "data"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Every case through ``rdkbook.cli.main`` in this process, in a folder of its input files: its
    exit status, stdout and stderr, any traceback that escaped, and whether the shipped data and the
    folder were left as they were."""
    folder = tmp_path_factory.mktemp("bad-input")
    _write_inputs(folder)
    status_before, digest_before = _git_status_data(), _digest(DATA)
    data_before, cwd_before = _snapshot(DATA), _snapshot(folder)
    out: dict[str, dict] = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(folder)
        for name, argv, _ in CASES:
            stdout, stderr = io.StringIO(), io.StringIO()
            escaped = None
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                try:
                    code = main(list(argv))
                except SystemExit as exc:
                    code = exc.code
                except BaseException:  # noqa: BLE001 - a traceback that would reach the user
                    code, escaped = None, traceback.format_exc()
            out[name] = {"code": code, "out": stdout.getvalue(), "err": stderr.getvalue(), "escaped": escaped,
                         "data_unchanged": _snapshot(DATA) == data_before, "cwd_unchanged": _snapshot(folder) == cwd_before}
    out["_data_unchanged"] = _digest(DATA) == digest_before
    out["_git_status_unchanged"] = _git_status_data() == status_before
    return out


def test_the_table_is_large_and_its_ids_unique():
    assert len(CASES) >= 50
    assert len({name for name, _, _ in CASES}) == len(CASES)


@pytest.mark.parametrize("name, argv, culprit", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_naming_the_culprit(results, name, argv, culprit):
    r = results[name]
    assert r["escaped"] is None, f"a traceback escaped:\n{r['escaped']}"
    assert r["code"] == 2, (r["code"], r["err"])
    lines = r["err"].splitlines()
    assert len(lines) == 1, r["err"]
    command = argv[0] if argv[0] in ("plan", "gaits", "characterize", "success", "reproduce") else None
    assert lines[0].startswith(f"rdkbook {command}: error: " if command else "rdkbook: error: "), lines[0]
    assert culprit in lines[0], lines[0]
    assert "Traceback" not in r["err"] and "np.float64" not in r["err"]
    assert r["out"] == ""
    assert r["data_unchanged"], "the shipped data/ changed"
    assert r["cwd_unchanged"], "a file was left in the working directory"


def test_git_status_of_data_is_unchanged(results):
    assert results["_git_status_unchanged"] and results["_data_unchanged"]


# ---------------------------------------------------------------------- real processes
def _run(argv, cwd, **kwargs):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "rdkbook", *argv], cwd=cwd, capture_output=True, text=True,
                          env=env, timeout=300, **kwargs)


def test_python_dash_m_gives_the_same_one_line(tmp_path):
    (tmp_path / "tiny.map").write_text(TINY_MAP)
    proc = _run(plan("--mu", "-2"), tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.splitlines() == ["rdkbook plan: error: μ=-2.0 must be a finite number ≥ 0 (eq. 9 weighs −μ log P)"]
    proc = _run(["plan", "--map", "exampel_4x4", "--start", "0,0,0", "--goal", "1,1,0", "--mu", "1"], tmp_path)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1 and "example_4x4" in proc.stderr


def test_version(tmp_path):
    from rdkbook import __version__

    proc = _run(["--version"], tmp_path)
    assert proc.returncode == 0 and proc.stdout.strip() == f"rdkbook {__version__}"
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert f'version = "{__version__}"' in pyproject


def test_broken_pipe_is_one_line(tmp_path):
    (tmp_path / "tiny.map").write_text(TINY_MAP)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-m", "rdkbook", "plan", *GOOD], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env)
    proc.stdout.close()                                    # like `| head` that has read enough
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == 2
    assert err.splitlines() == ["rdkbook plan: error: the output pipe was closed before all output was written "
                                "(broken pipe)"]


def _interruptible() -> None:
    """In the child: Ctrl-C's default disposition.  An xdist worker ignores SIGINT, and a process
    started with SIGINT ignored keeps ignoring it (Python installs its KeyboardInterrupt handler only
    over the default), so without this the command would run to the end."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_ctrl_c_during_characterize_exits_130_and_writes_nothing(tmp_path, jobs):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-m", "rdkbook", "characterize", "--runs", "38", "--jobs", jobs,
                             "--json"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            start_new_session=True, preexec_fn=_interruptible)
    time.sleep(2.0 if jobs == "1" else 3.0)                # imports done, trials under way (456 runs: ≥ 6 s)
    assert proc.poll() is None, "characterize finished before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)                     # Ctrl-C: the command and its worker processes
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert out == b"" and err.decode().splitlines() == ["rdkbook characterize: interrupted; nothing was written"]
    assert list(tmp_path.iterdir()) == []                  # no trials.csv, no temporary file


def test_interrupted_write_leaves_the_old_file(tmp_path):
    from rdkbook.io import write_csv_atomic

    path = tmp_path / "table.csv"
    path.write_text("old\n")
    df = pd.DataFrame({"a": np.arange(100_000)})

    class Interrupting(pd.DataFrame):
        def to_csv(self, fh, **kwargs):
            fh.write("a\n0\n1\n")
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_csv_atomic(Interrupting(df), path, "%.3f")
    assert path.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["table.csv"]
