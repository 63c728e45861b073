"""Phase where as a program: what a run writes, the eye it leaves, checkpoints, resume and bad input."""

import json

import pytest
import torch
from conftest import (
    WHERE_TINY,
    compose_where,
    interrupt_at_call,
    run_entry,
    tensorboard_tags,
    without_first_training_photo,
)

from dockbot.checkpoint import load_checkpoint, save_checkpoint
from dockbot.errors import DockbotError
from dockbot.phases.common import usable_cores
from dockbot.phases.where import train_where
from dockbot.runtime.eye import load_eye
from dockbot.runtime.vision import load_vision_model


def test_short_run_writes_everything(where_run, pixel_vision_run):
    summary = json.loads((where_run / "eval.json").read_text())
    assert summary["steps"] == 200 and summary["images"] == 200 * 50 and summary["held_out"] == ["grey3.png"]
    assert summary["vision_checkpoint"] == str(pixel_vision_run / "checkpoints" / "last.pt")
    assert 0 <= summary["missed_rate"] <= 1 and 0 <= summary["false_rate"] <= 1 and summary["threshold"] > 0
    names = {p.name for p in (where_run / "checkpoints").iterdir()}
    assert {"last.pt", "step_00000100.pt", "step_00000200.pt"} <= names
    assert (where_run / "relaxation.png").is_file() and (where_run / "where_fields.png").is_file()
    tags = tensorboard_tags(where_run)
    assert {"where/association_error", "where/median_px_first", "where/median_px_last", "where/p95_px_last",
            "eval/median_px_last", "eval/false_rate"} <= set(tags["scalars"])  # fmt: skip
    assert {"where/relaxation", "where/lateral_fields"} <= set(tags["images"])


def test_trained_tiny_eye_finds_the_orange_on_plain_backgrounds_within_a_pixel(where_run):
    summary = json.loads((where_run / "eval.json").read_text())  # 2000 held-out grey crops, half with an orange
    assert summary["p95_px_last"] < 1.0 and summary["median_px_last"] < 0.5
    assert summary["missed_rate"] < 0.05 and summary["false_rate"] < 0.05


def test_training_lowers_the_association_error(where_run, pixel_vision_run, tmp_path):
    untrained = train_where(compose_where(pixel_vision_run, "where.training.steps=1"), tmp_path)
    trained = json.loads((where_run / "eval.json").read_text())
    assert trained["association_error"] < 0.9 * untrained["association_error"]  # the same held-out crops


def test_checkpoint_carries_the_whole_eye(where_run, pixel_vision_run):
    eye = load_eye(where_run)
    vision = load_vision_model(pixel_vision_run)
    images = torch.rand(5, 3, 16, 24, generator=torch.Generator().manual_seed(0))
    assert torch.equal(eye.vision.encode(images), vision.encode(images))  # the vision weights travel along
    sighting = eye.see(images)
    assert sighting.found.dtype == torch.bool and sighting.col.shape == (5,)
    assert ((sighting.col >= 0) & (sighting.col <= 24) & (sighting.row >= 0) & (sighting.row <= 16)).all()
    assert eye.threshold == json.loads((where_run / "eval.json").read_text())["threshold"] or eye.threshold > 0
    with pytest.raises(DockbotError, match="the eye takes images of shape"):
        eye.see(torch.rand(2, 3, 8, 8))


def test_eye_refuses_checkpoints_of_other_phases(pixel_vision_run, tiny_run):
    for run, phase in ((pixel_vision_run, "vision"), (tiny_run, "rl")):
        with pytest.raises(DockbotError, match=f"of phase '{phase}', expected phase 'where'"):
            load_eye(run)


def test_where_needs_a_vision_checkpoint(tmp_path, tiny_run):
    cfg = compose_where(tmp_path, "vision_checkpoint=null", f"runs_root={tmp_path}")
    with pytest.raises(DockbotError, match="no vision checkpoint found"):
        train_where(cfg, tmp_path / "run")
    with pytest.raises(DockbotError, match="of phase 'rl', expected phase 'vision'"):
        train_where(compose_where(tiny_run), tmp_path / "run2")


