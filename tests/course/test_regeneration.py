"""``rdkbook regenerate`` rewrites every shipped data file: each file in data/ has a step that writes it
(the maps written for real, the experiments replaced by stand-ins that record what they were asked to
write, all into a temporary folder: nothing in data/ is touched)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from rdkbook.paths import data_dir


def test_every_shipped_data_file_has_a_regeneration_step(tmp_path, monkeypatch):
    from rdkbook import paths
    from rdkbook.course import regeneration
    from rdkbook.execution import generalisation, localisation_study, results, sensitivity
    from rdkbook.risk import localised_success, success, trials

    shipped = data_dir()
    out = tmp_path / "data"
    out.mkdir()
    monkeypatch.setattr(paths, "data_dir", lambda: out)
    frame = pd.DataFrame({"x": [1]})
    touch = lambda path: (Path(path).write_text("x"), Path(path))[1]  # noqa: E731
    monkeypatch.setattr(trials, "characterize", lambda *a, **k: frame)
    monkeypatch.setattr(trials, "write_trials", lambda table, path: touch(path))
    monkeypatch.setattr(trials, "read_trials", lambda path: frame)
    monkeypatch.setattr(success, "estimate_success", lambda *a, **k: frame)
    monkeypatch.setattr(success, "write_success", lambda est, path: (touch(success.turns_path(path)), touch(path))[1])
    monkeypatch.setattr(localised_success, "regenerate_levels", lambda folder, **k: [
        (touch(success.turns_path(Path(folder, localised_success.level_table(s)))),
         touch(Path(folder, localised_success.level_table(s))))[1]
        for s in localised_success.LOCALISATION_LEVELS if localised_success.level_table(s) != "success_laser.csv"])
    monkeypatch.setattr(results, "example_plans", lambda *a, **k: None)
    monkeypatch.setattr(results, "execution_study", lambda *a, **k: pd.DataFrame({"study_key": ["k"], "run": [0]}))
    from rdkbook import io

    monkeypatch.setattr(io, "write_csv_atomic", lambda table, path, fmt: touch(path))
    monkeypatch.setattr(sensitivity, "SENSITIVITY_PATH", out / "sensitivity_turn_rate.csv")
    monkeypatch.setattr(sensitivity, "turn_rate_study", lambda **k: touch(out / "sensitivity_turn_rate.csv"))
    monkeypatch.setattr(generalisation, "GENERATED_STUDY_PATH", out / "executions_generated.csv")
    monkeypatch.setattr(generalisation, "generated_example", lambda seed: seed)
    monkeypatch.setattr(generalisation, "validate_maps", lambda *a, **k: touch(out / "executions_generated.csv"))
    monkeypatch.setattr(localisation_study, "LOCALISATION_STUDY_PATH", out / "executions_localisation_laser.csv")
    monkeypatch.setattr(localisation_study, "buffer_study", lambda **k: touch(k["path"]))

    written = regeneration.regenerate(2, report=lambda line: None)
    data_files = {p.relative_to(shipped).as_posix() for p in shipped.rglob("*") if p.is_file() and p.suffix != ".md"}
    made = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert data_files <= made, f"no step writes {sorted(data_files - made)}"
    assert {Path(p).name for p in written} >= {"trials.csv", "success.csv", "executions_localisation_laser.csv",
                                               "success_laser_sigma5mm.csv", "executions_generated.csv"}
