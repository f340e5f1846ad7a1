"""Scenario files against their kinds' schemas: every shipped file is valid, and every mistake is one exact line
on stderr with exit code 2 (``tire-fmu run``), without a traceback unless ``--debug``."""

from pathlib import Path

import pytest

from tire_fmu import scenarios, studies
from tire_fmu.cli.main import main
from tire_fmu.scenarios import schema as sc

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "scenarios").glob("*.toml"))


def test_every_kind_has_a_schema_and_every_shipped_file_is_valid():
    for kind in studies.all_runners():
        assert isinstance(scenarios.kind_schema(kind, studies.all_runners()), sc.Table), kind
    assert len(SCENARIOS) >= 10
    for path in SCENARIOS:
        spec = studies.load_scenario(path)
        assert spec["kind"] in studies.all_runners() and spec["_path"] == str(path)
        assert sc.validate(spec, scenarios.kind_schema(spec["kind"], studies.all_runners())) == spec  # idempotent


def test_defaults_are_filled_in_from_the_schema():
    spec = studies.load_scenario("lsu_60rpm")
    assert spec["analysis"]["lowpass_order"] == 8 and spec["simulation"] == {}
    spec = studies.load_scenario("ring3d_response")
    assert spec["ring3d"]["sweep"]["n_points"] == 1991 and spec["ring3d"]["overrides"] == {}


CLEAT = REPO / "scenarios" / "cleat_0p4LI_30kmh.toml"


