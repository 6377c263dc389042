"""Seeds derived from seeds: ``derive_seed(run seed, generation, index, ...)`` names every episode of a run, and
``heldout_seed(run seed, k)`` the held-out episodes that evolution never sees."""

from __future__ import annotations

import numpy as np

from microrts_env.engine.seedseq import derive_seed_kernel, entropy_values, new_scratch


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
