"""The variables of ``QuarterCar.fmu`` declared through pythonfmu, which writes the raw ``modelDescription.xml``.

Build time only: the FMU runs :class:`fmu_build.quarter_car_slave.QuarterCarSlave` behind the project's native
FMI layer, not pythonfmu.  The declaration registers the variables of
:func:`fmu_build.quarter_car_slave.variable_table` in their order, so pythonfmu's value references (0, 1, 2, ...)
are the slave's; the build checks that.
"""

from __future__ import annotations

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real, String

from tire_fmu.interface import LOG_CATEGORIES

from .quarter_car_slave import variable_table

_KINDS = {  # causality -> (pythonfmu causality, variability, initial)
    "parameter": (Fmi2Causality.parameter, Fmi2Variability.fixed, Fmi2Initial.exact),
    "input": (Fmi2Causality.input, Fmi2Variability.continuous, None),
    "output": (Fmi2Causality.output, Fmi2Variability.continuous, Fmi2Initial.calculated),
    "local": (Fmi2Causality.local, Fmi2Variability.discrete, Fmi2Initial.calculated),
}


class QuarterCar(Fmi2Slave):
    """Linear quarter-car (sprung + unsprung mass) driven by the tire force."""

    author = "tire-fmu"
    description = "Linear quarter car (sprung/unsprung mass, spring-damper suspension) for tire co-simulation"
    version = "0.1.0"
    license = "MIT"
    log_categories = dict(LOG_CATEGORIES)
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=3.0, step_size=1e-3)
    TABLE = staticmethod(variable_table)  # the variables to declare (the vehicle body's declaration has its own)

    def __init__(self, **kwargs):
        super().__init__(instance_name=kwargs.pop("instance_name", "build"), **kwargs)
        for var in self.TABLE():
            causality, variability, initial = _KINDS[var.causality]
            start = 0.0 if var.causality == "output" else var.start
            kw = {"causality": causality, "variability": variability, "description": var.description,
                  "getter": (lambda value=start: value)}
            if initial is not None:
                kw["initial"] = initial
            if var.causality in ("input", "parameter"):
                kw["setter"] = lambda value: None
            self.register_variable((String if var.type == "String" else Real)(var.name, **kw))

    def do_step(self, current_time, step_size):  # pragma: no cover - never run (declaration only)
        raise NotImplementedError("QuarterCar runs behind fmu_build/native/fmi2_python.c, not pythonfmu")
