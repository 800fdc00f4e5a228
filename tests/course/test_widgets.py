"""The notebook controls (rdkbook.course.widgets): one look everywhere, and a figure in the saved output.

The last test runs a small notebook in a real kernel (nbclient), as ``jupyter nbconvert --execute``
does when the course is re-executed, and reads what would be committed.
"""

from __future__ import annotations

import math

import nbformat
import numpy as np
import pytest

ipywidgets = pytest.importorskip("ipywidgets")

from rdkbook.planning.examples import MU_SWEEP  # noqa: E402
from rdkbook.course.widgets import (  # noqa: E402
    MU_MAX,
    MU_MIN,
    choice,
    float_slider,
    mu_slider,
    run_picker,
    toggle,
)


def _px(width: str) -> float:
    assert width.endswith("px"), width
    return float(width[:-2])


def test_mu_slider_is_logarithmic_wide_and_reaches_every_mu_of_the_sweeps():
    s = mu_slider(5.0)
    assert isinstance(s, ipywidgets.FloatLogSlider)
    assert s.description == "μ"
    assert s.continuous_update is False
    assert s.value == pytest.approx(5.0)
    assert _px(s.layout.width) >= 500
    low, high = s.base**s.min, s.base**s.max
    assert (low, high) == pytest.approx((MU_MIN, MU_MAX))
    # Every nonzero μ the sweeps of Examples 1–3 plan for (where their plans switch) is on the track,
    # with room on both sides; below the smallest, the plan is the μ = 0 one.
    nonzero = [mu for mu in MU_SWEEP if mu > 0]
    assert low < min(nonzero) / 5 and high > max(nonzero) * 2
    # Fine enough to land between neighbouring μ of the sweep: more than one step per sweep interval.
    steps_per_decade = 1 / s.step
    sweep_per_decade = (len(nonzero) - 1) / math.log10(max(nonzero) / min(nonzero))
    assert steps_per_decade > 2 * sweep_per_decade


def test_mu_slider_rejects_a_value_off_its_track():
    with pytest.raises(ValueError, match="outside"):
        mu_slider(0.0)


def test_every_control_has_an_uncut_description_and_redraws_on_release():
    controls = [
        float_slider(3.0, 0.5, 8.0, 0.25, "rise time t_r [s]"),
        choice(["slow", "fast"], "slow", "controller κ"),
        toggle(False, "point robot"),
        run_picker(1, 200),
    ]
    for c in controls:
        assert c.style.description_width == "initial", c.description
    assert controls[0].continuous_update is False and _px(controls[0].layout.width) >= 500
    assert "[s]" in controls[0].description
    picker = controls[3]
    assert isinstance(picker, ipywidgets.BoundedIntText)
    assert (picker.min, picker.max, picker.value) == (0, 199, 1)


SHOW_CELL = '''\
import matplotlib.pyplot as plt
from rdkbook.course.widgets import mu_slider, show, toggle

calls = []

def view(mu=1.0, flag=False):
    calls.append((mu, flag))
    print(f"line: mu = {mu:g}, flag = {flag}")
    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [0, mu])
    plt.show()

show(view, mu=mu_slider(2.0), flag=toggle(True, "flag"))'''


def test_show_puts_the_default_figure_in_the_saved_output_and_echoes_nothing():
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_code_cell("%matplotlib inline"),
        nbformat.v4.new_code_cell(SHOW_CELL),
        nbformat.v4.new_code_cell("print(calls)"),
    ])  # fmt: skip
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3").execute()
    outputs = nb.cells[1].outputs
    assert len(outputs) == 1, [o.output_type for o in outputs]  # no `<function …>` echo after the widget
    (out,) = outputs
    assert out.output_type == "display_data"
    assert "application/vnd.jupyter.widget-view+json" in out.data  # live: the controls and the figure
    assert out.data["image/png"]  # cold (untrusted, GitHub): the figure of the default values
    assert out.data["text/plain"] == "line: mu = 2, flag = True"
    assert "interactive(" not in out.data["text/plain"]
    assert nb.cells[2].outputs[0].text.strip() == "[(2.0, True)]"  # drawn once, with the defaults
    # The live widget shows the same first figure: its Output widget's saved state holds it.
    state = nb.metadata["widgets"]["application/vnd.jupyter.widget-state+json"]["state"]
    held = [m["state"]["outputs"] for m in state.values() if m["model_name"] == "OutputModel"]
    assert len(held) == 1
    assert [o["output_type"] for o in held[0]] == ["stream", "display_data"]
    assert held[0][1]["data"]["image/png"] == out.data["image/png"]


def test_show_refuses_what_is_not_a_control():
    from rdkbook.course.widgets import show

    with pytest.raises(TypeError, match="'mu'"):
        show(lambda mu: None, mu=np.float64(1.0))
