"""Random streams with a domain tag: no two uses of randomness can draw the same numbers.

Every random draw in rdkbook comes from a :class:`numpy.random.Generator` made here, from a *domain*
(what the randomness is for: a characterisation trial, an execution, a gait measurement, …) and the
keys that tell its uses apart (a seed, a run, a controller's name …).  The entropy handed to
:class:`numpy.random.SeedSequence` is the SHA-256 of the domain and keys written out as text, so

- two domains never share a stream, whatever their keys (``trial`` run 3 and ``execution`` run 3
  differ);
- the keys' count and order matter: numpy pads a seed list with zeros, so ``SeedSequence([0, 1])``
  equals ``SeedSequence([0, 1, 0, 0])``, but ``("trial", 0, 1)`` and ``("trial", 0, 1, 0, 0)`` differ;
- names may be keys: adding a terrain does not renumber the streams of the others;
- the same domain and keys give the same bytes on every machine and in every process.

:data:`DOMAINS` lists every domain the package uses, one per use; :func:`seed_sequence` refuses
others, so that a new use of randomness is added here, beside the others, rather than borrowing a
stream.
"""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np

__all__ = ["DOMAINS", "seed_sequence", "generator", "spawn"]

#: Every use of randomness, with what it draws.
DOMAINS: dict[str, str] = {
    "trial": "a characterisation run's dynamics noise (and its localisation error, spawned from it)",
    "execution": "an execution of a plan: its dynamics noise and its localisation error (two children)",
    "localisation": "an execution's laser localiser: scan noise, odometry noise, the particle filter (three children)",
    "localisation check": "the poses and the localiser's draws of the check of σ_loc against the particle filter",
    "gait measurement": "the footfall noise of one run of a gait measurement (Table I, Fig. 3)",
    "turn measurement": "the footfall noise of a turn-in-place measurement",
    "step response": "the noise of a step response (notebook 03)",
    "corridor": "the noise of the corridor example (Fig. 5)",
    "approximations": "the synthetic sections of the checks of eqs. 5–8",
    "field map": "the obstacles and rocky patches of the 20 × 20 m benchmark field",
    "generated map": "the layout, gaps, obstacles and rocky patches of a generated paper-style map",
    "fingerprint": "the canonical rollouts that key the caches by behaviour",
    "widget": "the noise of a robot simulated live in a notebook widget",
    "notebook": "a draw made in a notebook's own code, keyed by the notebook and its purpose",
    "benchmark": "the noise of a benchmark's simulated robot",
    "spearman ceiling": "the re-executions drawn to find how high a map's Spearman can be measured",
}


def _word(key) -> object:
    if isinstance(key, bool) or key is None or isinstance(key, str):
        return key
    if isinstance(key, (int, np.integer)):
        return int(key)
    if isinstance(key, (float, np.floating)):
        value = float(key)
        if not math.isfinite(value):
            raise ValueError(f"a seed key must be finite, got {value!r}")
        return value.hex()  # exact: 0.1 and 0.1000000000000001 are different keys
    raise TypeError(f"a seed key must be an int, float, str, bool or None, got {type(key).__name__}")


def seed_sequence(domain: str, *keys) -> np.random.SeedSequence:
    """The :class:`numpy.random.SeedSequence` of ``domain`` and ``keys``.

    Parameters
    ----------
    domain : str
        One of :data:`DOMAINS`.
    *keys : int, float, str, bool or None
        What tells this use apart from the domain's others (a seed, a run, a name).
    """
    if domain not in DOMAINS:
        raise ValueError(f"unknown random domain {domain!r}; add it to rdkbook.seeding.DOMAINS "
                         f"(known: {', '.join(DOMAINS)})")
    text = json.dumps([domain, *(_word(k) for k in keys)], ensure_ascii=True, separators=(",", ":"))
    digest = hashlib.sha256(text.encode()).digest()
    return np.random.SeedSequence(np.frombuffer(digest, dtype="<u4").tolist())


def generator(domain: str, *keys) -> np.random.Generator:
    """A :class:`numpy.random.Generator` seeded from :func:`seed_sequence` ``(domain, *keys)``."""
    return np.random.default_rng(seed_sequence(domain, *keys))


def spawn(domain: str, *keys, n: int) -> tuple[np.random.Generator, ...]:
    """``n`` independent generators, the children of :func:`seed_sequence` ``(domain, *keys)`` (for a
    use that draws several streams: an execution's dynamics noise and its localisation error)."""
    return tuple(np.random.default_rng(child) for child in seed_sequence(domain, *keys).spawn(n))
