"""RobotModel against Pinocchio, where it is installed (e.g. the Pinocchio venv of .ci/run).

Pinocchio's free-flyer uses the same coordinates as RobotModel (quaternion x, y, z, w; base twist in base
axes; joints depth-first), so the matrices compare entry by entry. 1e-9 relative is the bound of the
Pinocchio oracle test of wbos-low (two independent implementations of the same recursions).
"""

import numpy as np
import pytest

import biped_locomotion as bl
from conftest import ROOT

pin = pytest.importorskip("pinocchio")


def test_dynamics_equal_pinocchio():
    urdf = str(ROOT / "robots/biped.urdf")
    ours = bl.RobotModel(urdf)
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    data = model.createData()
    assert (model.nq, model.nv) == (ours.nq, ours.nv)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v = rng.uniform(-1, 1, model.nv)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        scale = np.abs(m).max()
        np.testing.assert_allclose(ours.mass_matrix(q), m, atol=1e-9 * scale)
        b = pin.rnea(model, data, q, v, np.zeros(model.nv))
        np.testing.assert_allclose(ours.bias(q, v), b, atol=1e-9 * np.abs(b).max())
        np.testing.assert_allclose(ours.com(q), pin.centerOfMass(model, data, q), atol=1e-12)
        np.testing.assert_allclose(ours.com_jacobian(q), pin.jacobianCenterOfMass(model, data, q),
                                   atol=1e-9 * max(1.0, np.abs(ours.com_jacobian(q)).max()))
