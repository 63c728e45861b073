"""Phase vision as a program: what a run writes, checkpoints, resume, determinism, and bad input."""

import json

import pytest
import torch
from conftest import (
    VISION_TINY,
    compose_train,
    compose_vision,
    interrupt_at_call,
    run_entry,
    tensorboard_tags,
    without_first_training_photo,
)

from dockbot.checkpoint import load_checkpoint, save_checkpoint
from dockbot.data.photos import DataConfig, load_photo_sets
from dockbot.data.preprocess import PreprocessConfig, Preprocessor
from dockbot.errors import DockbotError, TrainingDiverged
from dockbot.phases.vision import eval_crops, evaluate_vision, train_vision
from dockbot.runtime.policy import load_rl_model
from dockbot.runtime.vision import load_vision_model


def test_short_run_writes_everything(vision_run):
    summary = json.loads((vision_run / "eval.json").read_text())
    assert summary["steps"] == 300 and summary["crops"] == 300 * 50 and summary["held_out"] == ["flower.jpg"]
    assert 0 < summary["reconstruction_error"] < 1.5 and 0 <= summary["active_share"] <= 1
    assert set(summary["fields"]) == {"localised", "oriented", "colour_selective"}
    names = {p.name for p in (vision_run / "checkpoints").iterdir()}
    assert {"last.pt", "step_00000150.pt", "step_00000300.pt"} <= names
    assert (vision_run / "receptive_fields.png").is_file() and (vision_run / "resolved_config.yaml").is_file()
    tags = tensorboard_tags(vision_run)
    scalars = set(tags["scalars"])
    assert {"vision/wake_error", "vision/sleep_error", "vision/active_share", "vision/heldout_error",
            "vision/heldout_kurtosis", "eval/reconstruction_error", "eval/localised"} <= scalars  # fmt: skip
    assert "vision/receptive_fields" in tags["images"]


def test_training_lowers_the_reconstruction_error(vision_run, tmp_path):
    summary = train_vision(compose_vision("vision.training.steps=1"), tmp_path)
    trained = json.loads((vision_run / "eval.json").read_text())
    assert trained["reconstruction_error"] < 0.95 * summary["reconstruction_error"]  # the same held-out crops


def test_checkpoint_round_trip_and_phase_check(vision_run):
    model = load_vision_model(vision_run)
    again = load_vision_model(vision_run / "checkpoints" / "last.pt")
    data = DataConfig.from_mapping(compose_vision().config["vision"]["data"])
    crops = eval_crops(load_photo_sets(data).test, data)
    assert torch.equal(model.encode(crops), again.encode(crops))
    assert model.encode(crops).shape == (100, 36)
    saved = json.loads((vision_run / "eval.json").read_text())
    assert evaluate_vision(model, crops)["reconstruction_error"] == saved["reconstruction_error"]
    with pytest.raises(DockbotError, match="of phase 'vision', expected phase 'rl'"):
        load_rl_model(vision_run)


def test_vision_refuses_an_rl_checkpoint(tiny_run):
    with pytest.raises(DockbotError, match="of phase 'rl', expected phase 'vision'"):
        load_vision_model(tiny_run)


def test_resume_equals_uninterrupted_run(vision_run, tmp_path):
    train_vision(compose_vision(f"resume={vision_run / 'checkpoints' / 'step_00000150.pt'}"), tmp_path)
    resumed = load_checkpoint(tmp_path / "checkpoints" / "last.pt", "vision")["state"]
    straight = load_checkpoint(vision_run / "checkpoints" / "last.pt", "vision")["state"]
    for part in ("network", "preprocessor"):
        assert all(torch.equal(resumed[part][k], straight[part][k]) for k in straight[part])
    assert resumed["counters"] == straight["counters"] and torch.equal(resumed["generator"], straight["generator"])
    assert all(torch.equal(resumed[k], straight[k]) for k in ("dream_generator", "noise_generator"))


