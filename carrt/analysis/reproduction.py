"""REPORT.md's reproduction tables: the paper protocol beside ours, the claims of Sec. V, the
ablations, the weights' sensitivity and the policies' training seeds.

Imports `tables` and `markdown` below it. Everything is read from an aggregate's summary and
comparisons frames (summary.csv, comparisons.csv); the paper's numbers are `PAPER` and
`CLAIMS`, typed in from its Sec. V, each claim with its tolerance stated before any number of
ours is seen. A table whose runs are missing (an experiment not run) is left out, and the
claims it would back read "not measured".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd

from carrt.analysis import markdown as md
from carrt.analysis.tables import BASELINE, METHOD, REGION, label

# the paper protocol's variant (conf/protocol/paper.yaml)
PROTOCOL = "protocol=paper"
ORACLE = "oracle"

# The paper's numbers (Sec. V), per env: median iterations of METHOD and BASELINE to saturate
# (or to the second room on CascadingLockDoor) where the paper gives them, and the reduction
# of METHOD against BASELINE.
PAPER = {
    "dual_hallway": {
        "figure": "3a",
        "metric": "saturation",
        METHOD: 6836,
        BASELINE: 12667,
        "reduction": 0.46,
        "note": "HS-RRT seeded with 134 of 213 positions; CA-RRT's rollouts reach 101 on average",
    },
    "sideways": {
        "figure": "3b",
        "metric": "saturation",
        "reduction": 0.18,
        "note": "CA-RRT 100% saturated within 20,000, weighted RRT 94%; rollouts reach 83",
    },
    "distractors": {"figure": "4a", "metric": "saturation", "reduction": 0.54, "note": ""},
    "distractors_obstacles": {
        "figure": "4b",
        "metric": "saturation",
        "reduction": 0.33,
        "note": "",
    },
    "cascading_lock_door": {
        "figure": "5",
        "metric": "first locked door",
        METHOD: 6659,
        BASELINE: 12592,
        "reduction": 0.47,
        "note": "to the second room; HS-RRT saturates in 1,269; RRT never reaches the second "
        "room; the last door: CA-RRT 2% of runs, weighted RRT 0%",
    },
}
ORDER = list(PAPER)
LABELS = {METHOD: "CA-RRT", BASELINE: "weighted RRT"}
COLUMNS = {"saturation": "sat_p50", "first locked door": "milestone_p50"}


def iters(value: float | None) -> str:
    return md.iterations(value, "budget", md.count)


def row(summary: pd.DataFrame, env: str, planner: str) -> pd.Series | None:
    rows = summary[(summary.env == env) & (summary.planner == planner)]
    return None if rows.empty else rows.iloc[0]


def comparison(comparisons: pd.DataFrame, env: str, metric: str, planner: str) -> pd.Series | None:
    """`planner` against its baseline (carrt.analysis.tables.baseline_of) on `metric`."""
    if comparisons.empty:
        return None
    rows = comparisons[
        (comparisons.env == env) & (comparisons.metric == metric) & (comparisons.planner == planner)
    ]
    return None if rows.empty else rows.iloc[0]


def reduction_text(comp: pd.Series | None) -> str:
    """The reduction and its CI; a bound (`>=`, `<=`) when one median rests on runs that did
    not get there within the budget, none when neither median was reached."""
    if comp is None:
        return "n/a"
    text = md.reduction(comp.reduction, comp.get("median_censored", "none"))
    if text.startswith("n/a"):
        return text
    return f"{text} [{md.percent(comp.reduction_ci_low)}, {md.percent(comp.reduction_ci_high)}]"


def _nan(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def mean_text(r: pd.Series) -> str:
    """The censored mean: unsaturated runs at the budget, so a lower bound when any was."""
    return md.censored_mean(r.get("sat_mean"), r.get("sat_mean_censored", 0))


# ---------------------------------------------------------------------------- paper protocol


def protocol_table(summary: pd.DataFrame, comparisons: pd.DataFrame) -> list[str]:
    """The headline: per map, the paper's numbers, ours under the paper protocol, ours under
    carrt's own protocol, CA-RRT against weighted RRT (medians; 95% bootstrap CIs)."""
    m, b = LABELS[METHOD], LABELS[BASELINE]
    header = ["figure", "env", "metric", f"paper: {m}", f"paper: {b}", "paper: reduction"]
    header += [f"paper protocol: {m}", f"paper protocol: {b}", "paper protocol: reduction"]
    header += [f"ours: {m}", f"ours: {b}", "ours: reduction", "runs"]
    rows = []
    for env in ORDER:
        paper = PAPER[env]
        metric, column = paper["metric"], COLUMNS[paper["metric"]]
        cells = [paper["figure"], env, f"{metric} (median)", iters(paper.get(METHOD))]
        cells += [iters(paper.get(BASELINE)), md.percent(paper["reduction"])]
        runs = []
        for variant in (PROTOCOL, ""):
            method = row(summary, env, label(METHOD, variant))
            base = row(summary, env, label(BASELINE, variant))
            comp = comparison(comparisons, env, metric, label(METHOD, variant))
            if method is None or base is None:
                cells += ["not run"] * 3
                continue
            cells += [iters(method[column]), iters(base[column]), reduction_text(comp)]
            runs.append(f"{int(method.runs)} + {int(base.runs)}")
        if not runs:
            continue
        rows.append([*cells, " / ".join(runs)])
    if not rows:
        return []
    return [
        "## The paper protocol",
        "",
        *md.template("report_protocol", protocol=PROTOCOL),
        "",
        *md.table(header, rows),
    ]


