"""FMI 2.0 compliance checks of the built FMUs (``tire-fmu validate [FMU]``).

Every check returns :class:`CheckResult` objects; :func:`validate` runs them all and :func:`format_report`
prints a readable table. The same functions back the tests in ``tests/simulation``.

Checks (TireRing; the QuarterCar and Vehicle FMUs get the applicable subset):

- ``fmpy.validation.validate_fmu`` reports no problem; the model description validates against the FMI 2.0
  XSD shipped with fmpy (lxml); every unit used is defined and every Real has one;
- a run logged with fmpy's ``fmiCallLogger`` in which every FMI call returns fmi2OK;
- reset-and-rerun on one instance is bit-identical; FMU state get/set and serialise/deserialise (also into
  a second instance) continue bit-identically in every contact regime (flat-road table, compiled solve on a
  cleat, Python route, preview road: :func:`state_scenarios`); two instances interleaved equal each run alone;
- the bad-input matrix: each case gives its documented status and a message naming variable and value,
  outputs stay finite and untouched, and the instance stays in error until fmi2SetFMUstate or fmi2Reset;
- the declared capability flags match what works; optionally: no RSS growth over many steps.

Physics does not matter here: the checks use a small mesh (``n_nodes`` 120, ``n_modes`` 20).
"""

from __future__ import annotations

import gc
import math
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..interface import OUTPUT_NAMES
from .fmu_runner import FmuRunner
from .runner import RunError

#: Small mesh for checks where the physics does not matter.
SMALL_MESH = {"n_nodes": 120, "n_modes": 20}

#: Allowed relative difference of a state restored into a *different* instance (see check_state_round_trip).
CROSS_INSTANCE_RTOL = 1e-9

TIRE_OUTPUTS = list(OUTPUT_NAMES)
QC_OUTPUTS = ["axle_z", "axle_vz", "body_z", "body_vz", "body_acc", "suspension_force"]
VEHICLE_OUTPUTS = ["axle_z_fl", "axle_z_rr", "speed_fl", "lateral_velocity_fl", "wheel_torque_fl", "heave", "pitch",
                   "roll", "vx", "vy", "r", "body_acc_z"]


@dataclass
class CheckResult:
    """Outcome of one check: ``name``, ``passed``, a one-line ``detail`` and the wall time [s]."""

    name: str
    passed: bool
    detail: str
    seconds: float = 0.0


def _model_of(fmu_path: Path) -> str:
    from fmpy import read_model_description

    return read_model_description(str(fmu_path), validate=False).coSimulation.modelIdentifier


def _check(name: str, fn: Callable[[], tuple[bool, str]]) -> CheckResult:
    t0 = time.perf_counter()
    try:
        ok, detail = fn()
    except Exception as exc:  # a crashing check is a failed check, with the reason
        ok, detail = False, f"{type(exc).__name__}: {exc}"
    return CheckResult(name, bool(ok), detail, time.perf_counter() - t0)


# ---- reference scenarios ---------------------------------------------------------------------------------------
@dataclass
class Scenario:
    """Inputs/parameters/outputs of a short reference run used by the dynamic checks."""

    parameters: dict
    inputs: dict[str, np.ndarray]
    outputs: list[str]
    dt: float


def reference_scenario(model: str, n_steps: int = 40, dt: float = 1e-3) -> Scenario:
    """A short run that exercises the hidden state: rolling at 30 km/h over a 2 mm road undulation.

    The axle stays at axle_x = 0 and the road moves under it at ``speed`` (as on a drum): the coupled model
    starts its belt at rest, so an axle moving from t = 0 would add a start-up transient.
    """
    t = np.arange(n_steps) * dt
    if model == "TireRing":
        speed = 30.0 / 3.6
        return Scenario(dict(SMALL_MESH), {
            "axle_x": np.zeros(n_steps), "axle_z": np.full(n_steps, 0.31), "speed": np.full(n_steps, speed),
            "road_height": 0.002 * np.sin(2 * np.pi * 15.0 * t), "drive_torque": np.zeros(n_steps)},
            list(TIRE_OUTPUTS), dt)
    if model == "QuarterCar":
        return Scenario({}, {"Fz": 3825.9 + 500.0 * np.sin(2 * np.pi * 3.0 * t)}, list(QC_OUTPUTS), dt)
    if model == "Vehicle":  # the body's state: ride, planar motion under a lateral force, the driver's integrator
        wave = np.sin(2 * np.pi * 3.0 * t)
        return Scenario({"driver_speed": 16.0, "initial_speed": 16.0}, {
            "Fz_fl": 4118.5 + 500.0 * wave, "Fz_fr": np.full(n_steps, 4118.5), "Fz_rl": 2724.0 - 200.0 * wave,
            "Fz_rr": np.full(n_steps, 2724.0), "Fy_fl": 300.0 * wave, "Fy_rl": 200.0 * wave,
            "omega_fl": np.full(n_steps, 50.0)}, list(VEHICLE_OUTPUTS), dt)
    raise ValueError(f"no reference scenario for model {model!r}")


