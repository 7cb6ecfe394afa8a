"""`python -m carrt.aggregate`: many run dirs -> percentile curves, the summary table and the
comparisons (the command line of `carrt.analysis`).

    python -m carrt.aggregate outputs/multiruns/2026-01-01_12-00-00
    python -m carrt.aggregate outputs/multiruns/a outputs/multiruns/b --out outputs/aggregate
    python -m carrt.aggregate DIR --grid 401

Every run dir (a dir holding `run.json`, see `carrt.records`) under the given dirs is read;
runs are grouped by (env, env_id, planner). Written, atomically, into the first DIR or --out:

- `curves.parquet`: per group, positions found against iterations on a grid, as the 5th, 50th
  and 95th percentiles across runs (the paper's Figures 3-5: median line, 5th-95th band);
- `summary.csv` / `summary.md`: per group, saturation iterations, the share of runs saturated,
  positions found at the budget, costs, and the reduction in median saturation iterations
  against weighted RRT (the paper's headline);
- `comparisons.csv` (and lines in `summary.md`): every planner against weighted RRT in the same
  env, with a bootstrap CI of the difference in median saturation iterations and the
  probability that a random run of one saturates before a random run of the other;
- `explorers.csv` (and lines in `summary.md`): each planner with CA-RRT's ideas on an explorer
  (ca_frontier, ca_go_explore) against that explorer, compared the same way.

The rules (percentiles with unsaturated runs, the censoring of the bootstrap, CascadingLockDoor's
first locked door) are in `carrt.analysis.tables` and in summary.md's footer.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from carrt.analysis import summary
from carrt.analysis.runs import AggregateError, RecordError
from carrt.analysis.tables import DEFAULT_GRID, aggregate


def _print_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"carrt.aggregate: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m carrt.aggregate",
        description="Aggregate carrt run dirs: percentile curves, summary table, comparisons.",
    )
    parser.add_argument("dirs", nargs="+", type=Path, help="run dirs or sweep dirs (recursive)")
    parser.add_argument("--out", type=Path, help="output dir (default: the first DIR)")
    parser.add_argument(
        "--grid", type=int, default=DEFAULT_GRID, help="grid points per curve (default 201)"
    )
    parser.add_argument(
        "--planners",
        type=lambda text: [p for p in text.split(",") if p],
        default=None,
        help="only the runs of these planners, comma-separated (default: every planner's)",
    )
    args = parser.parse_args(argv)
    command = "python -m carrt.aggregate " + " ".join(sys.argv[1:] if argv is None else list(argv))
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _print_warning
        try:
            agg = aggregate(args.dirs, grid=args.grid, planners=args.planners)
            paths = summary.write(agg, args.out or args.dirs[0], command)
        except (AggregateError, RecordError) as e:
            print(f"carrt.aggregate: error: {e}", file=sys.stderr)
            return 2
    print(summary.document(agg, command), end="")
    for path in paths:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
