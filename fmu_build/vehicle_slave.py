"""The FMI adapter of the vehicle body: :class:`fmu_build.quarter_car_slave.QuarterCarSlave` with the model
:class:`fmu_build.vehicle_model.VehicleModel` (same protocol, value references in :func:`variable_table` order).

Fast paths of the every-step calls (issue 23 item 4): the Real variables' value references are the positions in the
model's array of Real values (:attr:`VehicleModel.real_array`), so fmi2SetReal of inputs while stepping is one
numpy assignment (the index array of each value-reference tuple a master repeats is kept), and after a successful
step :meth:`VehicleSlave.do_step_cached` hands the native layer the outputs, from which it serves fmi2GetReal
without calling Python, also after the next step's fmi2SetReal of inputs (``native/fmi2_python.c``, the values kept
after a step, ``set_real_keeps_cache``).  Any other call takes the quarter
car's general path (its checks and messages).

The build embeds this file in ``Vehicle.fmu`` as ``<package>/fmu_slave.py`` with ``vehicle_model.py``,
``quarter_car_slave.py``, ``quarter_car_model.py`` and ``fmu_state.py`` beside it, and ``tire_fmu``'s physics
(the compiled step ``physics/vehicle_body.py``) in the package.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fmu_build import quarter_car_slave
from fmu_build.quarter_car_model import OK, WARNING
from fmu_build.vehicle_model import OUTPUT_POSITIONS, REAL_NAMES, VehicleModel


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

    def __init__(self, instance_name: str, config: dict):
        super().__init__(instance_name, config)
        if [v.name for v in self.variables if v.type == "Real"] != list(REAL_NAMES) or any(
                v.type == "Real" for v in self.variables[len(REAL_NAMES):]):
            raise RuntimeError("the body's Real value references are not the positions of its Real array")
        #: the outputs' value references: the native layer keeps their values after each successful step and serves
        #: fmi2GetReal of them without calling Python; while stepping only inputs can be set (a parameter is fixed),
        #: so an fmi2SetReal changes none of them and the values stay valid across it (the master sets the body's
        #: tire loads before it reads the body's outputs)
        self.cached_real_refs = tuple(range(OUTPUT_POSITIONS.start, OUTPUT_POSITIONS.stop))
        self.set_real_keeps_cache = True
        inputs = {vr for vr, var in enumerate(self.variables) if var.causality == "input"}
        self._is_input = np.array([vr in inputs for vr in range(len(REAL_NAMES))])
        # value-reference tuple -> int array of its positions, or None (not all Real, or for setting not all inputs)
        self._positions_of: dict[tuple[bool, tuple], np.ndarray | None] = {}

    def _positions(self, vrs, inputs: bool) -> np.ndarray | None:
        """The int array of ``vrs`` if all are Real variables (``inputs``: Real inputs), else None; kept per tuple."""
        try:
            return self._positions_of[inputs, vrs]
        except KeyError:
            pass
        except TypeError:                            # not hashable (a list): the general path
            return None
        ok = len(vrs) > 0 and all(isinstance(vr, int) and 0 <= vr < len(REAL_NAMES) for vr in vrs)
        positions = np.array(vrs, dtype=np.intp) if ok else None
        if positions is not None and inputs and not self._is_input[positions].all():
            positions = None
        if len(self._positions_of) < 64:             # a master repeats a few tuples; keep the table bounded
            self._positions_of[inputs, vrs] = positions
        return positions

    def set_real(self, vrs, values) -> int:
        positions = self._positions(vrs, True)
        if positions is not None and len(values) == len(positions):
            try:
                if self.model.set_real_inputs(positions, values):
                    return OK
            except (TypeError, ValueError):          # not numbers: the general path reports them
                pass
        return super().set_real(vrs, values)

    def get_real(self, vrs):
        positions = self._positions(vrs, False)
        if positions is None:
            return super().get_real(vrs)
        return OK, self.model.real_array[positions].tolist()

    def do_step_cached(self, current_time: float, step_size: float, no_set_prior: bool) -> tuple[int, list]:
        """:meth:`do_step`, and after a successful step the values of :attr:`cached_real_refs` (what
        :meth:`get_real` of them would return until the next call into the slave): ``(status, values)``."""
        status = self.model.do_step(current_time, step_size)
        return status, (self.model.real_array[OUTPUT_POSITIONS].tolist() if status <= WARNING else ())


def create_slave(instance_name: str, resources: str, config: dict, logging_on: bool) -> Any:
    """Entry point of the bootstrap (``fmu_bootstrap.py``): one slave per ``fmi2Instantiate``."""
    return VehicleSlave(instance_name, config)
