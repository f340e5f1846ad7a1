import math

import pytest

from tire_fmu.parameters import (BUILTIN_SETS, PARAMETER_SPECS, ParameterError, load_parameter_set,
                                 write_parameter_set)


def test_builtin_sets_carry_the_thesis_tables(params, params_ga, params_cleat_peaks):
    # Table 3.1 / 3.3 / 3.4
    assert (params.R, params.b, params.h, params.rho, params.p0) == (0.32, 0.172, 0.018, 1600.0, 2.1e5)
    assert (params.EI, params.k_u, params.k_Es, params.k_Gs, params.h0) == (2.10, 4.54e5, 4.63e5, 3.60e5, 0.0125)
    assert (params.m_b, params.k_bz, params.c_btheta) == (6.90, 1.19e6, 218.0)
    # Table 4.1 / 4.2 (masses and inertias unchanged)
    assert (params_ga.EI, params_ga.h0, params_ga.k_Es, params_ga.k_bx, params_ga.k_bz) == (2.199, 0.0140, 3.64e5, 6.58e5, 0.84e6)
    assert params_ga.m_a == params.m_a and params_ga.I_by == params.I_by
    assert set(BUILTIN_SETS) == {params.name, params_ga.name, params_cleat_peaks.name}
    assert params.sources["k_bz"] == "Table 3.4" and params_ga.sources["k_bz"] == "Table 4.2"
    # the cleat-peak set: Table 3.4 as printed except k_bx, k_bz, identified by `tire-fmu identify modes`
    changed = {k for k, v in params_cleat_peaks.as_dict().items() if v != getattr(params, k)}
    assert changed == {"k_bx", "k_bz"} and (params_cleat_peaks.k_bx, params_cleat_peaks.k_bz) == (8.49e5, 2.16e6)
    for k in params.as_dict():
        if k in changed:
            assert params_cleat_peaks.sources[k].startswith("tire-fmu identify modes") and "Sec. 3.4.3" in \
                params_cleat_peaks.sources[k]
        else:
            assert params_cleat_peaks.sources[k] == params.sources[k], k


def test_tread_stiffness_per_length_reading(params):
    # 4.63e5 N/m per node at 360 nodes over a node spacing of 2 pi R / 360
    assert params.k_Es_per_length == pytest.approx(4.63e5 / (2 * math.pi * 0.32 / 360), rel=1e-12)


@pytest.mark.parametrize("name,value,fragment", [
    ("k_Es", -1.0, "outside the allowed range"),
    ("R", float("nan"), "not finite"),
    ("EI", float("inf"), "not finite"),
    ("m_b", 1e6, "outside the allowed range"),
])
def test_bad_values_name_parameter_value_and_range(params, name, value, fragment):
    with pytest.raises(ParameterError) as exc:
        params.replace(**{name: value})
    msg = str(exc.value)
    assert name in msg and fragment in msg
    spec = PARAMETER_SPECS[name]
    if "range" in fragment:
        assert f"{spec.minimum:g}" in msg and f"{spec.maximum:g}" in msg


def test_modes_must_be_below_half_the_nodes(params):
    with pytest.raises(ParameterError, match="n_modes"):
        params.replace(n_nodes=60, n_modes=30)
    assert params.replace(n_nodes=64, n_modes=30).n_modes == 30


def test_unknown_keys_tables_and_units_are_errors(tmp_path):
    good = (tmp_path / "ok.toml")
    write_parameter_set(load_parameter_set(), good, description="copy")
    assert load_parameter_set(good).as_dict() == load_parameter_set().as_dict()
    text = good.read_text()
    (tmp_path / "unknown.toml").write_text(text.replace("[rigid_ring]", "[rigid_ring]\nk_bq = 1.0"))
    with pytest.raises(ParameterError, match="unknown parameter 'k_bq'"):
        load_parameter_set(tmp_path / "unknown.toml")
    (tmp_path / "table.toml").write_text(text + "\n[extras]\nfoo = 1\n")
    with pytest.raises(ParameterError, match=r"unknown table \[extras\]"):
        load_parameter_set(tmp_path / "table.toml")
    (tmp_path / "unit.toml").write_text(text.replace('unit = "N/m2"', 'unit = "N/mm2"', 1))
    with pytest.raises(ParameterError, match="unit"):
        load_parameter_set(tmp_path / "unit.toml")
    with pytest.raises(ParameterError, match="neither a built-in set"):
        load_parameter_set("no_such_set")
    with pytest.raises(ParameterError, match="unknown parameter"):
        load_parameter_set(foo=1.0)


def test_coupling_constraint_k_bz_above_the_n1_translation_stiffness(params, params_ga):
    # models/coupled.py, modelling choice 2: k_bz > pi R (k_u + k_v)
    from tire_fmu.parameters import check_coupling, coupling_margin, n1_translation_stiffness

    bound = math.pi * params.R * (params.k_u + params.k_v)
    assert n1_translation_stiffness(params) == pytest.approx(bound, rel=1e-15)
    assert coupling_margin(params) == pytest.approx(params.k_bz / bound - 1.0, rel=1e-15)
    assert coupling_margin(params.as_dict()) == coupling_margin(params) > 0
    assert coupling_margin(params_ga) > 0
    check_coupling(params)
    with pytest.raises(ParameterError) as exc:
        params.replace(k_bz=0.9 * bound)
    msg = str(exc.value)
    assert "'k_bz'" in msg and f"{0.9 * bound:g}" in msg and f"{bound:g}" in msg
    # raising the foundation stiffness above the sidewall is caught the same way
    with pytest.raises(ParameterError, match="k_bz"):
        params.replace(k_u=2 * params.k_bz / (math.pi * params.R))
