"""A training option that cannot work is refused with one clear error before any training starts."""

from __future__ import annotations

import pytest
from conftest import compose_vision, train_options

from dockbot.errors import DockbotError
from dockbot.phases.rl import train_rl
from dockbot.phases.vision import train_vision

# (phase, overrides, the error's words)
CASES = [
    ("rl", ["rl.learner.critic_rate=nan"], "rl.learner.critic_rate must be finite, got nan"),
    ("rl", ["world.speed=inf"], "world.speed must be finite, got inf"),
    ("rl", ["rl.learner.inverse_temperature=-1"], "inverse_temperature and final_inverse_temperature must be above 0"),
    ("rl", ["world.max_steps=0"], "world.max_steps must be at least 1"),
    ("rl", ["rl.learner.replay_capacity=-1"], "replay_capacity must be >= 0"),
    ("rl", ["rl.learner.replay_capacity=100", "rl.learner.replay_batch=0"], "replay_batch and replay_updates >= 1"),
    ("rl", ["rl.learner.replay_capacity=100", "rl.learner.replay_start=-1"], "replay_start >= 0"),
    (
        "rl",
        ["rl.learner.replay_capacity=100", "rl.learner.trace_decay=0.5", "rl.learner.window_tolerance=null"],
        "replay_capacity and trace_decay exclude each other",
    ),  # fmt: skip
    ("rl", ["rl.learner.trace_decay=0.5"], "window_tolerance and trace_decay exclude each other"),
    ("rl", ["rl.learner.window_tolerance=1"], "window_tolerance must lie strictly between 0 and 1"),
    ("rl", ["rl.learner.anneal_env_steps=0"], "anneal_env_steps must be at least 1"),
    ("rl", ["rl.learner.near_start_share=1.5"], r"near_start_share must lie in \[0, 1\]"),
    ("rl", ["rl.learner.rate_robots=0"], "rate_robots must be at least 1"),
    ("rl", ["phase.collapse_env_steps=0"], "phase.collapse_env_steps must be a whole number of at least 1"),
    ("vision", ["vision.network.transfer=softmax"], "vision.network.transfer must be one of"),
    ("vision", ["vision.preprocess.whiten=pca"], "vision.preprocess.whiten must be one of"),
    ("vision", ["vision.training.steps=0"], "steps and batch_size must be at least 1"),
    ("vision", ["vision.network.wake_relaxation_rate=2"], "wake_relaxation_rate in \\(0, 1\\]"),
    ("vision", ["vision.data.crop_rows=1"], "at least 2x2"),
    ("vision", ["vision.training.pool_crops=10"], "must hold at least one batch"),
    ("vision", ["+vision.training.learning_rate=1"], "unknown vision.training key"),
]


@pytest.mark.parametrize(("phase", "overrides", "message"), CASES, ids=[" ".join(case[1]) for case in CASES])
def test_an_option_that_cannot_work_is_a_clear_error(phase, overrides, message, tmp_path):
    with pytest.raises(DockbotError, match=message):
        if phase == "rl":
            train_rl(train_options(*overrides), tmp_path)
        else:
            train_vision(compose_vision(*overrides), tmp_path)
