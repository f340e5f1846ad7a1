"""The quarter-car model of the co-simulation demo: a linear two-mass quarter car, plain Python (no FMI code).

Sprung mass m_s on a spring-damper (k_s, c_s) over the unsprung mass m_u (wheel, rim, half axle); the tire
force ``Fz`` (input, up positive, from the tire FMU) acts on the unsprung mass; gravity g acts on both. The
states are deviations from the static equilibrium at ``Fz = (m_s + m_u) g`` with the wheel centre at
``axle_z0``:

    m_s a_s = -k_s (d_s - d_u) - c_s (v_s - v_u)
    m_u a_u = Fz - (m_s + m_u) g + k_s (d_s - d_u) + c_s (v_s - v_u)

Integration is exact for an input held constant over the communication step (zero-order hold, matrix
exponential of the augmented system, cached per step size), so the result does not depend on an internal
step. Default values: m_s = 350 kg, m_u = 40 kg, k_s = 20 kN/m, c_s = 1.5 kN.s/m, g = 9.81 m/s2.

Errors follow the tire's contract (:class:`tire_fmu.models.instance.TireInstance`; status codes 0 OK,
1 Warning, 2 Discard, 3 Error as in FMI 2.0; no step is ever discarded): a non-finite ``Fz``, a step outside
[1e-6, 1] s or a ``current_time`` that is not where the last step ended (:data:`TIME_TOLERANCE`) makes
:meth:`QuarterCarModel.do_step` return Error with a message naming the variable and the value; the state and the
outputs are unchanged, and the instance is in error (every later step returns Error, naming the first cause)
until :meth:`~QuarterCarModel.reset` or :meth:`~QuarterCarModel.set_state` (fmi2Reset, fmi2SetFMUstate).  Bad
parameters make :meth:`~QuarterCarModel.exit_initialisation` return Error, with the same error state.

``QuarterCarModel`` has the calls of :class:`tire_fmu.models.instance.TireInstance`, so the FMU slave
(``quarter_car_slave.py``, behind the project's native FMI layer) and the Python runner drive it the same way.
The module imports numpy and scipy only (it is embedded in ``QuarterCar.fmu`` without ``tire_fmu``).
"""

from __future__ import annotations

import math

import numpy as np

MIN_STEP = 1e-6
MAX_STEP = 1.0
OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
#: Allowed mismatch of a step's currentCommunicationPoint against the end of the last step, as a fraction of the
#: step size (plus 1e-12 of the time): the value of :data:`tire_fmu.interface.TIME_TOLERANCE` (a test checks it).
TIME_TOLERANCE = 1e-6

#: Parameters: name -> (unit, start, min, max, description)
PARAMETERS = {
    "m_s": ("kg", 350.0, 1e-3, None, "Sprung mass (quarter of the body)"),
    "m_u": ("kg", 40.0, 1e-3, None, "Unsprung mass (wheel, rim, brake, half axle)"),
    "k_s": ("N/m", 20000.0, 0.0, None, "Suspension spring stiffness"),
    "c_s": ("N.s/m", 1500.0, 0.0, None, "Suspension damping coefficient"),
    "g": ("m/s2", 9.81, 0.0, None, "Gravitational acceleration"),
    "axle_z0": ("m", 0.31, 0.0, None,
                "Static wheel-centre height above the road [m]: set it to the tire's loaded radius at "
                "(m_s + m_u) g for an equilibrium start"),
    "body_offset": ("m", 0.35, None, None, "Static height of the body reference point above the wheel centre"),
}
INPUTS = {"Fz": ("N", 3825.9, None, None,
                 "Vertical tire force on the wheel [N], up positive (the tire FMU's Fz)")}
OUTPUTS = {
    "axle_z": ("m", "Wheel-centre height above the road reference plane [m] (to the tire FMU's axle_z)"),
    "axle_vz": ("m/s", "Vertical velocity of the wheel centre [m/s], up positive"),
    "body_z": ("m", "Height of the body reference point above the road reference plane [m]"),
    "body_vz": ("m/s", "Vertical velocity of the body [m/s], up positive"),
    "body_acc": ("m/s2", "Vertical acceleration of the body [m/s2], up positive, gravity not included"),
    "suspension_force": ("N", "Force of the suspension on the body [N], up positive (static value m_s g)"),
}
ERROR_MESSAGE_DESCRIPTION = "Last error reported by the FMU (empty if none); also sent to the FMI logger"


