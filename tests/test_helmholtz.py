"""The wake-sleep network: shapes, which weights each phase changes, and each rule against its formula."""

import pytest
import torch

from dockbot.compute import set_matmul_precision
from dockbot.networks.helmholtz import (
    SPARSE_SHARE,
    WakeSleep,
    firing_shares,
    hard_threshold,
    relaxation_step,
    shifted_relu,
    sleep_weight_change,
    sparse_enough,
    sparse_random_code,
    threshold_change,
    topographic_kernel,
    wake_weight_change,
)


def tiny(**kwargs) -> WakeSleep:
    """A 2x3 sheet over 6 inputs, with random recognition weights (a new network's W^bu is all zero)."""
    net = WakeSleep(6, (2, 3), generator=torch.Generator().manual_seed(1), **kwargs)
    net.w_bu.copy_(torch.randn(6, 6, generator=torch.Generator().manual_seed(2)))
    return net


def test_shapes_and_inference_leaves_weights_alone():
    net = WakeSleep(30, (4, 5), threshold=0.01, generator=torch.Generator().manual_seed(0))
    net.w_bu.copy_(torch.randn(20, 30))
    before = {k: v.clone() for k, v in net.state_dict().items()}
    images = torch.randn(7, 30)
    assert net.recognise(images).shape == (7, 20) and net.reconstruct(images).shape == (7, 30)
    assert net.recognise(images).any()  # real codes, not all silent
    assert net.w_bu.shape == (20, 30) and net.w_td.shape == (30, 20)
    assert net.imagine(net.draw_dream(3, torch.Generator())).shape == (3, 30)
    assert all(torch.equal(before[k], v) for k, v in net.state_dict().items())
    assert not any(p.requires_grad for p in net.parameters())  # only local rules change them


def test_new_network_recognises_nothing_yet():
    net = WakeSleep(6, (2, 3))
    assert torch.equal(net.w_bu, torch.zeros(6, 6)) and torch.allclose(net.w_td.norm(dim=0), torch.ones(6))
    assert not net.recognise(torch.randn(3, 6)).any()


def test_wake_changes_only_td_by_its_formula():
    net = tiny(threshold=0.2, td_column_norm=None)
    images = torch.randn(4, 6)
    w_bu, w_td = net.w_bu.clone(), net.w_td.clone()
    drive = images @ w_bu.T
    code = drive * (drive > 0.2)
    assert 0 < (code > 0).sum() < code.numel()  # the hand case has silent and active units
    expected = w_td + 0.3 * (images - code @ w_td.T).T @ code / 4
    net.wake(images, rate=0.3)
    assert torch.equal(net.w_bu, w_bu)
    assert torch.allclose(net.w_td, expected, atol=1e-6)


def test_wake_relaxation_explains_away_by_its_formula():
    net = tiny(threshold=0.2, td_column_norm=None, wake_relaxation_steps=2, wake_relaxation_rate=0.5)
    images = torch.randn(4, 6, generator=torch.Generator().manual_seed(3))
    w_bu, w_td = net.w_bu.clone(), net.w_td.clone()
    code = hard_threshold(images @ w_bu.T, 0.2)
    for _ in range(2):
        code = hard_threshold(code + 0.5 * (images - code @ w_td.T) @ w_bu.T, 0.2)
    assert not torch.equal(code, net.recognise(images))  # the steps do change the code in this case
    assert torch.allclose(net.infer(images), code, atol=1e-6)
    drive = images @ w_bu.T
    assert torch.equal(relaxation_step(code, drive, 0.5, torch.relu), torch.relu(code + 0.5 * drive))
    expected = w_td + 0.3 * (images - code @ w_td.T).T @ code / 4
    net.wake(images, rate=0.3)
    assert torch.equal(net.w_bu, w_bu)
    assert torch.allclose(net.w_td, expected, atol=1e-6)
    plain = tiny()
    assert torch.equal(plain.infer(images), plain.recognise(images))  # no steps: the feed-forward code


