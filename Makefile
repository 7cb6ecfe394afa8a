# Every target that needs the environment depends on the stamp, so that on a fresh clone
# `make run` or `make test` works as the very first command.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
ARGS ?=

.PHONY: setup lock compiled run test test-slow lint format bench golden paper atari figures figure-names atari-names clean

setup: $(STAMP)

# The environment is installed from the lock (requirements.lock, pip-tools), then carrt itself
# without resolving anything again, so that every machine runs the same minigrid, gymnasium, ale-py
# and numpy (the maps, and with them every record, depend on them). One line a step; pip's own
# output goes to .venv/setup.log, shown only when a step fails.
SETUP_LOG := $(VENV)/setup.log
$(STAMP): pyproject.toml requirements.lock
	@echo "setup: a virtual environment in $(VENV) ($(PYTHON))"
	@$(PYTHON) -m venv $(VENV)
	@echo "setup: installing the locked dependencies (requirements.lock; log: $(SETUP_LOG))"
	@$(PY) -m pip install --upgrade pip > $(SETUP_LOG) 2>&1 \
	  && $(PY) -m pip install -r requirements.lock >> $(SETUP_LOG) 2>&1 \
	  && $(PY) -m pip install --no-deps -e . >> $(SETUP_LOG) 2>&1 \
	  || { tail -n 40 $(SETUP_LOG); echo "setup: failed (the whole log: $(SETUP_LOG))"; exit 1; }
	@touch $(STAMP)

# Update the lock to the newest releases pyproject.toml admits (pip-tools: pip's resolver, which
# takes torch's CPU wheel where pip finds it; uv's would resolve torch's CUDA build). Then
# `make test`: the golden records are the test that the update changed no result.
lock: $(STAMP)
	$(VENV)/bin/pip-compile --quiet --upgrade --extra dev --strip-extras --allow-unsafe \
	  --no-emit-index-url --no-emit-find-links -o requirements.lock pyproject.toml
	rm -f $(STAMP)

# The hot modules compiled by Cython from their unchanged source (carrt/compiled/__init__.py): only those
# missing or changed are compiled again, so that after the first build this takes a second. Every
# target that runs code builds first. A module out of date with its source runs as Python (the
# same records, slower) with a warning, until this builds it again.
compiled: $(STAMP)
	@$(PY) -m carrt.compiled build --quiet

run: compiled
	$(PY) -m carrt.run $(ARGS)

test: compiled
	$(PY) -m pytest -q $(ARGS)

test-slow: compiled
	$(PY) -m pytest -q -m slow $(ARGS)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff check --fix .
	$(VENV)/bin/ruff format .

bench: compiled
	$(PY) -m carrt.bench $(ARGS)

# Rewrite the golden records (tests/golden/records.json), which tests/test_golden.py checks on
# every machine: only on purpose, after a change meant to move results; say why in the commit.
golden: compiled
	$(PY) tests/golden/golden.py

# The paper's experiments (experiments/figure/*.yaml), resumable: a run whose complete run dir
# exists is not run again. `make figures SCALE=smoke` runs a small version in a few minutes.
SCALE ?= full
# the paper's figures (under carrt's protocol), then the paper protocol, the ablations, the
# weights' sensitivity and the policies' training seeds (experiments/figure/<name>.yaml each)
PAPER_FIGURES := dual_hallway sideways distractors distractors_obstacles cascading_lock_door
FIGURES := $(PAPER_FIGURES) \
  paper_protocol paper_protocol_hs ablation ablation_smoothed_rollouts ablation_duplicates \
  sensitivity policies go_explore_no_door_bonus go_explore_ref
# the stock minigrid envs (experiments/figure/stock.yaml), at a budget of their own
STOCK := stock
STOCK_BUDGET_full := 5000
STOCK_BUDGET_smoke := 2000
SEEDS_full := range(100)
BUDGET_full := 20000
SEEDS_smoke := range(4)
BUDGET_smoke := 2000
# Real games (experiments/figure/atari.yaml): every planner that runs on Atari on three games, at
# seeds and a budget of their own (iterations of one 4-frame action: 160,000 frames a run;
# README, "The Atari experiment", says how they were sized); a planner that runs on some games
# only adds its file here: atari_montezuma.yaml, the planners that need Montezuma's demonstration
ATARI := atari atari_montezuma
ATARI_SEEDS_full := range(10)
ATARI_BUDGET_full := 40000
ATARI_SEEDS_smoke := range(4)
ATARI_BUDGET_smoke := 1000
JOBS ?= -1
EXPERIMENTS := outputs/experiments/$(SCALE)
# The bug sweep (experiments/figure/bugs*.yaml): its runs apart from the paper's (outputs/bugs/),
# its tables into the aggregate, its figure beside the others, its section in REPORT.md
BUG_FIGURES := bugs bugs_hs_rrt
BUGS := outputs/bugs/$(SCALE)
FIGURES_OUT := $(if $(filter full,$(SCALE)),outputs/figures,outputs/figures/$(SCALE))