# ---------------------------------------------------------------------------------- claims


# the weight sets of the sensitivity experiment (experiments/figure/sensitivity.yaml)
WEIGHT_SETS = ("fwd20", "paper_fit", "fwd30", "toggle10", "fwd50")
# What may explain a claim about CA-RRT that is not reproduced, declared before any run: each
# measured choice of ours that the paper leaves open, as (planner, variant). A single training
# seed is not among them (one seed of five landing near the paper's number explains nothing);
# their pool is.
EXPLAIN_METHOD = (
    (METHOD, ""),
    (METHOD, "rollout_prior=smoothed"),
    (METHOD, "dedupe=false"),
    (METHOD, "bc.seed=pooled"),
    ("ca_rrt_seed_only", "ablation"),
    ("ca_rrt_prior_only", "ablation"),
    *((METHOD, f"weights={w}") for w in WEIGHT_SETS),
)
EXPLAIN_BASELINE = (
    (BASELINE, ""),
    (BASELINE, "dedupe=false"),
    *((BASELINE, f"weights={w}") for w in WEIGHT_SETS),
)

# measure(summary, comparisons, planner, variant) -> the claim's value, or None where the runs
# are missing
Measure = Callable[[pd.DataFrame, pd.DataFrame, str, str], "float | None"]


@dataclass(frozen=True)
class Claim:
    """One claim of Sec. V: what the paper says, its number, how ours is measured, and the
    tolerance within which ours reproduces it (stated here, before any run)."""

    text: str
    paper: float
    kind: str  # "iterations", "share", "positions", "reduction" or "holds"
    tolerance: float  # relative for iterations; absolute (points, positions) otherwise
    measure: Measure
    env: str = ""
    planner: str = METHOD  # the planner the claim is about (its variants explain it)
    explain: tuple[tuple[str, str], ...] = ()
    # a claim a choice of ours was fitted or calibrated to: its agreement proves nothing
    fitted: str = ""
    # for a comparison: which way its value is a bound (">=", "<=" or ""), per variant
    bound: Callable[[pd.DataFrame, str, str], str] | None = None

    def within(self, ours: float) -> bool:
        if self.kind == "holds":
            return bool(ours)
        if self.kind == "iterations":
            return math.isfinite(ours) and abs(ours - self.paper) <= self.tolerance * self.paper
        return abs(ours - self.paper) <= self.tolerance + 1e-9


def _stat(column: str, env: str) -> Measure:
    def measure(summary, comparisons, planner, variant):
        r = row(summary, env, label(planner, variant))
        return None if r is None or column not in r or _nan(r[column]) else float(r[column])

    return measure


def _compared(env: str, metric: str, field: str = "reduction") -> Measure:
    """A comparison's `field` (the reduction, the median difference) against the planner's
    baseline; None where neither median is reached."""

    def measure(summary, comparisons, planner, variant):
        comp = comparison(comparisons, env, metric, label(planner, variant))
        if comp is None or _nan(comp[field]) or comp.get("median_censored") == "both":
            return None
        return float(comp[field])

    return measure


def _bound_of(env: str, metric: str):
    """ ">=" when the reduction is a lower bound (the baseline's median is not reached within the
    budget), "<=" when an upper bound (the planner's), else ""."""

    def bound(comparisons, planner, variant):
        comp = comparison(comparisons, env, metric, label(planner, variant))
        if comp is None:
            return ""
        return md.BOUNDS.get(comp.get("median_censored"), "")

    return bound


