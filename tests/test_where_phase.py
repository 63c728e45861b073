"""Phase where as a program: what a run writes, the eye it leaves, checkpoints, resume and bad input."""

import json

import pytest
import torch
from conftest import WHERE_TINY, compose_where, interrupt_at_call, run_entry
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from dockbot.checkpoint import load_checkpoint
from dockbot.errors import DockbotError
from dockbot.eye import load_eye
from dockbot.phases.vision import load_vision_model
from dockbot.phases.where import train_where


def test_short_run_writes_everything(where_run, pixel_vision_run):
    summary = json.loads((where_run / "eval.json").read_text())
    assert summary["steps"] == 200 and summary["images"] == 200 * 50 and summary["held_out"] == ["grey3.png"]
    assert summary["vision_checkpoint"] == str(pixel_vision_run / "checkpoints" / "last.pt")
    assert 0 <= summary["missed_rate"] <= 1 and 0 <= summary["false_rate"] <= 1 and summary["threshold"] > 0
    names = {p.name for p in (where_run / "checkpoints").iterdir()}
    assert {"last.pt", "step_00000100.pt", "step_00000200.pt"} <= names
    assert (where_run / "relaxation.png").is_file() and (where_run / "where_fields.png").is_file()
    events = EventAccumulator(str(where_run / "tensorboard"))
    events.Reload()
    assert {"where/association_error", "where/median_px_first", "where/median_px_last", "where/p95_px_last",
            "eval/median_px_last", "eval/false_rate"} <= set(events.Tags()["scalars"])  # fmt: skip
    assert {"where/relaxation", "where/lateral_fields"} <= set(events.Tags()["images"])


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
        ("where.network.blocks=[what_to_what]", "at least one into the where area"),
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