def _discretise(m_s, m_u, k, c, h):
    """Exact zero-order-hold discretisation (Phi, Gamma) of the deviation dynamics for a step h [s]."""
    from scipy.linalg import expm

    a = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-k / m_s, -c / m_s, k / m_s, c / m_s],
                  [0.0, 0.0, 0.0, 1.0],
                  [k / m_u, c / m_u, -k / m_u, -c / m_u]])
    b = np.array([0.0, 0.0, 0.0, 1.0 / m_u])
    aug = np.zeros((5, 5))
    aug[:4, :4] = a
    aug[:4, 4] = b
    e = expm(aug * h)
    return a, b, e[:4, :4], e[:4, 4]


class QuarterCarModel:
    """Linear quarter car (sprung + unsprung mass) driven by the tire force (see the module docstring).

    Args:
        log: callback ``log(status, message)`` receiving every message.
    """

    #: the variable tables of the model (a subclass, the vehicle body, has its own)
    PARAMETERS, INPUTS, OUTPUTS = PARAMETERS, INPUTS, OUTPUTS
    #: the shape of the state vector ``_x`` (checked by :meth:`set_state`)
    STATE_SHAPE = (4,)

    def __init__(self, log=None):
        self._log = log
        self.variables = {**{n: "parameter" for n in self.PARAMETERS}, **{n: "input" for n in self.INPUTS},
                          **{n: "output" for n in self.OUTPUTS}, "error_message": "local"}
        self._values = self._new_values()
        self._input_names = frozenset(self.INPUTS)
        self._mode = "instantiated"
        self._failure = ""
        self.time = 0.0
        self._x = np.zeros(self.STATE_SHAPE)  # quarter car: deviations d_s, v_s, d_u, v_u
        self._cache: dict[float, tuple] = {}
        for name, (_u, start, _lo, _hi, desc) in self.PARAMETERS.items():
            self._values[name] = float(start)
        for name, (_u, start, _lo, _hi, desc) in self.INPUTS.items():
            self._values[name] = float(start)
        for name, (_u, desc) in self.OUTPUTS.items():
            self._values[name] = 0.0
        self._values["error_message"] = ""
        self._update_outputs()

    def _new_values(self) -> dict:
        """The (empty) name -> value table of the variables (the vehicle body keeps its Real ones in an array)."""
        return {}

    # ---- variable access ----
    def get(self, name: str):
        return self._values[name]

    def set_inputs(self, names, values) -> bool:
        """:meth:`set` of inputs while stepping, in one call (a master's every-step fmi2SetReal): True when done;
        False, and nothing set, when the model is not stepping or a name is not an input (then :meth:`set` each).
        The values are checked by the next doStep, as :meth:`set`'s."""
        if self._mode != "stepping" or not self._input_names.issuperset(names):
            return False
        v = self._values
        for name, value in zip(names, values):
            v[name] = float(value)
        return True

    def set(self, name: str, value) -> int:
        """Set an input or parameter; returns OK, or WARNING when a parameter is set after initialisation."""
        if self.variables[name] == "input":
            self._values[name] = float(value)  # checked in do_step, which returns Error for a bad one
            return OK
        if self._mode in ("stepping", "failed"):
            self.report(f"parameter {name!r} has variability 'fixed': setting it to {value!r} after "
                        "initialisation is ignored", WARNING)
            return WARNING
        self._values[name] = float(value)
        self._update_outputs()
        return OK

    def report(self, message, status=ERROR):
        self._values["error_message"] = message
        if self._log is not None:
            self._log(status, message)

    def _check_parameters(self) -> str:
        for name, (unit, _start, lo, hi, _desc) in self.PARAMETERS.items():
            value = self._values[name]
            if not math.isfinite(value):
                return f"parameter {name!r} = {value!r} {unit} is not finite"
            if (lo is not None and value < lo) or (hi is not None and value > hi):
                return f"parameter {name!r} = {value!r} {unit} is outside [{lo!r}, {hi!r}] {unit}"
        return ""

    def _accelerations(self):
        v = self._values
        d_s, v_s, d_u, v_u = self._x
        k, c = v["k_s"], v["c_s"]
        spring = -k * (d_s - d_u) - c * (v_s - v_u)  # dynamic part of the suspension force on the body
        a_s = spring / v["m_s"]
        return a_s, spring

    def _update_outputs(self):
        v = self._values
        if self._check_parameters():
            return
        d_s, v_s, d_u, v_u = (float(x) for x in self._x)
        a_s, spring = self._accelerations()
        v["axle_z"] = v["axle_z0"] + d_u
        v["axle_vz"] = v_u
        v["body_z"] = v["axle_z0"] + v["body_offset"] + d_s
        v["body_vz"] = v_s
        v["body_acc"] = float(a_s)
        v["suspension_force"] = float(v["m_s"] * v["g"] + spring)

    # ---- life cycle ----
    def setup_experiment(self, start_time):
        self.time = float(start_time)

    def enter_initialisation(self):
        self._mode = "initialization"

    def exit_initialisation(self) -> int:
        message = self._check_parameters()
        if message:
            self._mode, self._failure = "failed", f"initialisation failed: {message}"
            self.report(self._failure)
            return ERROR
        self._x = self.initial_state()
        self._update_outputs()
        self._mode = "stepping"
        return OK

    def initial_state(self) -> np.ndarray:
        """The state at the end of initialisation: the static equilibrium (all deviations 0)."""
        return np.zeros(self.STATE_SHAPE)

    def reset(self):
        """Back to the instantiated state with the start values, as after construction (fmi2Reset)."""
        self.__init__(self._log)

    def terminate(self):
        pass

    def _fail(self, message: str, keep_failure: bool = False) -> int:
        """Report ``message`` as ERROR and put the instance in error (the first cause is kept as the failure)."""
        if not keep_failure:
            self._mode, self._failure = "failed", message
        self.report(message, ERROR)
        return ERROR

    def do_step(self, current_time, step_size) -> int:
        """Advance one communication step; OK or ERROR (state and outputs unchanged, instance in error)."""
        refused = self._refusal(current_time, step_size)
        if refused is not None:
            return refused
        try:
            message = self._check_inputs(current_time)
            if message:
                return self._fail(message)
            x = self.advance(float(step_size))
            if not np.all(np.isfinite(x)):
                return self._fail(f"doStep at t={current_time!r} s: the state became non-finite")
        except Exception as exc:  # a model failure is an error of the step, never an exception
            return self._fail(f"doStep at t={current_time!r} s: {type(exc).__name__}: {exc}")
        self._x = x
        self._update_outputs()
        self.time = current_time + step_size
        return OK

    def _refusal(self, current_time, step_size) -> int | None:
        """ERROR (reported, the instance in error) if a step from ``current_time`` [s] over ``step_size`` [s] cannot
        be made: not stepping, a step size outside [MIN_STEP, MAX_STEP], a time that is not where the last step
        ended; else None."""
        if self._mode != "stepping":
            if self._mode == "failed":
                return self._fail(f"doStep at t={current_time!r} s refused: the instance is in error since "
                                  f"{self._failure} (call fmi2Reset, or fmi2SetFMUstate with a state saved before)",
                                  keep_failure=True)
            return self._fail(f"doStep at t={current_time!r} s called before fmi2ExitInitializationMode",
                              keep_failure=True)
        if not MIN_STEP <= step_size <= MAX_STEP:                  # NaN and inf fail too
            return self._fail(f"doStep at t={current_time!r} s: communication step size = {step_size!r} s is "
                              f"outside [{MIN_STEP:g}, {MAX_STEP:g}] s")
        if not abs(current_time - self.time) <= TIME_TOLERANCE * step_size + 1e-12 * max(1.0, abs(self.time)):
            return self._fail(f"doStep: currentCommunicationPoint = {current_time!r} s is not the end of the last "
                              f"step, {self.time!r} s (FMI 2.0 steps continue where the last one ended; "
                              f"fmi2SetFMUstate restores an earlier time)")
        return None

    def _check_inputs(self, current_time) -> str:
        """'' if every input is finite, else the message naming the first that is not."""
        for name, (unit, *_rest) in self.INPUTS.items():
            value = self._values[name]
            if not math.isfinite(value):
                return f"doStep at t={current_time!r} s: input {name!r} = {value!r} {unit} is not finite"
        return ""

    def advance(self, step_size: float) -> np.ndarray:
        """The state after one step of ``step_size`` [s] with the inputs held (exact, zero-order hold)."""
        v = self._values
        if step_size not in self._cache:
            if len(self._cache) > 64:  # variable step sizes: keep the cache bounded
                self._cache.clear()
            self._cache[step_size] = _discretise(v["m_s"], v["m_u"], v["k_s"], v["c_s"], step_size)
        _a, _b, phi, gamma = self._cache[step_size]
        return phi @ self._x + gamma * (v["Fz"] - (v["m_s"] + v["m_u"]) * v["g"])

    def get_state(self):
        return {"values": dict(self._values), "mode": self._mode, "failure": self._failure,
                "x": self._x.copy(), "time": self.time}

    def set_state(self, state):
        """Restore :meth:`get_state`'s snapshot (the error state too); raises on a malformed one."""
        values, mode, failure = dict(state["values"]), str(state["mode"]), str(state["failure"])
        x, when = np.array(state["x"], dtype=float), float(state["time"])
        if x.shape != self.STATE_SHAPE or set(values) != set(self.variables):
            raise ValueError(f"the state's vector or variables do not fit a {type(self).__name__}")
        self._values, self._mode, self._failure, self._x, self.time = values, mode, failure, x, when
        self._cache = {}
