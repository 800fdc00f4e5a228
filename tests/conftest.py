"""Per-test time limits (pytest-timeout, ``timeout`` in pyproject.toml) that fit each kind of test.

Every test gets the global limit, except the real-browser tests: each one starts JupyterLab and
Chromium and runs a whole notebook, and has its own, more informative deadlines for every stage
(``tests/test_browser.py``: server 120 s, page 120 s, "Run All" 300 s, replan 120 s).  Their
pytest-timeout limit sits above the sum of those, so that a stage that stalls fails with its own
message rather than with a bare timeout.
"""

from __future__ import annotations

import pytest

#: pytest-timeout limit [s] of a real-browser test: above the sum of its own stage deadlines.
BROWSER_TIMEOUT = 900


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.name == "test_browser.py" and item.get_closest_marker("timeout") is None:
            item.add_marker(pytest.mark.timeout(BROWSER_TIMEOUT))


# ---------------------------------------------------------------------- shared, expensive, immutable
# The μ sweeps of Examples 1 and 3 (the planner over the whole sweep, a few seconds each): several
# test modules read them, and nothing can change them (ExamplePlans and its plans are frozen), so each
# worker computes each once.
@pytest.fixture(scope="session")
def example_1_plans():
    from rdkbook.execution.results import example_plans
    from rdkbook.planning.examples import example_1

    return example_plans(example_1())


@pytest.fixture(scope="session")
def example_3_plans():
    from rdkbook.execution.results import example_plans
    from rdkbook.planning.examples import example_3

    return example_plans(example_3())
