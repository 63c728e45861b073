import math

import pytest
import torch

from dockbot.perception import PerceptConfig, PerceptEncoder, heading_code, where_code
from dockbot.world.docking import WorldConfig


def test_where_code_peak_is_at_the_perceived_target():
    # fwd = 3.5 rows above the lower edge, lat = -4.5: the pixel centred there is row 16 - 3.5 - 0.5, col 7
    p = where_code(torch.tensor([3.5]), torch.tensor([-4.5]), 24, 16, 1.0)
    assert p.shape == (1, 16, 24)
    row, col = divmod(int(p.flatten().argmax()), 24)
    assert (row, col) == (12, 7)
    assert float(p.max()) == pytest.approx(1.0)
    assert float(p[0, 12, 8]) == pytest.approx(math.exp(-0.5), rel=1e-5)


def test_heading_code_is_a_population_code():
    centres = PerceptConfig().heading_centres()
    assert torch.rad2deg(centres).tolist() == pytest.approx([-45, -30, -15, 0, 15, 30, 45], abs=1e-4)
    phi = heading_code(torch.tensor([math.radians(15)]), centres, 15.0)
    assert int(phi.argmax()) == 4 and float(phi[0, 4]) == pytest.approx(1.0)
    assert float(phi[0, 3]) == pytest.approx(math.exp(-0.5), rel=1e-5)


def test_perceptual_state_is_p_times_phi():
    encoder = PerceptEncoder(WorldConfig(), PerceptConfig())
    x, y, phi = torch.tensor([6.0, 3.0]), torch.tensor([2.0, -1.0]), torch.tensor([0.3, -0.1])
    f = encoder.from_pose(x, y, phi)
    assert f.shape == (2, 7 * 16 * 24) and encoder.shape == (7, 16, 24)
    p = encoder.where_from_pose(x, y, phi)
    heading = heading_code(phi, encoder.centres, 15.0)
    assert torch.allclose(f.view(2, 7, 16, 24), heading[:, :, None, None] * p[:, None])


def test_codes_from_view_are_the_where_and_heading_codes():
    """The fused path (one product and one exponential) gives the Gaussians of where_code and heading_code."""
    percept = PerceptConfig(where_sigma=1.3, heading_cells=21, heading_min_deg=-57.3, heading_max_deg=57.3,
                            heading_sigma_deg=5.73)  # fmt: skip
    encoder = PerceptEncoder(WorldConfig(), percept)
    generator = torch.Generator().manual_seed(0)
    fwd, lat = 18 * torch.rand(300, generator=generator) - 1, 28 * torch.rand(300, generator=generator) - 14
    phi, offset = 2 * torch.rand(300, generator=generator) - 1, 0.3 * torch.randn(300, 2, generator=generator)
    from dockbot.compute import matmul_precision, set_matmul_precision

    before = matmul_precision()
    try:  # the codes are as exact with bfloat16 matrix products (the main job's setting on most CPUs)
        set_matmul_precision("bf16")
        where, heading = encoder.codes_from_view(fwd, lat, phi, offset)
    finally:
        set_matmul_precision(before)
    expected = where_code(fwd + offset[:, 0], lat + offset[:, 1], 24, 16, 1.3)
    assert torch.allclose(where, expected, rtol=1e-4, atol=1e-7)
    assert torch.allclose(heading, heading_code(phi, encoder.centres, 5.73), rtol=1e-4, atol=1e-7)
    assert torch.equal(where == 0, expected == 0) or (where - expected).abs().max() < 1e-11  # tails cut alike


def test_gaussian_tails_are_zero_never_subnormal():
    from dockbot.perception import TAIL_CUTOFF, gaussian

    distance = torch.linspace(0, 40, 4001)
    value = gaussian(distance, 1.0)
    exact = torch.exp(-(distance.double() ** 2) / 2)
    kept = exact >= 2 * TAIL_CUTOFF
    assert torch.allclose(value[kept].double(), exact[kept], rtol=1e-5)
    assert not value[exact < TAIL_CUTOFF / 2].any()
    assert not ((value > 0) & (value < torch.finfo(torch.float32).tiny)).any()
