"""Compile the FMU's kernels at build time, in the FMU's own renamed package (run by :mod:`fmu_build.build`; TireRing,
and the Vehicle FMU with :data:`VEHICLE_SCENARIOS`).

Usage: ``python warm_kernels.py RESOURCES`` in a subprocess whose ``TIRE_FMU_NUMBA_CACHE`` is the (empty) folder
the compiled kernels go to.  ``RESOURCES`` is the staged ``resources/`` folder of the FMU being built: its
``fmu_bootstrap.py`` loads the renamed package (``tire_fmu_<hash>``) exactly as in a master, and the slave of one
instance is driven through :data:`SCENARIOS` -- initialisation and steps on each kind of road and contact the
interface offers -- so that every specialisation of every kernel a master can reach is compiled and written to the
cache (numba compiles one specialisation per argument-type signature, and each route of the model calls the
kernels with its own).  The build then carries that cache in the FMU (``resources/numba_cache/``), and the
bootstrap seeds the user's cache from it (:func:`tire_fmu.numerics._jit.seed_cache`).

Reproducible bytes: the order of the scenarios is fixed (numba numbers the specialisations of a function, and
the unique names in their code, in the order they are compiled), the build runs this with ``PYTHONHASHSEED=0``,
and :func:`_without_type_annotations` leaves out of each cache file the type annotation numba stores for
``inspect_types()`` -- a text dump of the typed IR that holds the source file's path (a temporary folder of the
build) and ``repr``s with memory addresses (``<function searchsorted at 0x7ff83b32c540>``), the only bytes in
which two builds' cache files differ (measured: each of the 69 data files by the path, 31 of them also by
addresses; the 66 index files not at all).  Loading the code does not use it.  It prints one JSON line: the
scenarios, the number of specialisations compiled and whether the annotations were left out.  It runs no master
and imports no fmpy: the FMI layer adds no kernels.  A new route of the model (a new input, road or contact kind)
needs its scenario here, or a fresh process compiles that route at its first use.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import shutil
import sys
import tempfile

# Scenarios: (string parameters, real parameters, initial inputs, steps, communication step [s], input function of
# the step index -> {input: value} or None).  Roads start 0.3 m ahead so that the footprint meets them
# within the steps (8 m/s, 1 ms: 8 mm per step).
_BASE = {"axle_z": 0.30, "speed": 8.0}
SCENARIOS = (
    ("flat", {}, {}, _BASE, 300, 1e-3, None),
    ("flat, half-ms steps, varying inputs", {}, {}, _BASE, 200, 5e-4,
     lambda k: {"axle_z": 0.30 + 0.002 * math.sin(0.05 * k), "axle_x": 1e-4 * k, "drive_torque": 50.0,
                "road_height": 0.001 * math.sin(0.02 * k)}),
    ("at rest", {}, {}, {"axle_z": 0.30, "speed": 0.0}, 50, 1e-3, None),
    ("random road", {"road_profile": "random:rms=0.004,seed=1"}, {}, _BASE, 150, 1e-3, None),
    ("rectangular cleat", {"road_profile": "rectangular_cleat:height=0.01,width=0.02,position=0.3"}, {}, _BASE,
     120, 1e-3, None),
    ("trapezoidal cleat", {"road_profile": "trapezoidal_cleat:height=0.01,top_width=0.02,ramp_length=0.01,"
                                            "position=0.3"}, {}, _BASE, 120, 1e-3, None),
    ("half-round cleat", {"road_profile": "half_round_cleat:radius=0.01,centre=0.3"}, {}, _BASE, 120, 1e-3, None),
    ("step", {"road_profile": "step:height=0.005,position=0.3"}, {}, _BASE, 120, 1e-3, None),
    ("pothole", {"road_profile": "pothole:depth=0.005,length=0.05,position=0.3"}, {}, _BASE, 120, 1e-3, None),
    ("preview road height", {"road_height_mode": "preview"}, {"preview_distance": 0.2}, _BASE, 150, 1e-3,
     lambda k: {"road_height": 0.003 * math.sin(0.05 * k)}),
    ("run-out", {"rro_profile": "harmonics:1=0.0005@0,2=0.0002@30"}, {}, _BASE, 120, 1e-3, None),
    ("drum with run-out", {"rro_profile": "harmonics:1=0.0005@0"}, {"drum_radius": 0.854}, _BASE, 120, 1e-3,
     None),
    ("drum", {}, {"drum_radius": 0.854}, _BASE, 100, 1e-3, None),
    ("single-point contact", {"contact_mode": "single_point"}, {}, _BASE, 100, 1e-3,
     lambda k: {"road_height": 0.002 * math.sin(0.05 * k)}),
    # reversing (issue 22): the contact solver and flat table at a negative spin, the brush relaxing with |V|,
    # at a 2 deg slip angle
    ("reversing", {}, {}, {"axle_z": 0.30, "speed": -8.0}, 100, 1e-3,
     lambda k: {"lateral_velocity": -8.0 * math.tan(math.radians(2.0))}),
    # the world road (issue 22): a grid road (its CSV written by warm(), {grid}) under a tire moving across y (the
    # section recomputed in place, the cross-slope output), and a cross slope at a half-track axle_y = 0.775 m
    ("grid road, moving axle_y", {"road_profile": "grid:path={grid}"}, {}, {**_BASE, "axle_y": 0.1}, 120, 1e-3,
     lambda k: {"axle_y": 0.1 + 0.004 * k}),
    ("cross slope", {"road_profile": "flat:cross_slope=0.02"}, {}, {"axle_z": 0.30 + 0.02 * 0.775, "speed": 8.0,
                                                                    "axle_y": 0.775}, 100, 1e-3, None),
    # the wheel's heading (issue 22): the grid road with a cross slope sampled along a turning heading (the line's
    # samples in place, its gradient for road_cross_slope); a turning heading on the flat road (the projection only)
    ("grid road at a heading", {"road_profile": "grid:path={grid},cross_slope=0.01"}, {},
     {**_BASE, "axle_y": 0.1, "heading": 0.3}, 120, 1e-3,
     lambda k: {"heading": 0.3 + 0.001 * k, "axle_x": 0.0076 * k, "axle_y": 0.1 + 0.0024 * k}),
    ("flat road at a heading", {}, {}, {**_BASE, "heading": 0.5}, 60, 1e-3,
     lambda k: {"heading": 0.5 + 0.001 * k, "axle_x": 0.007 * k, "axle_y": 0.0038 * k}),
    # spin mode 'speed' (issue 22): the rim spin prescribed (an infinite rim inertia in the kernels' parameters)
    ("spin mode speed", {"spin_mode": "speed"}, {}, {"axle_z": 0.30, "speed": 8.0, "spin_speed": 25.0}, 100, 1e-3,
     lambda k: {"spin_speed": 25.0 + 0.01 * k}),
)

#: the Vehicle FMU's warm-up (issue 23 item 4): its kernels are the body's step (tire_fmu/physics/vehicle_body.py), one
#: route whatever the driver or the spin does (those are values, not argument types): initialisation (the outputs)
#: and steps with the speed controller on
VEHICLE_SCENARIOS = (("body", {}, {"driver_speed": 16.0}, {}, 20, 1e-3, None),)

#: the grid road of the warm-up [m]: first row a corner cell then y, each further row x then z per y (a 1 cm bump
#: 0.32 .. 0.38 m ahead at y >= 0.3 m, ramping up from y = 0.2 m; level elsewhere).  warm() writes it to a temporary
#: file: its path is data read at initialisation, in no compiled code, so the cache bytes do not depend on it
_GRID_CSV = ("x\\y,-1.0,0.2,0.3,1.0\n-1.0,0,0,0,0\n0.3,0,0,0,0\n0.32,0,0,0.01,0.01\n0.38,0,0,0.01,0.01\n"
             "0.4,0,0,0,0\n10.0,0,0,0,0\n")


def _without_type_annotations() -> bool:
    """Make numba store an empty type annotation in the cache files this process writes (see the module docstring);
    False if this numba's compile result has another layout (the files are then written as numba writes them)."""
    try:
        from numba.core.compiler import CompileResult
    except ImportError:                          # pragma: no cover - another numba layout
        return False
    reduce = getattr(CompileResult, "_reduce", None)
    if reduce is None:                           # pragma: no cover
        return False

    def _reduce(self):
        parts = reduce(self)
        # numba 0.60-0.68: (libdata, fndesc, environment, signature, objectmode, lifted, typeann, reload_init,
        # referenced_envs); the annotation is the str of the TypeAnnotation, "# File: <path>" first
        if len(parts) == 9 and isinstance(parts[6], str) and parts[6].startswith("# File:"):
            parts = (*parts[:6], "", *parts[7:])
        return parts

    CompileResult._reduce = _reduce
    return True