def _slice(inputs: dict[str, np.ndarray], k: int) -> dict[str, float]:
    return {name: float(arr[k]) for name, arr in inputs.items()}


def _steps(inst: FmuRunner, sc: Scenario, k0: int, k1: int) -> np.ndarray:
    rows = []
    for k in range(k0, k1):
        inst.step(sc.dt, _slice(sc.inputs, k))
        rows.append(list(inst.get(sc.outputs).values()))
    return np.array(rows)


def _start(inst: FmuRunner, sc: Scenario) -> None:
    inst.initialise(sc.parameters, _slice(sc.inputs, 0))


def _identical(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def _max_diff(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b))) if a.size and a.shape == b.shape else math.inf


# ---- static checks ---------------------------------------------------------------------------------------------
def check_fmpy_validation(fmu_path: Path) -> tuple[bool, str]:
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_path))
    return not problems, "no problems" if not problems else "; ".join(problems)


def xsd_path() -> Path:
    """Path of the FMI 2.0 model-description schema shipped with fmpy."""
    import fmpy

    return Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"


def check_xsd(fmu_path: Path) -> tuple[bool, str]:
    from lxml import etree

    schema = etree.XMLSchema(etree.parse(str(xsd_path())))
    with zipfile.ZipFile(fmu_path) as zf:
        doc = etree.fromstring(zf.read("modelDescription.xml"))
    if schema.validate(doc):
        return True, f"valid against {xsd_path().name} (FMI 2.0)"
    return False, "; ".join(str(e) for e in list(schema.error_log)[:5])


def check_units(fmu_path: Path) -> tuple[bool, str]:
    from lxml import etree

    with zipfile.ZipFile(fmu_path) as zf:
        doc = etree.fromstring(zf.read("modelDescription.xml"))
    defined = {u.get("name"): {d.get("name") for d in u.findall("DisplayUnit")}
               for u in doc.findall("UnitDefinitions/Unit")}
    problems = []
    n_real = 0
    for sv in doc.findall("ModelVariables/ScalarVariable"):
        real = sv.find("Real")
        if real is None:
            continue
        n_real += 1
        unit = real.get("unit")
        if not unit:
            problems.append(f"{sv.get('name')}: no unit")
        elif unit not in defined:
            problems.append(f"{sv.get('name')}: unit {unit!r} not defined")
        elif real.get("displayUnit") and real.get("displayUnit") not in defined[unit]:
            problems.append(f"{sv.get('name')}: display unit {real.get('displayUnit')!r} not defined")
    if problems:
        return False, "; ".join(problems)
    return True, f"{n_real} Real variables, {len(defined)} units defined, all used units defined"


# ---- dynamic checks --------------------------------------------------------------------------------------------
def check_all_calls_ok(fmu_path: Path, model: str) -> tuple[bool, str]:
    calls: list[str] = []
    sc = reference_scenario(model, n_steps=10)
    inst = FmuRunner(fmu_path, "calls_ok", fmi_call_logger=calls.append)
    try:
        _start(inst, sc)
        inst.get(list(inst.variables))  # every variable, every type
        _steps(inst, sc, 0, 5)
        state = inst.get_state()
        data = inst.serialize_state(state)
        state2 = inst.deserialize_state(data)
        _steps(inst, sc, 5, 10)
        inst.set_state(state)
        inst.set_state(state2)
        inst.free_state(state)
        inst.free_state(state2)
        inst.reset()
        _start(inst, sc)
        _steps(inst, sc, 0, 2)
    finally:
        inst.close()
    bad = [c for c in calls if " -> " in c and not c.endswith(("-> OK",)) and not c.split(" -> ")[-1].startswith("0x")]
    bad_msgs = [m for m in inst.messages if m[0] > 0]
    if bad or bad_msgs:
        return False, "; ".join(bad[:3] + [m[2] for m in bad_msgs[:3]])
    n_status = sum(1 for c in calls if c.endswith("-> OK"))
    returns = {"fmi2Instantiate": "returns an instance", "fmi2FreeInstance": "returns nothing"}
    others = [c.split("(")[0] for c in calls if not c.endswith("-> OK")]
    others = ", ".join(f"{name} {returns.get(name, 'returns no status')}" for name in dict.fromkeys(others))
    return True, (f"{len(calls)} FMI calls: the {n_status} that return a status all returned fmi2OK"
                  + (f" ({others})" if others else "") + "; no log message above OK")


