"""The variables of ``Vehicle.fmu`` declared through pythonfmu (build time only), as
:mod:`fmu_build.quarter_car_description` does for the quarter car: the registration order is
:func:`fmu_build.vehicle_slave.variable_table`'s, so the value references are the slave's (the build checks it).
"""

from __future__ import annotations

from pythonfmu import DefaultExperiment

from .quarter_car_description import QuarterCar
from .vehicle_slave import variable_table


class Vehicle(QuarterCar):
    """Vehicle body (ride + planar handling, wheel spin, driver) for four TireRing FMUs."""

    description = ("C-segment car body: heave, pitch, roll, four unsprung masses, planar motion, wheel spin and a "
                   "simple driver, for four TireRing FMUs (issue 23)")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=2.0, step_size=1e-3)
    TABLE = staticmethod(variable_table)

    def do_step(self, current_time, step_size):  # pragma: no cover - never run (declaration only)
        raise NotImplementedError("Vehicle runs behind fmu_build/native/fmi2_python.c, not pythonfmu")