@pytest.mark.parametrize("missing", [("dream_generator", "noise_generator"), ("noise_generator",)])
def test_a_checkpoint_without_the_sleep_generators_resumes_with_seeded_streams(vision_run, tmp_path, missing):
    payload = load_checkpoint(vision_run / "checkpoints" / "step_00000150.pt", "vision")
    for key in missing:  # as a checkpoint written before the sleep draws had their own generators
        del payload["state"][key]
    older = save_checkpoint(tmp_path / "older.pt", "vision", payload["config"], payload["state"])
    runs = []
    for name in ("a", "b"):
        train_vision(compose_vision(f"resume={older}"), tmp_path / name)
        runs.append(load_checkpoint(tmp_path / name / "checkpoints" / "last.pt", "vision")["state"])
    straight = load_checkpoint(vision_run / "checkpoints" / "last.pt", "vision")["state"]
    assert runs[0]["counters"] == straight["counters"]
    assert all(torch.equal(runs[0]["network"][k], runs[1]["network"][k]) for k in straight["network"])


def test_resume_refuses_other_photos(vision_run, tmp_path, monkeypatch):
    import dockbot.phases.vision as vision

    monkeypatch.setattr(vision, "load_photo_sets", without_first_training_photo(vision.load_photo_sets))
    with pytest.raises(DockbotError, match="the photos differ"):
        train_vision(compose_vision(f"resume={vision_run}"), tmp_path)


