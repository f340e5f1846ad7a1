"""Developer benchmark of the compiled hot path (issue 13): the goals table, the contact solve, profiles.

``tire-fmu bench`` is the one entry with a verdict per goal of issue 13 (:mod:`tire_fmu.studies.bench`; this
script prints the same table first with ``--goals``).  The sections here add the detail behind the figures (every
time is the minimum over ``--repeat`` runs: the machine is shared and noisy):

- ``contact``: one contact solve at 360 nodes / 30 modes, 0.8 x 7179 N, at rest: cold (new solver sharing the
  compliance kernels) and warm (re-solve after a 0.1 mm move); and a *rough-road* sequence: the footprint
  moving over the seeded random road ``ROUGH_ROAD`` by 4.17 mm per solve (30 km/h, 0.5 ms internal step) at a
  fixed loaded radius, time per solve, with the Newton statistics (factorisations, iterations, sets per solve).
- ``threads``: the rough-road contact sequence solved by 1, 2 and 4 independent solvers, one after the other and
  in as many threads; throughput ratio (sequential time / threaded time: 2 is perfect scaling on 2 cores).
- ``cleat``: the 0.4 LI / 30 km/h cleat scenario, real-time factor in the Python model at 1 ms and at the
  scenario's 0.5 ms communication steps, and through the FMU (fmpy) at both.
- ``rough``: a flat road with the random profile ``ROUGH_ROAD`` (4 mm RMS), 4000 N, 30 km/h, 1 ms steps, 1 s:
  wall time per communication step in the Python model and through the FMU.

Real-time factors are those of :mod:`tire_fmu.simulation.runner` ("Timing"), as the scenario JSON and
``tire-fmu bench`` report them: the stepping loop's wall time over the simulated time; the run's reset and
initialisation (static equilibrium) is reported beside it (``*_initialise_s``).
- ``init``: reset + initialisation on the rough road, one instance alone and two in two threads at once.
- ``step_threads``: the model's compiled step in a compiled loop (no Python between steps), two models in two
  threads against one after the other: what the machine gives the step kernel itself.
- ``profile``: the top entries (by own time) of a cProfile of the Python cleat run at 0.5 ms.
- ``first``: first instantiation + initialisation of the FMU in a fresh process (fmpy), with an empty compile
  cache (seeded from the one the FMU carries) and again (warm); ``benchmarks/bench_first_use.py`` measures first
  use in detail (empty user caches, the FMU without its carried cache, the first 250 steps).

Usage: ``python benchmarks/bench_perf.py [--goals] [--only contact,threads,init,step_threads] [--repeat 5] [--json]``
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import sys
import tempfile
import threading
import time

import numpy as np

from tire_fmu.studies.bench import (OUTPUTS, ROUGH_LOAD, ROUGH_ROAD, ROUGH_SPEED, alternating_resolve,  # noqa: F401
                                    best_time, cleat_case, first_instantiation, loaded_radius, rough_case)


# ---- contact level ----------------------------------------------------------------------------------------
def rough_sequence(n: int = 400):
    """(params, loaded radius, road heights per solve (n, nb), z_max) of the rough-road contact sequence."""
    from tire_fmu.parameters import load_parameter_set
    from tire_fmu.physics.contact import ContactSolver
    from tire_fmu.roads.profiles import Road, profile_from_spec

    p = load_parameter_set()
    s = ContactSolver(p)
    R_l = loaded_radius(s, ROUGH_LOAD)
    road = Road(profile_from_spec(ROUGH_ROAD))
    z_max = road.max_height()
    band = s.candidate_nodes(R_l, z_max)
    x = -s.R_e * s.phi[band]
    seg = s.R_e * s.dphi
    ds = ROUGH_SPEED * 5e-4
    z = np.array([road.segment_height(1.0 + k * ds, x, seg) for k in range(n)])
    return p, R_l, z, z_max


def _solve_sequence(solver, R_l, z, z_max):
    """Solve on each row of road heights z (nb,) as the model's steps do (band, solve, forces)."""
    lean = hasattr(solver, "solve_band")
    for row in z:
        if lean:
            solver.solve_band(R_l, solver.band(R_l, z_max), row)
            solver.forces()
        else:                                        # the numpy solver before issue 13
            solver.solve(R_l, lambda _x, row=row: row, z_max)


