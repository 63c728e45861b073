"""The 'what'-'where' recurrent associator of Section 2.2: lateral weights W^lat over A = (u, p).

The joint activity A stacks the what code u (the vision module's sheet) and the where code p (the
24x16 where area). W^lat ``(units, units)`` holds four blocks (into what / into where, from what / from
where); which of them exist and learn is a choice (the paper's performance uses what->where and
where->where). Self-connections are always zero.

Relaxation: A(t+1) = g(W^lat A(t)), where an area that receives no weights keeps its activity (is
clamped). At performance time u is clamped to its feed-forward value and p starts at zero, so the where
activity after the first step is purely the feed-forward input from u.

Training (the pseudo-code of Section 2.2): A_orig = (u, p^L); relax a few steps to A_attrac;
dW^lat = rate * (A_orig - A_attrac) A_attrac^T, the association error times the attractor state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn

BLOCKS: tuple[str, ...] = ("what_to_where", "where_to_where", "where_to_what", "what_to_what")
WHERE_TRANSFERS: tuple[str, ...] = ("relu", "clip", "linear")


def association_error(original: torch.Tensor, attractor: torch.Tensor) -> torch.Tensor:
    """The under-braced term of step 6: A_orig - A_attrac, ``(B, units)``."""
    return original - attractor


def association_weight_change(
    original: torch.Tensor,
    attractor: torch.Tensor,
    rows: slice = slice(None),
    out: torch.Tensor | None = None,
    rate: float = 1.0,
) -> torch.Tensor:
    """Step 6 averaged over a batch: dW^lat = (A_orig - A_attrac) A_attrac^T, ``(units, units)``.

    ``rows`` picks the post units whose weights change (all by default): the result is those rows of
    dW^lat. With ``out`` (those rows of W^lat), ``rate`` times the change is added into it in place by the
    product itself, and ``out`` is returned.
    """
    error = association_error(original[:, rows], attractor[:, rows])
    if out is None:
        return error.T @ attractor / original.shape[0]
    return out.addmm_(error.T, attractor, alpha=rate / original.shape[0])


def block_mask(what_units: int, where_units: int, blocks: tuple[str, ...] | list[str]) -> torch.Tensor:
    """1 where W^lat ``[post, pre]`` has a weight of one of ``blocks``, 0 elsewhere and on the diagonal."""
    unknown = sorted(set(blocks) - set(BLOCKS))
    if unknown:
        raise ValueError(f"unknown associator blocks {unknown}; known: {list(BLOCKS)}")
    n = what_units + where_units
    what, where = slice(0, what_units), slice(what_units, n)
    spans = {"what_to_where": (where, what), "where_to_where": (where, where),
             "where_to_what": (what, where), "what_to_what": (what, what)}  # fmt: skip
    mask = torch.zeros(n, n)
    for block in blocks:
        post, pre = spans[block]
        mask[post, pre] = 1.0
    return mask.fill_diagonal_(0.0)


@dataclass(frozen=True)
class AssociationStats:
    """One training step: relative association error of the where area and of the whole state."""

    where_error: float
    error: float


class Associator(nn.Module):
    """Lateral weights over the what sheet and the where area, with relaxation and the attractor rule.

    Args:
        what_units: size of the what code u.
        where_shape: (rows, cols) of the where area.
        blocks: which weight blocks exist and learn (see :data:`BLOCKS`).
        transfer: ``relu`` (activities stay >= 0, like the Gaussian targets), ``clip`` (within [0, 1], the
            targets' range, so a recurrence with a gain above 1 saturates instead of exploding) or ``linear``.
        init_scale: std of the initial weights times sqrt(units of A). The rule multiplies the error
            by the attractor state, so an area that relaxes freely from all-zero weights would stay silent
            and never learn; a small random start lets the blocks into the what area learn too.
        generator: seeds the initial weights.
    """

    def __init__(self, what_units: int, where_shape: tuple[int, int],
                 blocks: tuple[str, ...] | list[str] = ("what_to_where", "where_to_where"),
                 transfer: str = "relu", init_scale: float = 0.01,
                 generator: torch.Generator | None = None) -> None:  # fmt: skip
        super().__init__()
        if transfer not in WHERE_TRANSFERS:
            raise ValueError(f"transfer must be one of {WHERE_TRANSFERS}, got {transfer!r}")
        self.what_units, self.where_shape = what_units, (int(where_shape[0]), int(where_shape[1]))
        self.where_units = self.where_shape[0] * self.where_shape[1]
        self.units = self.what_units + self.where_units
        self.blocks, self.transfer = tuple(blocks), transfer
        mask = block_mask(what_units, self.where_units, self.blocks)
        self.register_buffer("mask", mask, persistent=False)
        generator = generator or torch.Generator().manual_seed(0)
        weight = torch.randn(self.units, self.units, generator=generator) * init_scale / math.sqrt(self.units)
        self.weight = nn.Parameter(weight * mask, requires_grad=False)
        # An area that receives no weights keeps its activity while the network relaxes. The areas that
        # receive some are one span of rows: only those are computed and learnt (the default's where
        # area: 384 of 640 rows, 40% of the products of a where training step).
        into_what, into_where = (
            any(block.endswith(f"_to_{area}") for block in self.blocks) for area in ("what", "where")
        )
        self.free_rows = slice(0 if into_what else self.what_units, self.units if into_where else self.what_units)

    # --- inference: never changes a weight ---------------------------------------------------------
    def relax(self, state: torch.Tensor, steps: int, clamp_what: bool = False) -> list[torch.Tensor]:
        """The states after each of ``steps`` relaxation steps A <- g(W^lat A) from ``(B, units)`` ``state``.

        Clamped units (and, with ``clamp_what``, the what area) keep their values.
        """
        rows = self.free_rows
        if clamp_what:
            rows = slice(max(rows.start, self.what_units), rows.stop)
        if rows.start >= rows.stop:
            return [state.clone() for _ in range(steps)]
        # The units outside `rows` keep their activity, so their share of the drive is the same at every step:
        # it is computed once, and each step adds the moving units' share (none while they are all zero, as
        # the where area starts). A default where training step: a third fewer products, 2.3 ms against 3.3.
        weight = self.weight[rows]
        held = state[:, : rows.start] @ weight[:, : rows.start].T
        if rows.stop < self.units:
            held.addmm_(state[:, rows.stop :], weight[:, rows.stop :].T)
        trajectory = []
        silent = not bool(state[:, rows].any())  # checked at the start only: later steps multiply anyway
        for _ in range(steps):
            drive = held.clone() if silent else torch.addmm(held, state[:, rows], weight[:, rows].T)
            silent = False
            if self.transfer == "relu":
                drive.clamp_min_(0.0)
            elif self.transfer == "clip":
                drive.clamp_(0.0, 1.0)
            state = state.clone()
            state[:, rows] = drive
            trajectory.append(state)
        return trajectory

    def complete(self, what: torch.Tensor, steps: int) -> torch.Tensor:
        """Pattern completion: the where codes ``(steps, B, rows, cols)`` at each step, u clamped, p from 0."""
        start = torch.cat([what, what.new_zeros(what.shape[0], self.where_units)], 1)
        trajectory = self.relax(start, steps, clamp_what=True)
        return torch.stack([self.where_of(state) for state in trajectory])

    def where_of(self, state: torch.Tensor) -> torch.Tensor:
        """The where area's part of joint states, ``(B, rows, cols)``."""
        return state[:, self.what_units :].reshape(-1, *self.where_shape)

    def joint(self, what: torch.Tensor, where: torch.Tensor) -> torch.Tensor:
        """A = (u, p) from what codes ``(B, what_units)`` and where codes ``(B, rows, cols)``."""
        return torch.cat([what, where.reshape(where.shape[0], -1)], 1)

    def block(self, name: str) -> torch.Tensor:
        """One block of W^lat, ``(post units, pre units)`` (e.g. ``what_to_where``: ``(where, what)``)."""
        areas = {"what": slice(0, self.what_units), "where": slice(self.what_units, self.units)}
        pre, _, post = name.partition("_to_")
        return self.weight[areas[post], areas[pre]]

    def attract(self, what: torch.Tensor, where: torch.Tensor, steps: int,
                start: str = "target") -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
        """Steps 4-5: A_orig = (u, p^L) and the state A_attrac after ``steps`` relaxation steps.

        ``start="target"`` relaxes from A_orig itself (the paper's pseudo-code); ``start="what"`` relaxes
        from (u, 0), as at performance time.
        """
        if start not in ("target", "what"):
            raise ValueError(f"start must be 'target' or 'what', got {start!r}")
        original = self.joint(what, where)
        initial = original if start == "target" else self.joint(what, torch.zeros_like(where))
        return original, self.relax(initial, steps)[-1]

    def stats(self, original: torch.Tensor, attractor: torch.Tensor) -> AssociationStats:
        """Relative squared association error of the where area and of the whole state."""
        error = association_error(original, attractor).pow(2)
        where_part = slice(self.what_units, self.units)
        where_error = error[:, where_part].sum() / original[:, where_part].pow(2).sum().clamp_min(1e-12)
        return AssociationStats(float(where_error), float(error.sum() / original.pow(2).sum().clamp_min(1e-12)))

    # --- plasticity: the only method that changes weights --------------------------------------------
    @torch.no_grad()
    def learn(self, what: torch.Tensor, where: torch.Tensor, steps: int, rate: float,
              start: str = "target", normalise: bool = True) -> AssociationStats:  # fmt: skip
        """Steps 4-6 on a batch: :meth:`attract`, then dW^lat = rate (A_orig - A_attrac) A_attrac^T.

        With ``normalise`` the rate is divided by the batch's mean squared norm of A_attrac (as in the
        normalised delta rule), so one rate suits what codes of any amplitude and rates below 1 stay stable.
        """
        original, attractor = self.attract(what, where, steps, start)
        if normalise:
            rate = rate / float(attractor.pow(2).sum(1).mean().clamp_min(1e-12))
        rows = self.free_rows
        learning = self.weight[rows]  # a view: the change is added into W^lat itself
        association_weight_change(original, attractor, rows, out=learning, rate=rate)
        learning.mul_(self.mask[rows])  # outside the blocks and on the diagonal the weights stay zero
        return self.stats(original, attractor)
