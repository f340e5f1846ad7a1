"""Sweeps (tire_fmu.simulation.executor, ``tire-fmu sweep``): a real FMU sweep through the CLI, the same on a Dask
LocalCluster, resume after an interrupt, a worker that dies mid-sweep, determinism, failures, results file."""

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tire_fmu import uq
from tire_fmu.studies import lsu_uq
from tire_fmu.scenarios import load_scenario
from tire_fmu.simulation.fmu_cache import shared_runner
from tire_fmu.simulation.executor import ResultsFile, SweepError, execute
from waits import HANG_TIMEOUT_S, wait_for

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
SCENARIO = REPO / "scenarios" / "pcm_lsu.toml"
KEYS = ("method", "order", "points", "model_runs", "RFV_mean_N", "RFV_std_N", "RFV1H_mean_N", "RFV1H_std_N", "wall_s")


def cli(*args, check=True, env=None):
    proc = subprocess.run([sys.executable, "-m", "tire_fmu.cli.main", "sweep", *args], capture_output=True, text=True,
                          timeout=HANG_TIMEOUT_S, cwd=REPO, env=env)
    if check:
        assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def last_json(proc):
    return json.loads(proc.stdout.strip().splitlines()[-1])


def lines(path):
    return [json.loads(s) for s in Path(path).read_text().splitlines() if s.strip()]


def indices(path):
    """Indices of the parsable records (duplicates kept, a cut line skipped)."""
    out = []
    for s in Path(path).read_text().splitlines():
        try:
            out.append(json.loads(s)["index"])
        except ValueError:
            pass
    return out


def stand_in_toml(tmp_path, sleep_s=0.0):
    text = SCENARIO.read_text().replace('model = "lsu" ', 'model = "stand_in" ')
    assert 'model = "stand_in"' in text
    text += f"\n[uq.model_options]\nsleep_s = {sleep_s!r}\n"
    path = tmp_path / "stand_in.toml"
    path.write_text(text)
    return path


def stand_in_spec(**uq):
    spec = load_scenario(SCENARIO)
    spec["uq"].update(model="stand_in", **uq)
    return spec


# ---- the real thing: FMU runs ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fmu_sweep(tmp_path_factory):
    """2nd-order PCM-Indep (6 points, full model resolution) over the FMU on 2 worker processes, via the CLI."""
    out = tmp_path_factory.mktemp("fmu_sweep")
    proc = cli(str(SCENARIO), "--order", "2", "--workers", "2", "--out", str(out), "--json", "--no-progress")
    return out, last_json(proc)


