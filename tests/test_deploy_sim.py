"""``deploy.py robot=sim`` in batches: the same episodes and files as one batch, and memory flat in the starts."""

import csv

import pytest
from conftest import compose_deploy

from dockbot.errors import DockbotError
from dockbot.robots.sim import batch_bounds, deploy_sim


def test_batches_cover_the_starts_and_the_first_holds_the_movies():
    assert list(batch_bounds(7, 3)) == [(0, 3), (3, 6), (6, 7)]
    assert list(batch_bounds(7, 3, first=5)) == [(0, 5), (5, 7)]
    assert list(batch_bounds(2, 1000)) == [(0, 2)]
    assert list(batch_bounds(0, 3)) == []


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


def test_ctrl_c_or_sigterm_ends_the_running_batch_and_every_file_holds_the_same_episodes(
    tiny_run, tmp_path, monkeypatch, capsys
):
    import json
    import signal

    from dockbot.robots import sim

    for sig, status in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        folder = tmp_path / sig.name
        folder.mkdir()
        calls, run_episodes = [], sim.run_episodes

        def interrupted(*args, sig=sig, calls=calls, run_episodes=run_episodes):
            calls.append(1)
            if len(calls) == 2:  # in the middle of the second batch; the third never starts
                signal.raise_signal(sig)
            return run_episodes(*args)

        monkeypatch.setattr(sim, "run_episodes", interrupted)
        cfg = compose_deploy(f"checkpoint={tiny_run}", "episodes=9", "batch_episodes=3", "top_views=0")
        with pytest.raises(SystemExit) as stopped:
            deploy_sim(cfg, folder)
        assert stopped.value.code == status
        assert "after 6 of 9 episodes" in capsys.readouterr().err
        episodes, paths = read(folder / "episodes.csv"), read(folder / "paths.csv")
        assert [r["episode"] for r in episodes] == [str(i) for i in range(6)]
        assert sorted({r["episode"] for r in paths}, key=int) == [str(i) for i in range(6)]
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["episodes"] == 6 and summary["interrupted"] == {"signal": sig.name, "episodes": 6, "of": 9}
        assert not list(folder.glob(".*partial*"))


def test_an_error_half_way_leaves_no_torn_csv(tiny_run, tmp_path, monkeypatch):
    from dockbot.robots import sim

    calls, run_episodes = [], sim.run_episodes

    def failing(*args):
        calls.append(1)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return run_episodes(*args)

    monkeypatch.setattr(sim, "run_episodes", failing)
    cfg = compose_deploy(f"checkpoint={tiny_run}", "episodes=9", "batch_episodes=3", "top_views=0")
    with pytest.raises(DockbotError, match="No space left on device"):
        deploy_sim(cfg, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_many_episodes_draw_their_starts_a_batch_at_a_time(tiny_run, tmp_path, monkeypatch):
    """A million starts are never held at once: the stream hands out one batch's."""
    from dockbot.robots import sim

    taken = []
    take = sim.StartQueue.take
    monkeypatch.setattr(sim.StartQueue, "take", lambda self, n: taken.append(n) or take(self, n))
    monkeypatch.setattr(sim, "batch_bounds", lambda count, batch, first=0: iter([(0, 4), (4, 8)]))
    cfg = compose_deploy(f"checkpoint={tiny_run}", "episodes=1000000", "batch_episodes=4", "top_views=0",
                         "paths=false")  # fmt: skip
    summary = deploy_sim(cfg, tmp_path)
    assert taken == [4, 4] and summary["episodes"] == 8
