"""Preprocessing of camera-sized images: the centring modes, the fitted whitening and the fields it implies."""

import pytest
import torch

from dockbot.data.preprocess import PreprocessConfig, Preprocessor
from dockbot.errors import DockbotError

SHAPE = (3, 4, 5)


def plain(center: str) -> Preprocessor:
    """A preprocessor that only centres (no whitening, no contrast scale)."""
    return Preprocessor(PreprocessConfig(center=center, whiten="none", contrast="none"), SHAPE)


def test_channels_removes_the_colour_cast_and_keeps_local_contrast():
    images = torch.rand(6, *SHAPE, generator=torch.Generator().manual_seed(0))
    out = plain("channels")(images).reshape(6, *SHAPE)
    assert torch.allclose(out.mean((2, 3)), torch.zeros(6, 3), atol=1e-6)  # each channel's mean is gone
    # differences between pixels of one channel are what they were
    assert torch.allclose(out[:, :, 1:] - out[:, :, :-1], images[:, :, 1:] - images[:, :, :-1], atol=1e-6)
    cast = torch.tensor([0.9, 0.5, 0.1]).view(1, 3, 1, 1).expand(1, *SHAPE)  # a uniformly orange image
    assert torch.allclose(plain("channels")(cast), torch.zeros(1, 60), atol=1e-6)


def test_crop_keeps_the_colour_cast_and_none_keeps_everything():
    cast = torch.tensor([0.9, 0.5, 0.1]).view(1, 3, 1, 1).expand(1, *SHAPE)
    out = plain("crop")(cast).reshape(1, *SHAPE)
    assert torch.allclose(out.mean(), torch.zeros(()), atol=1e-6)
    assert torch.allclose(out[0, :, 0, 0], torch.tensor([0.4, 0.0, -0.4]), atol=1e-6)  # the cast stays
    assert torch.equal(plain("none")(cast), cast.reshape(1, -1))


@pytest.mark.parametrize("center", ["channels", "crop"])
def test_whitened_drive_equals_the_field_on_the_centred_image(center):
    pre = Preprocessor(PreprocessConfig(center=center, contrast="none", zca_epsilon=0.1), SHAPE)
    pre.fit(torch.rand(400, *SHAPE, generator=torch.Generator().manual_seed(1)))
    images = torch.rand(3, *SHAPE, generator=torch.Generator().manual_seed(2))
    weight = torch.randn(2, 60, generator=torch.Generator().manual_seed(3))
    centred = plain(center)(images)
    fields = pre.receptive_fields(weight).reshape(2, -1)
    assert torch.allclose(pre(images) @ weight.T, centred @ fields.T, atol=1e-4)


def test_unknown_centring_is_a_clear_error():
    with pytest.raises(DockbotError, match="vision.preprocess.center must be one of"):
        PreprocessConfig.from_mapping({"center": "pixels"})
