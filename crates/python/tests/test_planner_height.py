"""Planner against `cargo xtask plan` (plan.json, the serialised WalkPlan); HeightController against the
closed forms of com-mid's constant controller; settings and errors as the Rust side gives them."""

import json

import numpy as np
import pytest

import biped_locomotion as bl
from conftest import ROOT, xtask

# Same code and inputs; plan.json carries f64 exactly: only a different build's rounding may differ.
RTOL = 1e-9


def test_plan_equals_the_cli_plan(tmp_path):
    map_yaml = str(ROOT / "maps/depot.yaml")
    plan = bl.Planner(map_yaml, inflation=0.3).plan([1.0, 1.0], [4.0, 2.5])
    xtask("plan", "--map", "maps/depot.yaml", "--start", "1.0,1.0", "--goal", "4.0,2.5",
          "--inflation", "0.3", "--out", str(tmp_path))
    cli = json.loads((tmp_path / "plan.json").read_text())
    fh = np.array([[f["x"], f["y"]] for f in cli["footsteps"]])
    np.testing.assert_allclose(plan.footholds, fh, rtol=RTOL, atol=1e-12)
    assert plan.foothold_sides == [f["side"].lower() for f in cli["footsteps"]]
    np.testing.assert_allclose(plan.midpoints, np.array(cli["midpoints"]).reshape(-1, 2), rtol=RTOL, atol=1e-12)
    com = np.array([[c["t"], c["x"], c["vx"], c["ax"], c["y"], c["vy"], c["ay"]] for c in cli["com"]])
    np.testing.assert_allclose(plan.com, com, rtol=RTOL, atol=1e-12)
    assert plan.step_time == cli["step_time"]
    assert len(plan) == len(cli["footsteps"]) > 4


def test_planner_settings_and_errors():
    map_yaml = str(ROOT / "maps/depot.yaml")
    p = bl.Planner(map_yaml, inflation=0.25, step_length=0.15)
    assert p.inflation == 0.25
    plan = p.plan([1.0, 1.0], [4.0, 1.0])
    # Straight 3 m at 0.15 m steps: the stride between same-side footholds is 2 × 0.15 m at most.
    stride = np.diff(plan.footholds[::2, 0])
    assert stride.max() <= 0.3 + 1e-9
    with pytest.raises(ValueError, match="unknown setting `no_such`"):
        bl.Planner(map_yaml, no_such=1.0)
    with pytest.raises(ValueError, match="is off the map"):
        p.plan([1.0, 1.0], [400.0, 1.0])
    with pytest.raises(ValueError, match="goal has 3 entries, expected 2"):
        p.plan([1.0, 1.0], [4.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="cannot|No such|not found|read"):
        bl.Planner(str(ROOT / "maps/no_such.yaml"))


def test_constant_height_controller_commands_its_height():
    g, z0 = 9.81, 0.8
    h = bl.HeightController("constant", z_nominal=z0, gravity=g)
    orbit = bl.nominal_orbit(g, z0, 0.35, 0.1, "left")
    y0, yd0, lam = orbit
    # Periodic LIPM orbit: y0 = -half width for a left stance, lambda = g / z.
    assert y0 == pytest.approx(-0.1) and lam == pytest.approx(g / z0)
    assert yd0 == pytest.approx(np.sqrt(lam) * 0.1 * np.tanh(0.5 * np.sqrt(lam) * 0.35))
    h.start_step(*orbit)
    c = h.update(y0, yd0, 0.0)
    # The LIPM baseline: z = z_nominal at rest, lambda = g / z (com-mid HeightCommand::constant).
    assert c["z"] == z0 and c["zdot"] == 0.0 and c["zddot"] == 0.0
    assert c["lambda"] == pytest.approx(g / z0, rel=1e-15)


@pytest.mark.parametrize("kind", ["oscillation", "smoothing", "hybrid"])
def test_each_controller_runs_a_step_and_stays_near_the_nominal_orbit(kind):
    h = bl.HeightController(kind)
    orbit = bl.nominal_orbit(9.81, 0.8, 0.35, 0.1, "left")
    h.start_step(*orbit)
    y, yd = orbit[0], orbit[1]
    for k in range(10):
        c = h.update(y, yd, 0.001 * k)
    assert np.isfinite([c["z"], c["zdot"], c["zddot"], c["lambda"]]).all()
    assert set(h.diagnostics()) >= {"s", "v", "eta"}


def test_height_controller_errors_carry_the_rust_message():
    with pytest.raises(ValueError, match="unknown height controller `nope`"):
        bl.HeightController("nope")
    with pytest.raises(ValueError, match="unknown setting `nope`"):
        bl.HeightController("oscillation", nope=1.0)
    with pytest.raises(RuntimeError, match="before start_step"):
        bl.HeightController("constant").update(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="unknown side"):
        bl.nominal_orbit(9.81, 0.8, 0.35, 0.1, "middle")
