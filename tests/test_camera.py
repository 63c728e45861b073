"""The simulated camera: the orange where the world says, the scene's layout, perspective, lighting, errors."""

import pytest
import torch

from dockbot.errors import DockbotError
from dockbot.runtime.eye import load_eye
from dockbot.world.camera import Camera, CameraConfig, image_position, image_to_view
from dockbot.world.docking import WorldConfig, sample_starts

WORLD = WorldConfig()
PLAIN = {"table_photo": None, "floor_photo": None, "table_colour": [0.5, 0.5, 0.5], "floor_colour": [0.3, 0.3, 0.3]}


def poses(count=200, seed=0):
    x, y, phi = sample_starts(WORLD, count, torch.Generator().manual_seed(seed))
    return x, y, phi + 0.3 * (torch.rand(count, generator=torch.Generator().manual_seed(seed + 1)) - 0.5)


@pytest.mark.parametrize("perspective", [0.0, 0.4])
def test_projection_round_trip(perspective):
    rows, cols = torch.rand(100) * 16, torch.rand(100) * 24
    fwd, lat = image_to_view(rows, cols, WORLD, perspective)
    back_col, back_row, _ = image_position(fwd, lat, WORLD, perspective)
    assert torch.allclose(back_col, cols, atol=1e-4) and torch.allclose(back_row, rows, atol=1e-4)
    if perspective == 0.0:  # straight down: the identity layout, lat > 0 on the image's left
        assert torch.allclose(fwd, 16 - rows) and torch.allclose(lat, 12 - cols)


@pytest.mark.parametrize("perspective", [0.0, 0.4])
def test_orange_is_where_the_world_says(perspective):
    camera = Camera(CameraConfig.from_mapping({**PLAIN, "perspective": perspective, "orange_highlight": 0.0}), WORLD)
    x, y, phi = poses()
    grey = Camera(CameraConfig.from_mapping({**PLAIN, "perspective": perspective, "orange_value": 0.0}), WORLD)
    orange = camera.render(x, y, phi) - grey.render(x, y, phi)  # the orange's own light, background removed
    mass = orange.abs().sum(1)
    cols, rows = torch.arange(24) + 0.5, torch.arange(16) + 0.5
    centre_col = (mass * cols).sum((1, 2)) / mass.sum((1, 2))
    centre_row = (mass * rows[:, None]).sum((1, 2)) / mass.sum((1, 2))
    col, row = camera.target_position(x, y, phi)
    inside = (col > 3) & (col < 21) & (row > 3) & (row < 13)
    assert inside.sum() > 50
    assert torch.hypot(centre_col - col, centre_row - row)[inside].max() < 0.25


def test_table_floor_and_edge_layout():
    camera = Camera(CameraConfig.from_mapping({**PLAIN, "orange_value": 0.0, "orange_radius": 0.3}), WORLD)
    image = camera.render(torch.tensor([8.0]), torch.tensor([0.0]), torch.tensor([0.0]))[0]
    # Facing the table from x = 8: rows whose floor point has x < 0 (fwd > 8, i.e. rows 0-7) show the table.
    assert torch.allclose(image[:, :7, 16:], torch.tensor(0.5)) and torch.allclose(image[:, 9:, 16:], torch.tensor(0.3))
    assert image[:, 7, 16:].mean() < 0.5  # the darker edge strip just behind the edge


def test_world_anchored_texture_moves_with_the_robot():
    camera = Camera(CameraConfig(), WORLD)
    first = camera.render(torch.tensor([10.0]), torch.tensor([0.0]), torch.tensor([0.0]))
    moved = camera.render(torch.tensor([9.0]), torch.tensor([0.0]), torch.tensor([0.0]))  # one px closer
    assert torch.allclose(moved[0, :, 1:5], first[0, :, :4], atol=1e-5)  # the scene comes one row down
    assert not torch.allclose(first, moved)


def test_lighting_and_noise_are_seeded():
    config = CameraConfig.from_mapping({"brightness": [0.5, 1.5], "gradient": 0.4, "noise": 0.05})
    camera = Camera(config, WORLD)
    x, y, phi = poses(8)
    one = camera.render(x, y, phi, torch.Generator().manual_seed(3))
    again = camera.render(x, y, phi, torch.Generator().manual_seed(3))
    other = camera.render(x, y, phi, torch.Generator().manual_seed(4))
    assert torch.equal(one, again) and not torch.equal(one, other) and one.min() >= 0 and one.max() <= 1
    with pytest.raises(ValueError, match="needs a generator"):
        camera.render(x, y, phi)


def test_eye_reads_the_rendered_orange_where_the_world_says(where_run):
    eye = load_eye(where_run)  # trained on plain grey photos with a hand-made what area
    camera = Camera(CameraConfig.from_mapping(PLAIN), WORLD)
    x, y, phi = poses()
    sighting = eye.see(camera.render(x, y, phi))
    col, row = camera.target_position(x, y, phi)
    inside = (col > 1) & (col < 23) & (row > 1) & (row < 15)
    assert sighting.found[inside].all()
    assert torch.hypot(sighting.col - col, sighting.row - row)[inside].max() <= 1.0


