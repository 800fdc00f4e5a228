"""rdkbook: an interactive reproduction of Mellinger & Kumar, *Control and Planning for Vehicles with
Uncertainty in Dynamics*.

The package follows the paper's hierarchy (Fig. 1) bottom-up:

- :mod:`rdkbook.gait` — the Buehler-clock tripod gait and Table I (§III-B);
- :mod:`rdkbook.terrain` — terrain types ρ and terrain grids;
- :mod:`rdkbook.vehicle` — the planar pymunk hexapod with terrain- and speed-dependent noise (§II);
- :mod:`rdkbook.calibration` — measuring speed, η, turning radius (Table I, Fig. 3);
- :mod:`rdkbook.controller` — the hybrid line-following controllers (§III-C, eq. 2);
- :mod:`rdkbook.trials` — the characterisation trials and their table (§III-D, Table II, Fig. 4);
- :mod:`rdkbook.success` — P(S̃(L); δ), eq. 8 and the cost J of eq. 9 (§IV-B/C, Fig. 6);
- :mod:`rdkbook.maps`, :mod:`rdkbook.lattice`, :mod:`rdkbook.heuristic`, :mod:`rdkbook.search`,
  :mod:`rdkbook.planner` — maps, the (x, y, θ) lattice, the 2-D heuristic, ARA* and :func:`plan` (§IV);
- :mod:`rdkbook.examples`, :mod:`rdkbook.execute`, :mod:`rdkbook.results` — the paper's examples,
  executing plans on the simulator, Monte Carlo (§V, Figs. 7–9);
- :mod:`rdkbook.plots` — figure helpers (the only modules that import matplotlib);
- :mod:`rdkbook.cli` — the ``rdkbook`` command.
"""

__version__ = "0.1.0"


def plan(*args, **kwargs):
    """Plan on a map: see :func:`rdkbook.planner.plan` (imported lazily to keep ``import rdkbook`` light)."""
    from .planner import plan as _plan

    return _plan(*args, **kwargs)