def check_reset_rerun(fmu_path: Path, model: str) -> tuple[bool, str]:
    sc = reference_scenario(model)
    with FmuRunner(fmu_path, "reset") as inst:
        a = inst.run(sc.inputs, sc.dt, sc.parameters, sc.outputs)
        b = inst.run(sc.inputs, sc.dt, sc.parameters, sc.outputs)  # run() resets a used instance
    a, b = np.array(list(a.values())), np.array(list(b.values()))
    return _identical(a, b), f"{a.shape[1]} steps, max |diff| = {_max_diff(a, b):.3g} (must be bit-identical)"


def state_scenarios(model: str, n_steps: int = 40, dt: float = 1e-3) -> dict[str, Scenario]:
    """The reference runs of the state round trip, one per contact regime (TireRing), each with its obstacle
    under the footprint at the save (step 20 of 40, 0.167 m rolled at 30 km/h):

    - ``flat-road table``: :func:`reference_scenario` (a uniform road-height undulation: no contact solve);
    - ``cleat, compiled solve``: a 10 x 20 mm rectangular cleat, which the compiled step solves itself;
    - ``trapezoidal cleat, Python route``: solved by ``RoadContact.contact`` (NEED_CONTACT);
    - ``preview road``: a 5 mm step in the preview input, buffered 0.15 m ahead, under the footprint at the save.

    In the three solve regimes the contact solvers' warm starts are part of the state: a continuation restored
    without them differs by ~1e-10 N (``tests/models/test_coupled.py``).  QuarterCar: the reference run only.
    """
    ref = reference_scenario(model, n_steps, dt)
    if model != "TireRing":
        return {"reference": ref}
    at = float(ref.inputs["speed"][0]) * 20 * dt            # the axle over the obstacle at the save
    t = np.arange(n_steps) * dt

    def variant(parameters: dict, **inputs) -> Scenario:
        return Scenario({**ref.parameters, **parameters}, {**ref.inputs, **inputs}, list(ref.outputs), dt)

    return {
        "flat-road table": ref,
        "cleat, compiled solve": variant({"road_profile": f"rectangular_cleat:height=0.01,width=0.02,position={at!r}"}),
        "trapezoidal cleat, Python route": variant(
            {"road_profile": f"trapezoidal_cleat:height=0.01,top_width=0.01,ramp_length=0.01,position={at!r}"}),
        "preview road": variant({"road_height_mode": "preview", "preview_distance": 0.15},
                                road_height=np.where(t >= 2 * dt, 0.005, 0.0)),
    }


def check_state_round_trip(fmu_path: Path, model: str) -> tuple[bool, str]:
    """:func:`state_round_trip` in every regime of :func:`state_scenarios`."""
    results = [(name, *state_round_trip(fmu_path, model, sc)) for name, sc in state_scenarios(model).items()]
    return all(ok for _name, ok, _detail in results), "; ".join(f"{name}: {detail}" for name, _ok, detail in results)


def state_round_trip(fmu_path: Path, model: str, sc: Scenario | None = None) -> tuple[bool, str]:
    """Save at step 20, run to 40 (A); restore, run to 40 (B); deserialise, run (C); into instance 2 (D).

    A, B and C must be bit-identical; D (another instance) must agree to CROSS_INSTANCE_RTOL relative.
    """
    sc = sc or reference_scenario(model)
    n, m = len(next(iter(sc.inputs.values()))), 20
    with FmuRunner(fmu_path, "state1") as inst, FmuRunner(fmu_path, "state2") as other:
        _start(inst, sc)
        _steps(inst, sc, 0, m)
        t_save = inst.time
        state = inst.get_state()
        data = inst.serialize_state(state)
        a = _steps(inst, sc, m, n)
        inst.set_state(state, time=t_save)
        b = _steps(inst, sc, m, n)
        restored = inst.deserialize_state(data)
        inst.set_state(restored, time=t_save)
        c = _steps(inst, sc, m, n)
        inst.free_state(state)
        inst.free_state(restored)
        # A fresh instance, initialised differently, continues identically from the serialised state.
        _start(other, reference_scenario(model, n_steps=2))
        s2 = other.deserialize_state(data)
        other.set_state(s2, time=t_save)
        d = _steps(other, sc, m, n)
        other.free_state(s2)
    # Into another instance the continuation may differ by round-off only: the model's lazily filled
    # flat-road contact table depends (below the Newton tolerance) on each instance's own history.
    scale = np.maximum(np.max(np.abs(a), axis=0), 1e-300)
    rel = float(np.max(np.abs(a - d) / scale)) if a.shape == d.shape else math.inf
    results = {"get/set": _identical(a, b), "serialize/deserialize": _identical(a, c),
               "deserialize into a second instance": rel <= CROSS_INSTANCE_RTOL}
    detail = (f"get/set {'bit-identical' if results['get/set'] else 'DIFFERENT'}, serialize/deserialize "
              f"{'bit-identical' if results['serialize/deserialize'] else 'DIFFERENT'}, into a second instance "
              f"max rel. diff {rel:.2g} (<= {CROSS_INSTANCE_RTOL:g} required)")
    return all(results.values()), f"{detail}; {len(data)} bytes serialised"


