"""`python -m carrt.report DIR --out experiments`: the reproduction report, made from the
aggregate (the command line of `carrt.analysis.report`, which says what goes in it).

    python -m carrt.report outputs/experiments/full --out experiments
    python -m carrt.report outputs/experiments/smoke --out outputs/experiments/smoke --runs DIR
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from carrt.analysis.report import write
from carrt.analysis.tables import GAME_SUMMARY_CSV, SUMMARY_CSV


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="`python -m carrt.report DIR --out experiments`: the reproduction report, "
        "made from the aggregate."
    )
    parser.add_argument("agg_dir", type=Path, help="an aggregated experiment dir")
    parser.add_argument("--figures", type=Path, default=None, help="where the PNGs are")
    parser.add_argument("--out", type=Path, default=Path("experiments"))
    parser.add_argument(
        "--runs",
        type=Path,
        nargs="+",
        default=None,
        help="the dirs of the runs aggregated (default: agg_dir)",
    )
    args = parser.parse_args(argv)
    if not any((args.agg_dir / name).exists() for name in (SUMMARY_CSV, GAME_SUMMARY_CSV)):
        print(
            f"carrt.report: error: neither {args.agg_dir / SUMMARY_CSV} nor "
            f"{GAME_SUMMARY_CSV} exists: run "
            f"`python -m carrt.aggregate {args.agg_dir}` first (or `make figures`)",
            file=sys.stderr,
        )
        return 2
    figures = args.figures or (
        Path("outputs/figures") if args.out == Path("experiments") else args.agg_dir / "figures"
    )
    if not figures.is_dir():
        # a report that silently shows no figure is how a wrong dir goes unnoticed
        print(
            f"carrt.report: warning: no figures dir {figures}: the report shows no figure "
            f"(`python -m carrt.figures {args.agg_dir} --from-aggregate --out DIR` draws them; "
            "pass --figures DIR)",
            file=sys.stderr,
        )
    command = "python -m carrt.report " + " ".join(argv if argv is not None else sys.argv[1:])
    path = write(args.agg_dir, figures, args.out, command, args.runs)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
