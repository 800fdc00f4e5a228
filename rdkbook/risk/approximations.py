"""Checking the paper's approximations on simulated trials (paper §IV-B, eqs. 5–8).

The paper could not test its two approximations with nine real runs; with the simulator we can:

- **Eq. 8** (length scaling): ``P(S̃(l)) ≈ P(S̃(L))^(l/L)``.  Estimate ``P`` directly with sections
  of length ``l`` and compare with the value scaled from ``L``.
- **Eqs. 5–7** (chaining): ``P(S_cor) ≥ ∏ P(S̃_i)``, where ``P(S̃_i)`` conditions only on being within
  ``δ`` at the start of segment ``i``, not on having stayed within ``δ`` so far.  Compare the product
  of section probabilities with the directly measured probability that a whole 2 m run stays within
  ``δ``.

Direct estimates carry Clopper–Pearson intervals; products carry bootstrap intervals over runs
(a seeded ``numpy.random.Generator``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from ..seeding import generator
from .success import clopper_pearson, cut_sections, raw_success

__all__ = ["length_scaling_check", "chain_check", "approximation_discrepancies", "CHECK_DELTAS"]

#: The clearances [m] the checks are reported on.
CHECK_DELTAS = np.round(np.arange(0.01, 0.3001, 0.01), 6)


def length_scaling_check(trials, base_length: float = 1.0, lengths=(0.5, 2.0), delta=CHECK_DELTAS,
                         confidence: float = 0.95) -> pd.DataFrame:
    """Eq. 8 against direct estimates.

    Returns
    -------
    pandas.DataFrame
        One row per (controller, terrain, length, δ): ``p_direct`` with ``direct_low/high`` (exact
        binomial interval; ``n`` sections that started within δ), and ``p_scaled =
        P(S̃(base))^(length/base)`` with the base estimate's interval scaled the same way.
    """
    delta = np.asarray(delta, dtype=float)
    base = cut_sections(trials, base_length)
    frames = []
    for length in lengths:
        direct = cut_sections(trials, length)
        exponent = length / base_length
        for c, t in dict.fromkeys(zip(base.controller, base.terrain)):
            n0, k0 = raw_success(base, c, t, delta)
            lo0, hi0 = clopper_pearson(k0, n0, confidence)
            n, k = raw_success(direct, c, t, delta)
            lo, hi = clopper_pearson(k, n, confidence)
            with np.errstate(invalid="ignore", divide="ignore"):
                p0 = np.where(n0 > 0, k0 / np.maximum(n0, 1), np.nan)
                p = np.where(n > 0, k / np.maximum(n, 1), np.nan)
            frames.append(pd.DataFrame({
                "controller": c, "terrain": t, "length_m": float(length), "delta_m": delta, "n": n,
                "p_direct": p, "direct_low": lo, "direct_high": hi,
                "p_scaled": p0**exponent, "scaled_low": lo0**exponent, "scaled_high": hi0**exponent,
            }))
    return pd.concat(frames, ignore_index=True)


def chain_check(trials, length: float = 1.0, delta=CHECK_DELTAS, *, seed: int = 0, resamples: int = 1000,
                confidence: float = 0.95) -> pd.DataFrame:
    """Eqs. 5–7 against the directly measured probability of staying within δ over whole runs.

    Only runs that complete every section are used (in the shipped data: all 38 runs of 2 m, two
    sections of 1 m each).  For each δ:

    - ``p_direct``: fraction of runs whose ``|e|`` stays below δ over the whole run (they start on the
      line), with an exact binomial interval;
    - ``p_product``: ``∏_k P(S̃_k)``, each section's ``P(S̃_k)`` estimated among the runs that start
      section ``k`` within δ (eq. 6–7);
    - ``p_pooled``: ``P(S̃(L))^n``, one ``P(S̃(L))`` pooled over all sections (eqs. 7 and 8, what the
      planner uses);
    - ``p_conditional``: the exact chain ``P(S_1) P(S_2|S_1) …`` — equal to ``p_direct`` by definition,
      shown as a check of the bookkeeping;

    with bootstrap intervals (``resamples`` resamples of runs, seeded by ``seed``) for the products.
    """
    delta = np.asarray(delta, dtype=float)
    sections = cut_sections(trials, length)
    rng = generator("approximations", seed)
    alpha = 1.0 - confidence
    frames = []
    for c, t in dict.fromkeys(zip(sections.controller, sections.terrain)):
        sel = (sections.controller == c) & (sections.terrain == t)
        runs = sections.run[sel]
        index = sections.index[sel]
        n_sec = int(index.max()) + 1
        complete = [r for r in np.unique(runs) if np.sum(runs == r) == n_sec]
        if not complete:
            continue
        start = np.zeros((len(complete), n_sec))
        worst = np.zeros((len(complete), n_sec))
        for i, r in enumerate(complete):
            m = runs == r
            order = np.argsort(index[m])
            start[i] = sections.start_error[sel][m][order]
            worst[i] = sections.max_error[sel][m][order]

        began_at = [start < d for d in delta]  # per δ: (runs, sections), the runs that start each section within δ
        stayed_at = [worst < d for d in delta]  # and stay within δ along it

        def products(draws: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            """Eq. 7's per-section and pooled products, (..., δ) each, over a sample of the runs given
            by ``draws`` (..., runs): how many times it draws each run (the counts as whole numbers,
            exact in float64, so every resample's quotients are those of its runs listed one by one)."""
            n_k = np.stack([draws @ b for b in began_at], axis=-2)  # (..., δ, sections)
            k_k = np.stack([draws @ s for s in stayed_at], axis=-2)
            with np.errstate(invalid="ignore", divide="ignore"):
                per_section = np.where(n_k > 0, k_k / np.maximum(n_k, 1), np.nan)
                pooled = k_k.sum(axis=-1) / np.maximum(n_k.sum(axis=-1), 1)
            return np.prod(per_section, axis=-1), pooled**n_sec

        product, pooled = products(np.ones(len(complete)))
        direct = (worst.max(axis=1)[None, :] < delta[:, None]).mean(axis=1)
        boot = rng.integers(0, len(complete), size=(resamples, len(complete)))
        drawn = np.stack([np.bincount(b, minlength=len(complete)) for b in boot]).astype(float)  # (B, runs)
        bp = np.stack(products(drawn), axis=1)  # (B, 2, δ)
        with warnings.catch_warnings():  # a δ at which no resample has a section that starts within it
            warnings.simplefilter("ignore", RuntimeWarning)
            lo_prod, hi_prod = np.nanpercentile(bp[:, 0], [100 * alpha / 2, 100 * (1 - alpha / 2)], axis=0)
            lo_pool, hi_pool = np.nanpercentile(bp[:, 1], [100 * alpha / 2, 100 * (1 - alpha / 2)], axis=0)
        k_direct = np.round(direct * len(complete))
        lo_d, hi_d = clopper_pearson(k_direct, np.full_like(k_direct, len(complete)), confidence)
        # exact chain: P(S_1) P(S_2 | S_1) ...: the same runs counted step by step
        stayed_all = worst[None] < delta[:, None, None]
        chain = np.ones(len(delta))
        alive = np.ones((len(delta), len(complete)), dtype=bool)
        for k in range(n_sec):
            now = alive & stayed_all[:, :, k]
            with np.errstate(invalid="ignore", divide="ignore"):
                chain *= np.where(alive.sum(axis=1) > 0, now.sum(axis=1) / np.maximum(alive.sum(axis=1), 1), 0.0)
            alive = now
        frames.append(pd.DataFrame({
            "controller": c, "terrain": t, "runs": len(complete), "sections": n_sec, "delta_m": delta,
            "p_direct": direct, "direct_low": lo_d, "direct_high": hi_d,
            "p_product": product, "product_low": lo_prod, "product_high": hi_prod,
            "p_pooled": pooled, "pooled_low": lo_pool, "pooled_high": hi_pool,
            "p_conditional": chain,
        }))
    return pd.concat(frames, ignore_index=True)


def approximation_discrepancies(lengths, chain):
    """The largest ``|direct − approximation|`` over δ per (controller, terrain), for eq. 8 at 0.5 m
    and 2 m (:func:`length_scaling_check`) and for eq. 7's per-section and pooled products
    (:func:`chain_check`): one column each."""
    import pandas as pd

    def largest(df, a, b):
        return df.assign(d=(df[a] - df[b]).abs()).groupby(["controller", "terrain"])["d"].max()

    return pd.DataFrame({
        "eq. 8, l = 0.5 m": largest(lengths[lengths.length_m == 0.5], "p_direct", "p_scaled"),
        "eq. 8, l = 2 m": largest(lengths[lengths.length_m == 2.0], "p_direct", "p_scaled"),
        "eq. 7 per-section product": largest(chain, "p_direct", "p_product"),
        "eq. 7 pooled (planner)": largest(chain, "p_direct", "p_pooled"),
    })
