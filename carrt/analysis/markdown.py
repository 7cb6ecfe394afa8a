"""The one markdown writer of `carrt.analysis`: number formats, tables, static prose.

`summary` (summary.md) and `report` (REPORT.md) write through it; it imports nothing of carrt.
Static prose lives in `templates/<name>.md`, one paragraph or bullet a line as it is written
out, with `str.format` fields for the few values that come from the code (`template`), so that
it can be read and edited as the markdown it is, and the code holds only what it computes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

TEMPLATES = Path(__file__).resolve().parent / "templates"


def _missing(value: float | None) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def count(value: float) -> str:
    """A count, or a median of counts: thousands grouped, and the half that a median of an even
    number of runs can have kept (`12,667`, `10,332.5`). summary.md and REPORT.md write every
    count through it, so the same figure reads the same in both."""
    return f"{value:,.0f}" if float(value).is_integer() else f"{value:,.1f}"


def percent(value: float | None) -> str:
    """A share or a reduction as a whole percentage, `46%`; `n/a` where there is none."""
    return "n/a" if _missing(value) else f"{value:.0%}"


def probability(value: float) -> str:
    """A probability to two decimals: `0.62`."""
    return f"{value:.2f}"


# the side a median's bound is on, by which median rests on runs that did not get there within
# the budget (carrt.analysis.tables' comparisons: `median_censored`): the baseline's median is
# then at least the budget, so the reduction is at least what it reads; the planner's, at most
BOUNDS = {"none": "", "baseline": ">=", "planner": "<="}


def reduction(value: float | None, censored: str = "none") -> str:
    """A reduction of iterations against the baseline, `46%`, or its bound (`>=25%`, `<=-10%`)
    when one median rests on runs that did not get there; none when neither median did."""
    if censored == "both":
        return "n/a (neither median reached)"
    if _missing(value):
        return "n/a"
    return BOUNDS[censored] + percent(value)


def censored_mean(value: float | None, censored_runs: int) -> str:
    """The mean with unsaturated runs counted at the budget: a lower bound (`>=`) if any was."""
    if _missing(value):
        return ""
    return (">=" if censored_runs > 0 else "") + count(value)


def iterations(value: float | None, budget: Any, fmt: Callable[[float], str] = count) -> str:
    """An iteration count; +inf (not reached within the budget) reads `>budget`, none reads ``."""
    if _missing(value):
        return ""
    if not math.isinf(value):
        return fmt(value)
    return f">{budget}" if isinstance(budget, str) else f">{count(budget)}"


def ratio(value: float | None) -> str:
    """A ratio such as "x oracle": 2.4x; not reached (+inf) and missing (NaN) as such."""
    if _missing(value):
        return "-"
    if value == math.inf:
        return "not reached"
    return f"{value:.1f}x"


def share(n: float, runs: int, fraction: float) -> str:
    """`3/4 (75%)`."""
    return f"{int(n)}/{runs} ({percent(fraction)})"


def ordinal(n: int) -> str:
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def plural(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    """A markdown table, one line per row, and the blank line that ends it."""
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def template(name: str, **fields: Any) -> list[str]:
    """The lines of templates/<name>.md, its `{field}`s filled in."""
    return (TEMPLATES / f"{name}.md").read_text().format(**fields).splitlines()