def probe_state_capabilities(fmu_path: str | Path, model: str | None = None) -> tuple[bool, str]:
    """Used by the build: do FMU state get/set and serialisation give bit-identical continuations?"""
    fmu_path = Path(fmu_path)
    model = model or _model_of(fmu_path)
    try:
        return check_state_round_trip(fmu_path, model)
    except Exception as exc:
        return False, f"{type(exc).__name__}: {exc}"


def check_interleaved(fmu_path: Path, model: str) -> tuple[bool, str]:
    sc1 = reference_scenario(model)
    sc2 = reference_scenario(model)
    # A different load and road for the second instance, so a shared state would show.
    for name, arr in sc2.inputs.items():
        if name == "axle_z":
            sc2.inputs[name] = arr - 0.005
        elif name == "road_height":
            sc2.inputs[name] = -arr
        elif name.startswith("Fz"):
            sc2.inputs[name] = arr * 1.1
    n = len(next(iter(sc1.inputs.values())))
    with FmuRunner(fmu_path, "alone") as alone:
        a1 = alone.run(sc1.inputs, sc1.dt, sc1.parameters, sc1.outputs)
        a2 = alone.run(sc2.inputs, sc2.dt, sc2.parameters, sc2.outputs)
    a1, a2 = np.array(list(a1.values())).T, np.array(list(a2.values())).T
    with FmuRunner(fmu_path, "one") as i1, FmuRunner(fmu_path, "two") as i2:
        _start(i1, sc1)
        _start(i2, sc2)
        r1, r2 = [], []
        for k in range(n):
            i1.step(sc1.dt, _slice(sc1.inputs, k))
            i2.step(sc2.dt, _slice(sc2.inputs, k))
            r1.append(list(i1.get(sc1.outputs).values()))
            r2.append(list(i2.get(sc2.outputs).values()))
    r1, r2 = np.array(r1), np.array(r2)
    ok = _identical(a1, r1) and _identical(a2, r2) and not _identical(a1, a2)
    return ok, (f"instance 1 max |diff| = {_max_diff(a1, r1):.3g}, instance 2 max |diff| = {_max_diff(a2, r2):.3g}"
                f" (bit-identical required; the two runs differ from each other: {not _identical(a1, a2)})")


# ---- the bad-input matrix --------------------------------------------------------------------------------------
@dataclass
class BadCase:
    """One row of the bad-input matrix.

    Attributes:
        name: label.
        parameters: parameters set before initialisation (on top of the small mesh).
        init_inputs: inputs overriding the scenario's first sample before leaving initialisation.
        step_inputs: inputs overriding the scenario at the faulty (4th) step.
        dt: communication step of the faulty step [s] (None: the scenario's).
        status: expected status of the faulty call: "OK" or "Error" for the 4th step, or "Error" for
            ``fmi2ExitInitializationMode`` (a bad parameter or initial input).  After an Error the instance is in
            the FMI error state: it refuses steps with fmi2Error and reports fmi2Terminated until ``fmi2Reset`` or
            ``fmi2SetFMUstate``.
        must_contain: substrings the FMU's error message must contain (variable name, value).
        check: optional extra check on the outputs after the faulty step -> (ok, detail).
    """

    name: str
    status: str
    must_contain: tuple[str, ...] = ()
    parameters: dict | None = None
    init_inputs: dict | None = None
    step_inputs: dict | None = None
    dt: float | None = None
    check: Callable[[dict], tuple[bool, str]] | None = None


def _airborne(out: dict) -> tuple[bool, str]:
    return out["Fz"] == 0.0 and out["contact_length"] == 0.0, f"Fz = {out['Fz']!r} N (must be exactly 0)"


def bad_input_values(name: str) -> list[tuple[str, float]]:
    """(label, value) of the bad values of input ``name`` (:data:`tire_fmu.interface.INPUTS`): NaN, +inf, -inf,
    and just outside each bound of its range (the bound minus / plus half its magnitude, at least 1)."""
    from ..interface import INPUTS

    var = INPUTS[name]
    nan, inf = float("nan"), float("inf")
    values = [("NaN", nan), ("+inf", inf), ("-inf", -inf)]
    if var.minimum is not None:
        low = var.minimum - max(0.5 * abs(var.minimum), 1.0)
        values.append((f"{low!r} below its minimum", low))
    if var.maximum is not None:
        high = var.maximum + max(0.5 * abs(var.maximum), 1.0)
        values.append((f"{high!r} above its maximum", high))
    return values


