"""Pose3D against the formulas of MRPT's CPose3D, written out here in NumPy."""

import math

import numpy as np
import pytest


def rotation_ypr(yaw, pitch, roll):
    cy, sy, cp, sp, cr, sr = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def test_angles_give_rz_ry_rx(rm):
    p = rm.Pose3D(1.0, -2.0, 0.5, 0.3, -0.2, 1.1)
    np.testing.assert_allclose(p.rotation(), rotation_ypr(0.3, -0.2, 1.1), atol=1e-15)
    np.testing.assert_allclose(p.translation(), [1.0, -2.0, 0.5])
    assert (p.yaw, p.pitch, p.roll) == pytest.approx((0.3, -0.2, 1.1), abs=1e-12)


def test_matrix_round_trip_and_composition(rm):
    a = rm.Pose3D(1, 2, 3, 0.4, 0.1, -0.3)
    b = rm.Pose3D(-0.5, 0.2, 1.0, -1.2, 0.6, 0.2)
    ta, tb = a.asIsometry(), b.asIsometry()
    np.testing.assert_allclose((a + b).asIsometry(), ta @ tb, atol=1e-14)
    np.testing.assert_allclose((a - b).asIsometry(), np.linalg.inv(tb) @ ta, atol=1e-14)
    np.testing.assert_allclose(rm.Pose3D(ta).asIsometry(), ta, atol=1e-15)
    assert a.inverse().compose(a).isApprox(rm.Pose3D(), 1e-12)


def test_compose_point_is_vectorised(rm):
    pose = rm.Pose3D(0.5, -1, 2, 0.7, -0.4, 0.9)
    pts = np.random.default_rng(1).normal(size=(1000, 3))
    expected = pts @ pose.rotation().T + pose.translation()
    np.testing.assert_allclose(pose.composePoint(pts), expected, atol=1e-13)
    np.testing.assert_allclose(pose.inverseComposePoint(expected), pts, atol=1e-12)
    np.testing.assert_allclose(pose.composePoint([1.0, 2.0, 3.0]), pose.rotation() @ [1, 2, 3] + pose.translation(), atol=1e-14)


def test_quaternions(rm):
    p = rm.Pose3D.FromQuaternion(1, 2, 3, 2.0, 0.0, 0.0, 2.0)  # not unit: normalised
    qw, qx, qy, qz = p.quaternion()
    assert (qw, qx, qy, qz) == pytest.approx((math.sqrt(0.5), 0, 0, math.sqrt(0.5)))
    assert p.yaw == pytest.approx(math.pi / 2)
    with pytest.raises(ValueError, match="quaternion"):
        rm.Pose3D.FromQuaternion(0, 0, 0, 0, 0, 0, 0)
    with pytest.raises(ValueError, match="quaternion"):
        rm.Pose3D.FromQuaternion(0, 0, 0, float("nan"), 0, 0, 1)


def test_bad_matrices_are_rejected(rm):
    shear = np.eye(4)
    shear[0, 1] = 0.5
    with pytest.raises(ValueError):
        rm.Pose3D(shear)
    projective = np.eye(4)
    projective[3, 0] = 1
    with pytest.raises(ValueError, match="last row"):
        rm.Pose3D(projective)