def contact_figures(repeat: int) -> dict:
    from tire_fmu.parameters import load_parameter_set
    from tire_fmu.physics.contact import ContactSolver
    from tire_fmu.physics.flexible_ring import RingCompliance

    p = load_parameter_set()
    R_l = loaded_radius(ContactSolver(p), 0.8 * 7179.0)
    compliance = RingCompliance(p, 0.0)
    warm_solver = ContactSolver(p, compliance=compliance)
    warm_solver.solve(R_l)
    warm = alternating_resolve(warm_solver, R_l)

    pr, R_r, z, z_max = rough_sequence()
    rough = ContactSolver(pr)
    _solve_sequence(rough, R_r, z, z_max)
    n_rough = [rough.solve(R_r, lambda _x, row=row: row, z_max).n_contact for row in z[:50]]
    t_rough = best_time(lambda: _solve_sequence(rough, R_r, z, z_max), repeat)
    stats = np.zeros(3)
    for row in z:                                    # factorisations, Newton iterations, contact sets per solve
        rough.solve_band(R_r, rough.band(R_r, z_max), row)
        stats += rough._res[[10, 5, 9]]
    stats /= len(z)
    return {"rough_road_factorisations_per_solve": float(stats[0]),
            "rough_road_newton_iterations_per_solve": float(stats[1]),
            "rough_road_sets_per_solve": float(stats[2]),
            "cold_solve_ms": 1e3 * best_time(lambda: ContactSolver(p, compliance=compliance).solve(R_l), 4 * repeat),
            "warm_resolve_0p1mm_ms": 1e3 * best_time(warm, 20 * repeat),
            "rough_road_solve_us": 1e6 * t_rough / len(z),
            "rough_road_contact_nodes": float(np.mean(n_rough))}


def thread_figures(repeat: int, counts=(1, 2, 4)) -> dict:
    """Sequential vs threaded throughput of independent contact solvers on the rough-road sequence.

    Each solver solves the 400-step sequence 4 times (about 0.15 s per solver after the port); the ratio is the
    best sequential time over the best threaded time (2 = perfect on 2 free cores).  Other load on the
    machine shows in ``load_average``: on a 2-core machine one busy core from elsewhere caps the ratio near 1.
    """
    from tire_fmu.physics.contact import ContactSolver

    p, R_l, z, z_max = rough_sequence(400)
    z = np.concatenate([z] * 4)
    out = {}
    for n in counts:
        solvers = [ContactSolver(p) for _ in range(n)]
        for s in solvers:
            _solve_sequence(s, R_l, z, z_max)        # warm-up: compile, caches

        def sequential(solvers=solvers):
            for s in solvers:
                _solve_sequence(s, R_l, z, z_max)

        def threaded(solvers=solvers):
            threads = [threading.Thread(target=_solve_sequence, args=(s, R_l, z, z_max)) for s in solvers]
            for t in threads:
                t.start()
            for t in threads:
                t.join()

        t_seq = t_par = float("inf")
        for _ in range(repeat):                       # interleaved: both see the same machine load
            t_seq = min(t_seq, best_time(sequential, 1))
            t_par = min(t_par, best_time(threaded, 1))
        out[f"threads_{n}_sequential_s"] = t_seq
        out[f"threads_{n}_threaded_s"] = t_par
        out[f"threads_{n}_throughput_ratio"] = t_seq / t_par
    out["load_average_1min"] = os.getloadavg()[0]
    return out


# ---- model level ------------------------------------------------------------------------------------------
def init_thread_figures(repeat: int, fmu: bool) -> dict:
    """Reset + initialisation of the rough road (static equilibrium), one instance alone and two in two threads
    at the same moment (as every pair of the thread benchmark starts): wall time per instance, best of
    ``repeat``, through the FMU (fmpy) or the Python runner."""
    from tire_fmu.simulation.fmu_cache import ensure_fmu
    from tire_fmu.simulation.fmu_runner import FmuRunner
    from tire_fmu.simulation.python_runner import PythonRunner

    settings, inputs, _ = rough_case(1e-3, 0.01)
    first = {k: float(v[0]) for k, v in inputs.items()}
    runners = [FmuRunner(ensure_fmu(), instance_name=f"init_{k}") if fmu else PythonRunner() for k in range(2)]
    walls = {}

    def init(k):
        t0 = time.perf_counter()
        runners[k].initialise(settings, first, start_time=0.0)
        walls[k] = time.perf_counter() - t0

    try:
        init(0), init(1)                                  # warm-up
        alone = parallel = float("inf")
        for _ in range(repeat):
            init(0)
            alone = min(alone, walls[0])
            threads = [threading.Thread(target=init, args=(k,)) for k in range(2)]
            for th in threads:
                th.start()
            for th in threads:
                th.join()
            parallel = min(parallel, max(walls.values()))
    finally:
        for r in runners:
            r.close()
    kind = "fmu" if fmu else "python"
    return {f"init_alone_{kind}_ms": 1e3 * alone, f"init_two_in_parallel_{kind}_ms": 1e3 * parallel}


