"""The precision of torch's float32 matrix products on the CPU, a run-wide setting (``matmul_precision``).

dockbot's local rules spend most of their time in small float32 matrix products. A CPU that multiplies
bfloat16 natively (Intel AMX or AVX512-BF16) does them 3-4x faster through oneDNN with bfloat16 inputs and
float32 sums; the weights, their changes and every other operation stay float32. Each product then
carries a relative rounding error of about 2**-8 per input, far below the noise of the stochastic rules
(``bench/vision.py`` and the main job's figures are measured with it). Under ``bf16`` the rl learner also
keeps its where code in bfloat16 and multiplies bfloat16 by bfloat16 (:mod:`dockbot.phases.rl_learner`):
the same input rounding without a conversion in every product, whose results are then rounded to bfloat16
too; its weights and their sums stay float32. ``ieee`` keeps exact float32
products, ``auto`` takes bfloat16 only where the CPU has it natively (elsewhere it would be emulated, slower).
"""

from __future__ import annotations

from pathlib import Path

import torch

from dockbot.errors import DockbotError

MATMUL_PRECISIONS: tuple[str, ...] = ("auto", "ieee", "bf16")
NATIVE_BF16_FLAGS = frozenset({"amx_bf16", "avx512_bf16"})


def native_bf16(cpuinfo: str | Path = "/proc/cpuinfo") -> bool:
    """Whether this CPU multiplies bfloat16 natively (AMX or AVX512-BF16 in its flags; False where unknown)."""
    try:
        text = Path(cpuinfo).read_text()
    except OSError:
        return False
    for line in text.splitlines():
        if line.startswith("flags"):
            return bool(NATIVE_BF16_FLAGS & set(line.partition(":")[2].split()))
    return False


def resolve_matmul_precision(name: str) -> str:
    """``ieee`` or ``bf16`` for a ``matmul_precision`` setting (``auto``: :func:`native_bf16`)."""
    if name not in MATMUL_PRECISIONS:
        raise DockbotError(f"matmul_precision must be one of {list(MATMUL_PRECISIONS)}, got {name!r}")
    if name == "auto":
        return "bf16" if native_bf16() and torch.backends.mkldnn.is_available() else "ieee"
    return name


def set_matmul_precision(name: str) -> str:
    """Make torch's float32 CPU matrix products use ``name`` (resolved); return what was set."""
    precision = resolve_matmul_precision(name)
    torch.backends.mkldnn.matmul.fp32_precision = precision
    return precision


def matmul_precision() -> str:
    """The precision torch's float32 CPU matrix products use now (``ieee`` or ``bf16``)."""
    return "bf16" if torch.backends.mkldnn.matmul.fp32_precision == "bf16" else "ieee"