def tire_bad_input_matrix() -> list[BadCase]:
    """The documented bad-input behaviour of TireRing (see the slave's module docstring / README).

    Every input of :data:`tire_fmu.interface.INPUTS` x {NaN, +inf, -inf, below its minimum, above its maximum}
    (:func:`bad_input_values`), set before a step (the per-step check of ``TireInstance.do_step``) and before
    leaving initialisation (the initial equilibrium's check): fmi2Error with a message naming the variable and
    the value; then the physical bad inputs and the step sizes, parameters and configuration.
    """
    from ..interface import INPUTS

    nan = float("nan")
    cases = []
    for name in INPUTS:
        for label, value in bad_input_values(name):
            cases.append(BadCase(f"{name} {label}", "Error", (name, repr(value)), step_inputs={name: value}))
            cases.append(BadCase(f"{name} {label} at initialisation", "Error", (name, repr(value)),
                                 init_inputs={name: value}))
    cases += [
        BadCase("airborne (axle 1 m above road)", "OK", init_inputs={"axle_z": 1.0}, step_inputs={"axle_z": 1.0},
                check=_airborne),
        BadCase("deep penetration (axle 5 cm above road)", "Error", ("axle_z", "0.05"),
                step_inputs={"axle_z": 0.05}),
    ]
    for dt in (1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0):
        cases.append(BadCase(f"communication step {dt:g} s", "OK", dt=dt))
    for dt in (0.0, -1e-3, 5e-7, 1.5, float("nan")):
        cases.append(BadCase(f"communication step {dt!r} s", "Error", ("communication step size", repr(dt)), dt=dt))
    cases += [
        BadCase("unknown parameter_set", "Error", ("parameter_set", "no_such_set"),
                parameters={"parameter_set": "no_such_set"}),
        BadCase("bad road_profile", "Error", ("road_profile", "bogus_road"),
                parameters={"road_profile": "bogus_road"}),
        BadCase("bad road_height_mode", "Error", ("road_height_mode", "sideways"),
                parameters={"road_height_mode": "sideways"}),
        BadCase("bad contact_mode", "Error", ("contact_mode", "glue"), parameters={"contact_mode": "glue"}),
        BadCase("out-of-range k_u", "Error", ("k_u", "-1"), parameters={"k_u": -1.0}),
        BadCase("drum_radius below 0.3 m", "Error", ("drum_radius", "0.1"), parameters={"drum_radius": 0.1}),
        BadCase("missing road CSV", "Error", ("road_profile", "missing.csv"),
                parameters={"road_profile": "/nonexistent/missing.csv"}),
        BadCase("n_modes >= n_nodes/2", "Error", ("n_modes", "70"), parameters={"n_modes": 70}),
        BadCase("NaN internal_step", "Error", ("internal_step", "nan"), parameters={"internal_step": nan}),
    ]
    return cases


def qc_bad_input_matrix() -> list[BadCase]:
    """The documented bad-input behaviour of QuarterCar (``fmu_build/quarter_car_model.py``), the tire's contract:
    a non-finite ``Fz`` or a bad step size is fmi2Error at the step, a bad parameter fmi2Error at
    ``fmi2ExitInitializationMode``, each with a message naming the variable and the value."""
    nan, inf = float("nan"), float("inf")
    cases = [BadCase(f"{label} Fz", "Error", ("Fz", repr(value)), step_inputs={"Fz": value})
             for label, value in (("NaN", nan), ("+inf", inf), ("-inf", -inf))]
    cases += [BadCase(f"communication step {dt!r} s", "OK", dt=dt) for dt in (1e-6, 1.0)]
    cases += [BadCase(f"communication step {dt!r} s", "Error", ("communication step size", repr(dt)), dt=dt)
              for dt in (0.0, -1e-3, 5e-7, 2.0, nan)]
    cases += [
        BadCase("negative m_s", "Error", ("m_s", "-1.0"), parameters={"m_s": -1.0}),
        BadCase("NaN k_s", "Error", ("k_s", "nan"), parameters={"k_s": nan}),
    ]
    return cases


_STATUS_NAMES = {2: "Discard", 3: "Error", 4: "Fatal"}


def run_bad_case(fmu_path: Path, model: str, case: BadCase, inst: FmuRunner | None = None) -> tuple[bool, str]:
    """Run one bad-input case: 3 good steps, the faulty step, then 3 good steps (checking recovery).

    A case that fails initialisation stops at ``fmi2ExitInitializationMode`` with fmi2Error.  A step that fails
    (fmi2Error) must leave the outputs as they were, refuse the next step, and continue bit-identically to a clean
    run after ``fmi2SetFMUstate`` with the state saved before it.
    """
    sc = reference_scenario(model, n_steps=8)
    own = inst is None
    inst = inst or FmuRunner(fmu_path, "bad_input")
    try:
        status, before, bad_setup, saved = _provoke(inst, sc, case)
        after = inst.get(sc.outputs)
        message = inst.get(["error_message"])["error_message"]
        problems = _judge(case, status, before, after, message, " | ".join(m[2] for m in inst.messages))
        if status == "Error" and not bad_setup:
            problems += _error_recovery_problems(inst, sc, saved, case)
        if status in ("Discard", "Error") and bad_setup:
            problems += _failed_instance_problems(inst, sc, status)
        shown = message if message else "(no message)"
        if problems:
            return False, f"{status}: " + "; ".join(problems) + f" -- message: {shown}"
        return True, f"{status}: {shown}" if case.status != "OK" else f"OK, {sc.outputs[0]}..."
    finally:
        if own:
            inst.close()
        else:
            inst.reset()


