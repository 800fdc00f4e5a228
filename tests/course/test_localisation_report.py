"""Chapter 10's table and paragraph of the buffer study (rdkbook.course.localisation), rendered from the
study's summary: every number from it, and the verdict held to the course's bounds."""

from __future__ import annotations

from dataclasses import dataclass

from rdkbook.course.localisation import buffer_study_table, describe_conditioned


def _set(mean, largest, optimistic=(), pessimistic=()):
    return {"plans_checked": 4, "mean_abs_dp": mean, "max_abs_dp": largest, "optimistic": list(optimistic),
            "pessimistic": list(pessimistic), "lost_runs": 3, "localised_runs": 200}


@dataclass
class Study:
    tuning: dict
    held_out: dict
    runs: int = 50

    def summary(self):
        return {"tuning": self.tuning, "held_out": self.held_out}


def test_the_table_has_a_row_per_set_and_model_with_the_study_s_numbers():
    study = Study({"local": _set(0.155, 0.241), "conditioned": _set(0.065, 0.104)},
                  {"local": _set(0.121, 0.437, pessimistic=["a"]), "conditioned": _set(0.146, 0.376, pessimistic="abcde")})
    table = buffer_study_table(study)
    assert table.startswith("50 runs a plan")
    rows = [line for line in table.splitlines() if line.startswith("| tuning") or line.startswith("| held-out")]
    assert rows == ["| tuning | local | 4 | 0.155 | 0.241 | 0 | 0 | 3 of 200 |",
                    "| tuning | conditioned | 4 | 0.065 | 0.104 | 0 | 0 | 3 of 200 |",
                    "| held-out | local | 4 | 0.121 | 0.437 | 0 | 1 | 3 of 200 |",
                    "| held-out | conditioned | 4 | 0.146 | 0.376 | 0 | 5 | 3 of 200 |"]


def test_the_promises_hold_only_within_the_bound_and_with_none_optimistic():
    text = describe_conditioned(Study({"conditioned": _set(0.065, 0.1)}, {"conditioned": _set(0.146, 0.4)}))
    assert "tuning maps the promises conditioned on σ_loc miss their executions by 0.065" in text
    assert text.count("0.08 at most") == 2
    first, second = text.split(" On the held-out")
    assert first.endswith("they hold.") and second.endswith("they do not hold.")
    optimistic = describe_conditioned(Study({"conditioned": _set(0.05, 0.1, optimistic=["x"])}, {"conditioned": _set(0.05, 0.1)}))
    assert "none promises more" in text and "one promises more" in optimistic and optimistic.split(" On the held-out")[0].endswith("they do not hold.")


def test_the_diagnosis_pools_the_bands_over_maps_and_says_what_the_checks_show():
    from rdkbook.course.localisation import describe_diagnosis
    from rdkbook.execution.localisation_diagnosis import GaussianCheck, LocaliserErrors

    near, open_ = (0.0, 0.006), (0.035, float("inf"))
    a = LocaliserErrors((near, open_), (1, 2), (0.005, 0.06), (0.004, 0.12), 0.3, 4)
    b = LocaliserErrors((near,), (3,), (0.005,), (0.006,), 0.4, 4)
    low = GaussianCheck("m", "(1)", 0.005, 0.80, 100, 92, (0.85, 0.96))
    text = describe_diagnosis([a, b], [low], trial_correlation_time=1.0)
    # the near band over both maps: rms of 0.4 cm once and 0.6 cm three times
    assert f"0.50 cm predicted, {100 * ((0.004 ** 2 + 3 * 0.006 ** 2) / 4) ** 0.5:.2f} cm measured (4 scans)" in text
    assert "σ_loc is within a quarter of the measured error in 1 of the 2 bands" in text
    assert "over 3.5 cm, in the open, the localiser strays 2.0 times further" in text
    assert "in 0.30–0.40 s" in text and "noise more than a bias" in text and "Along 8 laser executions" in text
    assert "made it in 92 of 100 runs [0.85, 0.96] where that level promises 0.800" in text
    assert text.endswith("not σ_loc's, and not the interpolation between the levels.")
    inside = GaussianCheck("m", "(2)", 0.005, 0.90, 100, 92, (0.85, 0.96))
    mixed = describe_diagnosis([a], [low, inside], trial_correlation_time=0.2)
    assert mixed.endswith("1 of 2 of these promises lie below their executions' interval.")
    assert "noise more than a bias" not in mixed          # the localiser's error outlasts the trials'


def test_the_piece_table_has_a_row_per_piece_and_a_column_per_level():
    from rdkbook.course.localisation import piece_levels_table
    from rdkbook.execution.localisation_diagnosis import PieceLevels

    q = PieceLevels("generated 2000", "(1)", "straight", "fast", (7, 8), 0.125, 1.1, 0.0047,
                    (0.807, 0.9, 0.86), (0.877, 0.877, 0.86), 0.877, 50, 45)
    table = piece_levels_table([q, q], (0.005, 0.01, 0.02)).splitlines()
    assert table[0].count("|") == 11 and "| 0.5 cm | 1 cm | 2 cm |" in table[0]
    assert table[2] == "| generated 2000 | (1) | straight, fast | 12.5 | 0.47 | 0.807 | 0.900 | 0.860 | 0.877 | 45 of 50 |"
    assert len(table) == 4 and q.p_executed == 0.9
