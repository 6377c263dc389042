"""Small multilayer perceptrons as engine kernels: initialisation, forward pass, backpropagation and the SGD / Adam
steps, over flat float64 parameter arrays and caller-owned scratch, allocating nothing.

A network is a row of an int64 ``sizes`` array: its layer widths, input first (``sizes[row, 0]``) and output last
(``sizes[row, -1]``); every hidden layer is ReLU, the output is linear. Its parameters are ``w[off:off +
n_params(sizes, row)]``, layer by layer, each layer from ``a`` to ``b`` units as its weight matrix ``W[i, j]`` at
``W_offset + i * b + j`` (row-major, input unit ``i`` to output unit ``j``: the transpose of ``torch.nn.Linear.weight``)
followed by its ``b`` biases. Activations live in ``acts[k, :sizes[row, k]]`` (``acts[0]`` the input); backward
passes use the two rows of ``delta``.

Summation order is fixed (inputs in order, skipping exact zeros), so the same source gives the same floats compiled
and interpreted. The tests check the forward pass, the gradients and one Adam step against torch autograd.
"""

from __future__ import annotations

import math

import numpy as np

from microrts_env._jit import leaf_kernel
from microrts_env.engine.prng import uniform

OPT_SGD, OPT_ADAM = 0, 1
OPTIMIZERS = ("sgd", "adam")
ADAM_BETA1, ADAM_BETA2, ADAM_EPS = 0.9, 0.999, 1e-8
"""Adam's constants (torch.optim.Adam's defaults)."""


@leaf_kernel
def n_params(sizes: np.ndarray, row: int) -> int:
    """The number of parameters of network ``row`` (0 for a row of zeros)."""
    n = 0
    for layer in range(sizes.shape[1] - 1):
        n += sizes[row, layer] * sizes[row, layer + 1] + sizes[row, layer + 1]
    return n


@leaf_kernel
def init_params(w: np.ndarray, off: int, sizes: np.ndarray, row: int, rng: np.ndarray) -> None:
    """Draw network ``row``'s parameters from the PRNG words ``rng`` (``microrts_env.engine.prng``): every hidden
    layer's weights and biases uniform in ``[-1/sqrt(a), 1/sqrt(a)]`` for ``a`` inputs (``torch.nn.Linear``'s
    default), drawn layer by layer, weights row-major then biases; the output layer starts at zero, so the
    network's outputs start at 0 as a zeroed Q-table does."""
    last = sizes.shape[1] - 2
    for layer in range(last + 1):
        a = sizes[row, layer]
        n = a * sizes[row, layer + 1] + sizes[row, layer + 1]
        if layer == last:
            for k in range(n):
                w[off + k] = 0.0
        else:
            bound = 1.0 / math.sqrt(a)
            for k in range(n):
                w[off + k] = (2.0 * uniform(rng, 0) - 1.0) * bound
        off += n


@leaf_kernel
def forward(w: np.ndarray, off: int, sizes: np.ndarray, row: int, acts: np.ndarray) -> int:
    """The forward pass of network ``row`` on the input in ``acts[0]``: every layer's activations into the next
    row of ``acts``; returns the row holding the output."""
    depth = sizes.shape[1]
    for layer in range(depth - 1):
        a = sizes[row, layer]
        b = sizes[row, layer + 1]
        bias = off + a * b
        for j in range(b):
            acts[layer + 1, j] = w[bias + j]
        for i in range(a):
            x = acts[layer, i]
            if x != 0.0:
                base = off + i * b
                for j in range(b):
                    acts[layer + 1, j] += x * w[base + j]
        if layer < depth - 2:
            for j in range(b):
                if acts[layer + 1, j] < 0.0:
                    acts[layer + 1, j] = 0.0
        off = bias + b
    return depth - 1


@leaf_kernel
def backward(
    w: np.ndarray,
    off: int,
    sizes: np.ndarray,
    row: int,
    acts: np.ndarray,
    delta: np.ndarray,
    grad: np.ndarray,
    scale: float,
) -> None:
    """Backpropagation through network ``row`` after :func:`forward` filled ``acts``: with ``delta[0]`` holding
    the loss's gradient with respect to the outputs, adds ``scale`` times the gradient with respect to every
    parameter to ``grad`` (same layout as ``w``); ``delta`` is overwritten."""
    depth = sizes.shape[1]
    end = off + n_params(sizes, row)
    cur = 0
    for layer in range(depth - 2, -1, -1):
        a = sizes[row, layer]
        b = sizes[row, layer + 1]
        bias = end - b
        start = bias - a * b
        for j in range(b):
            grad[bias + j] += scale * delta[cur, j]
        for i in range(a):
            x = acts[layer, i]
            if x != 0.0:
                base = start + i * b
                g = scale * x
                for j in range(b):
                    grad[base + j] += g * delta[cur, j]
        if layer > 0:  # through this layer's weights and the ReLU of its input
            nxt = 1 - cur
            for i in range(a):
                s = 0.0
                if acts[layer, i] > 0.0:
                    base = start + i * b
                    for j in range(b):
                        s += w[base + j] * delta[cur, j]
                delta[nxt, i] = s
            cur = nxt
        end = start


@leaf_kernel
def optimizer_step(
    w: np.ndarray, grad: np.ndarray, m: np.ndarray, v: np.ndarray, powers: np.ndarray, lr: float, optimizer: int
) -> None:
    """One descent step on every parameter: SGD (``w -= lr * grad``) or Adam (moments ``m`` and ``v``, and
    ``powers`` = [beta1^t, beta2^t] of the steps before this one, 1 before the first: torch.optim.Adam's update
    without weight decay). The powers are running products, the same floats compiled and interpreted."""
    if optimizer == OPT_SGD:
        for k in range(w.shape[0]):
            w[k] -= lr * grad[k]
        return
    powers[0] *= ADAM_BETA1
    powers[1] *= ADAM_BETA2
    size = lr / (1.0 - powers[0])
    unbias = 1.0 / math.sqrt(1.0 - powers[1])
    for k in range(w.shape[0]):
        g = grad[k]
        m[k] = ADAM_BETA1 * m[k] + (1.0 - ADAM_BETA1) * g
        v[k] = ADAM_BETA2 * v[k] + (1.0 - ADAM_BETA2) * g * g
        w[k] -= size * m[k] / (math.sqrt(v[k]) * unbias + ADAM_EPS)
