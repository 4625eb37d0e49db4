"""RobotModel against `cargo xtask inspect-model` (the same dynamics through the CLI).

Both sides run wbos-low's code on the same f64 inputs and JSON carries f64 exactly (shortest round-trip
repr), so the numbers agree to rounding of a different build profile at most: rtol 1e-12 allows reordered
sums (~1e-16 per operation over ~1e3 operations) and nothing a wrong model could hide in (the negative
control shows a 1e-3 change of one joint moves the mass matrix by far more).
"""

import json

import numpy as np
import pytest

import biped_locomotion as bl
from conftest import ROOT, xtask, xtask_json

RTOL = 1e-12


def random_state(model, seed):
    rng = np.random.default_rng(seed)
    q = model.neutral_q()
    q[:3] = rng.uniform(-1, 1, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] = rng.uniform(-1, 1, model.nq - 7)
    v = rng.uniform(-1, 1, model.nv)
    return q, v


@pytest.mark.parametrize("robot", ["robots/biped.toml", "robots/biped.urdf", "robots/small.toml", "robots/biped_yaw.toml"])
def test_dynamics_equal_inspect_model(robot):
    path = ROOT / robot
    if not path.exists():
        pytest.skip(f"{robot} not in this checkout")
    m = bl.RobotModel(str(path))
    q, v = random_state(m, 7)
    cli = xtask_json("inspect-model", robot, "--q", json.dumps(q.tolist()), "--v", json.dumps(v.tolist()))
    assert (m.nq, m.nv) == (cli["nq"], cli["nv"])
    assert m.joint_names == cli["joint_names"]
    assert m.total_mass == pytest.approx(cli["total_mass"], rel=RTOL)
    np.testing.assert_allclose(m.mass_matrix(q), np.array(cli["mass_matrix"]), rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(m.bias(q, v), np.array(cli["bias"]), rtol=RTOL, atol=1e-12)
    np.testing.assert_allclose(m.gravity(q), np.array(cli["gravity"]), rtol=RTOL, atol=1e-12)
    np.testing.assert_allclose(m.com(q), np.array(cli["com"]), rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(m.com_jacobian(q), np.array(cli["com_jacobian"]), rtol=RTOL, atol=1e-14)


def test_the_comparison_detects_a_different_configuration():
    """Negative control: the CLI at a configuration 1e-3 rad off in one joint is not accepted."""
    m = bl.RobotModel(str(ROOT / "robots/biped.toml"))
    q, v = random_state(m, 7)
    q_off = q.copy()
    q_off[8] += 1e-3
    cli = xtask_json("inspect-model", "robots/biped.toml", "--q", json.dumps(q_off.tolist()))
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(m.mass_matrix(q), np.array(cli["mass_matrix"]), rtol=RTOL, atol=1e-14)


def test_mass_matrix_is_symmetric_positive_definite_and_com_jacobian_is_the_com_derivative():
    m = bl.RobotModel(str(ROOT / "robots/biped.toml"))
    q, _ = random_state(m, 3)
    a = m.mass_matrix(q)
    np.testing.assert_allclose(a, a.T, atol=1e-12)
    assert np.linalg.eigvalsh(a).min() > 0
    # A joint displacement moves the CoM by J dq to first order (the base rows use base-frame twists,
    # so only the joint columns are checked by finite differences; step 1e-6 rad: error O(1e-12) m).
    j = m.com_jacobian(q)
    for k in range(7, m.nq):
        dq = q.copy()
        dq[k] += 1e-6
        np.testing.assert_allclose((m.com(dq) - m.com(q)) / 1e-6, j[:, k - 1], atol=1e-5)


def test_bad_inputs_raise_value_error_with_the_rust_message():
    with pytest.raises(ValueError) as e:
        bl.RobotModel(str(ROOT / "robots/no_such_robot.urdf"))
    cli = xtask("inspect-model", str(ROOT / "robots/no_such_robot.urdf"), check=False)
    assert cli.returncode == 2
    assert str(e.value) in cli.stderr
    m = bl.RobotModel(str(ROOT / "robots/biped.toml"))
    with pytest.raises(ValueError, match=f"q has 3 entries, expected {m.nq}"):
        m.mass_matrix([0.0, 0.0, 0.0])

