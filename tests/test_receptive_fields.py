"""The receptive-field measures on fields whose answer is known."""

import math

import pytest
import torch

from dockbot.receptive_fields import colour_share, field_shares, kurtosis, localisation, orientation_index

ROWS, COLS = 16, 24
Y, X = torch.meshgrid(torch.arange(ROWS).float(), torch.arange(COLS).float(), indexing="ij")


def grey(pattern: torch.Tensor) -> torch.Tensor:
    return pattern.expand(3, ROWS, COLS)


def gabor(angle: float, sigma: float = 1.5, period: float = 4.0) -> torch.Tensor:
    along = (X - 12) * math.cos(angle) + (Y - 8) * math.sin(angle)
    return torch.exp(-((X - 12) ** 2 + (Y - 8) ** 2) / (2 * sigma**2)) * torch.cos(2 * math.pi * along / period)


def test_localised_oriented_and_colour_on_known_fields():
    blob = torch.exp(-((X - 5) ** 2 + (Y - 4) ** 2) / (2 * 1.2**2))
    wave = torch.cos(2 * math.pi * (X + Y) / 6)
    fields = torch.stack(
        [grey(gabor(0.0)), grey(gabor(1.0)), grey(blob), grey(wave), torch.stack([blob, -blob, 0 * blob])]
    )
    loc, ori, col = localisation(fields), orientation_index(fields), colour_share(fields)
    assert (loc[[0, 1, 2, 4]] > 0.9).all() and loc[3] < 0.1  # a plane wave fills the field
    assert (ori[[0, 1, 3]] > 0.6).all() and ori[2] < 0.05 and ori[4] < 0.05  # blobs are isotropic
    assert torch.allclose(col[:4], torch.zeros(4), atol=1e-6) and abs(col[4] - 1.0) < 1e-6
    shares = field_shares(fields)
    assert (shares.localised, shares.oriented, shares.colour_selective) == pytest.approx((0.8, 0.6, 0.2))


def test_single_channel_field_counts_as_colour():
    field = torch.zeros(1, 3, ROWS, COLS)
    field[0, 0] = gabor(0.5)
    assert abs(float(colour_share(field)) - 2 / 3) < 1e-6


def test_noise_is_neither_localised_nor_oriented():
    noise = torch.randn(200, 3, ROWS, COLS, generator=torch.Generator().manual_seed(0))
    shares = field_shares(noise)
    assert shares.localised == 0.0 and shares.oriented < 0.05 and shares.colour_selective > 0.95


def test_kurtosis_tells_sparse_from_gaussian():
    generator = torch.Generator().manual_seed(0)
    gaussian = torch.randn(20000, 4, generator=generator)
    sparse = gaussian * (torch.rand(20000, 4, generator=generator) < 0.05)
    assert abs(kurtosis(gaussian)) < 0.2 and kurtosis(sparse) > 20
