"""How trials turn into probabilities, as a hash: part of the key of studies that re-run trials.

:func:`risk_fingerprint` runs one short canonical trial of every protocol on carpet and on rocks
with both controllers, estimates a success table from them, and hashes the trial table and the
success table (rounded to 1e-9).  A change in how trials are run, cut into sections or turned into
P(S̃(L); δ) re-keys; a cosmetic edit does not.
"""

from __future__ import annotations

import functools
import hashlib

import numpy as np

from .success import estimate_success
from .trials import CORNER_OFFSETS, TrialSpec, run_trial

__all__ = ["risk_fingerprint", "digest_frame"]


def digest_frame(h, frame) -> None:
    """Feed a table into the hash ``h``: its columns, numbers rounded to 1e-9, text as text."""
    for name in frame.columns:
        values = frame[name].to_numpy()
        h.update(name.encode())
        if values.dtype.kind in "fc":
            h.update(np.ascontiguousarray(np.round(values.astype(float), 9) + 0.0).tobytes())
        else:
            h.update(repr(values.tolist()).encode())


@functools.lru_cache(maxsize=1)
def risk_fingerprint() -> str:
    """A SHA-256 (hex) of how trials are run and turned into a success table (module docstring)."""
    import pandas as pd

    specs = [TrialSpec(c, t, run, 0, 1.0, protocol, CORNER_OFFSETS[run % len(CORNER_OFFSETS)] if protocol == "corner"
                       else 0.0) for t in ("carpet", "rocky") for c in ("slow", "fast")
             for run, protocol in enumerate(("steady", "corner", "switch"))]
    trials = pd.concat([run_trial(s) for s in specs], ignore_index=True)
    h = hashlib.sha256()
    digest_frame(h, trials)
    digest_frame(h, estimate_success(trials).table)
    return h.hexdigest()
