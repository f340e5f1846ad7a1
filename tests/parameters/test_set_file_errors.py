"""Every error about a parameter-set file names the file, and a bad value also the [table] it is written in
(issue 21: a bad ``parameter_set`` gave "missing parameter(s): b, h, ..." or "parameter 'k_bz' = ... is outside
the allowed range" with no word of which file); through ``tire-fmu run`` the scenario file comes first."""

import re
from pathlib import Path

import pytest

from tire_fmu.cli.main import main
from tire_fmu.parameters import ParameterError, load_parameter_set, write_parameter_set
from tire_fmu.parameters.ring3d import Ring3DParameterError, load_parameters

REPO = Path(__file__).resolve().parents[2]


def _set_file(tmp_path, name="set.toml", **changes) -> Path:
    """The default set written to a file, with ``changes`` written in place of its values (no validation)."""
    path = write_parameter_set(load_parameter_set(), tmp_path / name)
    text = path.read_text()
    for key, value in changes.items():
        text, n = re.subn(rf"^{key} = {{ value = [^,]+,", f"{key} = {{ value = {value},", text, flags=re.M)
        assert n == 1, key
    path.write_text(text)
    return path


def test_a_value_out_of_range_names_the_file_and_its_table(tmp_path):
    path = _set_file(tmp_path, k_bz=-5.0)
    with pytest.raises(ParameterError) as err:
        load_parameter_set(path)
    assert str(err.value).startswith(f"{path}: [rigid_ring] parameter 'k_bz' = -5.0 N/m is outside the allowed range")


def test_a_missing_parameter_and_a_constraint_name_the_file(tmp_path):
    path = tmp_path / "part.toml"
    path.write_text('[rigid_ring]\nk_bz = { value = 1.0e6, unit = "N/m" }\n')
    with pytest.raises(ParameterError) as err:
        load_parameter_set(path)
    assert str(err.value).startswith(f"{path}: missing parameter(s): ")
    # each value in its range, but k_bz below the flexible ring's n = 1 stiffness pi R (k_u + k_v)
    low = _set_file(tmp_path, "low.toml", k_bz=1.0e5)
    with pytest.raises(ParameterError) as err:
        load_parameter_set(low)
    assert str(err.value).startswith(f"{low}: parameter 'k_bz'")
    # an override that breaks it: the set and the overrides are named
    with pytest.raises(ParameterError) as err:
        load_parameter_set("thesis_205_55R16_identified", k_bz=1.0e5)
    assert str(err.value).startswith("thesis_205_55R16_identified with overrides of k_bz: parameter 'k_bz'")


def test_a_set_that_is_neither_built_in_nor_a_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError) as err:
        load_parameter_set("nope.toml")
    assert f"parameter set 'nope.toml' is neither a built-in set nor a file (no file '{tmp_path / 'nope.toml'}')" \
        in str(err.value) and "did you mean" not in str(err.value)
    with pytest.raises(ParameterError, match=r"did you mean 'thesis_205_55R16_identified'\?$"):
        load_parameter_set("thesis_205_55R16_identifed")


def test_ring3d_set_errors_name_the_file_and_table(tmp_path):
    src = (REPO / "tire_fmu" / "parameters" / "data" / "ring3d_205_55R16.toml").read_text()
    text, n = re.subn(r"^R(\s*)= \{ value = 0.32,", r"R\1= { value = -1.0,", src, flags=re.M)
    assert n == 1
    (tmp_path / "r3.toml").write_text(text)
    with pytest.raises(Ring3DParameterError) as err:
        load_parameters(tmp_path / "r3.toml")
    assert str(err.value).startswith(f"{tmp_path / 'r3.toml'}: [geometry] parameter 'R' = -1.0")


def test_tire_fmu_run_names_the_scenario_then_the_set_file(tmp_path, capsys):
    bad = _set_file(tmp_path, "bad_set.toml", k_bz=-5.0)
    scenario = tmp_path / "radial.toml"
    scenario.write_text((REPO / "scenarios" / "radial_stiffness.toml").read_text().replace(
        'parameter_set = "thesis_205_55R16_identified"', f'parameter_set = "{bad}"'))
    assert main(["run", str(scenario), "--backend", "python", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err == (f"tire-fmu: error: {scenario}: {bad}: [rigid_ring] parameter 'k_bz' = -5.0 N/m is outside the "
                   "allowed range [1000, 1e+09] N/m (Vertical sidewall stiffness (rim-belt))\n")
