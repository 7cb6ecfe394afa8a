"""The config's schema: dataclasses in Hydra's ConfigStore that the YAML configs extend, so
that Hydra itself refuses a value of the wrong type or an unknown key when it composes, with its
own message (`budget=abc`, `stop_at_saturation=maybe`, `planner.rollouts=1.5`).

What a type cannot say (a budget must be positive, a seed not negative) is checked by the code
that reads it (`carrt.checks`). `register` is called when Hydra scans its plugins
(`hydra_plugins/carrt_sweeps/schema.py`), so that every process that composes a config, a
launcher's worker included, has the schema; `carrt.run` calls it too.

The groups' schemas mirror their YAML keys exactly and add none: a cloned policy's checkpoint is
named by the hash of its bc config, and a key added here would rename every checkpoint.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf


@dataclass
class CarrtConfig:
    """conf/config.yaml: one exploration run (its groups: env, planner, demo, bc, smoothing,
    weights, rules, protocol, bug)."""

    seed: int = 0
    instance: int = MISSING
    budget: int = 20000
    stop_at_saturation: bool = True
    variant: str = ""
    protocol: str = "ours"
    models_dir: str = "outputs/models"
    progress: bool = True
    coverage: Any = "auto"  # auto, true or false (checked by carrt.run)
    checkpoint_every_s: float | None = 300.0  # (checked by carrt.checkpoint)
    figure: str | None = None
    scale: str = "full"
    demo: Any = MISSING
    env: Any = MISSING
    planner: Any = MISSING
    bc: Any = MISSING
    smoothing: Any = MISSING
    weights: Any = MISSING
    rules: Any = MISSING
    bug: Any = MISSING
    # The cell a game's coverage counts (carrt/games/conf/cell/*.yaml, `cell=`); None on minigrid,
    # whose cell is the agent's position. A config without one is hashed as before cells
    # existed (carrt.run.config_hash), so that every minigrid run keeps its hash.
    cell: Any = None


@dataclass
class WeightsConfig:
    """conf/weights/*.yaml: hand-crafted action weights, one per minigrid action."""

    name: str = MISSING
    per_action: list[float] = MISSING


@dataclass
class RRTConfig:
    """conf/planner/rrt.yaml, weighted_rrt.yaml: the RRT loop with a prior."""

    _target_: str = MISSING
    name: str = MISSING
    prior: Any = MISSING
    dedupe: bool = MISSING


@dataclass
class SeededRRTConfig(RRTConfig):
    """conf/planner/hs_rrt.yaml: the RRT loop seeded with more than the start."""

    seeder: Any = MISSING


@dataclass
class _PlannerConfig:
    """What every planner's config holds: what it builds and the name its records carry."""

    _target_: str = MISSING
    name: str = MISSING


@dataclass
class _ClonedPolicyConfig(_PlannerConfig):
    """A planner guided by the cloned policy: it, its smoothing, and the hand weights past the
    smoothing's cutoff."""

    policy: Any = MISSING
    smoothing: Any = MISSING
    fallback: list[float] = MISSING


@dataclass
class _RolloutsConfig(_ClonedPolicyConfig):
    """... and seeded by CA-RRT's rollouts of it (K x N, and what they draw from)."""

    rollouts: int = MISSING
    rollout_steps: int = MISSING
    rollout_prior: str = MISSING


@dataclass
class CARRTConfig(_RolloutsConfig):
    """conf/planner/ca_rrt.yaml."""

    dedupe: bool = MISSING


@dataclass
class CARRTPriorOnlyConfig(_ClonedPolicyConfig):
    """conf/planner/ca_rrt_prior_only.yaml: CA-RRT without its rollouts."""

    dedupe: bool = MISSING


@dataclass
class _GoExploreSettings(_PlannerConfig):
    """Go-Explore's own settings (carrt/planners/go_explore.py)."""

    explore_steps: int = MISSING
    repeat_prob: float = MISSING
    seen: list[float] = MISSING
    chosen: list[float] = MISSING
    chosen_since_new: list[float] = MISSING
    neighbour_weight: float = MISSING
    low_level_weight: float = MISSING
    door_weight: float = MISSING
    reset_on_update: bool = MISSING
    doors: str = MISSING  # none | adjacent | all


@dataclass
class GoExploreConfig(_GoExploreSettings):
    """conf/planner/go_explore.yaml."""

    weights: Any = None  # a list of seven weights, or null for uniform


@dataclass
class GoExploreRefConfig(GoExploreConfig):
    """conf/planner/go_explore_ref_*.yaml: Go-Explore as the reference scripts ran it, with the
    reference code's rules (carrt/planners/go_explore.py's options, carrt's variant by default).
    A schema of their own, so that go_explore's and ca_go_explore's configs, and so the hashes
    of their runs, are those from before the options existed (a complete sweep stays complete)."""

    vertical_weight: float | None = MISSING  # null: neighbour_weight on both axes
    high_score_weight: float = MISSING
    low_score_weight: float = MISSING
    counting: str = MISSING  # carrt | reference
    score: str = MISSING  # progress | reward
    batch: int = MISSING
    level_in_cell: bool = MISSING
    cell: str = MISSING  # domain | frame
    done_cell: bool = MISSING


@dataclass
class OracleConfig:
    """conf/planner/oracle.yaml."""

    _target_: str = MISSING
    name: str = MISSING
    max_states: int = MISSING


@dataclass
class DemoConfig:
    """conf/demo/*.yaml: a shipped or recorded demonstration."""

    _target_: str = MISSING
    name: str = MISSING
    env_id: str | None = None
    instance: int | None = None


@dataclass
class ModelConfig:
    _target_: str = MISSING
    channels: list[int] = MISSING
    kernels: list[int] = MISSING
    strides: list[int] = MISSING
    hidden: int = MISSING
    dropout: float = MISSING


@dataclass
class BCConfig:
    """conf/bc/*.yaml: the network and how it is trained."""

    name: str = MISSING
    model: ModelConfig = MISSING
    epochs: int = MISSING
    batch_size: int = MISSING
    lr: float = MISSING
    weight_decay: float = MISSING
    mirror: bool = MISSING
    seed: int = MISSING


@dataclass
class FrameModelConfig(ModelConfig):
    """A network over a game's frames: its output count is the game's (the ALE's 18)."""

    actions: int = MISSING


@dataclass
class FrameBCConfig(BCConfig):
    """conf/bc/cnn_atari.yaml: the paper's network over an Atari game's first-person view. Its
    own schema, so that the minigrid bc configs hold no `actions` key (their checkpoints' names
    hash their keys)."""

    model: FrameModelConfig = MISSING


@dataclass
class EnvConfig:
    """conf/env_defaults.yaml and conf/env/*.yaml: a game and its parameters."""

    name: str = MISSING
    id: str = MISSING
    kwargs: dict[str, Any] = field(default_factory=dict)
    smoothing_rate: float = MISSING


@dataclass
class AtariEnvConfig(EnvConfig):
    """carrt/games/conf/env/atari.yaml: an Atari game of the Arcade Learning Environment
    (carrt.games.atari). Its own schema, so that a minigrid env's config holds none of its keys
    (and keeps its hash)."""

    game: str = MISSING
    frameskip: int = MISSING
    repeat_action_probability: float = MISSING
    full_action_space: bool = MISSING
    max_frames_per_episode: int = MISSING
    life_loss: str = MISSING  # ends | continues


@dataclass
class CellConfig:
    """carrt/games/conf/cell/*.yaml: what a game's coverage counts (carrt.games.cells)."""

    name: str = MISSING
    kind: str = MISSING
    x_bin: int = MISSING
    y_bin: int = MISSING
    width: int = MISSING
    height: int = MISSING
    levels: int = MISSING


@dataclass
class RulesConfig:
    """conf/rules/*.yaml: the env rules, ours or the authors' (carrt.envs.base.RULES)."""

    name: str = MISSING


@dataclass
class LaplaceConfig:
    """conf/smoothing/laplace.yaml: the paper's schedule (Sec. III)."""

    _target_: str = MISSING
    alpha0: float = MISSING
    rate: float = MISSING
    cutoff: float = MISSING


@dataclass
class NoSmoothingConfig:
    """conf/smoothing/none.yaml."""

    _target_: str = MISSING


@dataclass
class CAFrontierConfig(_RolloutsConfig):
    """conf/planner/ca_frontier.yaml: CA-RRT's rollouts and prior on the Frontier search."""

    noops: str = MISSING  # auto | never | probe
    hold: int | None = None  # a game's: the most steps an action is held


@dataclass
class CAGoExploreConfig(_RolloutsConfig, _GoExploreSettings):
    """conf/planner/ca_go_explore.yaml: CA-RRT's rollouts and prior on Go-Explore (its
    settings but the weights: the prior replaces them)."""


@dataclass
class BugConfig:
    """conf/bug/*.yaml: the bugs planted in the game (carrt.bugs), one of each kind listed."""

    name: str = MISSING
    kinds: list[str] = MISSING


@dataclass
class FrontierConfig:
    """conf/planner/frontier.yaml."""

    _target_: str = MISSING
    name: str = MISSING
    noops: str = MISSING  # auto | never | probe
    hold: int | None = None  # a game's: the most steps an action is held


SCHEMAS = {
    (None, "carrt_config"): CarrtConfig,
    ("schema/planner", "rrt"): RRTConfig,
    ("schema/planner", "seeded_rrt"): SeededRRTConfig,
    ("schema/planner", "ca_rrt"): CARRTConfig,
    ("schema/planner", "ca_rrt_prior_only"): CARRTPriorOnlyConfig,
    ("schema/planner", "go_explore"): GoExploreConfig,
    ("schema/planner", "go_explore_ref"): GoExploreRefConfig,
    ("schema/planner", "oracle"): OracleConfig,
    ("schema/demo", "demo"): DemoConfig,
    ("schema/bc", "bc"): BCConfig,
    ("schema/bc", "bc_frames"): FrameBCConfig,
    ("schema/env", "env"): EnvConfig,
    ("schema/env", "atari"): AtariEnvConfig,
    ("schema/cell", "cell"): CellConfig,
    ("schema/rules", "rules"): RulesConfig,
    ("schema/smoothing", "laplace"): LaplaceConfig,
    ("schema/smoothing", "none"): NoSmoothingConfig,
    ("schema/weights", "weights"): WeightsConfig,
    ("schema/bug", "bug"): BugConfig,
    ("schema/planner", "frontier"): FrontierConfig,
    ("schema/planner", "ca_frontier"): CAFrontierConfig,
    ("schema/planner", "ca_go_explore"): CAGoExploreConfig,
}


# `${carrt.on_game:A,B}`: A on a minigrid map, B on a game beyond minigrid (an env with a
# `game` key: env=atari). What a planner does in a game's own units (Go-Explore's exploration:
# the reference's 100 steps of 4 frames on Atari, carrt's 8 on minigrid, whose action moves a
# whole cell), with the value a minigrid config resolves to unchanged, and so its hash.
ON_GAME = "carrt.on_game"


def on_game(minigrid: Any, game: Any, *, _root_: Any) -> Any:
    env = _root_.get("env") if _root_ is not None else None
    return game if env is not None and "game" in env else minigrid


def register_resolvers() -> None:
    if not OmegaConf.has_resolver(ON_GAME):
        OmegaConf.register_new_resolver(ON_GAME, on_game)


def register() -> None:
    store = ConfigStore.instance()
    for (group, name), node in SCHEMAS.items():
        store.store(group=group, name=name, node=node, provider="carrt")
    register_resolvers()


register_resolvers()  # a process that only imports the schema resolves its configs too
