import numpy as np
import pytest

from dynsim import spatial


def test_rot_axis_matches_elementary_rotations():
    th = np.linspace(-3, 3, 7)
    c, s = np.cos(th), np.sin(th)
    rz = spatial.rotz(th)
    assert np.allclose(rz[:, 0, 0], c) and np.allclose(rz[:, 1, 0], s)
    assert np.allclose(spatial.rotx(th)[:, 2, 1], s)
    assert np.allclose(spatial.roty(th)[:, 0, 2], s)


@pytest.mark.parametrize("shape", [(), (5,), (2, 3)])
def test_the_elementary_rotations_are_rot_axis_about_the_base_axes(shape):
    # rotx/roty/rotz write their entries directly: Rodrigues' formula is their oracle
    th = np.random.default_rng(4).uniform(-4, 4, size=shape)
    for axis, rot in zip(np.eye(3), (spatial.rotx, spatial.roty, spatial.rotz), strict=True):
        got = rot(th)
        assert got.shape == shape + (3, 3)
        np.testing.assert_allclose(got, spatial.rot_axis(axis, th), rtol=0, atol=1e-15)


def test_rot_axis_is_a_rotation_about_its_axis():
    rng = np.random.default_rng(0)
    k = rng.normal(size=(20, 3))
    k /= np.linalg.norm(k, axis=1, keepdims=True)
    th = rng.uniform(-np.pi, np.pi, 20)
    r = spatial.rot_axis(k, th)
    assert np.allclose(r @ np.swapaxes(r, 1, 2), np.eye(3), atol=1e-14)
    assert np.allclose(np.linalg.det(r), 1.0)
    assert np.allclose((r @ k[..., None])[..., 0], k, atol=1e-14)
    assert np.allclose(spatial.rotation_error(np.eye(3), r), np.abs(th), atol=1e-12)


def test_rpy_round_trip_and_convention():
    rng = np.random.default_rng(1)
    rpy = rng.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], size=(50, 3))
    r = spatial.rpy_to_matrix(rpy)
    assert np.allclose(spatial.matrix_to_rpy(r), rpy, atol=1e-12)
    expect = spatial.rotz(rpy[:, 2]) @ spatial.roty(rpy[:, 1]) @ spatial.rotx(rpy[:, 0])
    assert np.allclose(r, expect)


def test_inverse_and_log3():
    rng = np.random.default_rng(2)
    tf = spatial.pose_to_matrix(rng.normal(size=(10, 3)), rng.uniform(-1, 1, size=(10, 3)))
    assert np.allclose(spatial.inverse(tf) @ tf, np.eye(4), atol=1e-14)
    k = rng.normal(size=(10, 3))
    k /= np.linalg.norm(k, axis=1, keepdims=True)
    th = rng.uniform(0, 3.1, 10)
    assert np.allclose(spatial.log3(spatial.rot_axis(k, th)), k * th[:, None], atol=1e-10)
    # at exactly pi the axis is recovered up to sign
    w = spatial.log3(spatial.rot_axis([0.0, 0.6, 0.8], np.pi))
    assert np.isclose(np.linalg.norm(w), np.pi)
    assert np.allclose(np.abs(w) / np.pi, [0.0, 0.6, 0.8])


@pytest.mark.parametrize("angle", [np.pi, 3.0, 1.0, 1e-7])
def test_log3_gives_back_the_rotation_about_any_axis(angle):
    # Rodrigues' formula is the oracle: Rot(w / |w|, |w|) is R again, with |w| <= π; axes
    # along each base direction pick each column of (R + I) / 2 at π. (Within 1e-6 of π,
    # short of it, the axis from the skew part loses digits as round-off / sin θ.)
    rng = np.random.default_rng(5)
    k = np.vstack([np.eye(3), np.eye(3) + 0.1 * rng.normal(size=(3, 3)),
                   rng.normal(size=(30, 3))])
    k /= np.linalg.norm(k, axis=1, keepdims=True)
    r = spatial.rot_axis(k, angle).reshape(3, 12, 3, 3)  # leading axes are kept
    w = spatial.log3(r)
    assert w.shape == (3, 12, 3)
    size = np.linalg.norm(w, axis=-1)
    assert np.all(size <= np.pi + 1e-15)
    np.testing.assert_allclose(size, angle, rtol=0, atol=1e-9)
    np.testing.assert_allclose(spatial.rot_axis(w / size[..., None], size), r, rtol=0, atol=1e-12)
    np.testing.assert_allclose(spatial.log3(r[1, 2]), w[1, 2], rtol=0, atol=0)  # one (3, 3)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-5])
def test_log3_small_angles(angle):
    w = spatial.log3(spatial.rotz(angle))
    assert np.allclose(w, [0, 0, angle], atol=1e-15, rtol=1e-9)


def test_cross_matches_numpy():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(4, 5, 3)), rng.normal(size=(5, 3))
    np.testing.assert_allclose(spatial.cross(a, b), np.cross(a, b), atol=1e-15)


def _turning_frame(t):
    """A frame A(t) = (Rz(a) Rx(b), p) with its twist and acceleration in closed form."""
    t = np.asarray(t, float)
    a, ad, add = 1.3 * t + 0.4 * t**2, 1.3 + 0.8 * t, 0.8 * np.ones_like(t)
    b, bd, bdd = np.sin(2 * t), 2 * np.cos(2 * t), -4 * np.sin(2 * t)
    p = np.stack([0.3 * t**2, -0.2 * t, 0.1 * t**3], -1)
    v = np.stack([0.6 * t, -0.2 * np.ones_like(t), 0.3 * t**2], -1)
    acc = np.stack([0.6 * np.ones_like(t), 0 * t, 0.6 * t], -1)
    z, x_turned = np.array([0.0, 0, 1]), spatial.rotz(a)[..., :, 0]  # Rz(a) x
    w = ad[..., None] * z + bd[..., None] * x_turned
    alpha = add[..., None] * z + bdd[..., None] * x_turned \
        + (ad * bd)[..., None] * np.cross(z, x_turned)
    pose = spatial.transform(spatial.rotz(a) @ spatial.rotx(b), p)
    return pose, np.concatenate([v, w], -1), np.concatenate([acc, alpha], -1)