def _provoke(inst: FmuRunner, sc: Scenario, case: BadCase) -> tuple[str, dict | None, bool, Any]:
    """Initialise with the case's parameters/inputs and, if that succeeds, run up to and through its faulty step.

    Returns:
        (status of the first call that failed, or "OK"; the outputs before the faulty step or None; whether
        the case is a bad set-up, i.e. its parameters or initial inputs are the fault; the FMU state saved
        before a faulty step that is expected to fail with Error, else None).
    """
    inst.enter_initialisation({**sc.parameters, **(case.parameters or {})})
    inst.set({**_slice(sc.inputs, 0), **(case.init_inputs or {})})
    inst.messages.clear()
    bad_setup = bool(case.parameters or case.init_inputs) and case.status != "OK"
    try:
        inst.exit_initialisation()
    except RunError as exc:
        return _STATUS_NAMES.get(exc.status, str(exc.status)), None, bad_setup, None
    faulty_k = 0 if bad_setup else 3
    # A successful initialisation with overridden inputs means "run in that condition": keep them.
    held = dict(case.init_inputs or {}) if not bad_setup else {}
    for k in range(faulty_k):
        inst.step(sc.dt, {**_slice(sc.inputs, k), **held})
    inst.messages.clear()
    before = inst.get(sc.outputs)
    saved = inst.get_state() if case.status == "Error" and not bad_setup else None
    inputs = {**_slice(sc.inputs, faulty_k), **held, **(case.step_inputs or {})}
    try:
        inst.step(case.dt if case.dt is not None else sc.dt, inputs)
    except RunError as exc:
        return _STATUS_NAMES.get(exc.status, str(exc.status)), before, bad_setup, saved
    return "OK", before, bad_setup, saved


def _judge(case: BadCase, status: str, before, after: dict, message: str, logged: str) -> list[str]:
    """The status, the message (in ``error_message`` and the log), finite outputs, untouched outputs."""
    problems = []
    if status != case.status:
        problems.append(f"status {status}, expected {case.status}")
    for text in case.must_contain:
        if text not in message or text not in logged:
            problems.append(f"message lacks {text!r}")
    if not all(math.isfinite(v) for v in after.values()):
        problems.append(f"non-finite outputs {after}")
    if status in ("Discard", "Error") and before is not None and before != after:
        problems.append(f"outputs changed by a rejected step ({status})")
    if case.check is not None:
        ok, detail = case.check(after)
        if not ok:
            problems.append(detail)
    return problems


def _continuation_difference(inst: FmuRunner, sc: Scenario) -> float | None:
    """Steps 3-5 from the instance's current state against a clean run's: None if bit-identical, else the max
    difference."""
    cont = _steps(inst, sc, 3, 6)
    inst.reset()
    _start(inst, sc)
    clean = _steps(inst, sc, 0, 6)[3:]
    return None if _identical(cont, clean) else _max_diff(cont, clean)


def _error_recovery_problems(inst: FmuRunner, sc: Scenario, saved, case: BadCase) -> list[str]:
    """After a step's fmi2Error: fmi2Terminated, the next step refused naming the first cause, and
    ``fmi2SetFMUstate`` with the state saved before the step continues bit-identically to a clean run."""
    problems = []
    if inst.wants_to_terminate() is False:
        problems.append("fmi2GetBooleanStatus(fmi2Terminated) is false after a step's fmi2Error")
    inst.messages.clear()
    try:
        inst.state = "stepping"
        inst.step(sc.dt)                                 # inputs cannot be set in the error state
        problems.append("the instance accepted a step after fmi2Error")
    except RunError as exc:
        logged = " | ".join(m[2] for m in inst.messages)
        if exc.status != 3 or "refused" not in logged or not all(t in logged for t in case.must_contain):
            problems.append(f"the step after fmi2Error returned status {exc.status} with {logged!r}")
    if saved is None:
        return problems + ["no state saved before the faulty step"]
    inst.set_state(saved, time=3 * sc.dt)
    inst.free_state(saved)
    diff = _continuation_difference(inst, sc)
    if diff is not None:
        problems.append(f"fmi2SetFMUstate did not restore the state (max |diff| {diff:.3g})")
    return problems


