"""``deploy.py robot=sim`` in batches: the same episodes and files as one batch, and memory flat in the starts."""

import csv

import pytest
from conftest import compose_deploy

from dockbot.errors import DockbotError
from dockbot.robots.sim import batch_bounds, deploy_sim


def test_batches_cover_the_starts_and_the_first_holds_the_movies():
    assert batch_bounds(7, 3) == [(0, 3), (3, 6), (6, 7)]
    assert batch_bounds(7, 3, first=5) == [(0, 5), (5, 7)]
    assert batch_bounds(2, 1000) == [(0, 2)]
    assert batch_bounds(0, 3) == []


def read(path):
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_episodes_in_batches_are_the_episodes_of_one_batch(tiny_run, tmp_path):
    runs = {}
    for batch in (1000, 3):
        folder = tmp_path / str(batch)
        folder.mkdir()
        cfg = compose_deploy(f"checkpoint={tiny_run}", "episodes=7", "top_views=4", f"batch_episodes={batch}")
        runs[batch] = (deploy_sim(cfg, folder), read(folder / "episodes.csv"), read(folder / "paths.csv"))
        assert sorted(p.name for p in folder.glob("top_view_*.png")) == [f"top_view_{i}.png" for i in range(4)]
    (one, episodes, paths), (batched, batched_episodes, batched_paths) = runs[1000], runs[3]
    assert one == batched and episodes == batched_episodes and paths == batched_paths
    assert [r["episode"] for r in episodes] == [str(i) for i in range(7)]
    assert len(paths) == sum(int(r["steps"]) + 1 for r in episodes)


def test_paths_false_writes_no_paths_and_a_bad_batch_size_is_refused(tiny_run, tmp_path):
    deploy_sim(compose_deploy(f"checkpoint={tiny_run}", "episodes=3", "top_views=0", "paths=false"), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["episodes.csv", "summary.json"]
    with pytest.raises(DockbotError, match="batch_episodes must be a whole number of at least 1, got 0"):
        deploy_sim(compose_deploy(f"checkpoint={tiny_run}", "batch_episodes=0"), tmp_path)