@pytest.mark.slow
def test_fmu_sweep_through_the_cli(fmu_sweep):
    out, s = fmu_sweep
    for k in KEYS:
        assert k in s, k
    assert (s["method"], s["order"], s["points"], s["model_runs"], s["points_resumed"]) == ("pcm-indep", 2, 6, 6, 0)
    assert s["executor"] == "processes(2)" and s["backend"] == "fmu" and s["fmu"].startswith("TireRing-")
    recs = lines(s["results_file"])
    assert sorted(r["index"] for r in recs) == list(range(6))
    assert len({r["pid"] for r in recs}) == 2                       # both workers took points
    assert all(r["outputs"]["height"] == "curve" and r["outputs"]["fmu"] == s["fmu"] for r in recs)
    # the statistics are those of the 2nd-order expansion of the six stored points (fitted again here)
    prob = lsu_uq.build_problem(load_scenario(SCENARIO))
    recs = sorted(recs, key=lambda r: r["index"])
    germ = np.array([r["germ"] for r in recs])
    y = np.array([[r["outputs"]["RFV_N"], r["outputs"]["RFV1H_N"]] for r in recs])
    x = np.array([[r["inputs"][k] for k in ("Fz_N", "RRoc_mm", "RRoc1H_mm")] for r in recs])
    pce = uq.fit_pce_from_values(prob.joint, 2, germ, y)
    assert [s["RFV_mean_N"], s["RFV1H_mean_N"]] == pytest.approx(list(pce.mean), rel=1e-12)
    assert [s["RFV_std_N"], s["RFV1H_std_N"]] == pytest.approx(list(pce.std), rel=1e-12)
    # physics, a second route to the numbers: the first harmonic follows k RRoc1H with k the static radial
    # stiffness of the tire at the mean load (from the FMU's static curve, +-50 N), so RFV1H's mean and std
    # are k times Table 7.2's mean and std of RRoc1H (0.1788, 0.0870 mm; F_z's share is below 1e-4).
    # Measured: k = 206.9 N/mm; mean 37.04 against 36.99 N (+0.15 %), std 18.07 against 18.00 N (+0.4 %); the
    # points' RFV1H / RRoc1H 205.9-207.9 N/mm (the drum at omega R_e, lsu.drum_speed: the analysed second is one
    # revolution of the tire at each point's load; at omega R it was 0.984 revolution and the ratio reached 211.4)
    runner, uniform = shared_runner(), dict(prob.settings, rro_profile="")
    za = runner.axle_height_for_load(uniform, 3921.5 - 50.0, prob.run["speed"])
    zb = runner.axle_height_for_load(uniform, 3921.5 + 50.0, prob.run["speed"])
    k = 100.0 / (za - zb) * 1e-3                                    # N/mm
    assert s["RFV1H_mean_N"] == pytest.approx(k * 0.1788, rel=0.01)
    assert s["RFV1H_std_N"] == pytest.approx(k * 0.0870, rel=0.015)
    for r in recs:
        assert r["outputs"]["RFV1H_N"] / r["inputs"]["RRoc1H_mm"] == pytest.approx(k, rel=0.01)
        assert r["outputs"]["RFV1H_N"] < r["outputs"]["RFV_N"]
    # RFV's std against the linear propagation of the points' least-squares slopes in F_z and RRoc with
    # Table 7.2's std (86.856 N, 0.0877 mm): measured 18.04 against 17.96 N (+0.45 %), tolerance 2 %
    A = np.column_stack([np.ones(len(x)), x[:, 0] - 3921.5, x[:, 1] - 0.3207])
    slope = np.linalg.lstsq(A, y[:, 0], rcond=None)[0]
    assert s["RFV_std_N"] == pytest.approx(math.hypot(slope[1] * 86.856, slope[2] * 0.0877), rel=0.02)
    # not a Table 7.3 design (order 2): no thesis row attached
    assert "thesis_table7_3" not in s
    # F_z barely matters for the RFV (Sec. 7.4.3): Sobol index of F_z < 1 %
    assert s["sobol_total"]["RFV"]["Fz"] < 0.01


@pytest.mark.slow
def test_fmu_sweep_rerun_resumes_without_running(fmu_sweep):
    out, s = fmu_sweep
    again = last_json(cli(str(SCENARIO), "--order", "2", "--workers", "2", "--out", str(out), "--json",
                          "--no-progress"))
    assert (again["model_runs"], again["points_resumed"]) == (0, 6)
    for k in ("RFV_mean_N", "RFV_std_N", "RFV1H_mean_N", "RFV1H_std_N"):
        assert again[k] == s[k]
    assert len(lines(s["results_file"])) == 6


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_points(fmu_sweep, tmp_path):
    """The same 6 FMU runs on a Dask LocalCluster (2 worker processes): bit-identical to the process pool."""
    distributed = pytest.importorskip("distributed")
    _, ref = fmu_sweep
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        s = lsu_uq.run_sweep(load_scenario(SCENARIO), tmp_path, order=2, scheduler=cl.scheduler_address,
                             progress=False)
    assert s["executor"].startswith("dask(tcp://") and s["model_runs"] == 6
    got = {r["index"]: r["outputs"] for r in lines(s["results_file"])}
    want = {r["index"]: r["outputs"] for r in lines(ref["results_file"])}
    assert got == want
    assert s["RFV_mean_N"] == ref["RFV_mean_N"] and s["RFV_std_N"] == ref["RFV_std_N"]


