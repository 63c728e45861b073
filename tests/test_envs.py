"""``dockbot/Docking-v0``: Gymnasium's checker, determinism, the world's physics, the batched env, SB3."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch
from conftest import require_extra, run_entry
from gymnasium.utils.env_checker import check_env

import dockbot.envs
from dockbot.envs.docking import DockingEnv
from dockbot.envs.vector import DockingVectorEnv
from dockbot.errors import DockbotError
from dockbot.perception import PerceptConfig, PerceptEncoder
from dockbot.world.docking import WorldConfig, move

FORWARD, BACKWARD, LEFT, RIGHT = range(4)


def rollout(env: gym.Env, seed: int, steps: int) -> tuple[list[np.ndarray], list[float], list[str]]:
    """Observations, rewards and outcomes of ``steps`` seeded random actions, resetting after each episode."""
    env.action_space.seed(seed)
    observation, info = env.reset(seed=seed)
    observations, rewards, outcomes = [observation], [], [info["outcome"]]
    for _ in range(steps):
        observation, reward, terminated, truncated, info = env.step(env.action_space.sample())
        observations.append(observation)
        rewards.append(reward)
        outcomes.append(info["outcome"])
        if terminated or truncated:
            observation, info = env.reset()
            observations.append(observation)
    return observations, rewards, outcomes


def test_the_id_is_registered_with_string_entry_points():
    spec = gym.spec(dockbot.envs.ENV_ID)
    assert spec.entry_point == "dockbot.envs.docking:DockingEnv"
    assert spec.vector_entry_point == "dockbot.envs.vector:DockingVectorEnv"
    assert isinstance(gym.make(dockbot.envs.ENV_ID).unwrapped, DockingEnv)


@pytest.mark.parametrize("observation", ["percept", "pose", "image"])
def test_gymnasium_check_env_passes(observation):
    env = gym.make(dockbot.envs.ENV_ID, observation=observation, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a checker warning fails the test ...
        warnings.filterwarnings("ignore", message=".*infinity.*")  # ... but this one: the pose's phi is unbounded
        check_env(env.unwrapped)
    shape = {"percept": (7, 16, 24), "pose": (3,), "image": (3, 16, 24)}[observation]
    assert env.observation_space.shape == shape


@pytest.mark.parametrize("observation", ["percept", "pose", "image"])
def test_same_seed_rollouts_are_identical(observation):
    camera = {"noise": 0.05, "brightness": [0.8, 1.2]}  # randomness inside the renderer too
    first = rollout(gym.make(dockbot.envs.ENV_ID, observation=observation, camera=camera), seed=7, steps=120)
    second = rollout(gym.make(dockbot.envs.ENV_ID, observation=observation, camera=camera), seed=7, steps=120)
    other = rollout(gym.make(dockbot.envs.ENV_ID, observation=observation, camera=camera), seed=8, steps=120)
    assert all(np.array_equal(a, b) for a, b in zip(first[0], second[0], strict=True))
    assert first[1:] == second[1:]
    assert not np.array_equal(first[0][0], other[0][0])


def test_a_step_is_the_worlds_eq_1():
    world = WorldConfig()
    env = DockingEnv(observation="pose")
    pose, _ = env.reset(seed=0, options={"pose": (8.0, 2.0, 0.2)})
    for action in (FORWARD, LEFT, LEFT, BACKWARD, RIGHT):
        expected = move(world, *(torch.tensor([float(v)]) for v in pose), torch.tensor([action]))
        pose, *_ = env.step(action)
        assert np.allclose(pose, [float(v) for v in expected], atol=1e-6)


def test_percept_is_the_shortcuts_f_at_the_pose():
    env = DockingEnv(observation="percept", percept={"heading_cells": 21, "heading_sigma_deg": 5.0})
    observation, info = env.reset(seed=3)
    x, y, phi = (torch.tensor([float(v)]) for v in info["pose"])
    encoder = PerceptEncoder(WorldConfig(), PerceptConfig(heading_cells=21, heading_sigma_deg=5.0))
    assert observation.shape == (21, 16, 24)
    assert np.allclose(observation.reshape(-1), encoder.from_pose(x, y, phi)[0].numpy())


def test_docking_terminates_with_the_papers_reward():
    env = DockingEnv()
    env.reset(seed=0, options={"pose": (2.0, 0.2, 0.0)})
    _, reward, terminated, truncated, info = env.step(FORWARD)
    assert (reward, terminated, truncated, info["outcome"]) == (1.0, True, False, "docked")
    with pytest.raises(DockbotError, match="call reset"):
        env.step(FORWARD)


def test_hitting_the_table_terminates_with_a_penalty():
    env = DockingEnv()
    env.reset(seed=0, options={"pose": (2.0, 0.0, 0.3)})  # turned: a shoulder reaches the table first
    _, reward, terminated, _, info = env.step(FORWARD)
    assert (math.isclose(reward, -0.3, abs_tol=1e-6), terminated, info["outcome"]) == (True, True, "hit")


def test_the_time_limit_truncates():
    env = DockingEnv(world={"max_steps": 4})
    env.reset(seed=0, options={"pose": (10.0, 0.0, 0.0)})
    ends = [env.step(action)[2:4] for action in (LEFT, RIGHT, LEFT, RIGHT)]
    assert ends == [(False, False)] * 3 + [(False, True)]


def test_bad_input_is_one_clear_error():
    with pytest.raises(DockbotError, match="observation must be one of"):
        DockingEnv(observation="pixels")
    with pytest.raises(DockbotError, match="render_mode"):
        DockingEnv(render_mode="human")
    with pytest.raises(DockbotError, match="world"):
        DockingEnv(world={"max_step": 10})
    env = DockingEnv()
    with pytest.raises(DockbotError, match="reset"):
        env.step(FORWARD)
    env.reset(seed=0)
    with pytest.raises(DockbotError, match="action must be one of"):
        env.step(4)
    for pose in ((1.0, 2.0), ("a", 1, 2), (1.0, float("nan"), 0.0), (6.0, 0.0, 1e39)):  # 1e39: inf in float32
        with pytest.raises(DockbotError, match="three finite float32 numbers"):
            env.reset(options={"pose": pose})
    with pytest.raises(DockbotError, match="not a start pose.*lost"):
        env.reset(options={"pose": (30.0, 0.0, 0.0)})


def test_render_is_the_top_view_of_the_episode_so_far():
    env = gym.make(dockbot.envs.ENV_ID, render_mode="rgb_array")
    env.reset(seed=1)
    first = env.render()
    env.step(FORWARD)
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert not np.array_equal(env.render(), first)
    without = DockingEnv()
    without.reset(seed=1)
    assert without.render() is None


def test_make_vec_builds_the_batched_env_and_it_is_deterministic():
    def run(seed: int) -> tuple[np.ndarray, np.ndarray]:
        env = gym.make_vec(dockbot.envs.ENV_ID, num_envs=8)
        assert isinstance(env, DockingVectorEnv)
        env.action_space.seed(seed)
        observation, _ = env.reset(seed=seed)
        rewards = []
        for _ in range(60):
            observation, reward, *_ = env.step(env.action_space.sample())
            rewards.append(reward)
        return observation, np.stack(rewards)

    first, second, other = run(3), run(3), run(4)
    assert first[0].shape == (8, 7, 16, 24)
    assert np.array_equal(first[0], second[0]) and np.array_equal(first[1], second[1])
    assert not np.array_equal(first[0], other[0])


def test_the_batched_env_restarts_finished_robots_in_the_same_step():
    env = DockingVectorEnv(num_envs=2, observation="pose")
    env.reset(seed=0)
    env._world.set_poses(torch.tensor([2.0, 10.0]), torch.tensor([0.2, 0.0]), torch.tensor([0.0, 0.0]))
    observation, reward, terminated, truncated, info = env.step(np.array([FORWARD, FORWARD]))
    assert terminated.tolist() == [True, False] and truncated.tolist() == [False, False]
    assert reward.tolist() == [1.0, 0.0]
    assert info["_final_obs"].tolist() == [True, False]
    assert np.allclose(info["final_obs"][0], [2.0 - 0.9, 0.2, 0.0])  # where it docked
    assert info["final_info"]["outcome"][0] == "docked" and info["outcome"].tolist() == ["docked", "running"]
    assert info["steps"].tolist() == [0, 1]  # robot 0 is at a fresh start
    assert not np.allclose(observation[0], info["final_obs"][0])
    assert np.allclose(observation[1], [10.0 - 0.9, 0.0, 0.0])


def test_the_batched_env_truncates_at_the_time_limit_and_masks_final_info():
    env = DockingVectorEnv(num_envs=3, observation="pose", world={"max_steps": 2})
    env.reset(seed=0)
    env._world.set_poses(torch.tensor([10.0, 10.0, 2.0]), torch.tensor([0.0, 1.0, 0.2]), torch.zeros(3))
    env._world.steps = torch.tensor([0, 1, 0])  # robot 1 is one step into its episode
    _, _, terminated, truncated, info = env.step(np.array([LEFT, LEFT, FORWARD]))
    assert terminated.tolist() == [False, False, True] and truncated.tolist() == [False, True, False]
    assert info["_final_obs"].tolist() == [False, True, True]
    final = info["final_info"]
    assert final["_outcome"].tolist() == [False, True, True]
    assert final["outcome"][1:].tolist() == ["timeout", "docked"] and final["steps"][1:].tolist() == [2, 1]


def test_the_batched_env_rejects_bad_input():
    with pytest.raises(DockbotError, match="num_envs"):
        DockingVectorEnv(num_envs=0)
    env = DockingVectorEnv(num_envs=3)
    with pytest.raises(DockbotError, match="reset"):
        env.step(np.zeros(3, dtype=np.int64))
    env.reset(seed=0)
    for actions in (np.zeros(2, dtype=np.int64), np.array([0, 1, 7]), np.array([0.7, 1.9, 2.2])):
        with pytest.raises(DockbotError, match="3 motor units"):
            env.step(actions)
    with pytest.raises(DockbotError, match="one int seed"):
        env.reset(seed=[1, 2, 3])


def test_sb3_trains_on_the_batched_env():
    require_extra("stable_baselines3", "baselines")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from dockbot.envs.sb3 import SB3DockingVecEnv

    venv = VecMonitor(SB3DockingVecEnv(DockingVectorEnv(num_envs=4, observation="pose", world={"max_steps": 20})))
    venv.seed(0)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps == 256
    assert len(model.ep_info_buffer) > 0  # episodes ended (at the latest by the 20-step limit) and were counted
    # SB3's conventions at the end of an episode: the last observation, and a timeout marked as such
    adapter = SB3DockingVecEnv(DockingVectorEnv(num_envs=2, observation="pose", world={"max_steps": 3}))
    adapter.reset()
    adapter.env._world.set_poses(torch.tensor([10.0, 2.0]), torch.tensor([0.0, 0.2]), torch.zeros(2))
    for actions in ([LEFT, LEFT], [RIGHT, RIGHT]):
        assert not adapter.step(np.array(actions))[2].any()
    _, reward, done, infos = adapter.step(np.array([LEFT, FORWARD]))  # robot 0 times out, robot 1 docks
    assert done.tolist() == [True, True] and reward.tolist() == [0.0, 1.0]
    assert infos[0]["TimeLimit.truncated"] is True and infos[1]["TimeLimit.truncated"] is False
    assert np.allclose(infos[0]["terminal_observation"], [10.0, 0.0, 0.1], atol=1e-6)
    assert infos[1]["outcome"] == "docked"


@pytest.mark.slow
def test_the_baselines_bench_runs_on_a_tiny_budget():
    require_extra("stable_baselines3", "baselines")
    result = run_entry("bench/baselines.py", "--only", "ppo", "--only", "default", "--observations", "pose",
                       "--steps", "1024", "--eval-every", "512", "--envs", "4", "--episodes", "10",
                       "--set", "rl.learner.num_robots=8", "--set", "rl.budget.env_steps=4000",
                       "--dockbot-eval-every", "2000", "--threads", "1")  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    rows = [line for line in result.stdout.splitlines() if line.startswith("| sb3") or line.startswith("| dockbot")]
    assert len(rows) == 2 and "| sb3 ppo | pose |" in rows[0] and "| dockbot rl=default | percept |" in rows[1]
