"""The deep eye: the convolutional what hierarchy's local rules, and the where phase that trains it first."""

import copy
import json

import pytest
import torch
from conftest import compose_where, interrupt_at_call

from dockbot.checkpoint import load_checkpoint, save_checkpoint
from dockbot.errors import DockbotError
from dockbot.networks.hierarchy import INPUT_CENTRE, ConvHierarchy, kernel_weight_change
from dockbot.phases.where import targets, train_where
from dockbot.runtime.eye import load_eye

DEEP = ["where.network.what_input=deep"]


def tiny(rule: str = "local", feedback: str = "readout", channels=(3, 4), readout_kernel: int = 1) -> ConvHierarchy:
    return ConvHierarchy(channels, rule=rule, feedback=feedback, readout_kernel=readout_kernel,
                         generator=torch.Generator().manual_seed(1))  # fmt: skip


def batch(seed: int = 0, size: int = 6):
    generator = torch.Generator().manual_seed(seed)
    images = torch.rand(size, 3, 8, 10, generator=generator)
    target = torch.rand(size, 8, 10, generator=generator)
    return images, target


@pytest.mark.parametrize("readout_kernel", [1, 3])
def test_explicit_changes_are_the_gradients_of_a_layers_own_read_out_error(readout_kernel):
    """The kernel and read-out changes equal autograd's gradients of 0.5 mean (y_l - p)^2 with the input fixed."""
    net = tiny(readout_kernel=readout_kernel)
    with torch.no_grad():  # a read-out that is not zero, so the layer's own error reaches its kernel
        net.readouts[0].normal_(generator=torch.Generator().manual_seed(2))
    images, target = batch()
    inputs = (images - INPUT_CENTRE).requires_grad_(False)
    weight = net.weights[0].detach().clone().requires_grad_(True)
    readout = net.readouts[0].detach().clone().requires_grad_(True)
    drive = torch.nn.functional.conv2d(inputs, weight, net.biases[0], padding=1)
    activity = drive.clamp_min(0.0)
    output = torch.nn.functional.conv2d(activity, readout, net.readout_biases[0], padding=readout_kernel // 2)
    error = output - target[:, None]
    (0.5 * error.pow(2).mean()).backward()
    with torch.no_grad():
        signal = net.readout_feedback(0, error) * (drive > 0)
        assert torch.allclose(kernel_weight_change(inputs, signal, weight.shape), weight.grad, atol=1e-6)
        assert torch.allclose(kernel_weight_change(activity, error, readout.shape), readout.grad, atol=1e-7)


def changes_of_the_first_layer(rule: str, feedback: str = "readout") -> list[torch.Tensor]:
    """The first layer's change in a second step, after one common step, with the second layer's kernel x1 and x3."""
    images, target = batch()
    trained = tiny(rule, feedback)
    trained.learn(images, target, 1e-2)  # the read-outs are no longer zero
    changes = []
    for scale in (1.0, 3.0):
        net = copy.deepcopy(trained)
        with torch.no_grad():
            net.weights[1].mul_(scale)
        before = net.weights[0].clone()
        net.learn(images, target, 1e-2)
        changes.append(net.weights[0] - before)
    return changes


@pytest.mark.parametrize("feedback", ["readout", "random"])
def test_a_layers_local_change_does_not_depend_on_the_layers_above(feedback):
    first, second = changes_of_the_first_layer("local", feedback)
    assert torch.equal(first, second)


@pytest.mark.parametrize("rule", ["dfa", "backprop"])
def test_the_top_error_reaches_the_first_layer_under_dfa_and_backprop(rule):
    first, second = changes_of_the_first_layer(rule)
    assert not torch.allclose(first, second)


def test_forward_never_changes_a_weight():
    net = tiny()
    before = {k: v.clone() for k, v in net.state_dict().items()}
    net(batch()[0])
    assert all(torch.equal(before[k], v) for k, v in net.state_dict().items())


def orange_scenes(generator: torch.Generator, size: int = 32):
    """Grey scenes with an orange square at a random place (half of them), and a blue one elsewhere."""
    from dockbot.data.orange import Oranges

    images = torch.full((size, 3, 8, 10), 0.4)
    orange, blue = torch.tensor([1.0, 0.5, 0.1])[:, None, None], torch.tensor([0.1, 0.3, 0.9])[:, None, None]
    col = torch.randint(1, 9, (size,), generator=generator)
    row = torch.randint(1, 7, (size,), generator=generator)
    present = torch.rand(size, generator=generator) < 0.5
    for i in range(size):
        if present[i]:
            images[i, :, row[i] - 1 : row[i] + 1, col[i] - 1 : col[i] + 1] = orange
        other_row, other_col = (row[i] + 4) % 7, (col[i] + 5) % 9
        images[i, :, other_row : other_row + 2, other_col : other_col + 2] = blue
    none = torch.zeros(size)
    oranges = Oranges(col.float(), row.float(), none + 1, torch.zeros(size, 3), none, none, present)
    return images, targets(oranges, (8, 10), 1.0)


@pytest.mark.parametrize("rule", ["local", "dfa", "backprop"])
def test_every_rule_learns_to_mark_the_orange(rule):
    net = tiny(rule, channels=(6, 6))
    generator = torch.Generator().manual_seed(3)
    test_images, test_target = orange_scenes(torch.Generator().manual_seed(99), 64)
    untrained = float((net(test_images).reshape(test_target.shape) - test_target).pow(2).mean())
    for _ in range(300):
        net.learn(*orange_scenes(generator), 1e-2)
    trained = float((net(test_images).reshape(test_target.shape) - test_target).pow(2).mean())
    assert trained < 0.5 * untrained


def test_bad_rules_and_shapes_are_refused():
    with pytest.raises(ValueError, match="rule must be one of"):
        ConvHierarchy(rule="hebb")
    for kernels in ({"kernel": 2}, {"readout_kernel": 2}):
        with pytest.raises(ValueError, match="kernels odd"):
            ConvHierarchy(**kernels)


def test_a_state_with_1x1_read_outs_as_matrices_loads_as_kernels():
    """Checkpoints of earlier versions hold each 1x1 read-out as (1, C), and their rate moments so too."""
    trained = tiny()
    trained.learn(*batch(), 1e-2)
    state = {k: v[:, :, 0, 0] if k.startswith("readouts.") else v for k, v in trained.state_dict().items()}
    extra = trained.extra_state()
    extra["moments"]["r0"] = [m[:, :, 0, 0] for m in extra["moments"]["r0"]]
    net = tiny()
    net.load_state_dict(state)
    net.load_extra_state(extra)
    assert torch.equal(net.readouts[0], trained.readouts[0])
    net.learn(*batch(1), 1e-2)
    trained.learn(*batch(1), 1e-2)
    assert torch.equal(net.readouts[0], trained.readouts[0])


@pytest.fixture(scope="module")
def deep_run(pixel_vision_run, tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("deep_where_run")
    train_where(compose_where(pixel_vision_run, *DEEP), run_dir)
    return run_dir


def test_deep_run_trains_the_hierarchy_first_and_leaves_a_whole_eye(deep_run):
    summary = json.loads((deep_run / "eval.json").read_text())
    assert summary["hierarchy_steps"] == 60 and summary["steps"] == 260  # the hierarchy's, then 200 associator
    eye = load_eye(deep_run)
    assert eye.hierarchy is not None and eye.hierarchy.channels == (4, 4)
    state = load_checkpoint(deep_run, "where")["state"]
    assert torch.equal(eye.hierarchy.weights[0], state["hierarchy"]["weights.0"])
    assert eye.associator.what_units == 16 * 24  # the associator reads the top read-out, a map of the where area
    images = torch.full((4, 3, 16, 24), 0.4)
    assert eye.see(images).col.shape == (4,)


@pytest.mark.parametrize("stop_at", [30, 100])  # inside the hierarchy's steps, inside the associator's
def test_deep_run_resumes_exactly_after_ctrl_c(deep_run, pixel_vision_run, tmp_path, monkeypatch, stop_at):
    from dockbot.networks.associator import Associator
    from dockbot.networks.hierarchy import ConvHierarchy as Hierarchy

    if stop_at < 60:
        interrupt_at_call(monkeypatch, Hierarchy, "learn", stop_at)
    else:
        interrupt_at_call(monkeypatch, Associator, "learn", stop_at - 60)
    with pytest.raises(SystemExit):
        train_where(compose_where(pixel_vision_run, *DEEP), tmp_path / "a")
    monkeypatch.undo()
    assert load_checkpoint(tmp_path / "a", "where")["state"]["counters"]["steps"] == stop_at
    train_where(compose_where(pixel_vision_run, *DEEP, f"resume={tmp_path / 'a'}"), tmp_path / "b")
    resumed = load_checkpoint(tmp_path / "b", "where")["state"]
    straight = load_checkpoint(deep_run, "where")["state"]
    for key in ("hierarchy", "associator"):
        assert all(torch.equal(resumed[key][k], straight[key][k]) for k in straight[key])
    assert resumed["threshold"] == straight["threshold"]


def test_deep_checkpoint_without_its_hierarchy_is_a_clear_error(deep_run, tmp_path):
    payload = load_checkpoint(deep_run, "where")
    payload["state"].pop("hierarchy")
    save_checkpoint(tmp_path / "broken.pt", "where", payload["config"], payload["state"])
    with pytest.raises(DockbotError, match="does not match its config"):
        load_eye(tmp_path / "broken.pt")


def test_a_checkpoint_from_before_read_out_kernels_loads_with_1x1_read_outs(deep_run, tmp_path):
    payload = load_checkpoint(deep_run, "where")
    payload["config"]["where"]["hierarchy"].pop("readout_kernel")
    state = payload["state"]["hierarchy"]
    for key in [k for k in state if k.startswith("readouts.")]:
        state[key] = state[key][:, :, 1, 1]  # as such a checkpoint holds a 1x1 read-out: (1, C)
    save_checkpoint(tmp_path / "old.pt", "where", payload["config"], payload["state"])
    eye = load_eye(tmp_path / "old.pt")
    assert eye.hierarchy.readout_kernel == 1 and eye.hierarchy.readouts[0].shape[-2:] == (1, 1)
    assert torch.equal(eye.hierarchy.readouts[-1][:, :, 0, 0], state[f"readouts.{eye.hierarchy.depth - 1}"])


def test_bad_hierarchy_options_are_clear_errors(pixel_vision_run, tmp_path):
    for override, message in (("where.hierarchy.rule=hebb", "where.hierarchy.rule must be one of"),
                              ("where.hierarchy.kernel=4", "kernel and readout_kernel odd"),
                              ("where.hierarchy.readout_kernel=2", "kernel and readout_kernel odd"),
                              ("where.hierarchy.channels=[]", "non-empty list")):  # fmt: skip
        with pytest.raises(DockbotError, match=message):
            train_where(compose_where(pixel_vision_run, *DEEP, override), tmp_path / override.split("=")[0])
