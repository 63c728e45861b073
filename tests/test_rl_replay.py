"""Replay of remembered transitions: the ring memory, an exact resume, the rule it applies, bad settings."""

import torch
from conftest import compose_train, train_options

from dockbot.checkpoint import load_checkpoint
from dockbot.phases.rl import train_rl
from dockbot.phases.rl_learner import ActorCriticLearner
from dockbot.phases.rl_replay import ReplayMemory
from dockbot.runtime.policy import build_configs

REPLAY = ["rl.learner.replay_capacity=1500", "rl.learner.replay_batch=32", "rl.learner.critic_rate=0.02",
          "rl.learner.motor_rate=0.02"]  # fmt: skip


def rows(start, count):
    values = torch.arange(start, start + count, dtype=torch.float32)
    return {"pose": values[:, None].repeat(1, 3), "next_pose": values[:, None].repeat(1, 3) + 1,
            "offset": torch.zeros(count, 2), "action": values.long() % 4, "probability": torch.full((count,), 0.25),
            "reward": values, "terminal": values > 100}  # fmt: skip


def test_the_memory_keeps_the_newest_transitions_and_its_state():
    memory = ReplayMemory(5)
    memory.add(**rows(0, 3))
    assert memory.size == 3 and memory.cursor == 3
    memory.add(**rows(3, 4))  # 0..6 into 5 places: 5 and 6 overwrite 0 and 1
    assert memory.size == 5 and sorted(memory.data["reward"].tolist()) == [2, 3, 4, 5, 6]
    drawn = memory.sample(200, torch.Generator().manual_seed(0))
    assert set(drawn["reward"].tolist()) == {2, 3, 4, 5, 6}
    assert torch.equal(drawn["next_pose"][:, 0], drawn["pose"][:, 0] + 1)  # the rows stay whole
    copy = ReplayMemory(5)
    copy.load_state_dict(memory.state_dict())
    assert (copy.size, copy.cursor) == (memory.size, memory.cursor)
    assert all(torch.equal(copy.data[k], memory.data[k]) for k in memory.data)


def test_replay_changes_learning_and_a_resume_is_exact(tmp_path):
    train_rl(train_options(*REPLAY), tmp_path / "replay")
    train_rl(train_options(*REPLAY[2:]), tmp_path / "plain")
    replay = load_checkpoint(tmp_path / "replay" / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    plain = load_checkpoint(tmp_path / "plain" / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    assert replay["memory"]["data"]["action"].shape == (1500,) and plain["memory"] is None
    assert not torch.equal(replay["network"]["weight"], plain["network"]["weight"])
    middle = tmp_path / "replay" / "checkpoints" / "step_0000002000.pt"
    train_rl(train_options(f"resume={middle}"), tmp_path / "resumed")
    resumed = load_checkpoint(tmp_path / "resumed" / "checkpoints" / "last.pt", "rl")["state"]["learner"]
    assert torch.equal(resumed["network"]["weight"], replay["network"]["weight"])
    assert torch.equal(resumed["memory"]["data"]["pose"], replay["memory"]["data"]["pose"])


def test_the_memory_holds_each_step_s_transitions_as_they_happened():
    cfg = compose_train("rl.learner.replay_capacity=8", "rl.learner.replay_batch=8")
    world, percept, learner_cfg, _ = build_configs(cfg)
    learner = ActorCriticLearner(world, percept, learner_cfg, seed=0)
    starts = torch.stack([learner.world.x, learner.world.y, learner.world.phi], 1)
    learner.step()
    memory = learner.memory.data
    assert learner.memory.size == 8 and torch.equal(memory["pose"], starts)  # the 8 robots, in order
    assert torch.all((memory["probability"] > 0) & (memory["probability"] <= 1))
    assert torch.equal(memory["next_pose"][:, 2] - memory["pose"][:, 2] != 0, memory["action"] >= 2)  # turns