def test_sleep_changes_only_bu_by_its_formula():
    net = tiny(transfer="shifted_relu", threshold=0.1, code_active_share=0.5, code_amplitude=1.0, sleep_noise=0.0)
    w_bu, w_td = net.w_bu.clone(), net.w_td.clone()
    code = net.sample_code(5, torch.Generator().manual_seed(9))
    image = code @ w_td.T
    reconstruction = shifted_relu(image @ w_bu.T, 0.1)
    expected = w_bu + 0.2 * (code - reconstruction).T @ image / 5
    threshold = net.threshold.clone()
    net.sleep(5, rate=0.2, generator=torch.Generator().manual_seed(9))
    assert torch.equal(net.w_td, w_td) and torch.equal(net.threshold, threshold)
    assert torch.allclose(net.w_bu, expected, atol=1e-6)


def test_sleep_noise_is_the_generative_models_pixel_noise():
    net = tiny(sleep_noise=3.0)
    w_bu, w_td = net.w_bu.clone(), net.w_td.clone()
    generator = torch.Generator().manual_seed(4)
    code = net.sample_code(5, generator)
    image = code @ w_td.T + torch.randn(5, 6, generator=generator) * 3.0 / 6**0.5
    drive = image @ w_bu.T
    expected = w_bu + 0.2 * (code - drive * (drive > 0.1)).T @ image / 5
    net.sleep(5, rate=0.2, generator=torch.Generator().manual_seed(4))
    assert torch.allclose(net.w_bu, expected, atol=1e-6)


def test_rules_on_a_hand_case():
    image, reconstruction, code = (
        torch.tensor([[1.0, 2.0]]),
        torch.tensor([[0.5, 2.5]]),
        torch.tensor([[2.0, 0.0, 1.0]]),
    )
    assert torch.equal(wake_weight_change(image - reconstruction, code), torch.tensor([[1.0, 0, 0.5], [-1.0, 0, -0.5]]))
    assert torch.equal(sleep_weight_change(code - code * 0.5, image), torch.tensor([[1.0, 2.0], [0, 0], [0.5, 1.0]]))
    assert torch.equal(shifted_relu(torch.tensor([0.5, 1.5, -1.0]), 1.0), torch.tensor([0, 0.5, 0]))
    assert torch.equal(hard_threshold(torch.tensor([0.5, 1.5, -1.0]), 1.0), torch.tensor([0, 1.5, 0]))


def test_rules_added_in_place_equal_the_changes_times_the_rate():
    generator = torch.Generator().manual_seed(3)
    image, reconstruction = torch.randn(8, 6, generator=generator), torch.randn(8, 6, generator=generator)
    code, code_rec = torch.rand(8, 4, generator=generator), torch.rand(8, 4, generator=generator)
    w_td, w_bu = torch.randn(6, 4, generator=generator), torch.randn(4, 6, generator=generator)
    expected_td = w_td + 0.3 * wake_weight_change(image - reconstruction, code)
    expected_bu = w_bu + 0.7 * sleep_weight_change(code - code_rec, image)
    assert wake_weight_change(image - reconstruction, code, out=w_td, rate=0.3) is w_td
    assert sleep_weight_change(code - code_rec, image, out=w_bu, rate=0.7) is w_bu
    assert torch.allclose(w_td, expected_td, atol=1e-6) and torch.allclose(w_bu, expected_bu, atol=1e-6)


