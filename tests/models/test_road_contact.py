"""The road under the belt and the contact composition: preview buffer, flat shortcut, obstacles."""

import numpy as np
import pytest

from tire_fmu.models.config import ModelConfig
from tire_fmu.models.coupled import CoupledTireModel, n1_stiffness_increment
from tire_fmu.models.road_contact import PreviewRoad, RoadContact
from tire_fmu.physics import ring_step as rs


def make(params, **config):
    return RoadContact(params, ModelConfig(**config), None, params.R, n1_stiffness_increment(params))


def test_preview_buffer_interpolates_and_forgets_far_behind():
    p = PreviewRoad(keep_behind=1.0)
    assert p.max_height() == 0.0 and p.constant_on(0.0, 1.0) == 0.0
    for k in range(40):
        p.add(0.1 * k, 0.01 * (k % 2), 0.1 * k)
    p.add(0.5, 1.0, 3.9)                        # behind the last sample: ignored
    assert p.s[0] >= 3.9 - 1.0 - 0.1 - 1e-12 and p.s[-1] == pytest.approx(3.9)
    assert p.height(np.array([3.85]))[0] == pytest.approx(0.005)
    assert p.max_height() == 0.01


def test_flat_road_uses_the_table_and_a_full_solve_agrees(params):
    R_belt = params.R + params.h0 - 0.012
    table = make(params).contact(0.0, 0.0, R_belt, 0.0, 10.0, 0.0)
    solved = make(params, contact_table=False).contact(0.0, 0.0, R_belt, 0.0, 10.0, 0.0)
    assert table.n > 0 and table.Fz == pytest.approx(solved.Fz, abs=0.1)
    assert table.K == solved.K
    clear = make(params).contact(0.0, 0.0, params.R + params.h0 + 0.01, 0.0, 10.0, 0.0)
    assert clear.n == 0 and clear.Fz == 0.0


def test_obstacle_out_of_reach_gives_the_flat_contact_and_under_the_belt_a_full_solve(params):
    cleat = {"type": "rectangular_cleat", "height": 0.01, "width": 0.02, "position": 0.25}
    R_belt = params.R + params.h0 - 0.012
    flat = make(params).contact(0.0, 0.0, R_belt, 0.0, 10.0, 0.0)
    rc = make(params, road_profile=cleat)
    assert rc.contact(0.0, 0.0, R_belt, 0.0, 10.0, 0.0) == flat          # cleat 0.25 m ahead
    on = rc.contact(0.26, 0.0, R_belt, 0.0, 10.0, 0.0)                 # cleat under the belt
    assert on.Fz > flat.Fz + 500.0
    # a uniform lift is the same as a lower belt
    lifted = make(params).contact(0.0, 0.0, R_belt + 0.002, 0.002, 10.0, 0.0)
    assert lifted.Fz == pytest.approx(flat.Fz, rel=1e-9)


@pytest.mark.parametrize("profile, drum", [
    ({"type": "rectangular_cleat", "height": 0.01, "width": 0.02, "position": 0.25}, 1.0),
    ({"type": "rectangular_cleat", "height": 0.012, "width": 0.03, "position": 0.25}, 0.0),
    ({"type": "step", "height": 0.015, "position": 0.25}, 0.0),
    ({"type": "step", "height": -0.01, "position": 0.25}, 1.0),
    ({"type": "pothole", "depth": 0.01, "length": 0.05, "position": 0.25}, 0.0),
])
def test_compiled_route_of_boxes_and_steps_is_the_python_route_bit_for_bit(params, profile, drum):
    # the compiled step samples a rectangular cleat, a pothole or a step under the band itself; forced to ask
    # RoadContact.contact instead (the Python route), the model must give the same outputs, bit for bit
    speed = 30 / 3.6

    def trace(python_route):
        m = CoupledTireModel(params, ModelConfig(road_profile=profile, drum_radius=drum))
        z = m.axle_height_for_load(3000.0, speed)
        rc = m.road_contact
        route_for, contact, calls = rc.route_for, rc.contact, []

        def forced(v):
            route = route_for(v)
            route.rd[rs.R_ROUTE] = rs.ROUTE_CALLER
            return route

        def counted(*args):
            calls.append(args)
            return contact(*args)
        if python_route:
            rc.route_for = forced
        m.initialise(axle_z=z, speed=speed)
        rc.contact = counted
        out = []
        for _ in range(240):
            m.step(5e-4, 0.0, 0.0, z, speed, 20.0)
            out.append(m.output_vector.copy())              # time, Fx, Fz, ... (all outputs)
        return np.array(out), len(calls)

    compiled, n_compiled = trace(False)
    python, n_python = trace(True)
    assert n_compiled == 0 and n_python == 240             # one contact per grid interval (h = dt)
    assert np.abs(compiled[:, 2] - 3000.0).max() > 200.0    # the obstacle changes the load
    assert np.array_equal(compiled, python)


@pytest.mark.parametrize("config", [
    {"road_profile": "random:rms=0.004,seed=1,length=20,spacing=0.002"},                       # sampled
    {"road_profile": {"type": "rectangular_cleat", "height": 0.01, "width": 0.02, "position": 0.0},
     "drum_radius": 1.0},                                                                    # box on a drum
    {"drum_radius": 1.0, "rro_profile": "harmonics:1=0.0003@20,3=0.0001@-40"},                  # run-out
    {"road_profile": {"type": "trapezoidal_cleat", "height": 0.01, "top_width": 0.01, "ramp_length": 0.01,
                      "position": 0.0}},                                                     # Python route
])
def test_static_equilibrium_contacts_by_the_compiled_route_are_the_python_routes(params, config):
    # the static equilibrium evaluates its contacts by the step's compiled route (one GIL-free call each); it
    # must give RoadContact.contact's forces bit for bit (the same sequence of solves, so the same warm starts),
    # and the Python route where the kernel has none
    speed = 30 / 3.6
    compiled, python = (CoupledTireModel(params, ModelConfig(**config)) for _ in range(2))
    R0 = params.R + params.h0
    for dx, R_belt in ((0.0, R0 - 0.02), (1e-4, R0 - 0.02), (2e-4, R0 - 0.025), (0.0, R0 + 0.05),
                       (0.0, R0 - 0.02)):
        by_route = compiled._route_contact(dx, R_belt, 0.0, speed)
        assert by_route == python.road_contact.contact(0.0, dx, R_belt, 0.0, speed, 0.0)
        assert type(by_route.n) is int and (by_route.n == 0) == (R_belt > R0)
    assert by_route.Fz > 1000.0
