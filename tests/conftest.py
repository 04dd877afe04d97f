"""Shared fixtures: one seeded generator, and floating-point errors raised, not ignored."""

from collections.abc import Iterator

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _raise_floating_point_errors() -> Iterator[None]:
    """Division by zero, overflow and invalid operations raise FloatingPointError.

    Underflow is benign (decaying exponentials, tails of series) and stays ignored. Library
    code that computes inf or nan on purpose, e.g. in a branch that ``np.where`` discards,
    says so with a local ``np.errstate``.
    """
    old = np.seterr(all="raise", under="ignore")
    try:
        yield
    finally:
        np.seterr(**old)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
