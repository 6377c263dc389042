"""Seeds derived from seeds: ``derive_seed(run seed, generation, index, ...)`` names every episode of a run."""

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
