"""Bring your own robot, terrains and data (issue 10): the walkthrough of docs/own-data.md end to end,
and "rough" terrain taken from the data rather than from a list of names."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rdkbook.planning.lattice import Footprint
from rdkbook.planning.maps import parse_map
from rdkbook.planning.planner import Planner, terrain_roughness
from rdkbook.risk.success import SuccessModel, load_success_model

ROOT = Path(__file__).resolve().parent.parent


def _data_fingerprint() -> dict:
    """Every file under data/ with its bytes' hash (works without git, e.g. in tools/mutate.py's copies)."""
    import hashlib

    return {str(f.relative_to(ROOT)): hashlib.sha256(f.read_bytes()).hexdigest()
            for f in sorted((ROOT / "data").rglob("*")) if f.is_file()}


def _walkthrough() -> str:
    """The shell block of the page's walkthrough section, exactly as the reader sees it."""
    page = (ROOT / "docs" / "own-data.md").read_text()
    section = page.split("\n## The walkthrough\n", 1)[1].split("\n## ", 1)[0]
    return re.search(r"```bash\n(.*?)```", section, re.S).group(1)


def test_the_docs_walkthrough_runs_end_to_end(tmp_path):
    script = _walkthrough()
    assert "mkdir -p /tmp/my-robot && cd /tmp/my-robot" in script
    script = script.replace("/tmp/my-robot", str(tmp_path / "my-robot"))
    status = _data_fingerprint()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    prelude = f'set -euo pipefail\nrdkbook() {{ "{sys.executable}" -m rdkbook "$@"; }}\n'
    proc = subprocess.run(["bash", "-c", prelude + script], capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    folder = tmp_path / "my-robot"
    success = pd.read_csv(folder / "mine-success.csv")
    assert set(success.controller) == {"walk", "trot"} and set(success.terrain) == {"lino", "gravel"}
    assert "written to " + str(folder / "mine-success.csv") in proc.stdout
    assert re.search(r"time [\d.]+ s, P\(success\) [\d.]+", proc.stdout)
    rows = [line.split() for line in proc.stdout.splitlines() if re.match(r"\s*\d+\s+\(", line)]
    assert rows and {r[-5] for r in rows} <= {"lino", "gravel"}
    assert {r[-6] for r in rows} <= {"walk", "trot", "turn_in_place"} and {r[-6] for r in rows} & {"walk", "trot"}
    assert (folder / "mine.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "picture written to " + str(folder / "mine.png") in proc.stdout
    assert _data_fingerprint() == status                     # the shipped data untouched


def _model(p_smooth: float, p_rough: float, smooth: str, rough: str) -> SuccessModel:
    delta = np.linspace(0.01, 0.5, 50)
    p = {}
    for t, top in ((smooth, p_smooth), (rough, p_rough)):
        p[("walk", t)] = np.minimum(top, delta / 0.05)
    return SuccessModel(1.0, delta, p, {("walk", smooth): 0.5, ("walk", rough): 0.5})


# a 2 x 1 m map, "moss" above y = 0.5 m and "grit" below: a plan from the grit to the moss crosses the
# boundary, and the segment that crosses it touches both terrains
STRADDLE = ("resolution 0.05\nlegend m moss\nlegend g grit\ngrid\n" + ("m" * 40 + "\n") * 10 + ("g" * 40 + "\n") * 10)


@pytest.mark.parametrize("rough", ["moss", "grit"])
def test_the_roughest_terrain_under_a_segment_comes_from_the_data(rough):
    smooth = {"moss": "grit", "grit": "moss"}[rough]
    model = _model(0.99, 0.6, smooth, rough)
    assert terrain_roughness(model) == (smooth, rough)
    m = parse_map(STRADDLE, name="straddle")
    robot = Footprint(0.1, 0.1)
    for order, expected in ((None, rough), ([rough, smooth], smooth)):  # from the data, or as the user states
        pl = Planner(m, robot, model, terrain_order=order)
        assert pl.map.terrains == ((smooth, rough) if order is None else tuple(order))
        p = pl.plan((0.375, 0.275, 0.0), (1.625, 0.725, 0.0), mu=1.0)
        crossing = [s for s in p.segments if s.controller != "turn_in_place"
                    and min(s.start[1], s.end[1]) < 0.5 < max(s.start[1], s.end[1])]
        assert p.found and crossing
        assert {s.terrain for s in crossing} == {expected}


def test_shipped_terrains_keep_their_order_under_the_shipped_table():
    order = terrain_roughness(load_success_model())
    assert order.index("carpet") < order.index("rocky")
    assert [t for t in order if t in ("easy", "tough", "tougher", "toughest")] == ["easy", "tough", "tougher",
                                                                                    "toughest"]