def _failed_instance_problems(inst: FmuRunner, sc: Scenario, status: str) -> list[str]:
    """A failed initialisation asks to stop, and the failed instance keeps refusing steps."""
    problems = []
    if status == "Error" and inst.wants_to_terminate() is False:
        problems.append("fmi2GetBooleanStatus(fmi2Terminated) is false after a failed initialisation")
    try:
        inst.state = "stepping"
        inst.step(sc.dt, _slice(sc.inputs, 1))
        problems.append("a failed instance accepted a later step")
    except RunError as exc:
        if exc.status != {"Discard": 2, "Error": 3}[status]:
            problems.append(f"later step returned status {exc.status}")
    return problems


def check_capability_flags(fmu_path: Path, model: str) -> tuple[bool, str]:
    from fmpy import read_model_description

    cs = read_model_description(str(fmu_path)).coSimulation
    declared = bool(cs.canGetAndSetFMUstate) and bool(cs.canSerializeFMUstate)
    works, detail = probe_state_capabilities(fmu_path, model)
    return declared == works, (f"declared canGetAndSetFMUstate={cs.canGetAndSetFMUstate}, "
                               f"canSerializeFMUstate={cs.canSerializeFMUstate}; round trip works: {works}")


def rss_bytes() -> int:
    """Resident set size of this process [bytes]."""
    import psutil

    return psutil.Process().memory_info().rss