def test_newest_vision_run_is_the_default(pixel_vision_run, tmp_path):
    cfg = compose_where(pixel_vision_run, "vision_checkpoint=null", f"runs_root={pixel_vision_run.parent}",
                        "where.training.steps=2")  # fmt: skip
    assert train_where(cfg, tmp_path)["vision_checkpoint"].endswith("last.pt")


def test_resume_equals_uninterrupted_run(where_run, pixel_vision_run, tmp_path):
    train_where(compose_where(pixel_vision_run, f"resume={where_run / 'checkpoints' / 'step_00000100.pt'}"), tmp_path)
    resumed = load_checkpoint(tmp_path, "where")["state"]
    straight = load_checkpoint(where_run, "where")["state"]
    assert torch.equal(resumed["associator"]["weight"], straight["associator"]["weight"])
    assert resumed["threshold"] == straight["threshold"] and resumed["counters"] == straight["counters"]


def test_same_seed_same_weights(where_run, pixel_vision_run, tmp_path):
    train_where(compose_where(pixel_vision_run), tmp_path)
    again = load_checkpoint(tmp_path, "where")["state"]["associator"]["weight"]
    assert torch.equal(again, load_checkpoint(where_run, "where")["state"]["associator"]["weight"])


@pytest.mark.parametrize(
    "override, message",
    [
        ("where.network.blocks=[where_to_where]", "what_to_where among them"),
        ("where.network.transfer=tanh", "where.network.transfer must be one of"),
        ("where.training.start=middle", "where.training.start must be one of"),
        ("where.orange.radius=[3,1]", "where.orange.radius must be a"),
        ("+where.training.momentum=0.9", "unknown where.training key"),
    ],
)
def test_bad_values_are_clear_errors(pixel_vision_run, tmp_path, override, message):
    with pytest.raises(DockbotError, match=message):
        train_where(compose_where(pixel_vision_run, override), tmp_path)


@pytest.mark.slow
def test_entry_point_trains_where_on_a_trained_vision_run(vision_run, tmp_path):
    run = tmp_path / "run"
    result = run_entry("train.py", *WHERE_TINY, f"vision_checkpoint={vision_run}", "where.training.steps=20",
                       f"hydra.run.dir={run}")  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert load_checkpoint(run, "where")["state"]["counters"]["steps"] == 20
    result = run_entry("train.py", *WHERE_TINY, f"vision_checkpoint={tmp_path / 'nothing'}",
                       f"hydra.run.dir={tmp_path / 'x'}")  # fmt: skip
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "checkpoint not found" in result.stderr


def test_ctrl_c_saves_a_checkpoint_that_resumes_exactly(where_run, pixel_vision_run, tmp_path, monkeypatch):
    from dockbot.networks.associator import Associator

    interrupt_at_call(monkeypatch, Associator, "learn", 50)
    with pytest.raises(SystemExit) as stopped:
        train_where(compose_where(pixel_vision_run), tmp_path / "a")
    assert stopped.value.code == 130
    monkeypatch.undo()
    assert load_checkpoint(tmp_path / "a", "where")["state"]["counters"]["steps"] == 50
    train_where(compose_where(pixel_vision_run, f"resume={tmp_path / 'a'}"), tmp_path / "b")
    resumed = load_checkpoint(tmp_path / "b", "where")["state"]
    straight = load_checkpoint(where_run, "where")["state"]
    assert torch.equal(resumed["associator"]["weight"], straight["associator"]["weight"])
    assert resumed["threshold"] == straight["threshold"]


