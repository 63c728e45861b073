"""The orange compositor: where it paints, what it paints, and its config errors."""

import pytest
import torch

from dockbot.data.orange import OrangeCompositor, OrangeConfig, Oranges, hsv_to_rgb, paint_orange
from dockbot.errors import DockbotError


def test_hsv_to_rgb_known_colours():
    hue, one = torch.tensor([0.0, 120.0, 240.0, 30.0]), torch.ones(4)
    rgb = hsv_to_rgb(hue, one, one)
    expected = torch.tensor([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0.5, 0]], dtype=torch.float32)
    assert torch.allclose(rgb, expected)
    assert torch.allclose(hsv_to_rgb(hue, torch.zeros(4), 0.5 * one), torch.full((4, 3), 0.5))


def test_compositor_puts_the_orange_where_it_says():
    generator = torch.Generator().manual_seed(0)
    config = OrangeConfig.from_mapping({"shading": 0.0, "highlight": [0.0, 0.0], "absent_share": 0.0})
    compositor = OrangeCompositor(config)
    oranges = compositor.draw(200, 16, 24, generator)
    inside = (oranges.col > 3) & (oranges.col < 21) & (oranges.row > 3) & (oranges.row < 13)
    background = torch.zeros(200, 3, 16, 24)
    painted = paint_orange(background, oranges, config.shading)
    mass = painted[:, 0]  # flat disc on black: the red channel is the coverage times the colour
    cols, rows = torch.arange(24) + 0.5, torch.arange(16) + 0.5
    centre_col = (mass * cols).sum((1, 2)) / mass.sum((1, 2))
    centre_row = (mass * rows[:, None]).sum((1, 2)) / mass.sum((1, 2))
    assert torch.hypot(centre_col - oranges.col, centre_row - oranges.row)[inside].max() < 0.05
    area = mass.sum((1, 2)) / oranges.rgb[:, 0]
    assert torch.allclose(area[inside], torch.pi * oranges.radius[inside] ** 2, rtol=0.08)


def test_absent_oranges_leave_the_image_alone_and_looks_stay_in_range():
    generator = torch.Generator().manual_seed(1)
    crops = torch.rand(300, 3, 16, 24, generator=generator)
    images, oranges = OrangeCompositor(OrangeConfig())(crops, generator)
    assert torch.equal(images[~oranges.present], crops[~oranges.present])
    assert 0.1 < (~oranges.present).float().mean() < 0.3  # absent_share 0.2
    assert not torch.equal(images[oranges.present], crops[oranges.present])
    assert images.min() >= 0 and images.max() <= 1
    assert ((oranges.radius >= 1.4) & (oranges.radius <= 2.6)).all()
    assert ((oranges.col >= 0) & (oranges.col <= 24) & (oranges.row >= 0) & (oranges.row <= 16)).all()


def test_orange_is_orange():
    one = torch.ones(1)
    orange = Oranges(torch.tensor([12.0]), torch.tensor([8.0]), torch.tensor([2.5]), hsv_to_rgb(30 * one, one, one),
                     torch.zeros(1), torch.zeros(1), torch.tensor([True]))  # fmt: skip
    pixel = paint_orange(torch.zeros(1, 3, 16, 24), orange, shading=0.0)[0, :, 8, 12]
    assert torch.allclose(pixel, torch.tensor([1.0, 0.5, 0.0]))


@pytest.mark.parametrize(
    "values, message",
    [({"radius": [2.0, 1.0]}, "radius must be a"), ({"hue_deg": [10]}, "hue_deg must be of type list of 2 floats"),
     ({"absent_share": 1.0}, "absent_share"), ({"colour": 3}, "unknown where.orange key")],
)  # fmt: skip
def test_bad_orange_config_is_a_clear_error(values, message):
    with pytest.raises(DockbotError, match=message):
        OrangeConfig.from_mapping(values)


@pytest.mark.parametrize("largest_radius", [2.6, 9.0, 30.0])
def test_painting_in_windows_matches_painting_a_larger_canvas_cropped(largest_radius):
    # paint_orange shades only a window around each orange; on a canvas 12 px larger on every side, no
    # window meets a border, so the crop of it checks the windows near (and over) the small image's borders.
    # Centres on a 1/64 px grid move by 12 px exactly, so every pixel must come out the same to the bit.
    generator = torch.Generator().manual_seed(3)
    batch, height, width, pad = 64, 16, 24, 12
    oranges = Oranges(
        col=(torch.rand(batch, generator=generator) * (width + 6) - 3).mul(64).round().div(64),
        row=(torch.rand(batch, generator=generator) * (height + 6) - 3).mul(64).round().div(64),
        radius=0.3 + torch.rand(batch, generator=generator) * (largest_radius - 0.3),
        rgb=torch.rand(batch, 3, generator=generator),
        highlight=torch.rand(batch, generator=generator),
        light=torch.rand(batch, generator=generator) * 6.3,
        present=torch.rand(batch, generator=generator) < 0.8,
    )
    images = torch.rand(batch, 3, height, width, generator=generator)
    canvas = torch.rand(batch, 3, height + 2 * pad, width + 2 * pad, generator=generator)
    canvas[:, :, pad:-pad, pad:-pad] = images
    shifted = Oranges(**{**vars(oranges), "col": oranges.col + pad, "row": oranges.row + pad})
    painted = paint_orange(images, oranges, 0.5)
    assert torch.equal(painted, paint_orange(canvas, shifted, 0.5)[:, :, pad:-pad, pad:-pad])
    assert torch.equal(painted[~oranges.present], images[~oranges.present])
    assert not torch.equal(painted[oranges.present], images[oranges.present])


def test_painting_promotes_dtypes_and_survives_degenerate_oranges():
    images = torch.rand(2, 3, 16, 24, generator=torch.Generator().manual_seed(0))

    def oranges(radius: float, col: float = 10.0, dtype: torch.dtype = torch.float32) -> Oranges:
        def two(value: float) -> torch.Tensor:
            return torch.full((2,), value, dtype=dtype)

        return Oranges(two(col), two(8.0), two(radius), torch.full((2, 3), 0.8, dtype=dtype), two(0.3), two(1.0),
                       torch.tensor([True, False]))  # fmt: skip

    wide = paint_orange(images, oranges(2.0, dtype=torch.float64), 0.5)
    assert wide.dtype == torch.float64  # as images * (1 - alpha) + colour * alpha would give
    assert torch.allclose(wide.float(), paint_orange(images, oranges(2.0), 0.5), atol=1e-6)
    assert torch.equal(paint_orange(images, oranges(-3.0), 0.5), images)  # no pixel within a negative radius
    everywhere = paint_orange(images, oranges(float("inf")), 0.5)  # covers the whole image, like a huge one
    assert (everywhere[0] != images[0]).all() and torch.equal(everywhere[1], images[1])
    assert torch.isnan(paint_orange(images, oranges(2.0, col=float("nan")), 0.5)[0]).any()  # NaN in, NaN out
