"""The vehicle's SSP 1.0 package (issue 23) in three masters: the project's fixed-step master over fmpy, libcosim
(libcosimpy's SSP loader) and Ecos (ecospy's SSP loader), on 0.3 s of the left-cleat event at 60 km/h.

Tolerance, from the coupling scheme: all three masters run Jacobi at h = 1 ms (every FMU steps on the outputs of the
last communication point; libcosim's and Ecos's fixed-step algorithms, the project master's ``jacobi``). Two such
runs can differ only through the initial exchange (which tire outputs of initialisation the body sees in its first
step), i.e. by less than a shift of one step of delay in the exchanged signals, whose effect on a signal y is
bounded by h max |dy/dt| over the run. The project master's Gauss-Seidel differs from its Jacobi by one step of delay
in the tire inputs: its exchanged tire loads are held to the same bound (the body's states, which integrate that
difference, are reported, not asserted). Measured: the Jacobi masters agree far inside the bound (tire Fz to
~0.1 N against a 4 kN event, 1e-4 of the bound), Gauss-Seidel's loads at 0.2-0.45 of it.

Each foreign master runs in a subprocess (a crash shows as a return code, never in the test run)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from tire_fmu.scenarios.vehicle import scenario_settings
from tire_fmu.simulation.ssp import NS, read_package
from tire_fmu.simulation.vehicle import write_vehicle_package

SIGNALS = ["tire_fl.Fz", "tire_rl.Fz", "tire_fr.Fz", "body.heave", "body.pitch", "body.roll", "body.vx"]
DURATION, DT = 0.3, 1e-3

RUN = """
import sys, numpy as np
from tire_fmu.simulation.vehicle import run_package
package, master, coupling, out = sys.argv[1:5]
signals = sys.argv[5:]
r = run_package(package, {duration}, {dt}, signals, master=master, coupling=coupling)
np.savez(out, time=r["time"], stepping_s=r["stepping_s"], **{{k: r[k] for k in signals}})
print("DONE")
"""


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("vehicle_ssp")
    spec = {"kind": "vehicle", "manoeuvre": {"type": "bump", "speed_kmh": 60.0, "cleat_distance_m": 0.6}}
    settings = scenario_settings(spec, tmp)
    return write_vehicle_package(tmp / "bump_ssp", settings["body"], settings["tire"], DURATION, step_size=DT).parent


def _run(package, master, coupling, tmp_path):
    out = tmp_path / f"{master}_{coupling}.npz"
    code = textwrap.dedent(RUN.format(duration=DURATION, dt=DT))
    proc = subprocess.run([sys.executable, "-c", code, str(package), master, coupling, str(out), *SIGNALS],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and "DONE" in proc.stdout, proc.stdout[-2000:] + proc.stderr[-3000:]
    return dict(np.load(out))


def test_the_package_is_ssp_1_0_with_connections_and_parameter_bindings(package):
    system = read_package(package)
    assert [c.name for c in system.components] == ["body", "tire_fl", "tire_fr", "tire_rl", "tire_rr"]
    # per wheel: 8 kinematic signals (heading among them) + the spin link to the tire, 6 loads + omega back
    assert len(system.connections) == 4 * (8 + 1 + 6 + 1)
    text = (package / "SystemStructure.ssd").read_text()
    assert 'version="1.0"' in text and NS["ssd"] in text and "ssv:ParameterSet" in text
    body = system.components[0].parameters
    assert 0.28 < body["axle_z0_front"] < 0.32 and body["driver_speed"] == pytest.approx(60 / 3.6)
    assert all(c.parameters["spin_mode"] == "torque" for c in system.components[1:])
    assert (package.with_suffix(".ssp")).is_file()
    # libcosim's algorithm annotation (tire_fmu/simulation/ssp.py): its fixed step at the communication step, the FMUs
    # stepped in the master's thread
    assert (system.step_size, system.worker_threads) == (DT, 0)
    assert 'type="com.opensimulationplatform"' in text and 'numWorkerThreads="0"' in text
    # a fourth reader: fmpy's SSP module validates the .ssd against the SSP 1.0 XSD (Modelica Association's
    # SystemStructureDescription.xsd, shipped with fmpy) and reads the same structure
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(package.with_suffix(".ssp")), validate=True)
    assert ssd.version == "1.0" and len(ssd.system.elements) == 5 and len(ssd.system.connections) == 64


def test_masters_agree_within_one_step_of_delay(package, tmp_path):
    pytest.importorskip("libcosimpy")
    pytest.importorskip("ecospy")
    ref = _run(package, "project", "jacobi", tmp_path)
    report = {}
    others = {m: _run(package, m, c, tmp_path) for m, c in (("libcosim", "jacobi"), ("ecospy", "jacobi"),
                                                           ("project", "gauss_seidel"))}
    fz_rate = max(np.max(np.abs(np.diff(ref[n]))) / DT for n in SIGNALS if n.endswith(".Fz"))
    for name in SIGNALS:
        y = ref[name]
        # h max |dy/dt|; for the tire loads the largest of the four (a wheel off the cleat sees the delay of the
        # loads the cleat excites, through the body)
        bound = DT * (fz_rate if name.endswith(".Fz") else np.max(np.abs(np.diff(y))) / DT)
        report[name] = {m: float(np.max(np.abs(r[name] - y))) for m, r in others.items()} | {"bound": bound}
        for master, rec in others.items():
            assert rec[name].shape == y.shape, (master, name)
            if master == "project" and not name.endswith(".Fz"):
                continue   # Gauss-Seidel: the bound is for the exchanged loads; the body's states integrate the
                #            loads' one-step difference (measured at 0.7-1.0 of h max |dy/dt|, reported only)
            assert np.max(np.abs(rec[name] - y)) <= bound, (master, name, np.max(np.abs(rec[name] - y)), bound)
    # the two foreign Jacobi masters run the same algorithm: far inside the bound (0.1 % of it)
    for name in ("tire_fl.Fz", "tire_rl.Fz"):
        bound = np.max(np.abs(np.diff(ref[name])))
        assert np.max(np.abs(others["libcosim"][name] - ref[name])) <= 1e-3 * bound
        assert np.max(np.abs(others["ecospy"][name] - ref[name])) <= 1e-3 * bound
    print("AGREEMENT", report)


def test_spin_in_the_body_is_unstable_with_jacobi_and_stable_with_gauss_seidel(tmp_path):
    """Why the tires keep the wheel spin (README "A vehicle in 5 minutes"): with the spin in the body (tires in
    spin_mode 'speed') a Jacobi step holds the spin against the tire's rim-belt torsion spring for a whole step and a
    ~40 Hz oscillation grows until a tire refuses its spin_speed input (> 500 rad/s); Gauss-Seidel (body first, the
    tires get the new spin) stays at the free-rolling spin."""
    from tire_fmu.simulation.runner import RunError
    from tire_fmu.simulation.vehicle import run_package

    spec = {"kind": "vehicle", "manoeuvre": {"type": "rough_road", "speed_kmh": 60.0}}
    settings = scenario_settings(spec, tmp_path)
    tire = {k: v for k, v in settings["tire"].items() if k != "road_profile"}          # a flat road
    package = write_vehicle_package(tmp_path / "spin_ssp", {**settings["body"], "spin_in_body": 1.0}, tire, 0.2).parent
    assert all(c.parameters["spin_mode"] == "speed" for c in read_package(package).components[1:])
    with pytest.raises(RunError, match="spin_speed"):
        run_package(package, 0.2, DT, ["body.spin_speed_fl"], coupling="jacobi")
    gs = run_package(package, 0.2, DT, ["body.spin_speed_fl"], coupling="gauss_seidel")["body.spin_speed_fl"]
    assert np.max(np.abs(gs - gs[0])) < 0.05 * gs[0]


def test_project_master_steps_the_tires_in_threads_bit_for_bit(package):
    """Jacobi in the project master steps the FMUs in 2 threads (``ProjectMaster(threads=...)``): a Jacobi step of one
    FMU reads only its own inputs of the last communication point, so the threaded run is the sequential one, bit
    for bit; a tire's failure in the worker thread is raised in the caller with that tire's message (tire_rl, in the
    worker's group, put 0.2 m into the road: the deep-penetration error), and the workers stop."""
    from tire_fmu.simulation.runner import RunError
    from tire_fmu.simulation.vehicle import ProjectMaster, run_package, step_groups

    assert step_groups(["body", "tire_fl", "tire_fr", "tire_rl", "tire_rr"], 2) == [
        ["body", "tire_fr", "tire_rr"], ["tire_fl", "tire_rl"]]
    assert step_groups(["a"], 2) == [["a"]]
    sequential = run_package(package, 0.1, DT, SIGNALS, threads=1)
    threaded = run_package(package, 0.1, DT, SIGNALS, threads=2)
    for name in SIGNALS:
        assert np.array_equal(sequential[name], threaded[name]), name
    pm = ProjectMaster(package, threads=2)
    try:
        assert pm.groups[1] == ["tire_fl", "tire_rl"]
        pm.initialise()
        rl = pm.runners["tire_rl"]
        rl.fmu.setReal([rl.var("axle_z").vr], [0.1])
        with pytest.raises(RunError) as exc:
            pm._pool.step(0.0, DT)
        assert "into the road" in str(exc.value) and "axle_z" in str(exc.value)
        workers = pm._pool._threads
    finally:
        pm.close()
    assert not any(th.is_alive() for th in workers)


def test_the_exchange_gathers_inputs_that_are_not_one_run_of_a_source_read(package):
    """The project master's exchange writes a destination's inputs straight from the buffer of the sources' reads
    when they lie there in one run, in input order (every link of the vehicle); otherwise it gathers them (np.take).
    With tire_fr's axle_y rewired to body.axle_y_fl (an output read once for two destinations), tire_fr's inputs
    take the gather path, and after the exchange every input equals its source's output bit for bit (both read
    back through fmpy)."""
    from tire_fmu.simulation.vehicle import ProjectMaster, _Exchange

    pm = ProjectMaster(package)
    try:
        body = pm.runners["body"]
        links = {dst: [(src, list(svr), list(dvr)) for src, svr, dvr in dst_links]
                 for dst, dst_links in pm.links.items()}
        (src, svr, dvr), = [link for link in links["tire_fr"] if link[0] == "body"]
        svr[svr.index(body.var("axle_y_fr").vr)] = body.var("axle_y_fl").vr
        pm._exchange_plan = _Exchange(pm.runners, links)
        gathered = [name for name, write in pm._exchange_plan.writes.items() if write[4] is not None]
        assert gathered == ["tire_fr"]
        pm.initialise()
        names = {name: {v.vr: v.name for v in runner.variables.values()} for name, runner in pm.runners.items()}
        checked = 0
        for dst, dst_links in links.items():
            for src, s_vrs, d_vrs in dst_links:
                got = pm.runners[dst].get([names[dst][vr] for vr in d_vrs])
                want = pm.runners[src].get([names[src][vr] for vr in s_vrs])
                assert list(got.values()) == list(want.values()), (src, dst)
                checked += len(d_vrs)
        assert checked == len(pm.system.connections)
        assert pm.runners["tire_fr"].get(["axle_y"])["axle_y"] == body.get(["axle_y_fl"])["axle_y_fl"] != \
            body.get(["axle_y_fr"])["axle_y_fr"]
    finally:
        pm.close()