def _negated(measure: Measure) -> Measure:
    def negated(*args):
        value = measure(*args)
        return None if value is None else -value

    return negated


def _fastest(env: str) -> Measure:
    """HS-RRT's median saturation is below every other paper planner's on its map (HS-RRT on
    its demonstration's instance, the others on the evaluation instances, as in the paper)."""

    def measure(summary, comparisons, planner, variant):
        hs = row(summary, env, label("hs_rrt", variant))
        if hs is None:
            return None
        others = [row(summary, env, label(p, variant)) for p in ("rrt", BASELINE, METHOD)]
        others = [o for o in others if o is not None]
        if not others:
            return None
        return float(all(hs.sat_p50 < o.sat_p50 for o in others))

    return measure


def _minimal_change(column: str) -> Measure:
    """Weighted RRT's median on Distractors (`column`: all cells, or the 213 hallway cells)
    against its DualHallway median: the relative change."""

    def measure(summary, comparisons, planner, variant):
        dist = row(summary, "distractors", label(planner, variant))
        dual = row(summary, "dual_hallway", label(planner, variant))
        if dist is None or dual is None or column not in dist or _nan(dist[column]):
            return None
        if not math.isfinite(dual.sat_p50):
            return None
        # +inf: the Distractors median is not reached within the budget
        return float(abs(dist[column] / dual.sat_p50 - 1))

    return measure


def _trapped(summary, comparisons, planner, variant):
    """Vanilla RRT's median to CascadingLockDoor's first locked door is beyond the budget."""
    r = row(summary, "cascading_lock_door", label("rrt", variant))
    if r is None or "milestone_p50" not in r or _nan(r.milestone_p50):
        return None
    return float(math.isinf(r.milestone_p50))


def _reduction_claim(env: str) -> Claim:
    paper = PAPER[env]
    goal = "saturate" if paper["metric"] == "saturation" else "reach the second room"
    return Claim(
        f"{LABELS[METHOD]} needs {md.percent(paper['reduction'])} fewer iterations than "
        f"{LABELS[BASELINE]} to {goal} ({env})",
        paper["reduction"],
        "reduction",
        0.10,
        _compared(env, paper["metric"]),
        env,
        explain=EXPLAIN_METHOD,
        bound=_bound_of(env, paper["metric"]),
    )


