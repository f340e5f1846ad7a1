"""Shared fixtures for the 3D ring tests."""

import numpy as np
import pytest

from tire_fmu.ring3d import load_parameters


@pytest.fixture(scope="session")
def params():
    """The built-in 205/55R16 3D-ring parameter set as a plain dict (SI)."""
    return load_parameters().as_dict()


@pytest.fixture(scope="session")
def sweep():
    """Excitation sweep of Sec. 2.5.3: 1-200 Hz in 0.1 Hz steps; returns (f in Hz, omega in rad/s)."""
    f = np.linspace(1.0, 200.0, 1991)
    return f, 2 * np.pi * f
