"""A deeper 'what' hierarchy: convolutional layers between the image and the where area, each learning locally.

Layer l maps the activity h_{l-1} (the image, centred, for l = 1) to h_l = relu(a_l), a_l = W_l * h_{l-1}
+ b_l: a 3x3 convolution with weights shared across the 24x16 field. With ``position``, the first layer
also reads two fixed maps of each place's row and column, so the layers can tell the border from the
middle (an orange cut off by the lower edge, as at docking, has its centre below what the layer sees).
Each layer has a read-out y_l = R_l * h_l + c_l (a 1x1 convolution, or with ``readout_kernel`` a wider
one that sees the layer's units around each place), a map over the where area; the top layer's read-out
is what the associator reads.

Every weight change is computed explicitly under ``torch.no_grad()`` from signals at the layer it changes,
against the Gaussian target p^L of the where phase (a map e = y - p^L, the association error of a
read-out):

- ``local`` (layer-local errors, Nøkland & Eidnes 2019): each layer's own read-out error e_l reaches the
  layer through its own read-out weights (``feedback="readout"``: d_l = R_l^T * e_l, the read-out's
  transposed convolution: each unit hears the errors of the places it is read at) or through fixed
  random 1x1 weights (``feedback="random"``). Nothing passes down between layers.
- ``dfa`` (direct feedback alignment, Nøkland 2016): the top read-out's error map reaches every layer
  through a fixed random 1x1 map of its own, d_l = B_l e, at the same place of the field.

Then, with delta_l = d_l * [a_l > 0] (the layer's own units), dW_l = -rate delta_l (x) h_{l-1}: each
kernel weight changes by the product of its post unit's signal and its pre unit's activity, summed over
the places that share it, and dR_l = -rate e_l (x) h_l (the read-out's own delta rule). The rates are per
synapse, normalised by running moments of that synapse's own changes (Adam's rule, which reads nothing but
the synapse's history).

``backprop`` is not local and never the default: the same network trained by backpropagation of the top
read-out's error (autograd), the reference that shows what locality costs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

RULES: tuple[str, ...] = ("local", "dfa", "backprop")
FEEDBACKS: tuple[str, ...] = ("readout", "random")
INPUT_CENTRE = 0.5  # images in [0, 1] are centred on mid grey: the colour itself is a cue, so no per-image mean


def kernel_weight_change(inputs: torch.Tensor, signal: torch.Tensor, kernel_shape: tuple[int, ...]) -> torch.Tensor:
    """sum over batch and places of signal (x) input patch: the local change of a shared convolution kernel.

    ``inputs`` ``(B, C_in, H, W)`` (the pre units), ``signal`` ``(B, C_out, H, W)`` (each post unit's
    signal), divided by the number of places ``B H W``; returns ``kernel_shape`` ``(C_out, C_in, k, k)``.
    """
    padding = kernel_shape[-1] // 2
    change = torch.nn.grad.conv2d_weight(inputs, kernel_shape, signal, padding=padding)
    return change / (signal.shape[0] * signal.shape[2] * signal.shape[3])


class SynapseRates:
    """Adam's per-synapse normalisation of a change: each weight keeps running moments of its own changes."""

    def __init__(self, betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8) -> None:
        self.betas, self.eps = betas, eps
        self.count = 0
        self.moments: dict[str, tuple[torch.Tensor, torch.Tensor]] = {}

    def step(self, name: str, weight: torch.Tensor, change: torch.Tensor, rate: float) -> None:
        """weight -= rate * m_hat / (sqrt(v_hat) + eps), with ``change`` the synapse's descent direction."""
        first, second = self.moments.get(name) or (torch.zeros_like(weight), torch.zeros_like(weight))
        first.mul_(self.betas[0]).add_(change, alpha=1 - self.betas[0])
        second.mul_(self.betas[1]).addcmul_(change, change, value=1 - self.betas[1])
        self.moments[name] = (first, second)
        correction1 = 1 - self.betas[0] ** self.count
        correction2 = 1 - self.betas[1] ** self.count
        step = rate * math.sqrt(correction2) / correction1
        weight.addcdiv_(first, second.sqrt().add_(self.eps), value=-step)

    def state_dict(self) -> dict:
        """The moments and the step count, for a checkpoint."""
        return {"count": self.count, "moments": {k: [m.clone(), v.clone()] for k, (m, v) in self.moments.items()}}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`."""
        self.count = int(state["count"])
        self.moments = {k: (m.clone(), v.clone()) for k, (m, v) in state["moments"].items()}


@dataclass(frozen=True)
class HierarchyStats:
    """One training step: the mean squared error of the top read-out against p^L."""

    error: float


class ConvHierarchy(nn.Module):
    """Convolutional what layers with a 1x1 read-out each, and their local learning rules (module docstring).

    Args:
        channels: units per place of each layer (its length is the depth).
        kernel: odd side of each layer's kernel.
        rule: ``local``, ``dfa`` or ``backprop`` (the non-local reference).
        feedback: with ``local``, ``readout`` (a layer's own read-out weights) or ``random`` (fixed).
        readout_kernel: odd side of each layer's read-out (1: a 1x1 read-out of the layer's units at a place).
        in_channels: the image's channels.
        position: the first layer also reads each place's row and column (module docstring).
        generator: seeds the initial and the fixed feedback weights.
    """

    def __init__(self, channels: tuple[int, ...] = (16, 16, 16), kernel: int = 3, rule: str = "local",
                 feedback: str = "readout", readout_kernel: int = 1, in_channels: int = 3,
                 position: bool = False, generator: torch.Generator | None = None) -> None:  # fmt: skip
        super().__init__()
        if rule not in RULES:
            raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
        if feedback not in FEEDBACKS:
            raise ValueError(f"feedback must be one of {FEEDBACKS}, got {feedback!r}")
        if not channels or min(channels) < 1 or min(kernel, readout_kernel) < 1 or kernel * readout_kernel % 2 == 0:
            raise ValueError(f"channels must be positive and kernels odd, got {channels}, {kernel}, {readout_kernel}")
        self.channels, self.kernel, self.rule, self.feedback = tuple(channels), kernel, rule, feedback
        self.readout_kernel = readout_kernel
        self.position = position
        generator = generator or torch.Generator().manual_seed(0)
        sizes = (in_channels + (2 if position else 0), *self.channels)
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        self.readouts = nn.ParameterList()
        self.readout_biases = nn.ParameterList()
        for index, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
            scale = math.sqrt(2.0 / (fan_in * kernel * kernel))  # He: a relu layer keeps its activity's size
            weight = torch.randn(fan_out, fan_in, kernel, kernel, generator=generator) * scale
            self.weights.append(nn.Parameter(weight, requires_grad=False))
            self.biases.append(nn.Parameter(torch.zeros(fan_out), requires_grad=False))
            readout = torch.zeros(1, fan_out, readout_kernel, readout_kernel)
            self.readouts.append(nn.Parameter(readout, requires_grad=False))
            self.readout_biases.append(nn.Parameter(torch.zeros(1), requires_grad=False))
            # The fixed random feedback (dfa, local with random feedback), unit norm per layer.
            feedback_weights = torch.randn(fan_out, 1, generator=generator) / math.sqrt(fan_out)
            self.register_buffer(f"feedback_{index}", feedback_weights)
        self.rates = SynapseRates()
        self._register_load_state_dict_pre_hook(_readouts_as_kernels)

    @property
    def depth(self) -> int:
        """The number of convolutional layers."""
        return len(self.channels)

    # --- inference: never changes a weight ---------------------------------------------------------
    def inputs(self, images: torch.Tensor) -> torch.Tensor:
        """The first layer's input: the centred images, and with ``position`` the row and column maps."""
        centred = images - INPUT_CENTRE
        if not self.position:
            return centred
        batch, _, rows, cols = images.shape
        row = ((torch.arange(rows, dtype=images.dtype) + 0.5) / rows - 0.5)[:, None].expand(rows, cols)
        col = ((torch.arange(cols, dtype=images.dtype) + 0.5) / cols - 0.5)[None, :].expand(rows, cols)
        return torch.cat([centred, torch.stack([row, col]).expand(batch, 2, rows, cols)], 1)

    def layers(self, images: torch.Tensor) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """``(a_l, h_l)`` of every layer for RGB images in [0, 1] ``(B, 3, rows, cols)``."""
        # Channels last: oneDNN's convolutions of these small maps take about 0.6 of the time.
        activity = self.inputs(images).contiguous(memory_format=torch.channels_last)
        states = []
        for weight, bias in zip(self.weights, self.biases, strict=True):
            kernel = weight.contiguous(memory_format=torch.channels_last)
            drive = F.conv2d(activity, kernel, bias, padding=self.kernel // 2)
            activity = drive.clamp_min(0.0)
            states.append((drive, activity))
        return states

    def readout(self, layer: int, activity: torch.Tensor) -> torch.Tensor:
        """y_l = R_l * h_l + c_l of layer ``layer``, ``(B, 1, rows, cols)``."""
        return F.conv2d(activity, self.readouts[layer], self.readout_biases[layer], padding=self.readout_kernel // 2)

    def readout_feedback(self, layer: int, error: torch.Tensor) -> torch.Tensor:
        """R_l^T * e: the read-out's error map sent back through its own weights to the layer's units."""
        readout = self.readouts[layer]
        shape = (error.shape[0], readout.shape[1], *error.shape[2:])
        return torch.nn.grad.conv2d_input(shape, readout, error, padding=self.readout_kernel // 2)

    @torch.no_grad()
    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """The top layer's read-out, rectified, flattened: the what activity the associator reads ``(B, places)``."""
        top = self.layers(images)[-1][1]
        return self.readout(self.depth - 1, top).clamp_min(0.0).flatten(1)

    # --- plasticity: the only method that changes weights --------------------------------------------
    @torch.no_grad()
    def learn(self, images: torch.Tensor, target: torch.Tensor, rate: float) -> HierarchyStats:
        """One step of the configured rule toward where codes ``target`` ``(B, rows, cols)``; returns the top error."""
        self.rates.count += 1
        if self.rule == "backprop":
            return self._backprop(images, target, rate)
        target = target[:, None]
        states = self.layers(images)
        inputs = [self.inputs(images)] + [activity for _, activity in states[:-1]]
        top_error = self.readout(self.depth - 1, states[-1][1]) - target
        for layer, ((drive, activity), below) in enumerate(zip(states, inputs, strict=True)):
            own_error = top_error if layer == self.depth - 1 else self.readout(layer, activity) - target
            if self.rule == "dfa" and layer < self.depth - 1:
                signal = torch.einsum("co,bohw->bchw", getattr(self, f"feedback_{layer}"), top_error)
            else:  # local (and dfa's top layer, whose read-out is its own)
                if self.feedback == "readout":
                    signal = self.readout_feedback(layer, own_error)
                else:
                    signal = torch.einsum("co,bohw->bchw", getattr(self, f"feedback_{layer}"), own_error)
            signal = signal * (drive > 0)
            weight = self.weights[layer]
            self.rates.step(f"w{layer}", weight, kernel_weight_change(below, signal, weight.shape), rate)
            self.rates.step(f"b{layer}", self.biases[layer], signal.mean((0, 2, 3)), rate)
            if self.rule == "local" or layer == self.depth - 1:  # dfa reads out the top layer only
                readout_change = kernel_weight_change(activity, own_error, self.readouts[layer].shape)
                self.rates.step(f"r{layer}", self.readouts[layer], readout_change, rate)
                self.rates.step(f"c{layer}", self.readout_biases[layer], own_error.mean().reshape(1), rate)
        return HierarchyStats(float(top_error.pow(2).mean()))

    def _backprop(self, images: torch.Tensor, target: torch.Tensor, rate: float) -> HierarchyStats:
        """The non-local reference: the top read-out's squared error backpropagated through every layer."""
        parameters = [*self.weights, *self.biases, self.readouts[-1], self.readout_biases[-1]]
        names = [f"w{i}" for i in range(self.depth)] + [f"b{i}" for i in range(self.depth)]
        names += [f"r{self.depth - 1}", f"c{self.depth - 1}"]
        with torch.enable_grad():
            leaves = [p.detach().requires_grad_(True) for p in parameters]
            activity = self.inputs(images)
            for weight, bias in zip(leaves[: self.depth], leaves[self.depth : 2 * self.depth], strict=True):
                activity = F.conv2d(activity, weight, bias, padding=self.kernel // 2).clamp_min(0.0)
            output = F.conv2d(activity, leaves[-2], leaves[-1], padding=self.readout_kernel // 2)
            loss = 0.5 * (output - target[:, None]).pow(2).mean()
            grads = torch.autograd.grad(loss, leaves)
        for name, parameter, grad in zip(names, parameters, grads, strict=True):
            self.rates.step(name, parameter, grad, rate)
        return HierarchyStats(float(2 * loss))

    def extra_state(self) -> dict:
        """The per-synapse rate moments, for resuming a run exactly."""
        return self.rates.state_dict()

    def load_extra_state(self, state: dict) -> None:
        """Restore :meth:`extra_state` (a 1x1 read-out's moments of an older checkpoint shaped as its kernel)."""
        self.rates.load_state_dict(state)
        for layer, readout in enumerate(self.readouts):
            moments = self.rates.moments.get(f"r{layer}")
            if moments is not None:
                self.rates.moments[f"r{layer}"] = tuple(m.reshape(readout.shape) for m in moments)


def _readouts_as_kernels(state: dict, prefix: str, *args: object) -> None:
    """Older checkpoints hold a 1x1 read-out as ``(1, C)``: load it as the kernel ``(1, C, 1, 1)``."""
    for key, value in state.items():
        if key.startswith(f"{prefix}readouts.") and value.dim() == 2:
            state[key] = value[:, :, None, None]