def step_kernel_thread_figures(pairs: int = 12) -> dict:
    """The model's compiled step on the rough road called in a compiled loop (no Python between steps; Python only
    for the kernel's rare table and band requests), two models in two threads against one after the other, 300
    steps each: the median over ``pairs`` pairs of the throughput ratio and of the CPU time's growth in
    parallel.  What the machine gives the step kernel itself, without the GIL or the FMI layer."""
    import statistics

    import numba

    from tire_fmu.physics import ring_step as rs
    from tire_fmu.simulation.python_runner import PythonRunner

    @numba.njit(nogil=True)
    def steps(n, st, w, backup, pv, rd, tab, cx, out, vin):
        for k in range(n):
            for i in range(len(vin)):
                w[rs.W_NEW + i] = vin[i]
            code = rs.step_kernel(st, w, backup, pv, rd, tab, cx, out)
            if code != rs.DONE:
                return k, code
        return n, rs.DONE

    settings, inputs, _ = rough_case(1e-3, 0.01)
    first = {k: float(v[0]) for k, v in inputs.items()}
    vin = np.array([float(inputs[k][0]) for k in ("road_height", "axle_x", "axle_z", "speed", "drive_torque")]
                   + [1e-3])
    models = []
    for _ in range(2):
        r = PythonRunner()
        r.initialise(settings, first, start_time=0.0)
        model = r.instance.model
        models.append(getattr(model, "inner", model))    # the in-plane model under the out-of-plane layer

    def run(m, n=300):
        done = 0
        while done < n:
            route = m.road_contact.route_for(float(vin[3]))
            k, code = steps(n - done, m._st, m._w, m._backup, m._pv, route.rd, route.table.tab, route.arrays(),
                            m.output_vector, vin)
            done += k
            if code == rs.NEED_POINT:
                route.table.fill(int(m._w[rs.W_POINT]))
            elif code == rs.NEED_BAND:
                route.set_band(int(m._w[rs.W_POINT]))
            elif code != rs.DONE:
                raise RuntimeError(f"step kernel returned {code}")

    cpu = {}

    def timed(k):
        c0 = time.thread_time()
        run(models[k])
        cpu[k] = time.thread_time() - c0

    timed(0), timed(1)                                    # warm-up: compile
    ratios, growth = [], []
    for _ in range(pairs):
        t0 = time.perf_counter()
        timed(0), timed(1)
        t_seq, c_seq = time.perf_counter() - t0, sum(cpu.values())
        threads = [threading.Thread(target=timed, args=(k,)) for k in range(2)]
        t0 = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        ratios.append(t_seq / (time.perf_counter() - t0))
        growth.append(sum(cpu.values()) / c_seq)
    return {"step_kernel_2_threads_ratio_median": statistics.median(ratios),
            "step_kernel_2_threads_ratio_best": max(ratios),
            "step_kernel_2_threads_cpu_growth_median": statistics.median(growth),
            "load_average_1min": os.getloadavg()[0]}


def _cleat_case(dt: float):
    return cleat_case(dt)


def _rough_case(dt: float, duration: float = 1.0):
    return rough_case(dt, duration)


def _python_vs_fmu(case, dt: float, repeat: int, fmu: bool) -> dict:
    from tire_fmu.simulation.python_runner import PythonRunner

    settings, inputs, sim = case
    n = len(inputs["axle_z"])
    runners = {"python": lambda: PythonRunner()}
    if fmu:
        from tire_fmu.simulation.fmu_cache import shared_runner

        shared_runner()                              # load once: runs are measured, not loading
        runners["fmu"] = shared_runner
    best = dict.fromkeys(runners, float("inf"))
    best_init = dict.fromkeys(runners, float("inf"))
    results = {}
    for name, make in runners.items():
        results[name] = make().run(inputs, dt, settings, OUTPUTS)      # warm-up
    for _ in range(repeat):
        for name, make in runners.items():
            runner = make()
            runner.run(inputs, dt, settings, OUTPUTS)
            best[name] = min(best[name], runner.last_timing.stepping_s)
            best_init[name] = min(best_init[name], runner.last_timing.initialise_s)
    out = {}
    for name, wall in best.items():
        out[f"{name}_real_time_factor"] = wall / sim
        out[f"{name}_per_step_us"] = 1e6 * wall / n
        out[f"{name}_initialise_s"] = best_init[name]
    if fmu:
        out["fmu_vs_python_max_rel_diff"] = max(
            float(np.max(np.abs(results["fmu"][k] - results["python"][k]))
                  / max(float(np.max(np.abs(results["python"][k]))), 1e-300)) for k in OUTPUTS)
    return out


