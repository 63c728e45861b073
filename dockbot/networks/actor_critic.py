"""The multiplexed actor-critic of Section 2.3: one critic unit and four motor units reading f.

The local learning rules are pure functions at the top of this file (each testable on a hand-made
case); :class:`ActorCritic` holds the weights, infers without touching them, and applies a rule's
weight change only in :meth:`ActorCritic.learn`, under ``torch.no_grad()`` with explicit rates.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import nn

ACTOR_RULES: tuple[str, ...] = ("active", "advantage")


def td_error(
    reward: torch.Tensor, value: torch.Tensor, next_value: torch.Tensor, terminal: torch.Tensor, gamma: float
) -> torch.Tensor:
    """Step 8: delta = R + gamma * c' - c, with c' = 0 where the trial ended."""
    return reward + gamma * torch.where(terminal, 0.0, next_value) - value


def postsynaptic_factors(
    action: torch.Tensor, probabilities: torch.Tensor, num_motors: int, actor_rule: str
) -> torch.Tensor:
    """The per-unit factor that gates each unit's update, ``(B, 1 + motors)``.

    It is 1 for the critic; for the motor units it depends on the actor rule:

    - ``"active"`` (the paper's step 10): m_i, i.e. 1 for the active motor unit and 0 for the others;
    - ``"advantage"``: m_i - P(m_i), so the other units are pushed the opposite way (still local: each
      unit knows only its own activity and firing probability).
    """
    active = torch.eye(num_motors, dtype=probabilities.dtype)[action]
    motor = active if actor_rule == "active" else active - probabilities
    return nn.functional.pad(motor, (1, 0), value=1.0)


def weight_change(delta: torch.Tensor, factors: torch.Tensor, f: torch.Tensor) -> torch.Tensor:
    """Steps 9-10 summed over robots: dW_u = sum_b delta_b * factor_bu * f_b, ``(units, N)``.

    Summing (not averaging) makes B robots learning at once apply B robots' worth of the paper's rule.
    """
    return (delta[:, None] * factors).T @ f


def trace_weight_change(delta: torch.Tensor, traces: torch.Tensor) -> torch.Tensor:
    """TD(lambda): dW_u = sum_b delta_b * e_bu with eligibility traces ``(B, units, N)``.

    The traces already hold each unit's factor (see :func:`accumulate_traces`), so with trace decay 0
    this is exactly :func:`weight_change`.
    """
    return torch.einsum("b,bun->un", delta, traces)


def factored_weight_change(
    delta: torch.Tensor,
    factors: torch.Tensor,
    where: torch.Tensor,
    heading: torch.Tensor,
    out: torch.Tensor | None = None,
    rates: torch.Tensor | None = None,
) -> torch.Tensor:
    """:func:`weight_change` for f = p (x) Phi given as its factors ``(B, H, W)`` and ``(B, K)``.

    dW_{u,k,j} = sum_b delta_b * factor_bu * Phi_bk * p_bj: the same local rule, summed in another order.
    With ``out`` (weights ``(units, N)``) and ``rates`` (one a unit), rate_u times the change is added into
    it by the product itself (no ``(units, N)`` temporary) and ``out`` is returned.
    """
    gate = delta[:, None] * factors if rates is None else delta[:, None] * factors * rates
    gated = (gate[:, :, None] * heading[:, None, :]).flatten(1).T.to(where.dtype)  # (units * K, B)
    if out is None:
        return (gated @ where.flatten(1)).to(factors.dtype).view(factors.shape[1], -1)
    if where.dtype == out.dtype:
        out.view(gated.shape[0], -1).addmm_(gated, where.flatten(1))
    else:  # a lower-precision where code: its product, added into the float32 weights
        out.view(gated.shape[0], -1).add_(gated @ where.flatten(1))
    return out


def accumulate_traces(traces: torch.Tensor, factors: torch.Tensor, f: torch.Tensor, decay: float) -> torch.Tensor:
    """Eligibility traces e <- decay * e + factor * f, in place, ``(B, units, N)``."""
    return traces.mul_(decay).add_(factors[:, :, None] * f[:, None, :])


class ActorCritic(nn.Module):
    """Critic weights W^c and motor weights W^m over the flattened perceptual state f.

    Both live in one ``weight`` of shape ``(1 + motors, N)`` (row 0 the critic), so one product with f
    gives the critic value and all motor drives. Weights start at zero; they change only in :meth:`learn`.
    """

    def __init__(self, num_features: int, num_motors: int = 4, inverse_temperature: float = 2.0) -> None:
        """Zero weights for ``num_features`` inputs; P(m_i) = softmax(inverse_temperature * a)_i (Eq. 3)."""
        super().__init__()
        self.num_motors = num_motors
        self.inverse_temperature = inverse_temperature
        self.weight = nn.Parameter(torch.zeros(1 + num_motors, num_features), requires_grad=False)

    @property
    def critic_weight(self) -> torch.Tensor:
        """W^c, ``(N,)``."""
        return self.weight[0]

    @property
    def motor_weight(self) -> torch.Tensor:
        """W^m, ``(motors, N)``."""
        return self.weight[1:]

    def forward(self, f: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Steps 2-3: the critic value c ``(B,)`` and the motor drives a ``(B, motors)``."""
        out = f @ self.weight.T
        return out[:, 0], out[:, 1:]

    def value(self, f: torch.Tensor) -> torch.Tensor:
        """Step 2 alone: the critic value c ``(B,)`` (what TD needs of the next state)."""
        return f @ self.weight[0]

    def motor_probabilities(self, drive: torch.Tensor, inverse_temperature: float | None = None) -> torch.Tensor:
        """Eq. 3: P(m_i = 1) = softmax(beta * a)_i; ``beta`` defaults to the module's."""
        beta = self.inverse_temperature if inverse_temperature is None else inverse_temperature
        # Over the robots' axis of the transpose: the same sums, 3x faster than along a row of four units.
        return torch.softmax((beta * drive).T, dim=0).T

    def act(self, f: torch.Tensor, **choice: Any) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Choose one active motor unit per robot: ``(action, probabilities, critic value)``.

        ``choice`` are :meth:`choose`'s keywords (``greedy``, ``generator``, ``inverse_temperature``): greedy
        picks the unit with the largest drive; otherwise one is drawn from Eq. 3.
        """
        value, drive = self(f)
        action, probabilities = self.choose(drive, **choice)
        return action, probabilities, value

    def choose(
        self,
        drive: torch.Tensor,
        greedy: bool = False,
        generator: torch.Generator | None = None,
        inverse_temperature: float | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Step 3 from given drives: ``(action, probabilities)``, greedy or drawn from Eq. 3."""
        probabilities = self.motor_probabilities(drive, inverse_temperature)
        if greedy:
            return drive.argmax(dim=-1), probabilities
        # One uniform number a robot, placed among the cumulative probabilities (inverse transform sampling):
        # unit i fires where P(m_0) + ... + P(m_(i-1)) <= u < P(m_0) + ... + P(m_i).
        uniform = torch.rand(probabilities.shape[0], 1, generator=generator, dtype=probabilities.dtype)
        boundaries = probabilities.cumsum(dim=-1)[:, :-1]
        return (boundaries <= uniform).sum(dim=-1), probabilities

    def factored_forward(self, where: torch.Tensor, heading: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """:meth:`forward` for f = p (x) Phi given as its factors ``(B, H, W)`` and ``(B, K)``.

        The same sums in another order: each unit first reads p through its K heading layers, then
        weighs the layers by Phi, so the ``(B, K * H * W)`` product f is never built (K-fold less memory
        traffic, which is what limits many robots on a CPU).
        """
        cells = heading.shape[1]
        layers = self.weight.view(-1, where[0].numel()).to(where.dtype)  # (units * K, H * W), heading-major f
        read = (where.flatten(1) @ layers.T).view(where.shape[0], -1, cells)
        out = (read * heading[:, None, :]).sum(-1)
        return out[:, 0], out[:, 1:]

    def factored_value(self, where: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
        """:meth:`value` for f given as its factors: the critic's row of :meth:`factored_forward` alone."""
        layers = self.weight[0].view(heading.shape[1], -1).to(where.dtype)  # (K, H * W)
        return ((where.flatten(1) @ layers.T) * heading).sum(-1)

    @torch.no_grad()
    def learn(self, change: torch.Tensor, critic_rate: float, motor_rate: float) -> None:
        """Apply a rule's weight change (``(1 + motors, N)``) with the critic's and the motors' rates."""
        self.weight[0].add_(change[0], alpha=critic_rate)
        self.weight[1:].add_(change[1:], alpha=motor_rate)

    @torch.no_grad()
    def learn_factored(
        self,
        delta: torch.Tensor,
        factors: torch.Tensor,
        where: torch.Tensor,
        heading: torch.Tensor,
        critic_rate: float,
        motor_rate: float,
    ) -> None:
        """``learn(factored_weight_change(...), critic_rate, motor_rate)`` in one product into the weights.

        The rates are folded into the gate, so no ``(units, N)`` change is built and added separately.
        """
        rates = torch.tensor([critic_rate] + [motor_rate] * self.num_motors, dtype=factors.dtype)
        factored_weight_change(delta, factors, where, heading, out=self.weight, rates=rates)