CLAIMS = [
    *(_reduction_claim(env) for env in ORDER),
    Claim(
        "CA-RRT saturates DualHallway 5,831 iterations before weighted RRT (median difference)",
        5831,
        "iterations",
        0.15,
        _negated(_compared("dual_hallway", "saturation", "p50_diff")),
        "dual_hallway",
        explain=EXPLAIN_METHOD,
    ),
    Claim(
        "CA-RRT reaches CascadingLockDoor's second room 5,933 iterations before weighted RRT "
        "(median difference)",
        5933,
        "iterations",
        0.15,
        _negated(_compared("cascading_lock_door", "first locked door", "p50_diff")),
        "cascading_lock_door",
        explain=EXPLAIN_METHOD,
    ),
    Claim(
        "weighted RRT saturates DualHallway in 12,667 iterations (median)",
        12667,
        "iterations",
        0.15,
        _stat("sat_p50", "dual_hallway"),
        "dual_hallway",
        planner=BASELINE,
        explain=EXPLAIN_BASELINE,
        fitted="weights=paper_fit is fitted to it",
    ),
    Claim(
        "CA-RRT saturates DualHallway in 6,836 iterations (median)",
        6836,
        "iterations",
        0.15,
        _stat("sat_p50", "dual_hallway"),
        "dual_hallway",
        explain=EXPLAIN_METHOD,
    ),
    Claim(
        "CA-RRT's rollouts reach 101 positions on DualHallway (mean)",
        101,
        "positions",
        10,
        _stat("seeded_mean", "dual_hallway"),
        "dual_hallway",
        explain=EXPLAIN_METHOD,
        fitted="K x N is calibrated to it",
    ),
    Claim(
        "CA-RRT's rollouts reach 83 positions on Sideways (mean)",
        83,
        "positions",
        10,
        _stat("seeded_mean", "sideways"),
        "sideways",
        explain=EXPLAIN_METHOD,
        fitted="K x N is calibrated to it",
    ),
    Claim(
        "HS-RRT's demonstration seeds 134 of DualHallway's 213 positions",
        134,
        "positions",
        5,
        _stat("seeded_p50", "dual_hallway"),
        "dual_hallway",
        planner="hs_rrt",
    ),
    Claim(
        "HS-RRT saturates DualHallway fastest of the paper's planners (on its demonstration's "
        "map; the others on 100 maps)",
        1,
        "holds",
        0,
        _fastest("dual_hallway"),
        "dual_hallway",
        planner="hs_rrt",
    ),
    Claim(
        "HS-RRT saturates CascadingLockDoor in 1,269 iterations (median)",
        1269,
        "iterations",
        0.15,
        _stat("sat_p50", "cascading_lock_door"),
        "cascading_lock_door",
        planner="hs_rrt",
        explain=(("hs_rrt", ""),),
    ),
    Claim(
        "weighted RRT saturates Sideways in 94% of runs within 20,000",
        0.94,
        "share",
        0.05,
        _stat("saturated_share", "sideways"),
        "sideways",
        planner=BASELINE,
        explain=EXPLAIN_BASELINE,
    ),
    Claim(
        "CA-RRT saturates Sideways in 100% of runs within 20,000",
        1.0,
        "share",
        0.05,
        _stat("saturated_share", "sideways"),
        "sideways",
        explain=EXPLAIN_METHOD,
    ),
    Claim(
        "weighted RRT changes minimally with distractors: its median on the 213 hallway cells "
        "against DualHallway's (ours: the relative change)",
        0.0,
        "share",
        0.10,
        _minimal_change(f"{REGION}hallways_p50"),
        "distractors",
        planner=BASELINE,
        explain=EXPLAIN_BASELINE,
    ),
    Claim(
        "weighted RRT changes minimally with distractors: its median on all 218 cells against "
        "DualHallway's (ours: the relative change)",
        0.0,
        "share",
        0.10,
        _minimal_change("sat_p50"),
        "distractors",
        planner=BASELINE,
        explain=EXPLAIN_BASELINE,
    ),
    Claim(
        "vanilla RRT stays trapped before CascadingLockDoor's second room (median beyond 20,000)",
        1,
        "holds",
        0,
        _trapped,
        "cascading_lock_door",
        planner="rrt",
        explain=(("rrt", ""), ("rrt", "dedupe=false")),
    ),
    Claim(
        "CA-RRT reaches CascadingLockDoor's last door (saturates) in 2% of runs",
        0.02,
        "share",
        0.05,
        _stat("saturated_share", "cascading_lock_door"),
        "cascading_lock_door",
        explain=EXPLAIN_METHOD,
    ),
    Claim(
        "weighted RRT reaches CascadingLockDoor's last door in 0% of runs",
        0.0,
        "share",
        0.05,
        _stat("saturated_share", "cascading_lock_door"),
        "cascading_lock_door",
        planner=BASELINE,
        explain=EXPLAIN_BASELINE,
    ),
]


def _show(claim: Claim, value: float | None) -> str:
    if value is None:
        return "not measured"
    if math.isinf(value):
        return "median not reached"
    if claim.kind == "holds":
        return "holds" if value else "does not hold"
    if claim.kind == "iterations":
        return iters(value)
    if claim.kind in ("share", "reduction"):
        return md.percent(value)
    return md.count(value)


def _tolerance(claim: Claim) -> str:
    if claim.kind == "holds":
        return "-"
    if claim.kind == "iterations":
        return f"±{md.percent(claim.tolerance)}"
    if claim.kind in ("share", "reduction"):
        return f"±{claim.tolerance * 100:.0f} points"
    return f"±{claim.tolerance:.0f}"


def variants_of(summary: pd.DataFrame, env: str, planner: str) -> list[str]:
    """The variants `planner` ran under on `env` (every measured ablation, weight set, policy)
    besides the paper protocol's and ours, sorted."""
    mine = summary[(summary.env == env) & (summary.planner_name == planner)]
    return sorted(v for v in mine.variant.unique() if v not in (PROTOCOL, ""))


