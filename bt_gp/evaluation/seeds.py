"""Seeds derived from seeds: ``derive_seed(run seed, generation, index, ...)`` names every episode of a run, and
``heldout_seed(run seed, k)`` the held-out episodes that evolution never sees."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from microrts_env._jit import kernel
from microrts_env.engine.seedseq import derive_seed_kernel, entropy_values, kernel_int, new_scratch
from microrts_env.validation import checked_integer


def checked_seed(value: Any, what: str = "seed") -> int:
    """``value`` as a seed: an integer >= 0 (a numpy integer too, not a bool), else a ValueError naming ``what``."""
    return checked_integer(value, 0, f"{what} must be a non-negative integer")


def derive_seed(*parts: int) -> int:
    """A 63-bit seed from integers (run seed, generation, index, ...) via ``numpy.random.SeedSequence`` (hashed by
    ``microrts_env.engine.seedseq.derive_seed_kernel`` when every part is in [0, 2**63), else by numpy itself)."""
    ints = [int(p) for p in parts]
    values = entropy_values(ints)
    if values is not None:
        return derive_seed_kernel(values, len(values), new_scratch())
    return int(np.random.SeedSequence(ints).generate_state(1, np.uint64)[0] >> np.uint64(1))


HELDOUT_STREAM = 0x7E57_5EED
"""The tag of the held-out stream: evolution seeds come from ``derive_seed(run seed, generation, index)`` with
generation < ``HELDOUT_STREAM`` (``Config`` enforces it), so held-out episodes are never episodes evolution saw."""


def heldout_seed(run_seed: int, k: int) -> int:
    """The seed of held-out episode ``k`` of a run seeded ``run_seed`` (an env ``reset(seed=...)`` seed, or the
    ``seed`` of a one-episode ``evaluate_tree``), from a stream that evolution never uses."""
    return derive_seed(run_seed, HELDOUT_STREAM, k)


def derive_seeds(parts: Sequence[int], last: Sequence[int]) -> list[int]:
    """``[derive_seed(*parts, k) for k in last]``, in one compiled call when the kernel takes every value."""
    values = entropy_values([int(p) for p in parts] + [0])
    last = [int(k) for k in last]
    if values is None or not all(kernel_int(k) for k in last):
        return [derive_seed(*parts, k) for k in last]
    out = np.empty(len(last), dtype=np.int64)
    _derive_seeds(values, np.array(last, dtype=np.int64), out, new_scratch())
    return out.tolist()


@kernel
def _derive_seeds(values: np.ndarray, last: np.ndarray, out: np.ndarray, scratch: np.ndarray) -> None:
    """``out[j]`` = ``derive_seed_kernel`` of ``values`` with its last value replaced by ``last[j]``."""
    n = values.shape[0]
    for j in range(last.shape[0]):
        values[n - 1] = last[j]
        out[j] = derive_seed_kernel(values, n, scratch)