def test_every_checkpoint_is_a_working_eye(where_run):
    middle = load_eye(where_run / "checkpoints" / "step_00000100.pt")
    assert 0 < middle.threshold < 1  # chosen on the weights of step 100, not left undecided
    images = torch.full((4, 3, 16, 24), 0.4)
    images[:, 0, 6:9, 10:13], images[:, 2, 6:9, 10:13] = 1.0, 0.0  # an orange-ish blob on grey
    assert middle.see(images).found.all()


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda s: s.update(associator={"weight": "x"}), "does not match its config"),
        (lambda s: s["vision"]["state"]["network"].pop("w_bu"), "does not match its config"),
        (lambda s: s.update(threshold=float("inf")), "has no 'no orange' threshold"),
        (lambda s: s.pop("threshold"), "does not match its config"),
    ],
)
def test_broken_where_checkpoints_are_clear_errors(where_run, tmp_path, change, message):
    payload = load_checkpoint(where_run, "where")
    change(payload["state"])
    save_checkpoint(tmp_path / "broken.pt", "where", payload["config"], payload["state"])
    with pytest.raises(DockbotError, match=message) as caught:
        load_eye(tmp_path / "broken.pt")
    assert "DockbotError(" not in str(caught.value)  # one message, not a wrapped one


def test_resume_refuses_a_broken_state_and_other_photos(where_run, pixel_vision_run, tmp_path, monkeypatch):
    payload = load_checkpoint(where_run / "checkpoints" / "step_00000100.pt", "where")
    payload["state"]["associator"] = {"weight": torch.zeros(2, 2)}
    save_checkpoint(tmp_path / "broken.pt", "where", payload["config"], payload["state"])
    with pytest.raises(DockbotError, match="does not match its config"):
        train_where(compose_where(pixel_vision_run, f"resume={tmp_path / 'broken.pt'}"), tmp_path / "a")
    import dockbot.phases.where as where

    monkeypatch.setattr(where, "load_photo_sets", without_first_training_photo(where.load_photo_sets))
    with pytest.raises(DockbotError, match="the photos differ"):
        train_where(compose_where(pixel_vision_run, f"resume={where_run}"), tmp_path / "b")


def test_no_orange_found_reports_no_error(where_run):
    from dockbot.data.orange import OrangeCompositor, OrangeConfig
    from dockbot.data.photos import DataConfig, load_photo_sets
    from dockbot.phases.where import evaluate_eye
    from dockbot.runtime.eye import WhereTrainingConfig

    eye = load_eye(where_run)
    eye.threshold = 1e9
    payload = load_checkpoint(where_run, "where")
    held = load_photo_sets(DataConfig.from_mapping(payload["state"]["vision"]["config"]["vision"]["data"])).test
    summary = evaluate_eye(eye, held, OrangeCompositor(OrangeConfig()), 1.0, WhereTrainingConfig(), 0, count=50)
    assert summary["median_px_last"] is None and summary["missed_rate"] == 1.0


def test_where_bench_measures_each_method_at_fixed_missed_shares(where_run):
    result = run_entry("bench/where.py", "--run", str(where_run), "--count", "60", "--at-missed", "0.25", "0.5")
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]
    fixed = [row for row in rows if "at_missed" in row]
    assert {row["method"] for row in fixed} == {row["method"] for row in rows if "at_missed" not in row}
    eye = {row["at_missed"]: row for row in fixed if row["method"] == "dockbot eye"}
    for share, row in eye.items():  # the eye's strengths do not tie: it misses the share, to one orange
        assert share - 0.05 < row["missed_rate"] <= share
    assert eye[0.5]["threshold"] > eye[0.25]["threshold"]
    assert eye[0.5]["false_rate"] <= eye[0.25]["false_rate"]
    bad = run_entry("bench/where.py", "--run", str(where_run), "--at-missed", "1.0")
    assert bad.returncode == 2 and "--at-missed takes shares in [0, 1)" in bad.stderr


