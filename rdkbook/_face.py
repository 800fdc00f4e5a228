"""A wing's public face: the names it offers, each loaded from its module when first used (PEP 562).

A wing's ``__init__`` lists its modules in reading order with the names each contributes; importing
the wing imports none of them, so ``from rdkbook.planning import load_map`` does not load the
compiled planner, and ``from rdkbook.risk import estimate_success`` does not load the simulator.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable

__all__ = ["public_face"]


def public_face(package: str, public: dict[str, tuple[str, ...]]) -> tuple[list[str], Callable, Callable]:
    """``(__all__, __getattr__, __dir__)`` for the package ``package``.

    Parameters
    ----------
    package : str
        The wing's ``__name__``.
    public : dict of str to tuple of str
        Module name (relative to the wing) to the public names it contributes, in reading order.
    """
    home = {}
    for module, names in public.items():
        for name in names:
            if name in home:
                raise ValueError(f"{package}: {name!r} is offered by both {home[name]} and {module}")
            home[name] = module

    def __getattr__(name: str):
        module = home.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(home))

    return list(home), __getattr__, __dir__
