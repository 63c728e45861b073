"""The windowed learner's whole step as one compiled kernel over the robots (numba).

Steps 1-10 of the paper for every robot, as :meth:`dockbot.phases.rl_learner.ActorCriticLearner.step`
takes them on the windowed path (read, choose, move, judge, restart, perceive, next value; then the TD
error and the learning), with the random numbers drawn by torch before the loop: one uniform number a
robot for its choice, and for each restart, beside its pool start, a row of pre-drawn restart numbers
(three uniform ones for a near start, two normal ones for a fresh offset), so that the robots that do not
restart in a step (most) draw nothing for it. Its pieces are the kernels the stepwise path calls one at a
time (:mod:`dockbot.networks.windowed`, :func:`dockbot.world.docking.outcome_one`); only the world's sines
and cosines are numba's here, not torch's, so a fused run follows its own random stream. With a few
hundred robots, the stepwise path spends about half its time between kernels; a fused step spends none.
It goes robot by robot (read, move, percept, next value), then learns: with the default's 7-cell windows
that was faster than phase by phase over all robots.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dockbot.networks.windowed import LEARN, READ, ROBOT_LOOP, choose_one, gates_one, walk_one
from dockbot.perception import percept_one
from dockbot.world.docking import outcome_one


@njit(**ROBOT_LOOP)
def fused_step(weights: np.ndarray, percept: tuple, next_percept: tuple, robots: tuple, pool: np.ndarray,
               choice: np.ndarray, restart: np.ndarray, world: tuple, starts: tuple, code: tuple, beta: float,
               rule: tuple, out: tuple, scratch: tuple) -> tuple:  # fmt: skip
    """One step of every robot; returns ``(trials ended, sum of |delta|, whether every drive was finite)``.

    ``percept`` and ``next_percept`` are ``(profiles, anchors)`` (the next one's profiles zero), ``robots``
    ``(x, y, phi, steps, offset)`` changed in place, ``pool`` the world's pre-drawn starts (at least one a
    robot), ``choice`` ``(B,)`` each robot's uniform number for its choice and ``restart`` ``(n, 5)`` the
    restarts' (near start, its fwd and lat: uniform; the offset's two: normal), row for row with ``pool``;
    ``world`` ``(distance, turn, limits, rewards, max_steps)``, ``starts`` ``(near share, near reach px,
    dock_max_fwd, dock_max_abs_lat, where_offset_px)``, ``code`` ``(distances, lengths, windows, walk
    shape)``, ``rule`` :func:`gates_one`'s. ``out`` is ``(reads (B, 8), probabilities (B, 4), action (B,),
    outcome (B,), ended (2, B), next_value (B,), gates (B, 8))``: the first columns of ``ended`` are the
    outcome and length of each trial that ended, in the robots' order (each took one row of ``pool`` and of
    ``restart``); a step with a drive that is not finite stops before any learning. ``scratch`` is
    ``(profile (H + W + K,), anchor (3,), read (8,), zero gates (8,))``: the kernel allocates nothing (see
    :data:`dockbot.networks.windowed.ROBOT_LOOP`).
    """
    profiles, anchors = percept
    next_profiles, next_anchors = next_percept
    x, y, phi, steps, offset = robots
    distance, turn, limits, rewards, max_steps = world
    near_share, near_reach, dock_fwd, dock_lat, offset_px = starts
    near_reach, dock_fwd, dock_lat = np.float32(near_reach), np.float32(dock_fwd), np.float32(dock_lat)
    offset_px = np.float32(offset_px)
    distances, lengths, windows, shape = code
    reads, probabilities, action, outcome, ended, next_value, gates = out
    spare_profile, spare_anchor, spare_read, no_gates = scratch
    taken, finite = 0, True
    for b in range(x.shape[0]):
        read = reads[b]
        walk_one(weights, profiles[b], anchors[b], no_gates, shape, READ, read)
        for i in range(1, 5):
            finite &= math.isfinite(read[i])
        action[b] = choose_one(read[1:5], beta, choice[b], probabilities[b])
        d = distance[action[b]]
        c, s = np.float32(math.cos(phi[b])), np.float32(math.sin(phi[b]))
        x[b], y[b], phi[b] = x[b] - d * c, y[b] - d * s, phi[b] + turn[action[b]]
        steps[b] += 1
        c, s = np.float32(math.cos(phi[b])), np.float32(math.sin(phi[b]))
        result = outcome_one(x[b], y[b], phi[b], c, s, steps[b], limits, max_steps)
        outcome[b] = result
        if result == 4:  # a timeout ends the trial but no task: bootstrap from the pose it ended on
            percept_one(x[b], y[b], c, s, phi[b], offset[b], distances, lengths, windows, spare_profile, spare_anchor)
            walk_one(weights, spare_profile, spare_anchor, no_gates, shape, READ, spare_read)
            next_value[b] = spare_read[0]
        if result != 0:  # restart from the pool's next start, or near the docking window
            ended[0, taken], ended[1, taken] = result, steps[b]
            x[b], y[b], phi[b] = pool[taken, 0], pool[taken, 1], pool[taken, 2]
            draw = restart[taken]
            taken += 1
            if draw[0] < near_share:
                x[b], y[b], phi[b] = dock_fwd + near_reach * draw[1], dock_lat * (2 * draw[2] - 1), 0.0  # float32
            steps[b] = 0
            offset[b, 0], offset[b, 1] = offset_px * draw[3], offset_px * draw[4]
            c, s = np.float32(math.cos(phi[b])), np.float32(math.sin(phi[b]))
        percept_one(x[b], y[b], c, s, phi[b], offset[b], distances, lengths, windows, next_profiles[b], next_anchors[b])
        if result == 0:  # a restarted robot's next value is unused: its trial ended
            walk_one(weights, next_profiles[b], next_anchors[b], no_gates, shape, READ, spare_read)
            next_value[b] = spare_read[0]
    if not finite:
        return taken, 0.0, False
    total = 0.0
    for b in range(x.shape[0]):
        terminal = 1 <= outcome[b] <= 3  # docked, hit or lost: no value after it
        delta = gates_one(reads[b, 0], rewards[outcome[b]], next_value[b], terminal, action[b], probabilities[b],
                          rule, gates[b])  # fmt: skip
        total += abs(delta)
        walk_one(weights, profiles[b], anchors[b], gates[b], shape, LEARN, spare_read)
    return taken, total, True
