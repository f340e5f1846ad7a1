import pytest

from tire_fmu.parameters import load_parameter_set


@pytest.fixture(scope="session")
def params():
    """Identified 205/55R16 set (Tables 3.1, 3.3, 3.4) at the default 360 nodes / 30 modes."""
    return load_parameter_set("thesis_205_55R16_identified")


@pytest.fixture(scope="session")
def params_ga():
    return load_parameter_set("thesis_205_55R16_ga")