# ---- robustness on the stand-in model --------------------------------------------------------------------------
@pytest.mark.slow
def test_interrupted_sweep_resumes(tmp_path):
    """SIGINT mid-sweep: the finished points stay, the rerun runs only the others, each point is stored once.

    No race with the clock: the point model (tests/simulation/gated_stand_in.py) runs points 0..5 and holds
    the others until a gate file exists, so the sweep is interrupted with exactly 6 points stored however
    loaded the machine is; the gate is opened for the rerun."""
    gate, n_first = tmp_path / "gate", 6
    text = SCENARIO.read_text().replace('model = "lsu" ', 'model = "gated_stand_in:gated_model" ')
    assert 'model = "gated_stand_in:gated_model"' in text
    scen = tmp_path / "gated.toml"
    scen.write_text(text + f'\n[uq.model_options]\ngate = "{gate}"\ngate_after = {n_first}\n')
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(HERE), os.environ.get("PYTHONPATH")])))
    out = tmp_path / "out"
    args = [sys.executable, "-m", "tire_fmu.cli.main", "sweep", str(scen), "--method", "random", "--points", "40",
            "--workers", "2", "--out", str(out), "--json", "--no-progress"]
    # Ctrl-C as in a terminal: a shell that starts a job in the background (CI runners, `cmd &`) hands it SIGINT
    # ignored, and Python then installs no KeyboardInterrupt handler; the sweep gets the default disposition back
    proc = subprocess.Popen(args, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))

    def results():
        return next(out.glob("points_*.jsonl"), None) if out.is_dir() else None

    def exited():
        return f"the sweep exited with {proc.returncode}: {proc.stderr.read()[-2000:]}" if proc.poll() is not None \
            else None

    wait_for(lambda: results() is not None and len(indices(results())) >= n_first, f"{n_first} stored points",
             abort=exited)
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=HANG_TIMEOUT_S)
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted" in err
    res = results()
    assert sorted(ResultsFile(res).load()) == list(range(n_first))     # exactly the ungated points
    gate.write_text("open")
    s = last_json(cli(str(scen), "--method", "random", "--points", "40", "--workers", "2", "--out", str(out),
                      "--json", "--no-progress", env=env))
    assert sorted(indices(res)) == list(range(40))                    # every point exactly once
    assert s["points_resumed"] == n_first and s["model_runs"] == 40 - n_first
    # same numbers as an uninterrupted run of the plain stand-in
    ref = lsu_uq.run_sweep(stand_in_spec(), tmp_path / "ref", method="random", points=40, workers=0, progress=False)
    assert s["RFV_mean_N"] == pytest.approx(ref["RFV_mean_N"], rel=1e-12)
    assert s["RFV_std_N"] == pytest.approx(ref["RFV_std_N"], rel=1e-12)


@pytest.mark.slow
def test_dead_worker_points_are_retried(tmp_path):
    """A worker process that dies (os._exit) mid-sweep breaks the pool: it is recreated, nothing is lost."""
    p = lsu_uq.build_problem(stand_in_spec(model_options={"sleep_s": 0.05}))
    plan = lsu_uq.plan_sweep(p, tmp_path, "lhs", 2, 24, 5, None, None)
    marker = tmp_path / "crashed.marker"
    for t in plan.tasks:
        t["crash_once"] = {"index": 9, "marker": str(marker)}
    rep = execute(plan.tasks, plan.results_path, workers=2, progress=False)
    assert marker.is_file()                                           # the hook fired (once)
    crashed_pid = int(marker.read_text())
    assert rep.worker_restarts == 1 and rep.n_run == 24
    recs = lines(plan.results_path)
    assert sorted(r["index"] for r in recs) == list(range(24))        # every point exactly once
    assert next(r for r in recs if r["index"] == 9)["pid"] != crashed_pid
    expect = lsu_uq.stand_in_response(*np.array([[r["inputs"][k] for k in ("Fz_N", "RRoc_mm", "RRoc1H_mm")]
                                                 for r in recs]).T)
    assert [r["outputs"]["RFV_N"] for r in recs] == pytest.approx(expect[0].tolist(), rel=1e-15)


@pytest.mark.slow
def test_dead_worker_on_dask_is_rescheduled(tmp_path):
    distributed = pytest.importorskip("distributed")
    p = lsu_uq.build_problem(stand_in_spec(model_options={"sleep_s": 0.05}))
    plan = lsu_uq.plan_sweep(p, tmp_path, "random", 2, 12, 5, None, None)
    marker = tmp_path / "crashed.marker"
    for t in plan.tasks:
        t["crash_once"] = {"index": 4, "marker": str(marker)}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        rep = execute(plan.tasks, plan.results_path, scheduler=cl.scheduler_address, progress=False)
    assert marker.is_file() and rep.n_run == 12
    assert sorted(r["index"] for r in lines(plan.results_path)) == list(range(12))


@pytest.mark.parametrize("method,points", [("random", 30), ("lhs", 30), ("mcs", 50)])
def test_same_seed_same_results(tmp_path, method, points):
    spec = stand_in_spec()
    a = lsu_uq.run_sweep(spec, tmp_path / "a", method=method, order=3, points=points, seed=11, workers=0,
                         progress=False)
    b = lsu_uq.run_sweep(spec, tmp_path / "b", method=method, order=3, points=points, seed=11, workers=0,
                         progress=False)
    c = lsu_uq.run_sweep(spec, tmp_path / "c", method=method, order=3, points=points, seed=12, workers=0,
                         progress=False)
    strip = [{k: r[k] for k in ("index", "germ", "inputs", "outputs")} for r in lines(a["results_file"])]
    assert strip == [{k: r[k] for k in ("index", "germ", "inputs", "outputs")} for r in lines(b["results_file"])]
    assert a["RFV_mean_N"] == b["RFV_mean_N"] and a["RFV1H_std_N"] == b["RFV1H_std_N"]
    assert c["RFV_mean_N"] != a["RFV_mean_N"]