def _load_bootstrap(resources: str):
    spec = importlib.util.spec_from_file_location("_tire_fmu_warm_bootstrap", os.path.join(resources, "fmu_bootstrap.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _specialisations(package: str) -> int:
    import numba.core.registry as registry

    seen = {}
    for name, module in list(sys.modules.items()):
        if name.startswith(package + "."):
            for obj in vars(module).values():
                if isinstance(obj, registry.CPUDispatcher):
                    seen[id(obj)] = len(obj.overloads)
    return sum(seen.values())


def warm(resources: str) -> dict:
    """Drive one slave of the staged FMU through :data:`SCENARIOS`; raise on any status but OK."""
    with open(os.path.join(resources, "fmu_runtime.json"), encoding="utf-8") as fh:
        config = json.load(fh)
    blank = _without_type_annotations()
    boot = _load_bootstrap(resources)
    slave, why = boot.instantiate(resources, config["guid"], "warm_kernels", False, False)
    if slave is None:
        raise RuntimeError(f"the staged FMU does not instantiate: {why}")
    vr = {v.name: k for k, v in enumerate(slave.variables)}

    def check(status, what):
        if status != 0:
            text = "; ".join(m for _, _, m in slave.messages[-3:])
            raise RuntimeError(f"warm-up {what}: status {status}: {text}")
        slave.messages.clear()

    grid_dir = tempfile.mkdtemp(prefix="tire_fmu_warm_")
    grid = os.path.join(grid_dir, "grid.csv")
    with open(grid, "w", encoding="utf-8") as fh:
        fh.write(_GRID_CSV)
    scenarios = VEHICLE_SCENARIOS if config.get("model_identifier") == "Vehicle" else SCENARIOS
    try:
        _drive(slave, vr, check, grid, scenarios)
    finally:
        shutil.rmtree(grid_dir, ignore_errors=True)
    return {"scenarios": [s[0] for s in scenarios], "specialisations": _specialisations(config["package"]),
            "annotations_left_out": blank}


def _fast_steps(slave, t: float, dt: float, check, name: str) -> None:
    """Up to three steps by the one-call step (tire_fmu/models/fast_step.py) through its C entry, as the native layer
    runs them, then the Python step that learns of them (and finishes a step the entry stopped): the entry compiled
    (one signature, int64(int64): one scenario)."""
    fast = slave._fast
    io_in = sys.modules[type(fast).__module__].IO_IN          # the FMU package's own fast_step module
    for _ in range(3):
        if fast(t, dt) != 0:
            break
        t += dt
    slave.fast_sync(t, fast.io[io_in:io_in + 12])
    check(slave.do_step_cached(t, dt, True)[0], f"{name}: the step after one-call steps")


def _drive(slave, vr: dict, check, grid: str, scenarios=SCENARIOS) -> None:
    """Run every scenario of ``scenarios`` on one slave (``{grid}`` in a string: the grid CSV's path)."""
    for name, strings, reals, start, steps, dt, inputs in scenarios:
        check(slave.reset(), f"{name}: reset")
        check(slave.setup_experiment(0.0, None, None), f"{name}: setup")
        check(slave.enter_initialization_mode(), f"{name}: enter initialisation")
        if strings:
            text = [v.replace("{grid}", grid) for v in strings.values()]
            check(slave.set_string(tuple(vr[k] for k in strings), text), f"{name}: strings")
        values = {**reals, **start}
        check(slave.set_real(tuple(vr[k] for k in values), list(values.values())), f"{name}: reals")
        check(slave.exit_initialization_mode(), f"{name}: exit initialisation")
        t = 0.0
        for k in range(steps):
            if inputs is not None:
                u = inputs(k)
                check(slave.set_real(tuple(vr[n] for n in u), list(u.values())), f"{name}: inputs")
            # the native layer's call: the step, and (TireRing) the plan of the one-call step, which compiles its C
            # entry; a slave without do_step_cached or without a plan steps as before
            step = getattr(slave, "do_step_cached", None)
            result = step(t, dt, True) if step is not None else (slave.do_step(t, dt, True),)
            check(result[0], f"{name}: step {k}")
            plan = result[2] if len(result) > 2 else None
            if plan is not None and k == steps - 1 and name == "random road":
                _fast_steps(slave, t + dt, dt, check, name)
            t += dt
        if name == "flat":          # the FMU state round trip of a master (fmi2GetFMUstate / fmi2SetFMUstate)
            status, snapshot = slave.get_fmu_state(2, t)
            check(status, "get state")
            check(slave.set_fmu_state(snapshot)[0], "set state")
            check(slave.do_step(t, dt, True), "step after set state")
        check(slave.terminate(), f"{name}: terminate")


if __name__ == "__main__":
    print(json.dumps(warm(sys.argv[1])))