def measure_memory(fmu_path: Path, model: str, n_steps: int = 100_000, dt: float = 1e-3,
                   parameters: dict | None = None, inputs: dict | None = None) -> dict:
    """Run ``n_steps`` communication steps and sample the RSS; returns growth after warm-up [bytes].

    The first 10% of the steps are warm-up (allocator pools, caches); growth is the RSS at the end minus the
    RSS after warm-up.
    """
    from fmpy.fmi2 import fmi2Real, fmi2True, fmi2ValueReference

    sc = reference_scenario(model, n_steps=2, dt=dt)
    params = dict(sc.parameters if parameters is None else parameters)
    base = _slice(sc.inputs, 0) if inputs is None else dict(inputs)
    samples = []
    with FmuRunner(fmu_path, "memory", logging_on=False) as inst:
        inst.initialise(params, base)
        names = [n for n in base if inst.var(n).causality == "input"]
        vr_in = (fmi2ValueReference * len(names))(*[inst.var(n).vr for n in names])
        val_in = (fmi2Real * len(names))(*[base[n] for n in names])
        outs = [inst.var(n).vr for n in sc.outputs]
        vr_out = (fmi2ValueReference * len(outs))(*outs)
        val_out = (fmi2Real * len(outs))()
        comp, fmu = inst.fmu.component, inst.fmu
        t0 = time.perf_counter()
        warm = max(n_steps // 10, 1)
        gc.collect()
        start = rss_bytes()
        for k in range(n_steps):
            fmu.fmi2SetReal(comp, vr_in, len(names), val_in)
            fmu.fmi2DoStep(comp, k * dt, dt, fmi2True)
            fmu.fmi2GetReal(comp, vr_out, len(outs), val_out)
            if k == warm - 1:
                gc.collect()
                after_warm = rss_bytes()
            if (k + 1) % max(n_steps // 20, 1) == 0:
                samples.append(rss_bytes())
        gc.collect()
        end = rss_bytes()
        wall = time.perf_counter() - t0
    return {"n_steps": n_steps, "rss_start": start, "rss_after_warmup": after_warm, "rss_end": end,
            "growth_after_warmup": end - after_warm, "samples": samples, "seconds": wall,
            "seconds_per_step": wall / n_steps}


# ---- driver ----------------------------------------------------------------------------------------------------
def validate(fmu_path: str | Path, memory_steps: int = 0, memory_bound: int = 4 * 2 ** 20,
             progress: Callable[[CheckResult], None] | None = None) -> list[CheckResult]:
    """Run every compliance check on an FMU and return the results (see module docstring).

    Args:
        fmu_path: the ``.fmu``.
        memory_steps: communication steps of the RSS check (0 skips it).
        memory_bound: allowed RSS growth after warm-up [bytes].
        progress: called with each result as it completes.
    """
    fmu_path = Path(fmu_path)
    model = _model_of(fmu_path)
    results: list[CheckResult] = []

    def add(result: CheckResult):
        results.append(result)
        if progress:
            progress(result)

    add(_check("fmpy validate_fmu", lambda: check_fmpy_validation(fmu_path)))
    add(_check("FMI 2.0 XSD", lambda: check_xsd(fmu_path)))
    add(_check("units defined", lambda: check_units(fmu_path)))
    add(_check("every FMI call returns OK", lambda: check_all_calls_ok(fmu_path, model)))
    add(_check("reset and rerun bit-identical", lambda: check_reset_rerun(fmu_path, model)))
    add(_check("FMU state round trips", lambda: check_state_round_trip(fmu_path, model)))
    add(_check("two instances interleaved", lambda: check_interleaved(fmu_path, model)))
    add(_check("capability flags honest", lambda: check_capability_flags(fmu_path, model)))
    matrix = tire_bad_input_matrix() if model == "TireRing" else qc_bad_input_matrix()
    with FmuRunner(fmu_path, "bad_inputs") as inst:
        for case in matrix:
            add(_check(f"bad input: {case.name}", lambda c=case: run_bad_case(fmu_path, model, c, inst)))
    if memory_steps:
        def memory():
            m = measure_memory(fmu_path, model, memory_steps)
            ok = m["growth_after_warmup"] <= memory_bound
            return ok, (f"{m['n_steps']} steps in {m['seconds']:.1f} s: RSS {m['rss_after_warmup'] / 2**20:.1f} -> "
                        f"{m['rss_end'] / 2**20:.1f} MiB after warm-up, growth "
                        f"{m['growth_after_warmup'] / 2**20:+.2f} MiB (bound {memory_bound / 2**20:.0f} MiB)")
        add(_check(f"memory over {memory_steps} steps", memory))
    return results


def format_check(r: CheckResult, width: int = 0, max_line: int = 160) -> str:
    """One check: ``[PASS] name  detail  (seconds)``, a long detail wrapped onto indented lines."""
    import textwrap

    head = f"  [{'PASS' if r.passed else 'FAIL'}] {r.name:<{width}}"
    text = f"{r.detail}  ({r.seconds:.2f} s)"
    if len(head) + 2 + len(text) <= max_line:
        return f"{head}  {text}"
    return head + "\n" + "\n".join(textwrap.wrap(text, max_line - 9, initial_indent=" " * 9,
                                                   subsequent_indent=" " * 9))


def format_verdict(results: list[CheckResult]) -> str:
    """The closing line: how many checks passed, and which failed."""
    failed = [r for r in results if not r.passed]
    return (f"{len(results) - len(failed)}/{len(results)} checks passed"
            + (f"; FAILED: {', '.join(r.name for r in failed)}" if failed else ""))


def format_report(fmu_path: str | Path, results: list[CheckResult]) -> str:
    """Readable report: one line per check, then a summary."""
    width = max(len(r.name) for r in results) if results else 10
    lines = [f"FMI 2.0 compliance of {fmu_path}", ""]
    lines += [format_check(r, width) for r in results]
    lines += ["", format_verdict(results)]
    return "\n".join(lines)


# ---- a parameter set checked before a run (issue 21: libcosim aborts on fmi2ExitInitializationMode's fmi2Error) ----
def check_parameters(parameter_set: str, assignments: dict[str, str] | None = None) -> tuple[bool, str, dict]:
    """Run the FMU's own initialisation on ``parameter_set`` with ``assignments``, without an FMU.

    The checks are those of ``fmi2ExitInitializationMode`` (the FMU wraps the same
    :class:`~tire_fmu.models.instance.TireInstance`, with FMI semantics: a value equal to its start value does
    not override the set), so a set that passes here initialises in any master.

    Args:
        parameter_set: a built-in set's name or a parameter-set file, as the FMU's ``parameter_set``.
        assignments: variable name -> value as text (``"2e5"``, ``"120"``, ``"preview"``): parameters and initial
            inputs, as a master would set them before leaving initialisation mode.

    Returns:
        (ok, the FMU's message or a summary, the outputs of the static equilibrium [SI units]; empty if not ok).

    Raises:
        ValueError: an unknown variable (with the closest names), an output, or a value of the wrong type.
    """
    import difflib

    from ..interface import ERROR, all_variables
    from ..models.instance import TireInstance

    messages: list[str] = []
    instance = TireInstance(log=lambda status, text: messages.append(text) if status >= ERROR else None,
                            start_keeps_set=True)
    variables = all_variables()
    values: dict[str, Any] = {"parameter_set": parameter_set}
    for name, text in (assignments or {}).items():
        var = variables.get(name)
        if var is None:
            close = difflib.get_close_matches(name, list(variables), n=3)
            hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
            raise ValueError(f"{name!r} is not a variable of the TireRing FMU{hint}")
        if var.causality not in ("parameter", "input"):
            raise ValueError(f"{name!r} is {var.causality!r}: only parameters and inputs can be set")
        try:
            values[name] = {"Real": float, "Integer": int, "String": str}[var.type](text)
        except ValueError:
            raise ValueError(f"{name} = {text!r}: not a {var.type} value") from None
    for name, value in values.items():
        instance.set(name, value)
    instance.enter_initialisation()
    if instance.exit_initialisation() != 0:
        return False, messages[-1] if messages else instance.values["error_message"], {}
    outputs = {name: instance.get(name) for name in OUTPUT_NAMES}
    return True, (f"parameter set {parameter_set!r} with {len(values) - 1} assignment(s) initialises: static "
                  f"Fz = {outputs['Fz']:.6g} N at axle_z = {instance.get('axle_z'):.6g} m"), outputs
