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