# The paper's five figures and their table alone (experiments/figure/<figure>.yaml, carrt's
# protocol), with the paper's own planners (PAPER_PLANNERS: RRT, weighted RRT, CA-RRT and, where
# the figure has it, HS-RRT, the lines of the paper's figures): the same runs as `make figures`
# makes for them, in the same dirs (either reuses the other's), aggregated apart into
# $(EXPERIMENTS)/paper, its figures into $(FIGURES_OUT)/paper and its report
# ($(EXPERIMENTS)/paper/REPORT.md: the paper's numbers beside ours, the claims, the figures),
# of those planners' runs alone. `make figures` runs these with every other planner (carrt's,
# the oracle's reference line), and the rest, and writes experiments/REPORT.md.
PAPER := $(EXPERIMENTS)/paper
PAPER_PLANNERS := rrt,weighted_rrt,ca_rrt,hs_rrt
paper: compiled
	@test -n "$(SEEDS_$(SCALE))" || { echo "SCALE=$(SCALE) is not valid: choose full or smoke"; exit 2; }
	$(PY) -m carrt.paper_sweeps $(PAPER_FIGURES) --planners=$(PAPER_PLANNERS) "seed=$(SEEDS_$(SCALE))" \
	  budget=$(BUDGET_$(SCALE)) scale=$(SCALE) hydra.launcher.n_jobs=$(JOBS)
	$(PY) -m carrt.aggregate $(addprefix $(EXPERIMENTS)/,$(PAPER_FIGURES)) --out $(PAPER) \
	  --planners $(PAPER_PLANNERS)
	$(PY) -m carrt.figures $(PAPER) --from-aggregate --out $(FIGURES_OUT)/paper
	$(PY) -m carrt.report $(PAPER) --out $(PAPER) --figures $(FIGURES_OUT)/paper \
	  --runs $(addprefix $(EXPERIMENTS)/,$(PAPER_FIGURES))

# The Atari sweep alone (experiments/figure/atari.yaml): the same runs as `make figures` makes for
# it, in the same dirs, aggregated apart into $(REAL_GAMES), its figures (one per game) into
# $(FIGURES_OUT)/real_games and its report ($(REAL_GAMES)/REPORT.md: the section "Real games").
REAL_GAMES := $(EXPERIMENTS)/real_games
atari: compiled
	@test -n "$(ATARI_SEEDS_$(SCALE))" || { echo "SCALE=$(SCALE) is not valid: choose full or smoke"; exit 2; }
	$(PY) -m carrt.paper_sweeps $(ATARI) "seed=$(ATARI_SEEDS_$(SCALE))" \
	  budget=$(ATARI_BUDGET_$(SCALE)) scale=$(SCALE) hydra.launcher.n_jobs=$(JOBS)
	$(PY) -m carrt.aggregate $(addprefix $(EXPERIMENTS)/,$(ATARI)) --out $(REAL_GAMES)
	$(PY) -m carrt.figures $(REAL_GAMES) --from-aggregate --out $(FIGURES_OUT)/real_games
	$(PY) -m carrt.report $(REAL_GAMES) --out $(REAL_GAMES) --figures $(FIGURES_OUT)/real_games \
	  --runs $(addprefix $(EXPERIMENTS)/,$(ATARI))

figures: compiled
	@test -n "$(SEEDS_$(SCALE))" || { echo "SCALE=$(SCALE) is not valid: choose full or smoke"; exit 2; }
	$(PY) -m carrt.paper_sweeps $(FIGURES) $(BUG_FIGURES) "seed=$(SEEDS_$(SCALE))" \
	  budget=$(BUDGET_$(SCALE)) scale=$(SCALE) hydra.launcher.n_jobs=$(JOBS)
	$(PY) -m carrt.paper_sweeps $(STOCK) "seed=$(SEEDS_$(SCALE))" budget=$(STOCK_BUDGET_$(SCALE)) \
	  scale=$(SCALE) hydra.launcher.n_jobs=$(JOBS)
	$(PY) -m carrt.paper_sweeps $(ATARI) "seed=$(ATARI_SEEDS_$(SCALE))" \
	  budget=$(ATARI_BUDGET_$(SCALE)) scale=$(SCALE) hydra.launcher.n_jobs=$(JOBS)
	$(PY) -m carrt.aggregate $(EXPERIMENTS) --out $(EXPERIMENTS)
	$(PY) -m carrt.figures $(EXPERIMENTS) --from-aggregate --out $(FIGURES_OUT)
	$(PY) -m carrt.analysis.bugs $(BUGS) --out $(EXPERIMENTS) --figures $(FIGURES_OUT)
	$(PY) -m carrt.report $(EXPERIMENTS) --out $(if $(filter full,$(SCALE)),experiments,$(EXPERIMENTS)) \
	  --figures $(FIGURES_OUT)

# the sweeps `make figures` runs, one per word (.ci/run counts them); the Atari ones alone
# (.ci/run replays their found cells)
figure-names:
	@echo $(FIGURES) $(BUG_FIGURES) $(STOCK) $(ATARI)

atari-names:
	@echo $(ATARI)

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
