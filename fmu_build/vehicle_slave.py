"""The FMI adapter of the vehicle body: :class:`fmu_build.quarter_car_slave.QuarterCarSlave` with the model
:class:`fmu_build.vehicle_model.VehicleModel` (same protocol, value references in :func:`variable_table` order).

The build embeds this file in ``Vehicle.fmu`` as ``<package>/fmu_slave.py`` with ``vehicle_model.py``,
``quarter_car_slave.py``, ``quarter_car_model.py`` and ``fmu_state.py`` beside it.
"""

from __future__ import annotations

from typing import Any

from fmu_build import quarter_car_slave
from fmu_build.vehicle_model import VehicleModel


def variable_table() -> list:
    """The vehicle body's variables in value-reference order."""
    return quarter_car_slave.variable_table(VehicleModel)


def fmi_metadata() -> dict[str, dict]:
    """name -> {unit, min, max, description} of every variable (read by ``fmu_build.build``)."""
    return quarter_car_slave.fmi_metadata(VehicleModel)


class VehicleSlave(quarter_car_slave.QuarterCarSlave):
    """One FMU instance of the vehicle body."""

    STATE_FORMAT = "Vehicle"
    MODEL = VehicleModel


def create_slave(instance_name: str, resources: str, config: dict, logging_on: bool) -> Any:
    """Entry point of the bootstrap (``fmu_bootstrap.py``): one slave per ``fmi2Instantiate``."""
    return VehicleSlave(instance_name, config)