def verdict(claim: Claim, summary: pd.DataFrame, comparisons: pd.DataFrame) -> list[str]:
    """[ours under the paper protocol, ours under carrt's, verdict] for one claim.

    Judged on the paper protocol where it ran, else on ours: *reproduced* within the claim's
    tolerance (*fitted* where a choice of ours was fitted to the number: agreement then proves
    nothing); otherwise *explained* where one of the claim's declared explanations (measured
    variants of ours) is within it, naming each; otherwise *not reproduced*."""
    protocol = claim.measure(summary, comparisons, claim.planner, PROTOCOL)
    ours = claim.measure(summary, comparisons, claim.planner, "")
    judged = protocol if protocol is not None else ours
    bounds = [
        claim.bound(comparisons, claim.planner, v) if claim.bound and value is not None else ""
        for v, value in ((PROTOCOL, protocol), ("", ours))
    ]
    shown = [b + _show(claim, v) for b, v in zip(bounds, (protocol, ours), strict=True)]
    if judged is None:
        return [*shown, "not measured"]
    bound = bounds[0] if protocol is not None else bounds[1]
    if not claim.within(judged) and (
        (bound == ">=" and claim.paper > judged) or (bound == "<=" and claim.paper < judged)
    ):
        # a bound on our side of the paper's number: the runs cannot tell them apart
        return [
            *shown,
            f"consistent: ours is a bound ({bound}{_show(claim, judged)}), a median "
            "not reached within the budget",
        ]
    if claim.within(judged):
        if claim.fitted:
            return [*shown, f"fitted ({claim.fitted})"]
        return [*shown, "reproduced" + ("" if protocol is not None else " (protocol not run)")]
    explained = []
    for planner, variant in claim.explain:
        if (planner, variant) == (claim.planner, "") and protocol is None:
            continue  # ours is what was judged
        value = claim.measure(summary, comparisons, planner, variant)
        if value is not None and claim.within(value):
            explained.append(f"`{label(planner, variant)}` ({_show(claim, value)})")
    if explained:
        return [*shown, "explained: " + ", ".join(explained)]
    return [*shown, "not reproduced"]


def claims_table(summary: pd.DataFrame, comparisons: pd.DataFrame) -> list[str]:
    header = ["claim (Sec. V)", "paper", "tolerance", "paper protocol", "ours", "verdict"]
    rows = []
    for claim in CLAIMS:
        paper = _show(claim, claim.paper) if claim.kind != "holds" else "holds"
        rows.append([claim.text, paper, _tolerance(claim), *verdict(claim, summary, comparisons)])
    return ["## Claims", "", *md.template("report_claims"), "", *md.table(header, rows)]


# -------------------------------------------------------------------------------- ablations

# (label's planner, variant, what it is), in the order the tables show them
ABLATIONS = [
    (BASELINE, "", "the baseline: hand weights, the start state alone"),
    (METHOD, "", "CA-RRT: pi_BC's rollouts, then the smoothed cloned prior"),
    ("ca_rrt_seed_only", "ablation", "rollouts, then the hand weights"),
    ("ca_rrt_prior_only", "ablation", "the cloned prior, no rollouts"),
    (METHOD, "rollout_prior=smoothed", "rollouts drawn from the smoothed prior"),
    (METHOD, PROTOCOL, "CA-RRT under the paper protocol"),
    (BASELINE, PROTOCOL, "weighted RRT under the paper protocol"),
    ("rrt", "dedupe=false", "vanilla RRT, duplicate states kept"),
    (BASELINE, "dedupe=false", "weighted RRT, duplicate states kept"),
    (METHOD, "dedupe=false", "CA-RRT, duplicate states kept"),
]


def ablation_tables(summary: pd.DataFrame, comparisons: pd.DataFrame) -> list[str]:
    lines = []
    for env in ORDER:
        metric = PAPER[env]["metric"]
        column = COLUMNS[metric]
        rows = []
        for planner, variant, what in ABLATIONS:
            name = label(planner, variant)
            r = row(summary, env, name)
            if r is None:
                continue
            comp = comparison(comparisons, env, metric, name)
            rows.append(
                [
                    f"`{name}`",
                    what,
                    int(r.runs),
                    md.percent(r.saturated_share),
                    iters(r[column]),
                    mean_text(r) if metric == "saturation" else "",
                    reduction_text(comp),
                    "" if comp is None else comp.baseline,
                    md.count(r.seeded_p50),
                ]
            )
        if len(rows) <= 2:  # the ablation experiments did not run here
            continue
        header = ["planner", "what it is", "runs", "saturated", f"{metric}: median"]
        header += ["mean (censored)", "reduction [95% CI]", "against", "seeded (median)"]
        lines += [f"### {env}", "", *md.table(header, rows)]
    if not lines:
        return []
    return ["## Ablations", "", *md.template("report_ablations"), "", *lines]


