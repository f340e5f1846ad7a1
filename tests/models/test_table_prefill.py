"""The flat-road table solved at initialisation (``table_prefill``, issue 23: a real-time run solves the band its ride
reaches before the steps, not one point per step on first use): the same points as the lazy table, bit for bit, so
the same results; the band is the one asked for; a bad value is refused naming it."""

from __future__ import annotations

import numpy as np
import pytest

from recorded_tire import DATA
from tire_fmu.models import tables
from tire_fmu.models.config import ModelConfig
from tire_fmu.models.registry import create_model
from tire_fmu.parameters import load_parameter_set

STEPS = 300         # 0.3 s of the vehicle's recorded front-left tire on the 4 mm rough road


def _run(prefill: float):
    """(F_z per step, the table) of the recorded tire with a fresh process-wide table cache."""
    tables._SHARED_TABLES.clear()
    d = np.load(DATA)
    x, z, v, tq = d["axle_x"], d["axle_z"], d["speed"], d["drive_torque"]
    params = load_parameter_set("thesis_205_55R16_identified", n_nodes=180)
    config = ModelConfig(road_profile="random:rms=0.004,seed=1", table_prefill=prefill)
    model = create_model("coupled", params, config)
    model.initialise(axle_x=x[0], axle_z=z[0], speed=v[0], drive_torque=tq[0])
    table = model.inner.road_contact.route_for(float(v[0])).table
    solved_at_start = set(table.points)
    fz = [model.step(1e-3, 0.0, float(x[k]), float(z[k]), float(v[k]), float(tq[k])).Fz for k in range(STEPS)]
    return np.array(fz), table, solved_at_start


def test_a_prefilled_table_gives_the_lazy_tables_results_bit_for_bit():
    lazy, lazy_table, _ = _run(0.0)
    filled, table, at_start = _run(0.015)
    assert lazy.tobytes() == filled.tobytes()
    # the band: every grid point within 15 mm of the static loaded radius, solved before the first step
    h = table.h
    idx = sorted(at_start)
    assert idx == list(range(idx[0], idx[-1] + 1)) and (idx[-1] - idx[0]) * h == pytest.approx(0.03, abs=2 * h)
    # the steps needed no point outside it (the ride stays within the band) and the points equal the lazy ones
    assert set(table.points) == at_start
    common = sorted(set(lazy_table.points))
    assert common and set(common) <= at_start
    for i in common:
        assert lazy_table.points[i] == table.points[i]
    rows = lambda t, i: t.tab[i - int(t.tab[0, 0]) + 1]          # noqa: E731
    assert all(rows(lazy_table, i).tobytes() == rows(table, i).tobytes() for i in common)


@pytest.mark.parametrize("value", [-0.001, 0.2, float("nan")])
def test_a_bad_prefill_band_is_refused_naming_it(value):
    with pytest.raises(ValueError, match="table_prefill"):
        ModelConfig(table_prefill=value).validate()
