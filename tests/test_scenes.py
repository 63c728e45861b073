"""The where phase's scene mix: seeded, the orange where its record says, hard negatives away from it."""

import pytest
import torch

from dockbot.data.orange import OrangeCompositor, OrangeConfig, Oranges
from dockbot.data.photos import PhotoSet
from dockbot.data.scenes import SceneConfig, SceneMix, dead_leaves, paint_negatives, shuffle_colours
from dockbot.errors import DockbotError
from dockbot.world.docking import WorldConfig

WORLD = WorldConfig()
GREY = PhotoSet([torch.full((3, 40, 60), 0.5), torch.full((3, 48, 64), 0.3)], ["a", "b"], 16, 24)
ONLY = {"leaves_share": 0.0, "camera_share": 0.0, "photo_scales": [1.0], "flip": False, "colour_shuffle": 0.0,
        "negatives_share": 0.0, "gain": [1.0, 1.0], "gradient": 0.0, "noise": 0.0}  # fmt: skip
# A matte orange of fixed size that the tests can find by its colour.
ORANGE = OrangeConfig.from_mapping({"radius": [2.0, 2.0], "highlight": [0.0, 0.0], "shading": 0.0})


def saturation(images):
    return images.amax(1) - images.amin(1)  # 0 on grey, high on the orange


def test_scenes_are_seeded_and_in_range():
    mix = SceneMix(SceneConfig(), GREY, OrangeCompositor(OrangeConfig()), WORLD)
    a, oranges = mix(64, torch.Generator().manual_seed(3))
    b, _ = mix(64, torch.Generator().manual_seed(3))
    assert torch.equal(a, b) and a.shape == (64, 3, 16, 24) and a.min() >= 0 and a.max() <= 1
    assert not torch.equal(a, mix(64, torch.Generator().manual_seed(4))[0])
    assert 0.6 < oranges.present.float().mean() < 0.95  # absent_share 0.2


@pytest.mark.parametrize("source", ["photos", "camera"])
def test_the_orange_is_where_its_record_says(source):
    config = SceneConfig.from_mapping({**ONLY, "camera_share": 1.0 if source == "camera" else 0.0})
    mix = SceneMix(config, GREY, OrangeCompositor(ORANGE), WORLD)
    images, oranges = mix(200, torch.Generator().manual_seed(0), absent_share=0.3)
    coloured = saturation(images) > 0.4  # the camera's table tint is 0.25
    assert not coloured[~oranges.present].any()  # grey textures: nothing but the orange has colour
    inside = oranges.present & (oranges.col > 3) & (oranges.col < 21) & (oranges.row > 3) & (oranges.row < 13)
    cols = torch.arange(24) + 0.5
    rows = torch.arange(16)[:, None] + 0.5
    for i in inside.nonzero().flatten().tolist():
        weight = coloured[i].float()
        centre = ((weight * cols).sum() / weight.sum(), (weight * rows).sum() / weight.sum())
        assert abs(centre[0] - oranges.col[i]) < 0.5 and abs(centre[1] - oranges.row[i]) < 0.5


def test_hard_negatives_stay_off_the_orange():
    batch = 300
    generator = torch.Generator().manual_seed(1)
    oranges = OrangeCompositor(ORANGE).draw(batch, 16, 24, generator, absent_share=0.0)
    grey = torch.full((batch, 3, 16, 24), 0.5)
    painted = paint_negatives(grey, oranges, 1.0, (18.0, 36.0), generator)
    changed = (painted - grey).abs().amax(1) > 1e-4
    assert changed.flatten(1).any(1).float().mean() > 0.9  # nearly every image got a negative
    cols, rows = torch.arange(24) + 0.5, torch.arange(16)[:, None] + 0.5
    near = (
        torch.hypot(cols - oranges.col[:, None, None], rows - oranges.row[:, None, None])
        < oranges.radius[:, None, None] + 1
    )
    small = changed.flatten(1).sum(1) < 60  # not an edge's half-plane or a big blob, which may lie under the orange
    assert small.sum() > 100 and not (changed & near)[small].any()


def test_dead_leaves_take_their_colours_from_the_palette():
    palette = torch.tensor([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    images = dead_leaves(20, 16, 24, palette, torch.Generator().manual_seed(0))
    assert torch.allclose(images[:, 1], torch.zeros(20, 16, 24))  # no green in any blend of red and blue
    assert torch.allclose(images[:, 0] + images[:, 2], torch.ones(20, 16, 24), atol=1e-5)
    assert (images[:, 0] > 0.99).any() and (images[:, 2] > 0.99).any()


def test_colour_shuffle_keeps_what_it_does_not_choose():
    images = torch.rand(10, 3, 16, 24, generator=torch.Generator().manual_seed(0))
    assert torch.equal(shuffle_colours(images, 0.0, torch.Generator().manual_seed(1)), images)
    shuffled = shuffle_colours(images, 1.0, torch.Generator().manual_seed(1))
    assert not torch.allclose(shuffled, images) and shuffled.min() >= 0 and shuffled.max() <= 1


@pytest.mark.parametrize(
    ("values", "message"),
    [({"leaves_share": 0.7, "camera_share": 0.5}, "at most 1"), ({"photo_scales": []}, "photo_scales"),
     ({"gain": [1.2, 1.0]}, "gain"), ({"max_tilt": 1.0}, "max_tilt"), ({"shares": 1}, "unknown where.scenes key")],
)  # fmt: skip
def test_scene_config_errors(values, message):
    with pytest.raises(DockbotError, match=message):
        SceneConfig.from_mapping(values)


def test_scenes_need_crops_of_the_visual_field():
    with pytest.raises(DockbotError, match="not the world's visual field"):
        SceneMix(SceneConfig(), PhotoSet([torch.zeros(3, 40, 60)], ["a"], 8, 8), OrangeCompositor(ORANGE), WORLD)


def test_oranges_record_is_unchanged_by_negatives():
    oranges = Oranges(*(torch.zeros(2) for _ in range(3)), torch.zeros(2, 3), torch.zeros(2), torch.zeros(2),
                      torch.ones(2, dtype=torch.bool))  # fmt: skip
    before = oranges.col.clone()
    paint_negatives(torch.zeros(2, 3, 16, 24), oranges, 1.0, (18.0, 36.0), torch.Generator().manual_seed(0))
    assert torch.equal(oranges.col, before)


def test_plain_scenes_are_plain_crops_with_oranges():
    """where=plain draws what the where phase drew before the mix: crops, then oranges, nothing else."""
    compositor = OrangeCompositor(OrangeConfig())
    images, oranges = SceneMix(SceneConfig.from_mapping(ONLY), GREY, compositor, WORLD)(
        50, torch.Generator().manual_seed(7)
    )
    generator = torch.Generator().manual_seed(7)
    expected, expected_oranges = compositor(GREY.crops(50, generator), generator)
    assert torch.equal(images, expected) and torch.equal(oranges.col, expected_oranges.col)
