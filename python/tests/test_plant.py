"""``tractive.Plant``: the open plant stepped from Python. A constant torque from rest follows
the equation of motion m_e·dv/dt = T·N·η/r_w − m·g·(a + b·v) − ½·ρ·C_d·A·v² (integrated here,
independently, in Python); the numpy loop equals the scalar one bit for bit; the ledger closes."""

from __future__ import annotations

import numpy as np
import pytest

import tractive


def test_constant_torque_from_rest_follows_the_equation_of_motion():
    veh = tractive.Vehicle.load("bmw-i3")
    p = tractive.Plant(veh)
    assert "motor.torque_ref_nm" in p.input_names
    assert "vehicle.speed_mps" in p.output_names
    torque, h, steps = 60.0, 1e-3, 2000
    p.set_input("motor.torque_ref_nm", torque)
    p.step(h, steps)
    assert p.time_s == pytest.approx(h * steps, rel=1e-12)
    v_plant = p.output("vehicle.speed_mps")

    m = veh["body.curb_mass_kg"] + veh["body.payload_mass_kg"]
    n, eta, rw = veh["driveline.gear_ratio"], veh["driveline.efficiency_motoring"], veh["body.wheel_radius_m"]
    j_rotor = veh["motor.rotor_inertia_kgm2"]
    m_e = m + (veh["body.rotating_inertia.wheels_kgm2"] + j_rotor * n * n) / rw**2
    a, b = veh["road_load.rolling.a"], veh["road_load.rolling.b_s_per_m"]
    k_aero = 0.5 * 1.225 * veh["road_load.drag_coefficient"] * veh["road_load.frontal_area_m2"]

    def dv(v: float) -> float:
        return (torque * n * eta / rw - m * 9.80665 * (a + b * v) - k_aero * v * v) / m_e

    v, dt = 0.0, 1e-4
    for _ in range(round(h * steps / dt)):
        k1 = dv(v)
        k2 = dv(v + 0.5 * dt * k1)
        k3 = dv(v + 0.5 * dt * k2)
        k4 = dv(v + dt * k3)
        v += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6
    assert v > 0.5
    # The torque builds through the drive's current loop (milliseconds): 0.5 % of v.
    assert v_plant == pytest.approx(v, rel=5e-3)
    audit = p.audit()
    assert abs(audit["residual_fraction"]) < 1e-6
    led = p.ledger()
    assert led["battery.discharge_j"] > 0


def test_numpy_simulate_equals_stepping_one_by_one():
    a = tractive.Plant("muev")
    b = tractive.Plant("muev")
    ni = len(a.input_names)
    k = a.input_names.index("motor.torque_ref_nm")
    u = np.tile(np.array([a.input(n) for n in a.input_names]), (500, 1))
    u[:, k] = np.linspace(0.0, 20.0, 500)
    y = a.simulate(1e-4, u)
    assert y.shape == (501, len(a.output_names))
    rows = [b.outputs()]
    for r in range(500):
        b.set_inputs(u[r])
        b.step(1e-4)
        rows.append(b.outputs())
    np.testing.assert_array_equal(y, np.array(rows))
    assert ni == u.shape[1]
    assert y[-1, a.output_names.index("vehicle.speed_mps")] > 0


def test_bad_inputs_are_errors():
    p = tractive.Plant("muev")
    with pytest.raises(tractive.ParameterError) as e:
        p.set_input("motor.no_such_input", 1.0)
    assert e.value.key == "motor.no_such_input" and "motor.torque_ref_nm" in str(e.value)
    with pytest.raises(tractive.ParameterError, match="finite"):
        p.set_input("motor.torque_ref_nm", float("inf"))
    with pytest.raises(tractive.ParameterError, match="step"):
        p.step(-1.0)
    with pytest.raises(tractive.ParameterError):
        p.output("nope")
    with pytest.raises(tractive.ParameterError):
        p.set_inputs(np.zeros(len(p.input_names) + 1))
