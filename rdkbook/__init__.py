"""rdkbook: an interactive reproduction of Mellinger & Kumar, *Control and Planning for Vehicles with
Uncertainty in Dynamics*.

The package follows the paper's hierarchy (Fig. 1) bottom-up:

- :mod:`rdkbook.gait` — the Buehler-clock tripod gait and Table I (§III-B);
- :mod:`rdkbook.terrain` — terrain types ρ and terrain grids;
- :mod:`rdkbook.vehicle` — the planar pymunk hexapod with terrain- and speed-dependent noise (§II);
- :mod:`rdkbook.calibration` — measuring speed, η, turning radius (Table I, Fig. 3);
- :mod:`rdkbook.plots` — figure helpers (the only modules that import matplotlib);
- :mod:`rdkbook.cli` — the ``rdkbook`` command.
"""

__version__ = "0.1.0"
