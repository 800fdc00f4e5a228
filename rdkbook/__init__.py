"""rdkbook: an interactive reproduction of Mellinger & Kumar, *Control and Planning for Vehicles with
Uncertainty in Dynamics*.

The package follows the paper's outline, one wing per part, each importing only from the wings
before it:

- :mod:`rdkbook.robot` — the RDK (§III): gait and Table I, terrains, the pymunk vehicle, the
  line-following controllers of eq. 2, calibration;
- :mod:`rdkbook.risk` — from trials to probabilities (§III-D, §IV-B): the characterisation trials,
  the corridor, P(S̃(L); δ) and eqs. 5–9;
- :mod:`rdkbook.planning` — the planner (§IV-A/C): maps, the (x, y, θ) lattice, the heuristic, ARA*,
  the paper's examples;
- :mod:`rdkbook.execution` — plans executed and checked (§V-D): Monte Carlo, execution studies,
  validation;
- :mod:`rdkbook.course` — the course around it: analyses, widgets, ``rdkbook reproduce``;
- :mod:`rdkbook.plots` — figure helpers (the only modules that import matplotlib);
- :mod:`rdkbook.cli` — the ``rdkbook`` command; :mod:`rdkbook.io` and :mod:`rdkbook.paths` — files.
"""

__version__ = "0.1.0"
