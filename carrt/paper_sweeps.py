"""The sweeps of the paper's figures, one Hydra multirun each, in one process:

    python -m carrt.paper_sweeps dual_hallway sideways 'seed=range(100)' budget=20000 scale=full

Each FIGURE runs as `python -m carrt.run -m +figure=FIGURE OVERRIDE...` would run it (words
with `=` are overrides, given to every figure). `--planners=a,b,...` keeps, of each figure's own
planners, those listed (`make paper`: the paper's own, RRT, weighted RRT, CA-RRT and HS-RRT,
which its figures show; HS-RRT runs only where the figure lists it, on its demonstrations' maps).
`make figures` runs them this way: one process
starts once for all the sweeps, so that re-issuing a complete `make figures` costs the
reading of its records, not a start of Python, carrt and Hydra per sweep. A figure whose sweep fails
stops the others, with its exit code.
"""

from __future__ import annotations

import runpy
import sys
import warnings
from pathlib import Path

FIGURES = Path(__file__).resolve().parents[1] / "experiments" / "figure"


def known() -> list[str]:
    return sorted(p.stem for p in FIGURES.glob("*.yaml") if not p.stem.startswith("_"))


def planners_of(figure: str) -> list[str]:
    """The planners a figure's sweep lists (its `hydra.sweeper.params.planner`)."""
    from omegaconf import OmegaConf

    params = OmegaConf.load(FIGURES / f"{figure}.yaml").hydra.sweeper.params
    return [p.strip() for p in str(params.planner).split(",")]


def main(argv: list[str] | None = None) -> int:
    words = sys.argv[1:] if argv is None else list(argv)
    keep = [w.split("=", 1)[1].split(",") for w in words if w.startswith("--planners=")]
    words = [w for w in words if not w.startswith("--planners=")]
    overrides = [w for w in words if "=" in w]
    figures = [w for w in words if "=" not in w]
    unknown = [f for f in figures if f not in known()]
    if not figures or unknown:
        what = f"unknown figure(s) {', '.join(unknown)}" if unknown else "no figure given"
        print(f"carrt.paper_sweeps: {what}: choose among {', '.join(known())}", file=sys.stderr)
        return 2
    lists = {f: planners_of(f) for f in figures} if keep else {}
    if keep:  # checked before any sweep runs
        listed = {p for f in figures for p in lists[f]}
        bad = [p for p in keep[-1] if p not in listed]
        empty = [f for f in figures if not any(p in keep[-1] for p in lists[f])]
        given = [w for w in overrides if w.split("=", 1)[0].lstrip("+~") == "planner"]
        problem = None
        if bad:
            problem = (
                f"{', '.join(bad)} is in none of these figures' sweeps: choose among "
                f"{', '.join(sorted(listed))}"
            )
        elif empty:
            problem = f"figure {empty[0]} runs none of them (it runs {', '.join(lists[empty[0]])})"
        elif given:
            problem = f"{given[0]} and --planners both choose the planners: give one"
        if problem is not None:
            print(f"carrt.paper_sweeps: --planners: {problem}", file=sys.stderr)
            return 2
    program = sys.argv[0]
    for figure in figures:
        chosen = []
        if keep:
            chosen = [f"planner={','.join(p for p in lists[figure] if p in keep[-1])}"]
        sys.argv = [program, f"+figure={figure}", *overrides, *chosen, "-m"]
        try:
            with warnings.catch_warnings():
                # carrt.run, run as the main module again, is also imported by the launcher
                warnings.filterwarnings("ignore", category=RuntimeWarning, module="runpy")
                runpy.run_module("carrt.run", run_name="__main__", alter_sys=True)
        except SystemExit as e:  # a sweep with failures ends with its code
            if e.code not in (None, 0):
                return e.code if isinstance(e.code, int) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