def _edit(src: Path, old: str, new: str, tmp_path: Path) -> Path:
    text = src.read_text()
    assert old in text, old
    path = tmp_path / "edited.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("src,old,new,line", [
    (CLEAT, "load_N = 2471.0", "laod_N = 2471.0", "unknown key 'laod_N' in [rig]; did you mean 'load_N'?"),
    (CLEAT, "height_m = 0.010", "heigth_m = 0.010", "unknown key 'heigth_m' in [cleat]; did you mean 'height_m'?"),
    (CLEAT, "duration_s = 0.30", "duraton_s = 0.30",
     "unknown key 'duraton_s' in [simulation]; did you mean 'duration_s'?"),
    (CLEAT, "[simulation]", "[simulaton]", "unknown table [simulaton]; did you mean [simulation]?"),
    (CLEAT, "load_N = 2471.0", "", "missing required key 'load_N' in [rig] (static load on the axle [N])"),
    (CLEAT, "load_N = 2471.0", "load_N = 0", "[rig] load_N = 0 N is outside its range (0, 20000] N"),
    (CLEAT, "load_N = 2471.0", "load_N = -2471.0", "[rig] load_N = -2471 N is outside its range (0, 20000] N"),
    (CLEAT, "load_N = 2471.0", 'load_N = "2471"', "[rig] load_N = '2471' must be a number (N)"),
    (CLEAT, "speed_kmh = 30.0", "speed_kmh = 0.0", "[rig] speed_kmh = 0 km/h is outside its range (0, 360] km/h"),
    (CLEAT, 'contact_mode = "flexible"', 'contact_mode = "flexibel"',
     "[simulation] contact_mode = 'flexibel' must be one of flexible, single_point; did you mean 'flexible'?"),
    (CLEAT, "arrival_s = 0.05", "arrival_s = 0.5",
     "[cleat] arrival_s = 0.5 s must be before the end of the run ([simulation] duration_s = 0.3 s)"),
    (REPO / "scenarios" / "radial_stiffness.toml", "loads_N = [3077.0, 5128.0, 7179.0]",
     "loads_N = [3077.0, -5128.0, 7179.0]", "[test] loads_N #2 = -5128 N is outside its range (0, 20000] N"),
    (REPO / "scenarios" / "radial_stiffness.toml", "fractions = [0.5, 0.8]", "fractions = [0.5, 0.8, 0.9]",
     "[test] fractions must have 2 entries, not 3"),
    (REPO / "scenarios" / "lsu_60rpm.toml", "load_N = 3921.5", "load_N = 0.0",
     "[rig] load_N = 0 N is outside its range (0, 20000] N"),
    (REPO / "scenarios" / "lsu_60rpm.toml", "rroc_mm = 0.3207", "",
     "[runout] type = 'reconstructed' needs the key 'rroc_mm' (peak-to-peak run-out of the centre line RRoc)"),
    (REPO / "scenarios" / "quarter_car_cleat.toml", "m_s = 350.0", "m_s = -350.0",
     "[vehicle] m_s = -350 kg is outside its range (0, 10000] kg"),
    (REPO / "scenarios" / "quarter_car_cleat.toml", 'contact_mode = "flexible"', 'contct_mode = "flexible"',
     "unknown key 'contct_mode' in [tire]; did you mean 'contact_mode'?"),
    (REPO / "scenarios" / "pcm_lsu.toml", "level = 1.0 ", "lvel = 1.0 ", "unknown key 'lvel' in [uq]; did you mean 'level'?"),
    (REPO / "scenarios" / "pcm_lsu.toml", "load_N = 3921.5", "load_N = -1.0",
     "[rig] load_N = -1 N is outside its range (0, 20000] N"),
    (REPO / "scenarios" / "pcm_lsu.toml", 'method = "pcm-indep"', 'method = "pcm-indp"',
     "[uq] method = 'pcm-indp' must be one of pcm-indep, tensor, lhs, random, mcs, pcm_indep; "
     "did you mean 'pcm-indep'?"),
    (REPO / "scenarios" / "ring3d_response.toml", "n_points = 1991", "n_point = 1991",
     "unknown key 'n_point' in [ring3d.sweep]; did you mean 'n_points'?"),
    (REPO / "scenarios" / "ring3d_response.toml", "speed_kmh = 80.0", "speed_kmh = -80.0",
     "[[ring3d.cases]] #3 speed_kmh = -80 km/h is outside its range [0, 400] km/h"),
    (REPO / "scenarios" / "ring3d_uq.toml", "n_monte_carlo = 10000", "n_monte_carlo = 10",
     "[ring3d_uq] n_monte_carlo = 10 is outside its range [100, 1e+07]"),
    (REPO / "scenarios" / "ring3d_uq.toml", 'dist = "normal",  mean = 4.603e7', 'dist = "normall",  mean = 4.603e7',
     "[[ring3d_uq.in_plane.inputs]] #1 dist = 'normall' must be one of normal, uniform; did you mean 'normal'?"),
])
def test_each_mistake_is_one_exact_line(src, old, new, line, tmp_path, capsys):
    path = _edit(src, old, new, tmp_path)
    assert main(["run", str(path), "--backend", "python", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err == f"tire-fmu: error: {path}: {line}\n"
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())   # nothing ran


def test_unknown_kind_and_missing_file(tmp_path, capsys):
    (tmp_path / "bad.toml").write_text('kind = "cleat_drun"\n')
    assert main(["run", str(tmp_path / "bad.toml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"tire-fmu: error: {tmp_path / 'bad.toml'}: unknown scenario kind 'cleat_drun'; "
                          "did you mean 'cleat_drum'? (known: ")
    (tmp_path / "far.toml").write_text('kind = "no_such_kind"\n')      # nothing close: no guess, the list only
    assert main(["run", str(tmp_path / "far.toml")]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario kind 'no_such_kind' (known: " in err and "did you mean" not in err
    assert main(["run", str(tmp_path / "nope.toml")]) == 2
    assert capsys.readouterr().err.startswith("tire-fmu: error: scenario file ")


def test_debug_shows_the_traceback(tmp_path):
    path = _edit(CLEAT, "load_N = 2471.0", "load_N = 0", tmp_path)
    with pytest.raises(sc.ScenarioError, match="outside its range"):
        main(["run", str(path), "--debug"])
    with pytest.raises(sc.ScenarioError):
        main(["--debug", "run", str(path)])


def test_schema_messages():
    schema = sc.scenario("t", {"t": sc.table("", {"n": sc.integer("count", 3, ge=1, le=9),
                                                  "x": sc.number("x", "m", gt=0.0, lt=1.0),
                                                  "on": sc.flag("on", True),
                                                  "v": sc.array(sc.number("v", "s"), "v", min_items=1)})})
    cases = [({"t": {"n": 2.5}}, "[t] n = 2.5 must be an integer"),
             ({"t": {"n": 0}}, "[t] n = 0 is outside its range [1, 9]"),
             ({"t": {"x": 1.0}}, "[t] x = 1 m is outside its range (0, 1) m"),
             ({"t": {"x": float("nan")}}, "[t] x = nan m is not a finite number"),
             ({"t": {"on": 1}}, "[t] on = 1 must be true or false"),
             ({"t": {"v": []}}, "[t] v must have at least 1 entry, not 0"),
             ({"t": {"v": 1.0}}, "[t] v = 1.0 must be an array"),
             ({"t": 3}, "[t] must be a table, not 3"),
             ({"t": {}, "zzz": 1}, "unknown key 'zzz' at the top level; valid keys: kind, name, description")]
    for doc, line in cases:
        with pytest.raises(sc.ScenarioError) as err:
            sc.validate({"kind": "k", **doc}, schema)
        assert str(err.value) == line
    assert sc.validate({"kind": "k", "t": {"n": 4.0}}, schema)["t"] == {"n": 4, "on": True}
