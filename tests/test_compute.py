"""The run-wide precision of float32 matrix products: resolved, applied, and refused when unknown."""

import pytest
import torch

from dockbot.compute import matmul_precision, native_bf16, resolve_matmul_precision, set_matmul_precision
from dockbot.errors import DockbotError


@pytest.mark.parametrize(
    ("flags", "native"),
    [("fpu avx2 avx512f amx_bf16 amx_tile", True), ("fpu avx512f avx512_bf16", True), ("fpu avx2 avx512f", False)],
)
def test_native_bf16_reads_the_cpu_flags(tmp_path, flags, native):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(f"processor\t: 0\nmodel name\t: test\nflags\t\t: {flags}\n\nprocessor\t: 1\n")
    assert native_bf16(cpuinfo) is native


def test_an_unreadable_cpuinfo_means_no_native_bf16(tmp_path):
    assert native_bf16(tmp_path / "missing") is False


def test_precisions_resolve_and_unknown_ones_are_refused():
    assert resolve_matmul_precision("ieee") == "ieee"
    assert resolve_matmul_precision("bf16") == "bf16"
    assert resolve_matmul_precision("auto") in ("ieee", "bf16")
    with pytest.raises(DockbotError, match=r"matmul_precision must be one of \['auto', 'ieee', 'bf16'\], got 'fp8'"):
        resolve_matmul_precision("fp8")


def test_the_set_precision_is_used_and_bf16_products_stay_close():
    generator = torch.Generator().manual_seed(0)
    a, b = torch.randn(100, 1152, generator=generator), torch.randn(1152, 256, generator=generator)
    exact = (a.double() @ b.double()).float()
    assert set_matmul_precision("ieee") == "ieee" == matmul_precision()
    assert torch.allclose(a @ b, exact, atol=1e-3)
    assert set_matmul_precision("bf16") == "bf16" == matmul_precision()
    error = ((a @ b) - exact).norm() / exact.norm()
    assert error < 0.01  # bfloat16 inputs (8 bits of mantissa), float32 sums
