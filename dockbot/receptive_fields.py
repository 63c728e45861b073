"""How V1-like a set of receptive fields is: localised, oriented, colour selective; how sparse a code is.

A receptive field is a ``(3, rows, cols)`` RGB weight pattern. The measures (documented in the README's
vision results, used by the training program's evaluation and by ``bench/vision.py``):

- **localised**: at least ``LOCALISED_SHARE`` of the field's energy (the squared weights summed over the
  colour channels) lies inside the best ``WINDOW`` x ``WINDOW`` window;
- **oriented**: the orientation index of the field's power spectrum, |sum P(k) e^{2i angle(k)}| / sum P(k)
  over non-zero frequencies (0 for an isotropic field, 1 for a pure grating), is at least ``ORIENTED_INDEX``;
- **colour selective**: at least ``COLOUR_SHARE`` of the field's energy lies in the differences between its
  red, green and blue sub-layers (each pixel minus its mean over the channels): a grey field has 0, a
  field in one channel only 2/3, a red-green opponent field 1.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch

WINDOW = 5
LOCALISED_SHARE = 0.5
ORIENTED_INDEX = 0.3
COLOUR_SHARE = 1 / 3
_SPECTRUM_SIZE = 48  # zero-padded square FFT, so orientations are sampled evenly whatever the field's shape


def localisation(fields: torch.Tensor, window: int = WINDOW) -> torch.Tensor:
    """Per field ``(N,)``: the largest share of its energy inside one ``window`` x ``window`` window."""
    energy = fields.double().pow(2).sum(1, keepdim=True)  # (N, 1, rows, cols)
    size = (min(window, energy.shape[2]), min(window, energy.shape[3]))
    inside = torch.nn.functional.avg_pool2d(energy, size, stride=1) * (size[0] * size[1])
    return (inside.flatten(1).amax(1) / energy.flatten(1).sum(1).clamp_min(1e-300)).float()


def orientation_index(fields: torch.Tensor) -> torch.Tensor:
    """Per field ``(N,)``: how much of its spectral power lies along one orientation, in [0, 1]."""
    power = torch.fft.fft2(fields.double(), s=(_SPECTRUM_SIZE, _SPECTRUM_SIZE)).abs().pow(2).sum(1)
    freqs = torch.fft.fftfreq(_SPECTRUM_SIZE, dtype=torch.float64)
    fy, fx = torch.meshgrid(freqs, freqs, indexing="ij")
    doubled = torch.polar((fy**2 + fx**2 > 0).double(), 2 * torch.atan2(fy, fx))  # zero at DC
    resultant = (power * doubled).sum((1, 2)).abs()
    return (resultant / (power * doubled.abs()).sum((1, 2)).clamp_min(1e-300)).float()


def colour_share(fields: torch.Tensor) -> torch.Tensor:
    """Per field ``(N,)``: the share of its energy in the differences between its colour sub-layers."""
    fields = fields.double()
    chroma = fields - fields.mean(1, keepdim=True)
    return (chroma.pow(2).sum((1, 2, 3)) / fields.pow(2).sum((1, 2, 3)).clamp_min(1e-300)).float()


@dataclass(frozen=True)
class FieldShares:
    """Shares of fields that are localised, oriented and colour selective (see the module docstring)."""

    localised: float
    oriented: float
    colour_selective: float

    def as_dict(self) -> dict[str, float]:
        """The shares by name, rounded for reports."""
        return {key: round(value, 4) for key, value in asdict(self).items()}


def field_shares(fields: torch.Tensor) -> FieldShares:
    """Measure a set of receptive fields ``(N, 3, rows, cols)``."""
    return FieldShares(
        localised=float((localisation(fields) >= LOCALISED_SHARE).float().mean()),
        oriented=float((orientation_index(fields) >= ORIENTED_INDEX).float().mean()),
        colour_selective=float((colour_share(fields) >= COLOUR_SHARE).float().mean()),
    )


def active_share(code: torch.Tensor, tolerance: float = 0.0) -> float:
    """The share of (unit, image) activities above ``tolerance`` in absolute value."""
    return float((code.abs() > tolerance).float().mean())


def kurtosis(code: torch.Tensor) -> float:
    """Excess kurtosis of all activities of a code ``(B, units)``, each unit standardised on its own.

    Gaussian activities give 0; a sparse code (mostly silent, sometimes strong) a large positive value.
    Units that never vary are left out.
    """
    code = code.double()
    centred = code - code.mean(0)
    variance = centred.pow(2).mean(0)
    alive = variance > 1e-20
    if not alive.any():
        return float("nan")
    standard = centred[:, alive] / variance[alive].sqrt()
    return float(standard.pow(4).mean() - 3.0)
