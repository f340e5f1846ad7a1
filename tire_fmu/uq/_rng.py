"""Seed handling shared by the ``tire_fmu.uq`` modules (determinism: same seed, bit-identical draws)."""

from __future__ import annotations

from typing import Union

import numpy as np

SeedLike = Union[int, np.integer, np.random.SeedSequence, np.random.Generator]

__all__ = ["SeedLike", "as_generator"]


def as_generator(seed: SeedLike | None, *, what: str = "this operation") -> np.random.Generator:
    """Return a numpy ``Generator`` for an explicit seed.

    Parameters
    ----------
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        Explicit seed.  An ``int``/``SeedSequence`` always yields a fresh generator with the same
        stream (bit-identical results); a ``Generator`` is used as is (its state advances).
        ``None`` is refused so that every stochastic result in the library is reproducible.
    what : str
        Name of the caller, only used in the error message.

    Returns
    -------
    numpy.random.Generator
    """
    if seed is None:
        raise ValueError(
            f"{what} is stochastic: pass an explicit seed (int, SeedSequence or numpy Generator) "
            "so that results are reproducible"
        )
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, (bool, np.bool_)):
        raise TypeError("seed must be an int, SeedSequence or Generator, not bool")
    return np.random.default_rng(seed)