def test_results_file_cut_line_and_foreign_file(tmp_path):
    p = lsu_uq.build_problem(stand_in_spec())
    plan = lsu_uq.plan_sweep(p, tmp_path, "random", 2, 8, 1, None, None)
    execute(plan.tasks[:3], plan.results_path, workers=0, progress=False)
    with plan.results_path.open("a") as fh:       # a process killed while writing
        fh.write('{"index": 3, "germ": [0.1')
    rf = ResultsFile(plan.results_path)
    assert sorted(rf.load()) == [0, 1, 2] and rf.skipped_lines == 1
    rep = execute(plan.tasks, plan.results_path, workers=0, progress=False)
    assert (rep.n_resumed, rep.n_run) == (3, 5)
    assert sorted(ResultsFile(plan.results_path).load()) == list(range(8))
    assert ResultsFile(plan.results_path).load() and len(plan.results_path.read_text().splitlines()) == 9
    # the file of another design is refused
    other = lsu_uq.plan_sweep(p, tmp_path, "random", 2, 8, 2, None, None)
    with pytest.raises(SweepError, match="belongs to another sweep"):
        execute(other.tasks, plan.results_path, workers=0, progress=False)


def test_failing_model_is_reported_after_the_others_are_stored(tmp_path):
    p = lsu_uq.build_problem(stand_in_spec())
    plan = lsu_uq.plan_sweep(p, tmp_path, "random", 2, 6, 1, None, None)
    plan.tasks[2]["model"] = "tire_fmu.studies.lsu_uq.point_model:no_such_model"
    with pytest.raises(SweepError, match=r"1 point\(s\) failed after 2 attempts.*#2: AttributeError"):
        execute(plan.tasks, plan.results_path, workers=0, progress=False)
    assert sorted(ResultsFile(plan.results_path).load()) == [0, 1, 3, 4, 5]


@pytest.mark.slow
def test_pcm_indep_point_count_and_scenario_runner(tmp_path):
    from tire_fmu.studies import run_scenario

    proc = cli(str(SCENARIO), "--points", "20", "--out", str(tmp_path), check=False)
    assert proc.returncode == 2 and "exactly N + 1 = 21" in proc.stderr
    summary = run_scenario(stand_in_toml(tmp_path), tmp_path / "run", backend="python")
    s = summary["studies"]["sweep"]
    assert summary["kind"] == "lsu_uq" and s["method"] == "pcm-indep" and s["points"] == 21 and s["n_terms"] == 21
    # the Table 7.3 design (PCM-Indep, 21 points, order 5) carries the thesis's row; its errors against the
    # measured 200 tires (Table 7.3: 43.77 N, 13.46 N) are computed from the sweep's own statistics
    row = s["thesis_table7_3"]
    assert set(row) == {"RFV_mean_N", "RFV_mean_error_pct", "RFV_std_N", "RFV_std_error_pct"}
    assert s["RFV_mean_error_vs_measurement_pct"] == pytest.approx(100 * (s["RFV_mean_N"] - 43.77) / 43.77,
                                                                   rel=1e-12)
    assert s["RFV_std_error_vs_measurement_pct"] == pytest.approx(100 * (s["RFV_std_N"] - 13.46) / 13.46, rel=1e-12)
    # the rows as typed in (Table 7.3) are consistent with themselves: each error column follows from its mean /
    # std and the measurement row to the table's rounding (0.005 N moves a mean's error by 0.011 %, a std's by
    # 0.037 %, plus half the last printed digit of the error), except two std errors of the thesis itself:
    # random 84 prints 12.65 N and -5.964 % (12.65 N is -6.018 %), random 126 prints 13.52 N and -0.413 %
    # (13.52 N is +0.446 %; -0.413 % would be 13.404 N)
    from tire_fmu.studies.lsu_uq.summary import TABLE_7_3

    def printed(v):
        return 0.5 * 10.0 ** -len(repr(float(v)).split(".")[1])

    inconsistent = set()
    for (method, n), (mean, mean_err, std, std_err) in TABLE_7_3.items():
        if method != "measurement":
            assert abs(100 * (mean - 43.77) / 43.77 - mean_err) < 0.0115 + printed(mean_err), (method, n)
            if abs(100 * (std - 13.46) / 13.46 - std_err) > 0.0372 + printed(std_err):
                inconsistent.add((method, n))
    assert inconsistent == {("random", 84), ("random", 126)}


