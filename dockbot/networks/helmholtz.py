"""The vision module of Section 2.1: a Helmholtz machine trained by the wake-sleep algorithm.

The 'what' area is a 2-D sheet of units. Recognition weights W^bu map a preprocessed image I to the
drive of the units, a sparse transfer function turns the drive into the code u; generative weights
W^td map a code back to an image. The local rules are pure functions at the top of this file; the
:class:`WakeSleep` module infers without touching its weights and changes them only in :meth:`wake`
(W^td alone) and :meth:`sleep` / :meth:`sleep_on` (W^bu alone), under ``torch.no_grad()`` with explicit
rates.

Wake phase: u = g(W^bu I), optionally refined by relaxation steps u <- g(u + eta W^bu (I - W^td u)) that
explain the image away (each unit gets the recognised residual, so units whose features are already in
the reconstruction stop competing for it); I_rec = W^td u, dW^td = rate * (I - I_rec) u^T.
Sleep phase: u_orig = a sparse (topographic) random code, I = W^td u_orig (+ noise), u_rec = g(W^bu I),
dW^bu = rate * (u_orig - u_rec) I^T.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from concurrent.futures import Executor, wait
from dataclasses import dataclass

import torch
from torch import nn

TRANSFERS: tuple[str, ...] = ("hard_threshold", "shifted_relu")
# A float32 product with a code costs less through the code's nonzeros (compressed sparse rows) than dense
# while at most this share of it is active: 100 x 256 codes by 256 x 1152 weights on one AVX2 core cost
# 0.27 ms sparse against 0.67 ms dense at 4% active, and break even at about 12%.
SPARSE_SHARE = 0.1

with warnings.catch_warnings():  # torch says once per process that CSR support is in beta: say it here, silenced
    warnings.simplefilter("ignore")
    torch.zeros(1, 1).to_sparse_csr()


def hard_threshold(drive: torch.Tensor, threshold: torch.Tensor | float) -> torch.Tensor:
    """u = drive where drive > threshold, else 0: silent below threshold, undiminished above it."""
    # sign(relu(drive - threshold)) is the 0/1 mask itself. Its float passes are twice as fast as a bool
    # comparison multiplied in, which converts the bool first (a silent unit may read -0.0, which equals 0).
    return torch.relu(drive - threshold).sign().mul_(drive)


def shifted_relu(drive: torch.Tensor, threshold: torch.Tensor | float) -> torch.Tensor:
    """u = max(0, drive - threshold): like :func:`hard_threshold`, but every active unit is shrunk too."""
    return (drive - threshold).clamp_min(0.0)


def relaxation_step(
    code: torch.Tensor, residual_drive: torch.Tensor, rate: float, transfer: Callable[[torch.Tensor], torch.Tensor]
) -> torch.Tensor:
    """One explaining-away step of the wake code: u <- g(u + rate * W^bu (I - W^td u)).

    ``residual_drive`` is W^bu (I - W^td u): what the units recognise in the part of the image that the
    current code does not yet reconstruct. Only the current code, the image and the two weight matrices
    take part, so the step is local.
    """
    return transfer(code + rate * residual_drive)


def sparse_enough(code: torch.Tensor) -> bool:
    """Whether products with ``code`` should go through its nonzeros (the same sums, in another order).

    They do for float32 products (oneDNN's bfloat16 ones are fast enough dense) with at most
    :data:`SPARSE_SHARE` of the code active.
    """
    bfloat16 = torch.backends.mkldnn.matmul.fp32_precision == "bf16"  # the run's matmul_precision (dockbot.compute)
    return not bfloat16 and int(torch.count_nonzero(code)) <= SPARSE_SHARE * code.numel()


def sparse_rows(matrix: torch.Tensor) -> torch.Tensor:
    """``matrix`` in compressed sparse rows (CSR), whose products cost its nonzeros, not its size."""
    return matrix.contiguous().to_sparse_csr()


def _code_operand(code: torch.Tensor) -> torch.Tensor:
    """``code`` as the left operand of its products: in compressed sparse rows if :func:`sparse_enough`."""
    return sparse_rows(code) if sparse_enough(code) else code


def wake_weight_change(
    image_error: torch.Tensor, code: torch.Tensor, out: torch.Tensor | None = None, rate: float = 1.0
) -> torch.Tensor:
    """Wake step 4 averaged over a batch: dW^td = (I_orig - I_rec) u^T, ``(inputs, units)``.

    ``image_error`` is I_orig - I_rec ``(B, inputs)``, ``code`` is u ``(B, units)``. With ``out`` (W^td),
    ``rate`` times the change is added into it in place and ``out`` is returned.
    """
    if not sparse_enough(code):
        return _batch_product(image_error.T, code, out, rate)
    # Its transpose, dW^td^T = u^T (I_orig - I_rec), through the nonzeros of u.
    change = _batch_product(sparse_rows(code.T), image_error, None if out is None else out.T, rate)
    return change.T if out is None else out


def sleep_weight_change(
    code_error: torch.Tensor, image: torch.Tensor, out: torch.Tensor | None = None, rate: float = 1.0
) -> torch.Tensor:
    """Sleep step 4 averaged over a batch: dW^bu = (u_orig - u_rec) I^T, ``(units, inputs)``.

    ``code_error`` is u_orig - u_rec ``(B, units)``, ``image`` the imagined I ``(B, inputs)``. With ``out``
    (W^bu), ``rate`` times the change is added into it in place and ``out`` is returned.
    """
    left = sparse_rows(code_error.T) if sparse_enough(code_error) else code_error.T
    return _batch_product(left, image, out, rate)


def _batch_product(left: torch.Tensor, right: torch.Tensor, out: torch.Tensor | None, rate: float) -> torch.Tensor:
    """left @ right over the batch size; or, into ``out``, ``out += rate`` times that in one product.

    Added by the product itself, the change needs no weight-sized temporary and no second pass over the
    weights: about 6% of a one-thread vision step (3000 steps: 9.1 s against 9.7 s).
    """
    batch = right.shape[0]
    if out is None:
        return torch.mm(left, right).div_(batch)
    return out.addmm_(left, right, alpha=rate / batch)


def relative_square_error(error: torch.Tensor, target: torch.Tensor) -> float:
    """|error|^2 / |target|^2 over the whole batch (|target|^2 floored at 1e-12)."""
    # vector_norm reads each tensor once; pow(2).sum() writes a temporary first.
    return (float(torch.linalg.vector_norm(error)) / max(float(torch.linalg.vector_norm(target)), 1e-6)) ** 2


def firing_shares(code: torch.Tensor) -> torch.Tensor:
    """The share of the batch in which each unit is active (codes are never negative), ``(units,)``."""
    return torch.count_nonzero(code, dim=0).div(len(code))


def threshold_change(firing: torch.Tensor, target_active: float) -> torch.Tensor:
    """Homeostasis: a unit active more often than ``target_active`` raises its threshold, and vice versa.

    ``firing`` is each unit's share of active samples (:func:`firing_shares`).
    """
    return firing - target_active


def topographic_kernel(sheet: tuple[int, int], sigma: float) -> torch.Tensor:
    """``(units, units)`` Gaussian of the distance between units on the sheet, each column summing to 1."""
    rows, cols = torch.meshgrid(torch.arange(sheet[0]), torch.arange(sheet[1]), indexing="ij")
    points = torch.stack([rows.flatten(), cols.flatten()], 1).float()
    kernel = torch.exp(-torch.cdist(points, points).pow(2) / (2 * sigma**2))
    return kernel / kernel.sum(0, keepdim=True)


def sparse_random_code(
    batch: int,
    units: int,
    active_share: float,
    amplitude: float,
    generator: torch.Generator,
    kernel: torch.Tensor | None = None,
) -> torch.Tensor:
    """Sleep step 1: each unit fires with probability ``active_share``, with an exponential amplitude.

    With a topographic ``kernel`` each firing spreads to its neighbours on the sheet (the total stays the
    same), so neighbouring units are co-active in the imagined images and learn similar features.
    """
    # One uniform U per unit decides both: the unit fires where U < active_share, and given that, U /
    # active_share is uniform on (0, 1), so -log(1 - U / active_share) is an exponential amplitude. One
    # draw instead of two halves the generator's share of a sleep step (torch's CPU generator is serial).
    uniform = torch.rand(batch, units, generator=generator)
    silent = uniform >= active_share
    code = uniform.div_(active_share).neg_().log1p_().mul_(-amplitude).masked_fill_(silent, 0.0)
    return code if kernel is None else code @ kernel.T


@dataclass(frozen=True)
class Dream:
    """What chance decides in one sleep phase: the codes u_orig and the pixel noise.

    ``code`` is ``(B, units)``, ``noise`` ``(B, inputs)`` (None: no noise). Drawn apart from the weights,
    so it can be drawn ahead of its step.
    """

    code: torch.Tensor
    noise: torch.Tensor | None


@dataclass(frozen=True)
class WakeSleepStats:
    """What one wake or sleep step measured: relative reconstruction error and the code's active share."""

    error: float
    active_share: float


def _then(after: Callable[[], None] | None, learn: Callable[..., WakeSleepStats], *args: object) -> WakeSleepStats:
    """``learn(*args)``, then ``after()`` if given; ``learn``'s statistics."""
    stats = learn(*args)
    if after is not None:
        after()
    return stats


class WakeSleep(nn.Module):
    """Recognition W^bu ``(units, inputs)`` and generation W^td ``(inputs, units)`` over a sheet of units.

    Args:
        inputs: length of a preprocessed image.
        sheet: (rows, cols) of the 'what' area.
        transfer: ``hard_threshold`` or ``shifted_relu``, each with per-unit (optionally homeostatic) thresholds.
        threshold: the units' initial threshold.
        code_active_share: the share of units each sleep code activates (see :func:`sparse_random_code`).
        code_amplitude: the mean of the sleep code's exponential amplitudes.
        topographic_sigma: spread of the sleep code over the sheet, in units (0: not topographic).
        sleep_noise: std of the noise added to each imagined pixel, relative to a unit-norm image's pixel;
            it keeps W^bu close to a matched filter of W^td instead of an exact, noise-amplifying inverse.
        td_column_norm: if set, each unit's generative weights are kept at this norm.
        wake_relaxation_steps: explaining-away steps of the wake code (see :func:`relaxation_step`); 0: the
            wake code is the feed-forward one.
        wake_relaxation_rate: the rate of those steps, in (0, 1].
        generator: seeds the initial weights.
    """

    def __init__(
        self,
        inputs: int,
        sheet: tuple[int, int],
        transfer: str = "hard_threshold",
        threshold: float = 0.1,
        code_active_share: float = 0.04,
        code_amplitude: float = 0.2,
        topographic_sigma: float = 0.0,
        sleep_noise: float = 3.0,
        td_column_norm: float | None = 1.0,
        wake_relaxation_steps: int = 0,
        wake_relaxation_rate: float = 1.0,
        generator: torch.Generator | None = None,
    ) -> None:
        super().__init__()
        if transfer not in TRANSFERS:
            raise ValueError(f"transfer must be one of {TRANSFERS}, got {transfer!r}")
        if threshold < 0:
            raise ValueError(f"threshold must be >= 0 (a code is never negative), got {threshold}")
        if wake_relaxation_steps < 0 or not 0 < wake_relaxation_rate <= 1:
            raise ValueError("wake_relaxation_steps must be >= 0 and wake_relaxation_rate in (0, 1]")
        self.inputs, self.sheet, self.transfer = inputs, (int(sheet[0]), int(sheet[1])), transfer
        self.units = self.sheet[0] * self.sheet[1]
        self.code_active_share, self.code_amplitude = code_active_share, code_amplitude
        self.topographic_sigma, self.sleep_noise, self.td_column_norm = topographic_sigma, sleep_noise, td_column_norm
        self.wake_relaxation_steps, self.wake_relaxation_rate = int(wake_relaxation_steps), float(wake_relaxation_rate)
        generator = generator or torch.Generator().manual_seed(0)
        w_td = torch.randn(inputs, self.units, generator=generator)
        w_td *= (td_column_norm or 1.0) / w_td.norm(dim=0, keepdim=True)
        # Stored column-major (each unit's generative weights contiguous), so keeping their norms reads
        # memory in order: 13 us a step against 95 us row-major. Loading a state dict keeps this layout.
        self.w_td = nn.Parameter(w_td.T.contiguous().T, requires_grad=False)
        # Recognition starts blank: random W^bu components outside the span of W^td would never be unlearnt.
        self.w_bu = nn.Parameter(torch.zeros(self.units, inputs), requires_grad=False)
        self.register_buffer("threshold", torch.full((self.units,), float(threshold)))
        kernel = topographic_kernel(self.sheet, topographic_sigma) if topographic_sigma > 0 else None
        self.register_buffer("kernel", kernel, persistent=False)

    # --- inference: never changes a weight ---------------------------------------------------------
    def drive(self, images: torch.Tensor) -> torch.Tensor:
        """The units' input W^bu I, ``(B, units)``."""
        return images @ self.w_bu.T

    def code(self, drive: torch.Tensor) -> torch.Tensor:
        """The sparse transfer function g applied to a drive."""
        if self.transfer == "shifted_relu":
            return shifted_relu(drive, self.threshold)
        return hard_threshold(drive, self.threshold)

    def recognise(self, images: torch.Tensor) -> torch.Tensor:
        """The feed-forward 'what' code u = g(W^bu I) of preprocessed images ``(B, inputs)``: recognition."""
        return self.code(self.drive(images))

    def infer(self, images: torch.Tensor) -> torch.Tensor:
        """Wake step 2: the feed-forward code, refined by the wake relaxation steps (none: :meth:`recognise`)."""
        drive = self.drive(images)
        code = self.code(drive)
        if self.wake_relaxation_steps:
            # W^bu (I - W^td u) = W^bu I - (W^bu W^td) u: one small units x units product per step instead
            # of two image-sized ones, so the steps cost little.
            overlap = self.w_bu @ self.w_td
        for _ in range(self.wake_relaxation_steps):
            code = relaxation_step(code, drive - code @ overlap.T, self.wake_relaxation_rate, self.code)
        return code

    def generate(self, code: torch.Tensor, noise: torch.Tensor | None = None, noise_scale: float = 1.0) -> torch.Tensor:
        """The image W^td u that a code stands for, ``(B, inputs)``; plus ``noise_scale * noise`` if given."""
        if noise is None:
            return torch.mm(_code_operand(code), self.w_td.T)
        return torch.addmm(noise, _code_operand(code), self.w_td.T, beta=noise_scale)

    def image_error(self, images: torch.Tensor, code: torch.Tensor) -> torch.Tensor:
        """Wake step 3: I_orig - W^td u, what ``code`` leaves unexplained of ``images``, ``(B, inputs)``."""
        # Subtracted by the product itself: one pass over the batch of images fewer.
        return torch.addmm(images, _code_operand(code), self.w_td.T, alpha=-1.0)

    def reconstruct(self, images: torch.Tensor) -> torch.Tensor:
        """The image that recognition's code stands for, W^td g(W^bu I)."""
        return self.generate(self.recognise(images))

    def sample_code(self, batch: int, generator: torch.Generator) -> torch.Tensor:
        """Sleep step 1: a sparse, topographic random code ``(batch, units)``."""
        return sparse_random_code(
            batch, self.units, self.code_active_share, self.code_amplitude, generator, self.kernel
        )

    def sample_noise(self, batch: int, generator: torch.Generator) -> torch.Tensor | None:
        """Sleep step 2's unit pixel noise ``(batch, inputs)`` (None without ``sleep_noise``)."""
        return torch.randn(batch, self.inputs, generator=generator) if self.sleep_noise > 0 else None

    def draw_dream(self, batch: int, generator: torch.Generator) -> Dream:
        """The random part of a sleep phase: the codes of step 1 and the pixel noise of step 2."""
        code = self.sample_code(batch, generator)
        return Dream(code, self.sample_noise(batch, generator))

    def imagine(self, dream: Dream) -> torch.Tensor:
        """Sleep step 2: the imagined picture W^td u_orig, with the generative model's pixel noise."""
        if dream.noise is None:
            return self.generate(dream.code)
        return self.generate(dream.code, dream.noise, self.sleep_noise / math.sqrt(self.inputs))

    # --- plasticity: the only methods that change weights -------------------------------------------
    @torch.no_grad()
    def wake(self, images: torch.Tensor, rate: float, threshold_rate: float = 0.0,
             target_active: float | None = None) -> WakeSleepStats:  # fmt: skip
        """One wake phase on a batch of preprocessed images: only W^td (and the thresholds) change."""
        return self._wake_learn(images, *self._wake_infer(images), rate, threshold_rate, target_active)

    @torch.no_grad()
    def sleep(self, batch: int, rate: float, generator: torch.Generator) -> WakeSleepStats:
        """One sleep phase on ``batch`` random codes: only W^bu changes."""
        return self.sleep_on(self.draw_dream(batch, generator), rate)

    @torch.no_grad()
    def sleep_on(self, dream: Dream, rate: float) -> WakeSleepStats:
        """One sleep phase on a drawn :class:`Dream` (see :meth:`draw_dream`): only W^bu changes."""
        return self._sleep_learn(dream, *self._sleep_infer(dream), rate)

    @torch.no_grad()
    def wake_sleep(
        self,
        images: torch.Tensor,
        dream: Dream,
        wake_rate: float,
        sleep_rate: float,
        threshold_rate: float = 0.0,
        beside: Executor | None = None,
        after_wake: Callable[[], None] | None = None,
        after_sleep: Callable[[], None] | None = None,
    ) -> tuple[WakeSleepStats, WakeSleepStats]:
        """A wake phase on ``images`` and a sleep phase on ``dream``, both on the weights as they are now.

        Unlike :meth:`wake` then :meth:`sleep_on`, the sleep phase does not see this wake phase's change
        of W^td and the thresholds (it sees it one step later). Then neither phase reads what the other
        writes, so with ``beside`` (an executor, such as a one-thread pool) the sleep phase runs on its
        thread beside the wake phase, and the weights come out the same, to the bit, as without it.

        ``after_wake`` and ``after_sleep`` run once that phase has learnt, on its thread: work that touches
        no weight (such as drawing the next step's random numbers) then overlaps the other phase.
        """
        if beside is None:
            sleep_seen, wake_seen = self._sleep_infer(dream), self._wake_infer(images)
            sleep = _then(after_sleep, self._sleep_learn, dream, *sleep_seen, sleep_rate)
            return _then(after_wake, self._wake_learn, images, *wake_seen, wake_rate, threshold_rate), sleep
        sleep_seen = beside.submit(self._sleep_infer, dream)
        try:
            wake_seen = self._wake_infer(images)
        finally:
            wait([sleep_seen])  # the sleep phase has read W^td and the thresholds; the wake phase, W^bu
        sleep = beside.submit(_then, after_sleep, self._sleep_learn, dream, *sleep_seen.result(), sleep_rate)
        try:
            wake = _then(after_wake, self._wake_learn, images, *wake_seen, wake_rate, threshold_rate)
        finally:
            wait([sleep])  # no weight is changing when this returns, or raises
        return wake, sleep.result()

    def _wake_infer(self, images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Wake steps 2-3: the code u and the image error I_orig - I_rec (reads W^bu, W^td, thresholds)."""
        code = self.infer(images)
        return code, self.image_error(images, code)

    def _wake_learn(
        self,
        images: torch.Tensor,
        code: torch.Tensor,
        image_error: torch.Tensor,
        rate: float,
        threshold_rate: float,
        target_active: float | None = None,
    ) -> WakeSleepStats:
        """Wake step 4 and homeostasis (writes W^td and the thresholds)."""
        wake_weight_change(image_error, code, out=self.w_td, rate=rate)
        if self.td_column_norm is not None:
            norms = torch.linalg.vector_norm(self.w_td, dim=0, keepdim=True).clamp_min_(1e-12)
            self.w_td.mul_(norms.reciprocal_().mul_(self.td_column_norm))
        firing = firing_shares(code)
        if threshold_rate > 0:
            target = self.code_active_share if target_active is None else target_active
            self.threshold.add_(threshold_change(firing, target), alpha=threshold_rate).clamp_(min=0.0)
        return WakeSleepStats(relative_square_error(image_error, images), float(firing.mean()))

    def _sleep_infer(self, dream: Dream) -> tuple[torch.Tensor, torch.Tensor]:
        """Sleep steps 2-3: the imagined image and the code error u_orig - u_rec (reads W^td, W^bu, thresholds)."""
        image = self.imagine(dream)
        return image, dream.code - self.recognise(image)

    def _sleep_learn(self, dream: Dream, image: torch.Tensor, code_error: torch.Tensor, rate: float) -> WakeSleepStats:
        """Sleep step 4 (writes W^bu)."""
        sleep_weight_change(code_error, image, out=self.w_bu, rate=rate)
        share = float(firing_shares(dream.code).mean())
        return WakeSleepStats(relative_square_error(code_error, dream.code), share)