def test_offset_motion_is_the_motion_of_the_carried_frame():
    """B = A · offset, differentiated numerically, against the rigid-offset formulas."""
    offset = spatial.pose_to_matrix([0.05, -0.12, 0.3], np.radians([20, -35, 70]))
    t = np.linspace(-1.0, 1.5, 6)
    pose, twist, accel = _turning_frame(t)
    b_pose, b_twist, b_accel = spatial.offset_motion(pose, twist, accel, offset)
    np.testing.assert_allclose(b_pose, pose @ offset, atol=1e-15)
    h = 1e-5
    ahead, behind = (_turning_frame(t + s)[0] @ offset for s in (h, -h))
    v_fd = (ahead[:, :3, 3] - behind[:, :3, 3]) / (2 * h)
    w_fd = spatial.log3(ahead[:, :3, :3] @ np.swapaxes(behind[:, :3, :3], 1, 2)) / (2 * h)
    np.testing.assert_allclose(b_twist, np.concatenate([v_fd, w_fd], -1), atol=1e-8)
    h = 1e-4
    p = [(_turning_frame(t + s)[0] @ offset)[:, :3, 3] for s in (h, 0.0, -h)]
    a_fd = (p[0] - 2 * p[1] + p[2]) / h**2
    np.testing.assert_allclose(b_accel[:, :3], a_fd, atol=1e-6)
    np.testing.assert_array_equal(b_accel[:, 3:], accel[:, 3:])  # the frames turn together
    # without accel, the same pose and twist; the identity offset changes nothing
    assert spatial.offset_motion(pose, twist, None, offset)[2] is None
    same = spatial.offset_motion(pose, twist, accel, np.eye(4))
    for got, want in zip(same, (pose, twist, accel), strict=True):
        np.testing.assert_array_equal(got, want)


def test_matrix_to_quaternion_gives_back_the_rotation():
    from dynsim.spatial import matrix_to_quaternion, rot_axis

    rng = np.random.default_rng(7)
    axes = rng.normal(size=(500, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    angles = rng.uniform(-np.pi, np.pi, 500)
    axes[:6] = np.repeat(np.eye(3), 2, axis=0)  # half-turns and no turn about each axis
    angles[:6] = [np.pi, 0.0] * 3
    rot = rot_axis(axes, angles)
    w, x, y, z = np.moveaxis(matrix_to_quaternion(rot), -1, 0)
    back = np.stack([  # the rotation of a unit quaternion, written out
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]).transpose(2, 0, 1)
    assert np.abs(back - rot).max() < 1e-14
    assert np.allclose(w**2 + x**2 + y**2 + z**2, 1.0, atol=1e-15) and np.all(w >= 0)
    assert np.allclose(np.abs(w), np.abs(np.cos(angles / 2)), atol=1e-12)


def test_is_rigid_is_its_definition_entry_by_entry():
    # the definition, in numpy, is the oracle of the compiled check: finite, |RᵀR − I| and
    # |last row − [0, 0, 0, 1]| within atol entry by entry, det R > 0
    rng = np.random.default_rng(6)
    tf = spatial.pose_to_matrix(rng.normal(size=(600, 3)), rng.uniform(-3, 3, size=(600, 3)))
    tf = tf.reshape(6, 100, 4, 4)
    tf[0] += rng.normal(scale=3e-10, size=(100, 4, 4))  # around the tolerance, every entry
    tf[1, :, :3, 0] *= -1  # reflections
    tf[2, :, rng.integers(4, size=100), rng.integers(4, size=100)] = np.nan
    tf[3, :50, 0, 0], tf[3, 50:, 3, 3] = np.inf, 1.0 + 2e-9
    tf[4, :, :3, :3] *= 0.0
    rot = tf[..., :3, :3]
    with np.errstate(invalid="ignore"):
        expect = (np.all(np.isfinite(tf), axis=(-2, -1))
                  & np.all(np.abs(np.swapaxes(rot, -1, -2) @ rot - np.eye(3)) <= 1e-9,
                           axis=(-2, -1))
                  & (np.linalg.det(np.nan_to_num(rot, posinf=0.0)) > 0)
                  & np.all(np.abs(tf[..., 3, :] - [0, 0, 0, 1]) <= 1e-9, axis=-1))
    got = spatial.is_rigid(tf)
    assert got.shape == (6, 100) and 0 < got[0].sum() < 100 and got[5].all()
    np.testing.assert_array_equal(got, expect)
    assert spatial.is_rigid(tf[5, 0]) and not spatial.is_rigid(tf[1, 0])
    assert spatial.is_rigid(tf[0] * [1, 1, 1, 1], atol=1e-7).all()


def test_log3_refuses_what_is_not_a_rotation_matrix_shape():
    from dynsim.errors import ShapeError

    with pytest.raises(ShapeError, match=r"^log3: rotations must have shape \(\.\.\., 3, 3\), "
                                         r"got \(2, 4, 4\)$"):
        spatial.log3(np.broadcast_to(np.eye(4), (2, 4, 4)))