def cleat_figures(repeat: int, fmu: bool) -> dict:
    out = {}
    for dt in (1e-3, 5e-4):
        tag = f"{dt * 1e3:g}ms"
        out.update({f"{k}_{tag}": v for k, v in _python_vs_fmu(_cleat_case(dt), dt, repeat, fmu).items()})
    return out


def rough_figures(repeat: int, fmu: bool) -> dict:
    return {f"{k}_1ms": v for k, v in _python_vs_fmu(_rough_case(1e-3), 1e-3, repeat, fmu).items()}


def profile_figures(top: int = 14) -> dict:
    from tire_fmu.simulation.python_runner import PythonRunner

    settings, inputs, _sim = _cleat_case(5e-4)
    PythonRunner().run(inputs, 5e-4, settings, OUTPUTS)
    pr = cProfile.Profile()
    pr.enable()
    PythonRunner().run(inputs, 5e-4, settings, OUTPUTS)
    pr.disable()
    buf = io.StringIO()
    stats = pstats.Stats(pr, stream=buf)
    stats.sort_stats("tottime").print_stats(top)
    lines = [ln.rstrip() for ln in buf.getvalue().splitlines() if ln.strip()]
    head = [ln for ln in lines if "function calls" in ln]
    rows = [ln for ln in lines if ln.strip()[:1].isdigit()][:top]
    # the contact solves' share: cumulative time of ContactSolver.solve / solve_band
    solve = sum(v[3] for (f, _line, name), v in stats.stats.items()
                if f.endswith(os.path.join("physics", "contact.py")) and name in ("solve", "solve_band"))
    calls = sum(v[1] for (f, _line, name), v in stats.stats.items()
                if f.endswith(os.path.join("physics", "contact.py")) and name in ("solve", "solve_band"))
    total = sum(v[2] for v in stats.stats.values())
    return {"profile_total": head[0].strip() if head else "", "contact_solve_calls": calls,
            "contact_solve_cumulative_s": solve, "profile_total_s": total, "profile_top": rows}


def first_instantiation_figures() -> dict:
    """Fresh-process extraction + instantiation + initialisation + first step of the FMU (fmpy only in that process,
    so the FMU's embedded package runs): compile cache empty (seeded from the FMU's carried cache), then warm, twice."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        for label in ("empty", "warm", "warm_again"):
            out[f"first_{label}_s"] = first_instantiation(cache)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="contact,threads,cleat,rough,profile")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--no-fmu", action="store_true", help="Python model only")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON line at the end")
    parser.add_argument("--goals", action="store_true", help="first the goals table of `tire-fmu bench --quick`")
    args = parser.parse_args(argv)
    if args.goals:
        from types import SimpleNamespace

        from tire_fmu.studies import bench

        bench.main(SimpleNamespace(quick=True, full=False, json=False, profile=False, only=None))
    only = set(args.only.split(","))
    figures = {}
    sections = [("contact", lambda: contact_figures(args.repeat)), ("threads", lambda: thread_figures(args.repeat)),
                ("cleat", lambda: cleat_figures(max(args.repeat // 2, 1), not args.no_fmu)),
                ("rough", lambda: rough_figures(max(args.repeat // 2, 1), not args.no_fmu)),
                ("init", lambda: init_thread_figures(args.repeat, not args.no_fmu)),
                ("step_threads", step_kernel_thread_figures),
                ("profile", profile_figures), ("first", first_instantiation_figures)]
    for name, fn in sections:
        if name not in only:
            continue
        figures[name] = fn()
        print(f"== {name}", flush=True)
        for k, v in figures[name].items():
            if isinstance(v, list):
                print(f"  {k}:")
                for line in v:
                    print(f"    {line}")
            else:
                print(f"  {k}: {v:.4g}" if isinstance(v, float) else f"  {k}: {v}", flush=True)
    if args.json:
        print(json.dumps(figures, separators=(",", ":")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