# ------------------------------------------------------------------------------ sensitivity


def sensitivity_frame(summary: pd.DataFrame, comparisons: pd.DataFrame) -> pd.DataFrame:
    """Per env and weight set: weighted RRT's median (the baseline's strength), CA-RRT's, and
    the reduction with its CI. Weight sets are the `weights=<name>` variants, `ours` the
    figures' own runs."""
    rows = []
    for env in ORDER:
        metric = PAPER[env]["metric"]
        column = COLUMNS[metric]
        variants = [""] + [
            v for v in variants_of(summary, env, BASELINE) if v.startswith("weights=")
        ]
        if len(variants) < 2:
            continue
        for variant in variants:
            base = row(summary, env, label(BASELINE, variant))
            method = row(summary, env, label(METHOD, variant))
            comp = comparison(comparisons, env, metric, label(METHOD, variant))
            if base is None or method is None or comp is None:
                continue
            rows.append(
                {
                    "env": env,
                    "metric": metric,
                    "weights": variant.removeprefix("weights=") or "ours",
                    "baseline_p50": float(base[column]),
                    "method_p50": float(method[column]),
                    "reduction": float(comp.reduction),
                    "reduction_ci_low": float(comp.reduction_ci_low),
                    "reduction_ci_high": float(comp.reduction_ci_high),
                    "median_censored": comp.get("median_censored", "none"),
                    "runs": int(method.runs),
                }
            )
    return pd.DataFrame(rows)


def sensitivity_table(frame: pd.DataFrame, figure: str | None) -> list[str]:
    if frame.empty:
        return []
    lines = ["## Sensitivity to the hand weights", "", *md.template("report_sensitivity"), ""]
    header = ["env", "weights", "weighted RRT: median", "CA-RRT: median", "reduction [95% CI]"]
    header += ["runs each"]
    rows = [
        [
            r.env,
            f"`{r.weights}`",
            iters(r.baseline_p50),
            iters(r.method_p50),
            f"{md.reduction(r.reduction, r.median_censored)} [{md.percent(r.reduction_ci_low)}, "
            f"{md.percent(r.reduction_ci_high)}]",
            r.runs,
        ]
        for r in frame.sort_values(["env", "baseline_p50"]).itertuples()
    ]
    lines += md.table(header, rows)
    if figure:
        lines += [f"![sensitivity](figures/{figure})", ""]
    return lines


# -------------------------------------------------------------------------------- policies


def policies_table(summary: pd.DataFrame, comparisons: pd.DataFrame) -> list[str]:
    """CA-RRT per training seed of its policy (bc.seed 0 is the figures' own), the spread of
    their medians, and the pooled median."""
    rows = []
    for env in ORDER:
        metric = PAPER[env]["metric"]
        column = COLUMNS[metric]
        seeds = [v for v in variants_of(summary, env, METHOD) if v.startswith("bc.seed=")]
        per_seed = [s for s in seeds if s != "bc.seed=pooled"]
        if not per_seed:
            continue
        cells, medians = [], []
        for variant in ["", *sorted(per_seed, key=lambda v: int(v.split("=")[1]))]:
            r = row(summary, env, label(METHOD, variant))
            comp = comparison(comparisons, env, metric, label(METHOD, variant))
            if r is None:
                continue
            seed = variant.split("=")[1] if variant else "0"
            medians.append(float(r[column]))
            cells.append(f"{seed}: {iters(r[column])} ({reduction_text(comp).split(' [')[0]})")
        pooled = row(summary, env, label(METHOD, "bc.seed=pooled"))
        comp = comparison(comparisons, env, metric, label(METHOD, "bc.seed=pooled"))
        finite = [m for m in medians if math.isfinite(m)]
        spread = f"{iters(min(medians))}-{iters(max(medians))}" if finite else "n/a"
        rows.append(
            [
                env,
                metric,
                "; ".join(cells),
                spread,
                "" if pooled is None else f"{iters(pooled[column])} ({int(pooled.runs)} runs)",
                reduction_text(comp),
            ]
        )
    if not rows:
        return []
    header = ["env", "metric", "bc.seed: CA-RRT median (reduction)", "spread of medians"]
    header += ["pooled median", "pooled reduction [95% CI]"]
    return [
        "## Policies: five training seeds",
        "",
        *md.template("report_policies"),
        "",
        *md.table(header, rows),
    ]
