"""From run dirs to tables, figures and the report.

Layers, each importing only those above it in this list (and `carrt.records`):

- `runs`: reading run dirs (`find_run_dirs`, `read_runs`, `Run`, the milestones);
- `stats`: percentiles with +inf, curves of one run, the bootstrap;
- `tables`: the aggregate's frames (`aggregate`, `load`, `Aggregate`) and its file names;
- `markdown`: the one markdown writer: number formats, tables, static prose (`templates/`);
- `summary`: summary.md, and an aggregate dir written whole;
- `figures`: the paper's figures (seaborn);
- `report`: REPORT.md.

The command lines are `python -m carrt.aggregate`, `carrt.figures` and `carrt.report`
(`carrt/aggregate.py`, `figures.py`, `report.py`). Nothing is imported here, so that reading
runs does not load matplotlib.
"""