def test_sparse_codes_multiply_through_their_nonzeros_with_the_same_results():
    generator = torch.Generator().manual_seed(5)
    code = sparse_random_code(50, 64, 0.04, 0.2, generator)
    dense = torch.rand(50, 64, generator=generator)
    error, image = torch.randn(50, 96, generator=generator), torch.randn(50, 96, generator=generator)
    net = WakeSleep(96, (8, 8), generator=generator)
    set_matmul_precision("ieee")
    assert 0 < int(code.count_nonzero()) <= SPARSE_SHARE * code.numel() and sparse_enough(code)
    assert not sparse_enough(dense)
    set_matmul_precision("bf16")
    assert not sparse_enough(code)  # bfloat16 products are dense: they are fast enough
    set_matmul_precision("ieee")
    assert torch.allclose(net.generate(code), code @ net.w_td.T, atol=1e-5)
    for some_code in (code, dense):  # the wake image error, sparse and dense, as the subtraction it replaces
        assert torch.allclose(net.image_error(image, some_code), image - net.generate(some_code), atol=1e-6)
    assert torch.allclose(wake_weight_change(error, code), error.T @ code / 50, atol=1e-6)
    assert torch.allclose(sleep_weight_change(code, image), code.T @ image / 50, atol=1e-6)
    w_td, w_bu = net.w_td.clone(), torch.randn(64, 96, generator=generator)
    expected_td, expected_bu = w_td + 0.3 * error.T @ code / 50, w_bu + 0.7 * code.T @ image / 50
    assert wake_weight_change(error, code, out=w_td, rate=0.3) is w_td  # W^td's own column-major layout
    assert sleep_weight_change(code, image, out=w_bu, rate=0.7) is w_bu
    assert torch.allclose(w_td, expected_td, atol=1e-6) and torch.allclose(w_bu, expected_bu, atol=1e-6)


def trained_a_little() -> tuple[WakeSleep, torch.Tensor, torch.Generator]:
    """A 6x6 sheet over 48 inputs after 30 wake-sleep steps, its images, and the dreams' generator."""
    net = WakeSleep(48, (6, 6), threshold=0.05, generator=torch.Generator().manual_seed(0))
    generator = torch.Generator().manual_seed(1)
    images = torch.randn(40, 48, generator=generator) / 7
    for _ in range(30):
        net.wake_sleep(images, net.draw_dream(40, generator), 2.0, 2.0, 0.01)
    return net, images, generator


def test_wake_sleep_is_a_wake_and_a_sleep_phase_on_the_same_weights():
    from concurrent.futures import ThreadPoolExecutor

    net, images, generator = trained_a_little()
    dream = net.draw_dream(40, generator)
    wake_first, sleep_first = WakeSleep(48, (6, 6)), WakeSleep(48, (6, 6))
    wake_first.load_state_dict(net.state_dict())
    sleep_first.load_state_dict(net.state_dict())
    wake = wake_first.wake(images, 2.0, 0.01)
    sleep = sleep_first.sleep_on(dream, 3.0)  # on the weights before the wake phase changed W^td
    together = WakeSleep(48, (6, 6))
    together.load_state_dict(net.state_dict())
    assert together.wake_sleep(images, dream, 2.0, 3.0, 0.01) == (wake, sleep)
    assert torch.equal(together.w_td, wake_first.w_td) and torch.equal(together.threshold, wake_first.threshold)
    assert torch.equal(together.w_bu, sleep_first.w_bu) and not torch.equal(together.w_bu, net.w_bu)
    with ThreadPoolExecutor(1) as beside:  # the sleep phase on its own thread: the same, to the bit
        assert net.wake_sleep(images, dream, 2.0, 3.0, 0.01, beside) == (wake, sleep)
    assert all(
        torch.equal(a, b) for a, b in zip(net.state_dict().values(), together.state_dict().values(), strict=True)
    )


