"""Before/after figures of issue 24 items 1, 2, 7 (python backend)."""
import json, sys, time
from pathlib import Path
import tire_fmu
from tire_fmu.scenarios import load_scenario, runner_module
from tire_fmu.scenarios.output import jsonable
root = Path(sys.argv[1]); out = Path(sys.argv[2]); out.mkdir(parents=True, exist_ok=True)
names = sys.argv[3:] or ["radial_stiffness", "cleat_0p4LI_30kmh", "cleat_0p4LI_60kmh", "cleat_0p4LI_90kmh",
                         "cleat3", "lsu_60rpm", "slip_sweep", "rolling_resistance"]
print(tire_fmu.__file__, flush=True)
res = {}
for n in names:
    t = time.time()
    if n == "cleat3":
        text = (root / "scenarios" / "cleat_0p4LI_30kmh.toml").read_text().replace("speed_kmh = 30.0", "speed_kmh = 3.0")
        text = text.replace('name = "cleat_0p4LI_30kmh"', 'name = "cleat_0p4LI_3kmh"')
        text = text.replace("duration_s = 0.30", "duration_s = 0.40")
        p = out / "cleat3.toml"; p.write_text(text)
    else:
        p = root / "scenarios" / f"{n}.toml"
    spec = load_scenario(p)
    s = jsonable(runner_module(spec["kind"]).run(spec, out, spec["name"], backend="python"))
    s.pop("files", None)
    res[n] = s
    print(n, round(time.time() - t, 1), "s", json.dumps(s)[:3000], flush=True)
    (out / "summary.json").write_text(json.dumps(res, indent=1))
