"""The statistics of `carrt.analysis`: percentiles with +inf, curves, the bootstrap.

numpy only, on arrays (and a `Run`'s discoveries for its curve); it imports `runs` below it and
nothing else of carrt. Percentiles are numpy's default (linear interpolation) everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from carrt.analysis.runs import Run

PERCENTILES = (5, 50, 95)
BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 0
CONFIDENCE = 0.95


def percentiles(values: Sequence[float], qs: Sequence[float] = PERCENTILES) -> np.ndarray:
    """numpy's linear percentiles, where values may be +inf (a run that never saturated).

    A percentile whose interpolation gives any weight to an infinite value is +inf; every other
    one equals np.percentile of the same values exactly."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return np.full(len(qs), np.nan)
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return np.full(len(qs), np.inf)
    top = finite.max()
    # a stand-in above every finite value: interpolating towards it lands above `top`
    out = np.percentile(np.where(np.isfinite(values), values, top + 1.0), qs)
    return np.where(out > top, np.inf, out)


def make_grid(budgets: Iterable[int], points: int) -> np.ndarray:
    """`points` integer iterations from 0 to the largest budget, plus every budget itself."""
    budgets = np.asarray(sorted(set(budgets)), dtype=np.int64)
    grid = np.rint(np.linspace(0, budgets.max(), points)).astype(np.int64)
    return np.unique(np.concatenate([grid, budgets]))


def run_curve(run: Run, grid: np.ndarray) -> np.ndarray:
    """Positions found at each grid iteration: discoveries with iteration <= t.

    A run that saturated (and stopped there) stays at its final count up to any budget; a run
    that did not saturate is known only up to its own budget (NaN beyond it)."""
    counts = np.searchsorted(run.found_at, grid, side="right").astype(float)
    if run.record["saturated_at"] is None:
        counts[grid > run.record["budget"]] = np.nan
    return counts


def reduction(planner_median: float, baseline_median: float) -> float:
    """1 - median(planner) / median(baseline): the paper's "x% fewer iterations".

    NaN when either median is not reached (+inf): the ratio is then only bounded, and
    summary.md states the bound."""
    if not (math.isfinite(planner_median) and math.isfinite(baseline_median)):
        return math.nan
    if baseline_median == 0:
        return math.nan
    return 1.0 - planner_median / baseline_median


def pairwise_wins(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """wins[i, j] = 1 if a[i] < b[j] (A's run i is first), 1/2 on a tie, else 0."""
    a, b = np.asarray(a, float)[:, None], np.asarray(b, float)[None, :]
    return (a < b) + 0.5 * (a == b)


def probability_first(a: np.ndarray, b: np.ndarray) -> float:
    """P(a random run of A gets there before a random run of B), ties counting half."""
    return float(pairwise_wins(a, b).mean())


def bootstrap_comparison(
    a: np.ndarray,
    b: np.ndarray,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
    confidence: float = CONFIDENCE,
) -> dict[str, float]:
    """Percentile-bootstrap CIs for median(a) - median(b), for 1 - median(a)/median(b) and for
    P(a run of A gets there before a run of B); A and B resampled independently (stratified).

    `a` and `b` must be finite: the caller censors unsaturated runs first. numpy only (scipy is
    not installed); scipy.stats.bootstrap(method="percentile") computes the same intervals."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    rng = np.random.default_rng(seed)
    ia = rng.integers(0, len(a), (resamples, len(a)))
    ib = rng.integers(0, len(b), (resamples, len(b)))
    med_a, med_b = np.median(a[ia], axis=1), np.median(b[ib], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        red = 1.0 - med_a / med_b
    # P(first) of every resample at once, from how often each run is drawn into it
    prob = ((_counts(ia, len(a)) @ pairwise_wins(a, b)) * _counts(ib, len(b))).sum(axis=1)
    prob /= len(a) * len(b)
    out = {
        "median_a": float(np.median(a)),
        "median_b": float(np.median(b)),
        "prob_a_first": probability_first(a, b),
    }
    out["diff"] = out["median_a"] - out["median_b"]
    out["reduction"] = reduction(out["median_a"], out["median_b"])
    tails = 100 * np.array([(1 - confidence) / 2, (1 + confidence) / 2])
    for name, sample in (("diff", med_a - med_b), ("reduction", red), ("prob", prob)):
        sample = sample[np.isfinite(sample)]
        low, high = np.percentile(sample, tails) if sample.size else (np.nan, np.nan)
        out[f"{name}_ci_low"], out[f"{name}_ci_high"] = float(low), float(high)
    return out


def _counts(index: np.ndarray, n: int) -> np.ndarray:
    """counts[r, i] = how many times run i is drawn into resample r."""
    rows = np.repeat(np.arange(index.shape[0]), index.shape[1])
    flat = np.bincount(rows * n + index.ravel(), minlength=index.shape[0] * n)
    return flat.reshape(index.shape[0], n).astype(float)
