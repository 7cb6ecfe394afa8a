"""Every file a doc, a docstring, a comment or a config cites exists."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# what cites: the docs, and every source and config file
CITING = [ROOT / "README.md", *ROOT.glob("docs/**/*.md")]
CITING += [*ROOT.glob("carrt/**/*.py"), *ROOT.glob("hydra_plugins/**/*.py"), ROOT / "Makefile"]
CITING += [*ROOT.glob("conf/**/*.yaml"), *ROOT.glob("experiments/figure/*.yaml")]
# a path inside the repository: a top-level dir of it, then a file with an extension
CITED = re.compile(
    r"(?<![\w/.<-])((?:carrt|conf|docs|experiments|tests|hydra_plugins|\.ci)/[\w./-]*\w\.(?:py|yaml|md|json|pt))\b"
)
# files that say `ARCHITECTURE.md` alone; docs/ARCHITECTURE.md is the one there is
BARE = re.compile(r"(?<![/\w])ARCHITECTURE\.md")
# Pending the core-contracts change of issue #15, which rewrites these two files
PENDING: set[str] = set()


def test_every_cited_file_exists():
    missing = []
    for path in CITING:
        name = str(path.relative_to(ROOT))
        text = path.read_text()
        for cited in CITED.findall(text):
            if "*" not in cited and not (ROOT / cited).exists():
                missing.append(f"{name} cites {cited}")
        if BARE.search(text) and name not in PENDING:
            missing.append(f"{name} cites ARCHITECTURE.md: docs/ARCHITECTURE.md is meant")
    assert not missing, "\n".join(missing)


def test_the_readmes_python_api_runs_as_shown(capsys):
    text = (ROOT / "README.md").read_text()
    block = text.split("The Python API underneath:", 1)[1].split("```python\n", 1)[1]
    exec(compile(block.split("```", 1)[0], "README.md", "exec"), {})
    saturated, found, steps = capsys.readouterr().out.split()
    assert int(found) <= 213 and int(steps) >= 20000