# ---- the map of identification (EvaluationMap) -----------------------------------------------------------------
def _features(x):
    """A model with every output type of the identification objectives: array, tuple of arrays, float, None."""
    x = np.asarray(x, dtype=float)
    if x[0] < 0:
        return None
    trace = np.sin(np.arange(64) * 0.1 * x[0]) * np.exp(x[1:].sum())
    return trace, (trace ** 2, float(trace @ trace)), float(np.linalg.norm(trace))


def _die_once(marker, x):
    """Kill the worker (no exception, like a segfault) the first time it sees x[0] == 3."""
    if x[0] == 3.0:
        try:
            fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            os.write(fd, f"{os.getpid()}\n".encode())
            os.close(fd)
            os._exit(77)
    return float(np.sum(np.asarray(x) ** 2)), os.getpid()


def _points(n, seed):
    return list(np.random.default_rng(seed).uniform(-0.2, 2.0, size=(n, 3)))


def _same(a, b):
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(u, v) for u, v in zip(a, b))
    return type(a) is type(b) and a == b


@pytest.mark.slow
def test_map_parallel_equals_serial_bit_for_bit():
    from tire_fmu.simulation.executor import EvaluationMap

    xs = _points(17, 1)
    runs = {}
    for workers in (0, 1, 2):
        with EvaluationMap(workers=workers) as pmap:
            runs[workers] = pmap(_features, xs) + pmap(_features, xs[:3])   # two batches, one pool
            assert pmap.count == pmap.n_run == 20
    assert any(r is None for r in runs[0]) and any(r is not None for r in runs[0])
    direct = [_features(x) for x in xs + xs[:3]]
    for workers in (0, 1, 2):
        assert all(_same(a, b) for a, b in zip(runs[workers], direct)), workers


@pytest.mark.slow
def test_map_dead_worker_is_retried(tmp_path):
    from functools import partial

    from tire_fmu.simulation.executor import EvaluationMap

    marker = tmp_path / "died.marker"
    xs = [np.array([float(i), 1.0]) for i in range(8)]
    with EvaluationMap(workers=2) as pmap:
        out = pmap(partial(_die_once, str(marker)), xs)
        assert pmap.worker_restarts == 1
        again = pmap(partial(_die_once, str(marker)), xs[:2])       # the recreated pool serves the next batch
    assert marker.is_file()
    assert [v for v, _ in out] == [float(np.sum(x ** 2)) for x in xs]
    assert out[3][1] != int(marker.read_text())                     # rerun on another process
    assert [v for v, _ in again] == [v for v, _ in out[:2]]


def test_map_resumes_from_its_results_file(tmp_path):
    from tire_fmu.simulation.executor import EvaluationMap

    path = tmp_path / "evaluations.jsonl"
    xs = _points(6, 2)
    with EvaluationMap(workers=0, results_path=path) as pmap:
        first = pmap(_features, xs) + pmap(_features, xs[:2])
    assert len(lines(path)) == 8
    with path.open("a") as fh:                                      # a process killed while writing
        fh.write('{"index": 8, "inputs": {"fn"')
    with EvaluationMap(workers=2, results_path=path) as pmap:       # the same calls: read back, none run
        again = pmap(_features, xs) + pmap(_features, xs[:2])
        assert pmap.n_run == 0
        more = pmap(_features, xs[2:4])                             # the next call runs
        assert pmap.n_run == 2
    assert all(_same(a, b) for a, b in zip(again, first))
    assert all(_same(a, b) for a, b in zip(more, first[2:4]))
    assert sorted(ResultsFile(path).load()) == list(range(10))
    with EvaluationMap(workers=0, results_path=path) as pmap:       # another sequence of evaluations
        with pytest.raises(SweepError, match="belongs to another"):
            pmap(_features, xs[1:])


def test_map_on_dask_equals_serial():
    distributed = pytest.importorskip("distributed")
    from tire_fmu.simulation.executor import EvaluationMap

    xs = _points(9, 3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        with EvaluationMap(scheduler=cl.scheduler_address) as pmap:
            got = pmap(_features, xs)
            assert pmap.label.startswith("dask(tcp://")
    assert all(_same(a, _features(x)) for a, x in zip(got, xs))