def test_same_seed_same_weights(vision_run, tmp_path):
    train_vision(compose_vision(), tmp_path)
    a = load_checkpoint(tmp_path, "vision")["state"]["network"]
    b = load_checkpoint(vision_run, "vision")["state"]["network"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_fresh_crops_instead_of_a_pool(tmp_path):
    summary = train_vision(compose_vision("vision.training.pool_crops=null", "vision.training.steps=20"), tmp_path)
    assert summary["steps"] == 20 and summary["crops"] == 20 * 50 and (tmp_path / "checkpoints" / "last.pt").is_file()


def test_localised_preset_is_the_default_with_two_changes_and_its_own_budget(tmp_path):
    full = (compose_train("phase=vision", *o, tiny=[]).vision.training.steps for o in ([], ["vision=localised"]))
    assert tuple(full) == (24000, 36000)  # localised keeps the budget its figures were measured with
    default, localised = (compose_vision(*o).config["vision"] for o in ([], ["vision=localised"]))
    assert (
        localised["network"].pop("wake_relaxation_steps") == 3 and default["network"].pop("wake_relaxation_steps") == 0
    )
    assert localised["preprocess"].pop("center") == "channels" and default["preprocess"].pop("center") == "crop"
    assert {**localised, "name": None} == {**default, "name": None}
    summary = train_vision(compose_vision("vision=localised"), tmp_path)
    assert summary["steps"] == 300 and summary["reconstruction_error"] < 1.0


def test_divergence_is_a_clear_error(tmp_path):
    with pytest.raises(TrainingDiverged, match="vision training diverged at step .*wake_relaxation_rate"):
        train_vision(compose_vision("vision.training.wake_rate=1e38", "vision.network.td_column_norm=null"), tmp_path)


@pytest.mark.slow
def test_entry_point_trains_and_reports_an_empty_folder(tmp_path):
    run = tmp_path / "run"
    result = run_entry("train.py", *VISION_TINY, f"hydra.run.dir={run}")
    assert result.returncode == 0, result.stderr
    assert (run / "checkpoints" / "last.pt").is_file() and (run / ".hydra" / "config.yaml").is_file()
    # resume= alone continues a vision run (the phase comes from the checkpoint, not the default phase=rl)
    middle = run / "checkpoints" / "step_00000150.pt"
    result = run_entry("train.py", f"resume={middle}", f"hydra.run.dir={tmp_path / 'r'}")
    assert result.returncode == 0, result.stderr
    assert load_checkpoint(tmp_path / "r", "vision")["state"]["counters"]["steps"] == 300
    empty = tmp_path / "empty"
    empty.mkdir()
    result = run_entry("train.py", *VISION_TINY, f"vision.data.images_dir={empty}", f"hydra.run.dir={tmp_path / 'x'}")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"error: no photos (png/jpg) in {empty}" in result.stderr


def test_ctrl_c_saves_a_checkpoint_that_resumes_exactly(vision_run, tmp_path, monkeypatch):
    import signal

    from dockbot.networks.helmholtz import WakeSleep

    interrupt_at_call(monkeypatch, WakeSleep, "wake_sleep", 100)
    with pytest.raises(SystemExit) as stopped:
        train_vision(compose_vision(), tmp_path / "a")
    assert stopped.value.code == 130
    monkeypatch.undo()
    assert load_checkpoint(tmp_path / "a", "vision")["state"]["counters"]["steps"] == 100
    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN  # the stopped program ignores a second Ctrl-C
    signal.signal(signal.SIGINT, signal.default_int_handler)
    train_vision(compose_vision(f"resume={tmp_path / 'a'}"), tmp_path / "b")
    resumed = load_checkpoint(tmp_path / "b", "vision")["state"]["network"]
    straight = load_checkpoint(vision_run, "vision")["state"]["network"]
    assert all(torch.equal(resumed[k], straight[k]) for k in straight)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # given back after the run


def test_an_eye_drives_its_what_area_in_one_product_equal_to_preprocessing_then_w_bu(vision_run):
    from dataclasses import replace

    from dockbot.networks.associator import Associator
    from dockbot.runtime.eye import Eye, what_activity

    model = load_vision_model(vision_run)
    images = torch.rand(20, *model.preprocessor.shape, generator=torch.Generator().manual_seed(0))
    associator = Associator(2 * model.network.units, (16, 24))
    for what_input in ("drive", "onoff"):
        eye = Eye(model, associator, 3, 2, 0.1, what_input)
        assert eye.drive_matrix is not None
        expected = what_activity(model, images, what_input)
        assert expected.abs().amax() > 0.1 and torch.allclose(eye.what(images), expected, atol=1e-5)
    assert Eye(model, associator, 3, 2, 0.1, "code").drive_matrix is None
    model.preprocessor.cfg = replace(model.preprocessor.cfg, contrast="crop")  # each image's own scale
    assert model.drive_matrix() is None and Eye(model, associator, 3, 2, 0.1, "drive").drive_matrix is None


def test_the_sleep_phase_beside_or_in_turn_trains_the_same_weights(vision_run, tmp_path, monkeypatch):
    import dockbot.phases.vision as phase

    monkeypatch.setattr(torch, "get_num_threads", lambda: 1)  # a core to spare for the sleep phase's thread
    monkeypatch.setattr(phase.common, "usable_cores", lambda: 2)
    threads = []
    executor = phase.ThreadPoolExecutor

    def counted(*args, **kwargs):
        threads.append(kwargs["thread_name_prefix"])  # the sleep phase's executor, or the crop pool's
        return executor(*args, **kwargs)

    monkeypatch.setattr(phase, "ThreadPoolExecutor", counted)
    train_vision(compose_vision(), tmp_path / "beside")
    train_vision(compose_vision("phase.sleep_beside=false"), tmp_path / "in_turn")
    runs = [
        load_checkpoint(folder, "vision")["state"]["network"]
        for folder in (tmp_path / "beside", tmp_path / "in_turn", vision_run)
    ]
    assert threads.count("dockbot-sleep") == 1  # the first run had the sleep phase's thread, the second not
    assert all(torch.equal(runs[0][k], run[k]) for run in runs[1:] for k in runs[0])


@pytest.mark.parametrize("cores", [1, 2, 3])
def test_the_crop_pool_is_the_same_floats_on_any_number_of_cores(monkeypatch, cores):
    import dockbot.phases.vision as phase

    train = load_photo_sets(DataConfig(short_side=48)).train
    preprocessor = Preprocessor(PreprocessConfig(), (3, 16, 24))
    preprocessor.fit(train.crops(500, torch.Generator().manual_seed(1)))
    generator = torch.Generator().manual_seed(2)
    with torch.no_grad():  # chunk by chunk on this thread, drawn in order: the pool as it was built before
        expected = torch.cat([preprocessor(train.crops(n, generator)) for n in (300, 300, 300, 100)])
    monkeypatch.setattr(phase.common, "usable_cores", lambda: cores)
    pool = phase._crop_pool(train, preprocessor, 1000, torch.Generator().manual_seed(2), chunk=300)
    assert torch.equal(pool, expected) and not pool.requires_grad
