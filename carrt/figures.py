"""`python -m carrt.figures`: the paper's Figures 3-5 from the aggregate (the command line of
`carrt.analysis.figures`).

    python -m carrt.figures outputs/multiruns/2026-01-01_12-00-00        # run dirs (recursive)
    python -m carrt.figures outputs/aggregate --out outputs/figures      # a carrt.aggregate dir
    python -m carrt.figures outputs/experiments/full --from-aggregate   # its aggregate, not runs

Given dirs holding run dirs, the aggregate is recomputed from them (the records are the source
of truth); given only aggregate dirs (curves.parquet, summary.csv), or `--from-aggregate`, those
are read. Written,
atomically, into --out: `<env>.png`/`.pdf` per env and `all_envs.png`/`.pdf`.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from carrt.analysis.figures import write_figures
from carrt.analysis.runs import AggregateError, RecordError
from carrt.analysis.tables import DEFAULT_GRID, load


def _print_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"carrt.figures: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m carrt.figures",
        description="The paper's figures (positions found against iterations) per env.",
    )
    parser.add_argument(
        "dirs",
        nargs="*",
        type=Path,
        default=[Path("outputs/multiruns")],
        help="run/sweep dirs (recursive) or carrt.aggregate output dirs "
        "(default: outputs/multiruns)",
    )
    parser.add_argument("--out", type=Path, default=Path("outputs/figures"))
    parser.add_argument("--grid", type=int, default=DEFAULT_GRID, help="grid points per curve")
    parser.add_argument(
        "--from-aggregate",
        action="store_true",
        help="read the aggregate that carrt.aggregate wrote into the dirs, even where they hold "
        "run dirs too (make figures: it has just written it)",
    )
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _print_warning
        try:
            paths = write_figures(load(args.dirs, args.grid, args.from_aggregate), args.out)
        except (AggregateError, RecordError) as e:
            print(f"carrt.figures: error: {e}", file=sys.stderr)
            return 2
    for path in paths:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