def test_wake_sleep_beside_lets_its_sleep_phase_finish_when_the_wake_phase_fails(monkeypatch):
    from concurrent.futures import ThreadPoolExecutor

    net, images, generator = trained_a_little()
    dream = net.draw_dream(40, generator)
    expected = WakeSleep(48, (6, 6))
    expected.load_state_dict(net.state_dict())
    expected.sleep_on(dream, 3.0)

    def fail(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(net, "_wake_learn", fail)
    with ThreadPoolExecutor(1) as beside, pytest.raises(KeyboardInterrupt):
        net.wake_sleep(images, dream, 2.0, 3.0, 0.01, beside)
    assert torch.equal(net.w_bu, expected.w_bu)  # its change was made in full before the failure went on


@pytest.mark.parametrize("with_thread", [False, True])
def test_wake_sleep_runs_each_after_hook_once_its_phase_has_learnt_on_that_phases_thread(with_thread):
    import threading
    from concurrent.futures import ThreadPoolExecutor

    net, images, generator = trained_a_little()
    dream = net.draw_dream(40, generator)
    seen = {}

    def hook(name: str, weight: str) -> None:  # the weight its phase writes, as it is when the hook runs
        seen[name] = (threading.current_thread().name, getattr(net, weight).clone())

    with ThreadPoolExecutor(1, thread_name_prefix="beside") as beside:
        net.wake_sleep(images, dream, 2.0, 3.0, 0.01, beside if with_thread else None,
                       after_wake=lambda: hook("wake", "w_td"), after_sleep=lambda: hook("sleep", "w_bu"))  # fmt: skip
    assert seen["wake"][0] == threading.current_thread().name
    assert seen["sleep"][0].startswith("beside") == with_thread
    assert torch.equal(seen["wake"][1], net.w_td) and torch.equal(seen["sleep"][1], net.w_bu)  # after learning


def test_td_columns_keep_their_norm():
    net = tiny(td_column_norm=2.0)
    net.wake(torch.randn(8, 6), rate=0.5)
    assert torch.allclose(net.w_td.norm(dim=0), torch.full((6,), 2.0))


def test_sparse_code_and_topography():
    generator = torch.Generator().manual_seed(0)
    code = sparse_random_code(4000, 25, 0.1, 0.5, generator)
    assert abs(float((code > 0).float().mean()) - 0.1) < 0.01 and abs(float(code[code > 0].mean()) - 0.5) < 0.05
    kernel = topographic_kernel((5, 5), 1.0)
    assert torch.allclose(kernel.sum(0), torch.ones(25))
    assert kernel[0, 1] > kernel[0, 2] > kernel[0, 24]  # neighbours on the sheet share more
    spread = sparse_random_code(4000, 25, 0.1, 0.5, torch.Generator().manual_seed(0), kernel)
    assert torch.allclose(spread.sum(1), code.sum(1), atol=1e-4)  # the same firing, spread out
    corr = torch.corrcoef(spread.T)
    assert corr[12, 13] > 0.3 > corr[12, 0]


def test_homeostasis_moves_thresholds_toward_the_target():
    code = torch.tensor([[1.0, 0.0], [1.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    assert torch.equal(firing_shares(code), torch.tensor([0.75, 0.25]))
    assert torch.equal(threshold_change(firing_shares(code), 0.25), torch.tensor([0.5, 0.0]))
    net = tiny(threshold=0.0, code_active_share=0.05)
    net.wake(torch.randn(64, 6), rate=0.1, threshold_rate=0.1)
    assert (net.threshold > 0).any()  # units firing more often than 5% raise their threshold
    quiet = tiny(threshold=100.0, code_active_share=0.05)
    quiet.wake(torch.randn(64, 6), rate=0.1, threshold_rate=0.1)
    assert torch.allclose(quiet.threshold, torch.full((6,), 100.0 - 0.005))  # silent units lower theirs
    floor = tiny(threshold=0.0, code_active_share=1.0)
    floor.wake(torch.zeros(4, 6), rate=0.1, threshold_rate=1.0)
    assert (floor.threshold == 0).all()  # never below zero, so a negative drive never counts as activity


def test_bad_transfer_and_relaxation():
    with pytest.raises(ValueError, match="transfer"):
        tiny(transfer="softmax")
    for steps, rate in ((-1, 1.0), (2, 0.0), (2, 1.5)):
        with pytest.raises(ValueError, match="wake_relaxation"):
            tiny(wake_relaxation_steps=steps, wake_relaxation_rate=rate)


def test_hard_threshold_equals_the_drive_times_its_mask():
    generator = torch.Generator().manual_seed(6)
    drive = torch.randn(50, 8, generator=generator)
    drive[0, :3] = torch.tensor([float("inf"), float("-inf"), 0.3])
    threshold = torch.linspace(0.0, 1.0, 8)  # one a unit, as homeostasis keeps them
    expected = drive * (drive > threshold)  # -inf times a silent 0 is nan in both
    torch.testing.assert_close(hard_threshold(drive, threshold), expected, rtol=0, atol=0, equal_nan=True)
    with pytest.raises(ValueError, match="threshold must be >= 0"):
        WakeSleep(6, (2, 3), threshold=-0.1)
