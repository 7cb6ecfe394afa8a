"""The paper's experiment configs, resuming runs, and the generated report."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

from carrt import records
from carrt.analysis.reproduction import PAPER
from carrt.report import main as report_main
from carrt.run import run

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
# experiments/figure/_base.yaml is what the experiments share, not one of them; bugs*.yaml are
# the bug sweep's (tests/test_replay.py), not the paper's; atari*.yaml are the real games'
# (tests/test_atari_analysis.py)
EXPERIMENTS = sorted(
    p.stem
    for p in (ROOT / "experiments" / "figure").glob("*.yaml")
    if not p.stem.startswith(("_", "bugs", "atari"))
    and p.stem != "stock"  # stock: test_explorers.py
)
# the paper's figures: one env each; the other experiments sweep envs and name a variant
FIGURES = sorted(PAPER)
OTHERS = sorted(set(EXPERIMENTS) - set(FIGURES))
MODELS = tempfile.mkdtemp(prefix="carrt-test-models-")


def make_cfg(*overrides: str, return_hydra_config: bool = False):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=["progress=false", f"models_dir={MODELS}", *overrides],
            return_hydra_config=return_hydra_config,
        )


def test_one_experiment_per_paper_figure():
    assert set(FIGURES) <= set(EXPERIMENTS)


def test_make_figures_runs_every_experiment():
    names = subprocess.run(
        ["make", "-s", "figure-names"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    others = ("bugs", "atari")
    assert sorted(n for n in names if not n.startswith(others) and n != "stock") == EXPERIMENTS
    assert {"bugs", "bugs_hs_rrt", "stock", "atari", "atari_montezuma"} <= set(names)


@pytest.mark.parametrize("experiment", OTHERS)
def test_every_other_experiment_names_its_variant_and_lands_apart(experiment):
    """Runs of the ablation, sensitivity, policy and protocol experiments are grouped apart from
    the figures' (their `variant`), and a swept choice the run dir would not otherwise name
    (weights, bc.seed) is in its subdir."""
    cfg = make_cfg(f"+figure={experiment}", "scale=smoke", return_hydra_config=True)
    if cfg.variant == "":
        # planners of their own (go_explore_ref: the reference scripts' presets), which no
        # paper figure sweeps, so that their runs cannot mix with the figures' either
        figures = " ".join(
            (ROOT / "experiments" / "figure" / f"{f}.yaml").read_text() for f in FIGURES
        )
        own = cfg.hydra.sweeper.params.planner.split(",")
        assert own and not any(p in figures for p in own), own
    assert cfg.figure == experiment
    assert cfg.hydra.sweep.dir == f"outputs/experiments/smoke/{experiment}"
    params = cfg.hydra.sweeper.params
    text = (ROOT / "experiments" / "figure" / f"{experiment}.yaml").read_text()
    for swept, name in (("weights", "${weights.name}"), ("bc.seed", "${bc.seed}")):
        if swept in params:
            assert name in cfg.hydra.sweep.subdir or name in text.split("subdir:")[1]
            assert swept in text.split("variant:")[1].splitlines()[0]


@pytest.mark.parametrize("figure", FIGURES)
def test_experiment_selects_env_sweep_and_the_papers_settings(figure):
    cfg = make_cfg(f"+figure={figure}", return_hydra_config=True)
    assert cfg.figure == figure and cfg.env.name == figure
    assert cfg.budget == 20000
    assert cfg.smoothing._target_.endswith("LaplaceSmoothing")
    # the paper's rates: 1e-5 on the DualHallway family, 1e-3 on CascadingLockDoor
    expected_rate = 1e-3 if figure == "cascading_lock_door" else 1e-5
    assert cfg.smoothing.rate == pytest.approx(expected_rate)
    planners = set(cfg.hydra.sweeper.params.planner.split(","))
    assert {"rrt", "weighted_rrt", "ca_rrt", "go_explore", "oracle"} <= planners
    # HS-RRT only where its demonstration's map is the figure's
    assert ("hs_rrt" in planners) == (figure in ("dual_hallway", "cascading_lock_door"))
    assert cfg.demo.env_id == cfg.env.id or "hs_rrt" not in planners


@pytest.mark.parametrize("figure", FIGURES)
def test_a_figure_is_its_env_and_planners_over_the_shared_base(figure):
    """Each figure file names only its env, its planners and itself; the rest is _base.yaml's,
    and lands where `make figures` resumes it."""
    cfg = make_cfg(f"+figure={figure}", "scale=smoke", return_hydra_config=True)
    assert cfg.hydra.sweep.dir == f"outputs/experiments/smoke/{figure}"
    assert cfg.hydra.sweep.subdir == f"{figure}/{cfg.planner.name}/seed={cfg.seed}"
    lines = (ROOT / "experiments" / "figure" / f"{figure}.yaml").read_text().splitlines()
    text = "\n".join(line for line in lines if not line.lstrip().startswith("#"))
    assert "budget" not in text and "sweep:" not in text and "smoothing" not in text


def test_smoothing_rate_is_a_default_of_every_env():
    """The DualHallway family's rate is the default (conf/env_defaults.yaml); only
    CascadingLockDoor, whose rate the paper gives apart, sets its own."""
    setting = [p.stem for p in (CONF / "env").glob("*.yaml") if "smoothing_rate" in p.read_text()]
    assert setting == ["cascading_lock_door"]
    for env in ("dual_hallway", "sideways", "distractors", "distractors_obstacles", "minigrid"):
        assert make_cfg(f"env={env}").env.smoothing_rate == pytest.approx(1e-5)
    assert make_cfg("env=cascading_lock_door").env.smoothing_rate == pytest.approx(1e-3)
    assert make_cfg("env=sideways", "env.smoothing_rate=0.01").smoothing.rate == 0.01


def test_the_rollout_study_prints_every_k_x_n_on_every_env(capsys):
    from carrt import studies

    studies.rollouts(instances=[2000])
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if line.startswith("    rollout_prior=")]
    shapes = len(studies.ROLLOUT_SHAPES)
    assert len(lines) == 2 * 2 * shapes  # two envs, two rollout priors
    assert sum("K= 8 N=200" in line for line in lines) == 4
    assert "the paper's rollouts: 101" in out and "the paper's rollouts: 83" in out
    # calibration never touches an evaluation instance
    assert min(studies.CALIBRATION) >= 100


def test_hs_rrt_runs_on_its_demonstrations_instance_unless_told_otherwise():
    cfg = make_cfg("planner=hs_rrt", "seed=7")
    assert cfg.instance == cfg.demo.instance == 1_000_000 and cfg.seed == 7
    assert make_cfg("planner=hs_rrt", "instance=3").instance == 3
    assert make_cfg("planner=weighted_rrt", "seed=7").instance == 7
    # CascadingLockDoor brings its own demonstration
    cld = make_cfg("planner=hs_rrt", "env=cascading_lock_door")
    assert cld.demo.env_id == "CARRT/CascadingLockDoor-v0"


def test_a_complete_run_is_not_run_again(tmp_path):
    cfg = make_cfg("planner=weighted_rrt", "budget=300", "seed=1")
    first = run(cfg, tmp_path)
    stamp = {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()}
    again = run(cfg, tmp_path)
    assert again["resumed"] and again["config_hash"] == first["config_hash"]
    assert {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()} == stamp


def test_a_run_dir_of_another_config_is_refused_and_kept(tmp_path):
    run(make_cfg("planner=weighted_rrt", "budget=300", "seed=1"), tmp_path)
    before = (tmp_path / records.RUN_JSON).read_bytes()
    with pytest.raises(ValueError, match="another config") as err:
        run(make_cfg("planner=weighted_rrt", "budget=301", "seed=1"), tmp_path)
    assert str(tmp_path) in str(err.value)
    assert (tmp_path / records.RUN_JSON).read_bytes() == before


def test_an_interrupted_sweep_resumes(tmp_path):
    sweep = tmp_path / "sweep"
    args = [
        sys.executable,
        "-m",
        "carrt.run",
        "-m",
        "planner=rrt,weighted_rrt",
        "seed=0,1",
        "budget=300",
        f"hydra.sweep.dir={sweep}",
        "hydra.sweep.subdir=${planner.name}/${seed}",
        "hydra.launcher.n_jobs=2",
        f"models_dir={MODELS}",
    ]
    first = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert first.returncode == 0, first.stderr[-2000:]
    # lose one run, as an interrupted sweep would
    lost = sweep / "rrt" / "1" / records.RUN_JSON
    lost.unlink()
    second = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert second.returncode == 0, second.stderr[-2000:]
    assert "4 jobs, 3 complete already (not run again), 1 to run" in second.stdout
    assert lost.exists() and len(list(sweep.glob("*/*/run.json"))) == 4


def test_report_puts_our_numbers_beside_the_papers(tmp_path):
    runs = tmp_path / "runs"
    for planner in ("weighted_rrt", "ca_rrt"):
        for seed in (0, 1, 2):
            cfg = make_cfg(f"planner={planner}", f"seed={seed}", "budget=20000")
            run(cfg, runs / planner / f"seed={seed}")
    agg = subprocess.run(
        [sys.executable, "-m", "carrt.aggregate", str(runs), "--out", str(tmp_path / "agg")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert agg.returncode == 0, agg.stderr
    assert report_main([str(tmp_path / "agg"), "--out", str(tmp_path / "report")]) == 0
    text = (tmp_path / "report" / "REPORT.md").read_text()
    summary = pd.read_csv(tmp_path / "agg" / "summary.csv")
    ours = summary.set_index("planner").loc["ca_rrt", "sat_p50"]
    assert f"{ours:,.0f}" in text
    assert "6,836" in text and "12,667" in text and "46%" in text  # the paper's, Sec. V
    assert "dual_hallway" in text and "Where and why we differ" in text


def _recipe_words(target: str, scale: str) -> dict[str, list[str]]:
    """The words of `make -n TARGET SCALE=scale`'s carrt.figures and carrt.report commands."""
    text = subprocess.run(
        ["make", "-n", "-o", ".venv/.installed", target, f"SCALE={scale}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.replace("\\\n", " ")
    out = {}
    for line in text.splitlines():
        for module in ("carrt.figures", "carrt.report"):
            if f"-m {module} " in line:
                out[module] = line.split()
    return out


@pytest.mark.parametrize("target", ["figures", "paper", "atari"])
@pytest.mark.parametrize("scale", ["full", "smoke"])
def test_each_make_target_reports_the_figures_it_drew(target, scale):
    """The report a make target writes links the figures that target drew: its carrt.report
    reads them from where its carrt.figures wrote them (at SCALE=smoke too, whose figures are
    not where carrt.report would look by default)."""
    words = _recipe_words(target, scale)
    drawn = words["carrt.figures"][words["carrt.figures"].index("--out") + 1]
    assert drawn.startswith("outputs/figures") and (scale == "full") != ("smoke" in drawn)
    report = words["carrt.report"]
    assert "--figures" in report, report
    assert report[report.index("--figures") + 1] == drawn


def test_report_without_an_aggregate_says_what_to_run(tmp_path, capsys):
    assert report_main([str(tmp_path), "--out", str(tmp_path / "out")]) == 2
    assert "python -m carrt.aggregate" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_paper_sweeps_refuse_an_unknown_figure(capsys):
    from carrt import paper_sweeps

    assert paper_sweeps.main(["dual_hallway", "nope", "seed=0"]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and "cascading_lock_door" in err and "_base" not in err


def test_the_paper_sweeps_keep_the_planners_asked_for_of_each_figure(tmp_path):
    """`--planners` (make paper): of each figure's own planners, those listed; HS-RRT only where
    the figure runs it (DualHallway, not Sideways)."""
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.paper_sweeps", "dual_hallway", "sideways"]
        + ["--planners=rrt,hs_rrt", "seed=0", "budget=100", "scale=paper-sweeps-test"]
        + [f"models_dir={MODELS}", f"hydra.sweep.dir={tmp_path}/" + "${figure}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    runs = sorted(p.relative_to(tmp_path).parts[:3] for p in tmp_path.glob("**/run.json"))
    assert runs == [
        ("dual_hallway", "dual_hallway", "hs_rrt"),
        ("dual_hallway", "dual_hallway", "rrt"),
        ("sideways", "sideways", "rrt"),
    ]


@pytest.mark.parametrize(
    ("words", "said"),
    [
        (["--planners=rrt,nope"], ["nope", "weighted_rrt"]),
        (["--planners=hs_rrt"], ["sideways", "runs none"]),
        (["--planners=rrt", "planner=oracle"], ["planner=oracle", "give one"]),
    ],
)
def test_the_paper_sweeps_refuse_planners_that_cannot_be_kept(capsys, tmp_path, words, said):
    from carrt import paper_sweeps

    argv = ["dual_hallway", "sideways", *words, f"hydra.sweep.dir={tmp_path}/x"]
    assert paper_sweeps.main(argv) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in said) and err.count("\n") == 1, err
    assert not (tmp_path / "x").exists()  # refused before any sweep ran


def test_the_paper_sweeps_run_each_figure_as_a_multirun(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.paper_sweeps", "dual_hallway", "sideways", "seed=0"]
        + ["budget=200", "planner=rrt", "scale=paper-sweeps-test", f"models_dir={MODELS}"]
        + [f"hydra.sweep.dir={tmp_path}/" + "${figure}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.count(" ran, 0 failed") == 2 and "RuntimeWarning" not in proc.stderr
    runs = sorted(p.relative_to(tmp_path).parts[:2] for p in tmp_path.glob("**/run.json"))
    assert runs == [("dual_hallway", "dual_hallway"), ("sideways", "sideways")]
