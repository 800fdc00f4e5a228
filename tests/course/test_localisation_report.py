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