@pytest.mark.parametrize(
    "values, message",
    [({"perspective": 1.0}, "perspective must be in"), ({"brightness": [1.2, 0.8]}, "brightness must be"),
     ({"table_colour": [2, 0, 0]}, "table_colour must be"), ({"table_photo": "nope.png"}, "neither a bundled"),
     ({"zoom": 2}, "unknown camera key"), ({"distractors": -1}, "distractors must be >= 0"),
     ({"distractor_spread": 3.0}, "distractor_spread >=")],
)  # fmt: skip
def test_bad_camera_config_is_a_clear_error(values, message):
    with pytest.raises(DockbotError, match=message):
        Camera(CameraConfig.from_mapping(values), WORLD)


@pytest.mark.parametrize("floor_shape", [(9, 4), (5, 4), (9, 7), (5, 7)])  # the table's: (5, 7)
def test_each_surface_samples_its_own_texture_through_the_atlas_up_to_its_far_edges(floor_shape):
    import torch.nn.functional as F

    generator = torch.Generator().manual_seed(0)
    table, floor = torch.rand(3, 5, 7, generator=generator), torch.rand(3, *floor_shape, generator=generator)
    camera = Camera(CameraConfig(texture_contrast=1.0), WorldConfig(), table=table, floor=floor)

    def fold(coordinate, size):  # mirrored tiling into [0, size - 1]
        folded = coordinate % (2 * size - 2)
        return torch.where(folded > size - 1, 2 * size - 2 - folded, folded)

    def alone(texture, px, py):  # one texture sampled by itself (texels_per_pixel 2)
        _, height, width = texture.shape
        u, v = fold(py * 2.0, width) / (width - 1) * 2 - 1, fold(px * 2.0, height) / (height - 1) * 2 - 1
        grid = torch.stack([u, v], -1)
        return F.grid_sample(texture.expand(px.shape[0], -1, -1, -1), grid, mode="bilinear", align_corners=True)

    px = torch.cat([torch.rand(1, 6, 8, generator=generator) * 20 - 10, torch.full((1, 6, 8), -2.0)])  # -2: row 4
    py = torch.cat([torch.rand(1, 6, 8, generator=generator) * 20 - 10, torch.full((1, 6, 8), 3.0)])  # 3: col 6
    on_table = px < 0
    expected = torch.where(on_table[:, None], alone(camera.table, px, py), alone(camera.floor, px, py))
    assert torch.allclose(camera._sample(on_table, px, py), expected, atol=1e-6)
    assert torch.allclose(camera._sample(on_table, px, py)[1], camera.table[:, 4, 6, None, None].expand(3, 6, 8))


def test_distractors_are_seeded_world_anchored_and_clear_of_the_orange():
    x, y, phi = poses(50)
    plain = Camera(CameraConfig.from_mapping(PLAIN), WORLD)
    cluttered = Camera(CameraConfig.from_mapping({**PLAIN, "distractors": 8, "distractor_seed": 4}), WORLD)
    again = Camera(CameraConfig.from_mapping({**PLAIN, "distractors": 8, "distractor_seed": 4}), WORLD)
    other = Camera(CameraConfig.from_mapping({**PLAIN, "distractors": 8, "distractor_seed": 5}), WORLD)
    images = cluttered.render(x, y, phi)
    assert torch.equal(images, again.render(x, y, phi)) and not torch.equal(images, other.render(x, y, phi))
    assert torch.equal(Camera(CameraConfig.from_mapping({**PLAIN, "distractors": 0}), WORLD).render(x, y, phi),
                       plain.render(x, y, phi))  # fmt: skip
    assert not torch.equal(images, plain.render(x, y, phi))
    objects = cluttered.distractors
    assert (torch.hypot(objects.x, objects.y) - objects.half_long >= 4.0).all()  # clear of the target
    col, row = cluttered.target_position(x, y, phi)
    inside = (col > 3) & (col < 21) & (row > 3) & (row < 13)

    def around_the_orange(frames: torch.Tensor) -> list[torch.Tensor]:
        return [frames[i, :, int(row[i]) - 1 : int(row[i]) + 2, int(col[i]) - 1 : int(col[i]) + 2]
                for i in inside.nonzero().squeeze(1)]  # fmt: skip

    near, clean = around_the_orange(images), around_the_orange(plain.render(x, y, phi))
    assert all(
        torch.equal(a, b) for a, b in zip(near, clean, strict=True)
    )  # the orange and what is just around it are as without distractors
    moved = cluttered.render(x + 1.0, y, phi)  # the objects lie in the world: a step changes where they are seen
    assert not torch.equal(moved, images)