@pytest.mark.slow
def test_where_bench_trains_the_backprop_reference_on_the_runs_scenes(where_run):
    result = run_entry("bench/where.py", "--run", str(where_run), "--count", "100", "--cnn-steps", "150")
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]
    cnn = {row["set"]: row for row in rows if row["method"] == "CNN by backprop (reference)"}
    assert set(cnn) == {"clean", "distractor", "contrast", "brightness", "noise"}
    # trained, it finds and places oranges; untrained, its output would be noise around zero
    assert cnn["clean"]["missed_rate"] + cnn["clean"]["false_rate"] < 0.6
    assert cnn["clean"]["median_px"] < 1.5
    bad = run_entry("bench/where.py", "--run", str(where_run), "--cnn-steps", "-1")
    assert bad.returncode == 2 and "--cnn-steps takes" in bad.stderr


@pytest.mark.parametrize("pool", ["3000", "null"])
def test_scenes_drawn_by_other_processes_train_the_same_eye(pixel_vision_run, tmp_path, pool):
    """A pool drawn by every core, or fresh batches drawn ahead by a worker: the serial run's eye, exactly."""
    torch.set_num_threads(1)  # a core to spare, so the workers draw (conftest gives the count back)
    states = {}
    for worker in ("true", "false"):
        cfg = compose_where(pixel_vision_run, f"phase.scene_worker={worker}", f"where.training.pool_scenes={pool}")
        train_where(cfg, tmp_path / worker)
        states[worker] = load_checkpoint(tmp_path / worker, "where")["state"]
    assert torch.equal(states["true"]["associator"]["weight"], states["false"]["associator"]["weight"])
    assert torch.equal(states["true"]["generator"], states["false"]["generator"])  # so a resume is exact too


def test_before_associator_runs_once_the_pool_is_drawn_and_before_the_first_step(pixel_vision_run, tmp_path,
                                                                                   monkeypatch):  # fmt: skip
    """The main job starts its rl phase there, so the pool's workers have every core while they draw."""
    from dockbot.networks.associator import Associator
    from dockbot.phases import where

    events = []
    draw_pool, learn = where._scene_pool, Associator.learn
    monkeypatch.setattr(where, "_scene_pool", lambda *args: events.append("pool") or draw_pool(*args))
    monkeypatch.setattr(Associator, "learn", lambda self, *args: events.append("step") or learn(self, *args))
    train_where(compose_where(pixel_vision_run, "where.training.steps=3"), tmp_path, lambda: events.append("after"))
    assert events == ["pool", "after", "step", "step", "step"]


def test_a_deep_eye_learns_its_hierarchy_on_its_threads_before_the_associator(pixel_vision_run, tmp_path,
                                                                              monkeypatch):  # fmt: skip
    """``phase.hierarchy_threads`` while the hierarchy learns; the run's threads again for the associator."""
    from dockbot.networks.associator import Associator
    from dockbot.networks.hierarchy import ConvHierarchy

    torch.set_num_threads(1)  # conftest gives the count back
    events = []
    learn, hierarchy_learn = Associator.learn, ConvHierarchy.learn
    monkeypatch.setattr(
        Associator, "learn", lambda self, *args: events.append(("step", torch.get_num_threads())) or learn(self, *args)
    )
    monkeypatch.setattr(ConvHierarchy, "learn", lambda self, *args: events.append(
        ("hierarchy", torch.get_num_threads())) or hierarchy_learn(self, *args))  # fmt: skip
    cfg = compose_where(pixel_vision_run, "where.network.what_input=deep", "where.hierarchy.steps=2",
                        "where.training.steps=2", "phase.hierarchy_threads=2")  # fmt: skip
    train_where(cfg, tmp_path, lambda: events.append(("after", torch.get_num_threads())))
    hierarchy_threads = min(2, usable_cores())
    assert events == [("hierarchy", hierarchy_threads)] * 2 + [("after", 1)] + [("step", 1)] * 2
    assert torch.get_num_threads() == 1


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("two", "phase.hierarchy_threads must be of type int or null"),
        ("0", "phase.hierarchy_threads must be a whole number of at least 1"),
    ],
)
def test_a_bad_hierarchy_thread_count_is_refused(pixel_vision_run, tmp_path, value, message):
    with pytest.raises(DockbotError, match=message):
        train_where(compose_where(pixel_vision_run, f"phase.hierarchy_threads={value}"), tmp_path)
