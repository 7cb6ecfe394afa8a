"""The shipped policies cover every training seed CA-RRT's results are reported over
(carrt.bc.ship.SHIPPED_SEEDS), so that a sweep over `bc.seed=0,1,2,3,4` never trains."""

from __future__ import annotations

import pytest

from carrt.bc import ship
from carrt.bc.checkpoint import checkpoint_name, shipped_manifest


def test_the_reported_seeds_are_five():
    assert tuple(ship.SHIPPED_SEEDS) == (0, 1, 2, 3, 4)


@pytest.mark.parametrize("demo, bc", ship.SHIPPED_POLICIES)
@pytest.mark.parametrize("seed", ship.SHIPPED_SEEDS)
def test_every_seed_of_every_shipped_policy_ships(demo, bc, seed):
    name = checkpoint_name(*ship.recipe(demo, bc, seed))
    entry = shipped_manifest().get(name)
    assert entry is not None, f"{demo} x {bc} seed {seed} is not shipped: python -m carrt.bc.ship"
    assert (entry["demo"], entry["bc"], entry["seed"]) == (demo, bc, seed)
    assert 0 < entry["train_accuracy"] <= 1


def test_the_seeds_give_distinct_policies():
    weights = [entry["weights"] for entry in shipped_manifest().values()]
    games = sum(len(seeds) for _, _, seeds in ship.SHIPPED_GAME_POLICIES)
    assert len(weights) == len(ship.SHIPPED_POLICIES) * len(ship.SHIPPED_SEEDS) + games
    assert len(set(weights)) == len(weights)
