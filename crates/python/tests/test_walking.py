"""WalkingController from a Python loop: around biped-sim's rapier plant (Simulator) it walks as the Rust
closed loop does; in Python's own MuJoCo (examples/python/walk_in_mujoco.py) it walks 10 s, where the mujoco
wheel is installed; its errors carry the Rust messages."""

import importlib.util
import pathlib
import sys

import numpy as np
import pytest

import biped_locomotion as bl
from conftest import ROOT


def python_loop(duration, scenario="walk_forward", corrupt=None):
    ctrl = bl.WalkingController(scenario)
    sim = bl.Simulator(scenario)
    for _ in range(int(round(duration / ctrl.dt))):
        s = sim.state()
        q, v = s["q"], s["v"]
        if corrupt is not None:
            q, v = corrupt(q, v)
        tau = ctrl.step(s["t"], q, v, s["contacts"], s["foot_forces"])
        sim.step(tau)
        if ctrl.stop_reason:
            break
    return ctrl, sim


def test_the_initial_state_is_the_rapier_plants_standing_start():
    q0, v0 = bl.WalkingController("walk_forward").initial_state()
    s = bl.Simulator("walk_forward").state()
    # Both lower the same standing pose onto the ground (the MJCF geoms and the rapier shapes of the
    # feet agree: 1e-9 m is rounding of the two forward kinematics).
    np.testing.assert_allclose(s["q"], q0, atol=1e-9)
    np.testing.assert_array_equal(v0, 0.0)


def test_the_python_loop_walks_like_the_rust_loop(tmp_path):
    duration = 4.0
    ctrl, sim = python_loop(duration)
    assert ctrl.stop_reason is None
    steps = ctrl.steps()
    rust = bl.run_scenario(str(ROOT / "scenarios/walk_forward.toml"), out=str(tmp_path))
    log = bl.load_log(str(tmp_path))
    # The Rust loop's torso x at the same time, from its log.
    k = int(np.searchsorted(log["t"], duration - ctrl.dt))
    x_rust = log["base_x"][k]
    # The Python loop sees each touchdown one period (1 ms) later: per step at most a few ms of timing
    # and a few mm of placement; over ~12 steps the torso may drift by a centimetre or two, far less than
    # one step (0.1 m or more) that a broken loop (a missed step, a fall) would lose.
    assert abs(sim.state()["q"][0] - x_rust) < 0.05
    swing = np.array([s["swing_time"] for s in steps[1:]])
    assert len(steps) >= 10
    assert np.all(np.abs(swing - np.median(swing)) < 0.01), swing


def test_a_frame_convention_mistake_makes_it_fall():
    """Negative control: the torso velocity in world axes given as base axes after a 90° yaw of the
    velocity (v rotated by 90° about z) — the controller then balances against a wrong velocity and falls
    within the run, so the test above would see a loop with a frame error."""

    def wrong(q, v):
        v = v.copy()
        v[0], v[1] = -v[1], v[0]
        return q, v

    ctrl, _ = python_loop(4.0, corrupt=wrong)
    assert ctrl.stop_reason is not None


def test_step_errors_raise_with_the_rust_message():
    ctrl = bl.WalkingController("walk_forward")
    q0, v0 = ctrl.initial_state()
    with pytest.raises(ValueError, match=f"q has 3 entries, expected {len(q0)}"):
        ctrl.step(0.0, [0.0, 0.0, 0.0], v0, [True, True])
    with pytest.raises(ValueError, match="contacts has 1 entries, expected 2"):
        ctrl.step(0.0, q0, v0, [True])
    with pytest.raises(ValueError, match=r"foot_forces has shape \[2, 2\], expected \(2, 3\)"):
        ctrl.step(0.0, q0, v0, [True, True], np.zeros((2, 2)))
    ctrl.step(0.01, q0, v0, [True, True])
    with pytest.raises(ValueError, match="time went back"):
        ctrl.step(0.0, q0, v0, [True, True])
    with pytest.raises(ValueError) as e:
        bl.WalkingController("no_such_scenario")
    assert "no_such_scenario" in str(e.value)
    sim = bl.Simulator("walk_forward")
    with pytest.raises(ValueError, match="tau has 2 entries, expected 6"):
        sim.step([0.0, 0.0])
    with pytest.raises(ValueError, match="no_such_link"):
        sim.push("no_such_link", [10.0, 0.0, 0.0], 0.1)


def test_a_fallen_controller_refuses_further_steps():
    ctrl = bl.WalkingController("walk_forward")
    q0, v0 = ctrl.initial_state()
    q = q0.copy()
    q[2] = 0.1  # torso on the ground: the loop's fall check stops it
    ctrl.step(0.0, q, v0, [True, True])
    assert ctrl.stop_reason is not None and "too low" in ctrl.stop_reason
    with pytest.raises(RuntimeError, match="the controller has stopped: torso too low"):
        ctrl.step(0.001, q, v0, [True, True])


def test_the_mujoco_example_walks_ten_seconds():
    pytest.importorskip("mujoco")
    path = ROOT / "examples/python/walk_in_mujoco.py"
    spec = importlib.util.spec_from_file_location("walk_in_mujoco", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = mod.walk("walk_forward", 10.0, verbose=True)
    assert out["fell"] is None
    assert out["sim_time_s"] == pytest.approx(10.0, abs=1e-6)
    assert len(out["steps"]) >= 20
    # It walks forward along the plan (walk_forward goes +x): at least 2 m in 10 s.
    assert out["x_m"] > 2.0


def test_the_scenarios_pushes_are_handed_over_and_the_robot_recovers_from_them():
    """push_recovery (a 4.2 N·s push at t = 3 s, which the Rust loop survives): the controller hands the push
    to the caller at its time, the caller applies it in its simulator, and the robot keeps walking."""
    ctrl = bl.WalkingController("push_recovery")
    sim = bl.Simulator("push_recovery")
    model = bl.RobotModel(str(ROOT / "robots/biped.toml"))
    handed, vy_com = [], {}
    for _ in range(int(round(6.0 / ctrl.dt))):
        s = sim.state()
        for t_mark in (2.999, 3.011):
            if abs(s["t"] - t_mark) < 0.5 * ctrl.dt:
                vy_com[t_mark] = (model.com_jacobian(s["q"]) @ s["v"])[1]
        tau = ctrl.step(s["t"], s["q"], s["v"], s["contacts"], s["foot_forces"])
        for p in ctrl.take_pushes():
            handed.append((s["t"], p))
            sim.push(p["link"], p["f_world"], p["duration"], p["p_link_point"])
        sim.step(tau)
        assert ctrl.stop_reason is None, ctrl.stop_reason
    assert len(handed) == 1
    t, p = handed[0]
    # Started at the tick that reaches t_s = 3 s (one period of tolerance for the tick grid).
    assert abs(t - 3.0) <= ctrl.dt + 1e-9
    assert p["f_world"] == [0.0, 2100.0, 0.0] and p["duration"] == pytest.approx(0.002)
    # The push reached the simulated robot: 4.2 N·s on 29.3 kg is 0.143 m/s of lateral CoM velocity; stepping
    # in place changes it by ~0.02 m/s over the same 12 ms, so more than half the impulse's share shows it.
    assert vy_com[3.011] - vy_com[2.999] > 0.5 * 4.2 / sim.total_mass
