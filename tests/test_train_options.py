"""train.py's options, typed once at the door: every bad value one error naming its key."""

import re

import pytest
from conftest import compose_train, train_options

from dockbot.errors import DockbotError
from dockbot.phases.options import JobPhase, RlPhase, TrainOptions, VisionPhase, WherePhase


def test_each_phase_gets_its_own_typed_settings():
    job = train_options(tiny=[])
    assert isinstance(job.phase, JobPhase) and job.phase.where.hierarchy_threads == 2
    assert job.phase.loop.scene.perception == "vision" and job.phase.loop.scene.docked_by == "perception"
    assert job.phase.loop.episodes == job.phase.rl.eval.episodes  # the loop's starts are the rl evaluation's
    for name, kind in (("vision", VisionPhase), ("where", WherePhase), ("rl", RlPhase)):
        alone, in_job = train_options(f"phase={name}", tiny=[]), job.for_phase(name)
        assert isinstance(alone.phase, kind) and isinstance(in_job.phase, kind) and in_job.resume is None
    assert job.config == dict(job.config) and job.config["phase"]["name"] == "all"


def test_a_phase_given_another_phase_s_options_is_one_error(tmp_path):
    from dockbot.phases.vision import train_vision

    with pytest.raises(DockbotError, match="these are the options of phase rl, not of VisionPhase"):
        train_vision(train_options("phase=rl"), tmp_path / "run")


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["seed=-1"], "seed must be a whole number of at least 0, got -1"),
        (["torch_threads=0"], "torch_threads must be a whole number of at least 1, got 0"),
        (["seed=one"], "seed must be of type int, got 'one'"),
        (["phase=vision", "phase.log_every_steps=0"], "phase.log_every_steps must be a whole number of at least 1"),
        (["phase=vision", "phase.sleep_beside=sometimes"], "phase.sleep_beside must be of type bool"),
        (["phase=rl", "phase.eval.episodes=0"], "phase.eval.episodes must be a whole number of at least 1, got 0"),
        (["phase=where", "phase.hierarchy_threads=0"], "phase.hierarchy_threads must be a whole number of at least 1"),
        (["phase.where.checkpoint_every_steps=0"], "phase.where.checkpoint_every_steps must be a whole number"),
        (["phase.loop.texture_contrasts=[]"], "phase.loop.texture_contrasts names no contrast"),
        (["phase.loop.track_steps=-1"], "track_steps must be a whole number of at least 0, got -1"),
        (["phase.loop.docked_by=eye"], "docked_by must be one of ['world', 'perception'], got 'eye'"),
        (["phase.loop.videos=-2"], "phase.loop.videos must be a whole number of at least 0, got -2"),
    ],
)
def test_a_bad_value_is_one_error_naming_its_key(overrides, message):
    with pytest.raises(DockbotError, match=re.escape(message)):
        train_options(*overrides, tiny=[])


def test_a_checkpoint_config_from_before_a_phase_setting_existed_takes_its_old_behaviour():
    config = TrainOptions.from_config(compose_train("phase=where", tiny=[])).config
    for key in ("scene_worker", "hierarchy_threads"):
        config["phase"].pop(key)
    old = TrainOptions.from_config(config)
    assert old.phase.scene_worker is True and old.phase.hierarchy_threads is None
    with pytest.raises(DockbotError, match="phase 'draw' is not available"):
        TrainOptions.from_config({**config, "phase": {"name": "draw"}})
