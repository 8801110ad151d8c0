"""sqd.Robot, sqd.plan_walk and the plotting helpers (issue 4), checked with
numpy re-implementations: URDF mass sums, stretched-leg hip height, eq 6."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import sqd

REPO = Path(__file__).resolve().parents[2]


def shared_models() -> Path | None:
    env = os.environ.get("SQD_SHARED_MODELS")
    for p in ([Path(env)] if env else []) + [REPO.parent / "shared" / "models"]:
        if p.is_dir():
            return p
    return None


@pytest.fixture(scope="module")
def robot() -> sqd.Robot:
    return sqd.Robot.default()


@pytest.fixture(scope="module")
def plan(robot: sqd.Robot) -> sqd.SpatialPattern:
    return sqd.plan_walk(robot)


def test_default_robot_matches_its_urdf(robot: sqd.Robot) -> None:
    root = ET.fromstring(robot.urdf)
    masses = [float(m.get("value")) for m in root.iter("mass")]
    assert robot.mass == pytest.approx(sum(masses), abs=1e-12)
    assert robot.mass == pytest.approx(62.4, abs=1e-9)
    assert robot.foot_links == ("L_SOLE", "R_SOLE")
    movable = [j.get("name") for j in root.iter("joint") if j.get("type") != "fixed"]
    assert robot.joint_names == movable
    assert len(robot.joint_names) == 12


def test_plan_shapes_and_read_only_arrays(plan: sqd.SpatialPattern, robot: sqd.Robot) -> None:
    n = 1501
    assert plan.x.shape == plan.v.shape == plan.px.shape == plan.py.shape == plan.t.shape == (n,)
    assert plan.q.shape == (n, len(robot.joint_names))
    assert plan.joint_names == robot.joint_names
    assert plan.base_position.shape == (n, 3)
    assert plan.base_orientation.shape == (n, 4)
    assert plan.com.shape == (n, 3)
    assert plan.leg_points.shape == (n, 2, 4, 3)
    np.testing.assert_array_equal(plan.footsteps[:, 0], [0.0, 0.5, 1.0, 1.5])
    np.testing.assert_array_equal(plan.base_orientation, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
    for a in (plan.x, plan.q, plan.com):
        assert a.dtype == np.float64
        with pytest.raises(ValueError):
            a[0] = 1.0
    assert plan.converged
    assert plan.com_height == pytest.approx(plan.com[:, 2].mean(), abs=1e-12)


def test_eq6_and_hip_height_independently(plan: sqd.SpatialPattern) -> None:
    # Eq 6 rollout in numpy from the returned ZMP.
    w2 = 9.81 / plan.com_height
    v = plan.v
    pred = v[:-1] + w2 * (plan.x[:-1] - plan.px[:-1]) * plan.dx / v[:-1]
    np.testing.assert_allclose(v[1:], pred, atol=1e-12)
    # Single support (one sole flat at a footprint, the other high): the hip is
    # at the stretched-leg height 0.108 + sqrt(0.75^2 - (x - f)^2) over the sole.
    sole = plan.leg_points[:, :, 3, :]  # (N+1, 2, 3)
    hip = plan.base_position
    checked = 0
    for k in range(len(hip)):
        z = sole[k, :, 2]
        for leg in (0, 1):
            if abs(z[leg]) < 1e-9 and z[1 - leg] > 0.01:
                d = hip[k, 0] - sole[k, leg, 0]
                assert hip[k, 2] == pytest.approx(0.108 + np.sqrt(0.75**2 - d * d), abs=1e-9)
                checked += 1
    assert checked > 1000
    swing = hip[:, 2].max() - hip[:, 2].min()
    assert 0.01 < swing < 0.08  # a few centimetres (Fig. 3)


def test_save_load_and_file_errors(plan: sqd.SpatialPattern, robot: sqd.Robot, tmp_path: Path) -> None:
    path = tmp_path / "walk.sqdpat"
    plan.save(path)
    back = sqd.SpatialPattern.load(path, robot=robot)
    np.testing.assert_array_equal(back.q, plan.q)
    np.testing.assert_array_equal(back.v, plan.v)
    assert back.joint_names == plan.joint_names
    data = path.read_bytes()
    (tmp_path / "short.sqdpat").write_bytes(data[: len(data) // 2])
    with pytest.raises(sqd.PatternFileError, match="truncated"):
        sqd.load_pattern(tmp_path / "short.sqdpat")
    (tmp_path / "magic.sqdpat").write_bytes(b"NOTAPAT!" + data[8:])
    with pytest.raises(sqd.PatternFileError, match="magic"):
        sqd.load_pattern(tmp_path / "magic.sqdpat")
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 1
    (tmp_path / "flip.sqdpat").write_bytes(bytes(flipped))
    with pytest.raises(sqd.PatternFileError, match="checksum"):
        sqd.load_pattern(tmp_path / "flip.sqdpat")
    other = tmp_path / "other.urdf"
    other.write_text(robot.urdf.replace("R_KNEE", "R_KNEE_P"))
    with pytest.raises(sqd.PatternFileError, match="R_KNEE_P"):
        sqd.SpatialPattern.load(path, robot=sqd.Robot.from_urdf(other))


def test_the_planned_zmp_stays_between_the_rolling_edges(robot: sqd.Robot, plan: sqd.SpatialPattern) -> None:
    # In the middle of each heel/toe double support (double-support progress
    # s in [1/3, 0.6] around the midpoint m_j = (j + 1/2) L: the rear sole
    # rolled by 0.3 s^3 >= 0.011 rad on its toe, the front by 0.2 (1 - s)^3
    # >= 0.013 rad on its heel) only the rear toe and the front heel edges
    # carry the robot: 0.5 - 0.25 m of sole apart, so the ZMP must stay
    # within 0.125 m of m_j. Eq 9 as printed plans it at the foot centres.
    length, d = 0.5, 0.08
    eq9 = sqd.plan_walk(robot, zmp_support_margin=None)
    worst = {"default": 0.0, "eq9": 0.0}
    for j in range(3):
        m = (j + 0.5) * length
        window = (plan.x >= m - d / 6) & (plan.x <= m + 0.1 * d)
        worst["default"] = max(worst["default"], np.abs(plan.px[window] - m).max())
        worst["eq9"] = max(worst["eq9"], np.abs(eq9.px[window] - m).max())
    # The default keeps it 4 cm inside the edges: within 0.125 - 0.04 m, plus
    # 1 mm for the penalty's excursion (0.3 mm measured; max 0.0853 m here).
    assert worst["default"] < 0.125 - 0.04 + 1e-3, worst
    assert worst["eq9"] > 0.2, worst
    # Both solve their problem.
    assert plan.converged and eq9.converged
    with pytest.raises(sqd.InvalidInputError, match="zmp_support_margin"):
        sqd.plan_walk(robot, zmp_support_margin=-0.01)
    with pytest.raises(sqd.InvalidInputError, match="zmp_support_margin"):
        sqd.plan_walk(robot, zmp_support_margin=0.2)
    # The signature's default is the margin applied.
    import inspect

    assert inspect.signature(sqd.plan_walk).parameters["zmp_support_margin"].default == 0.04
    np.testing.assert_array_equal(sqd.plan_walk(robot, zmp_support_margin=0.04).px, plan.px)
    # Its rolling-edge angle: the default is the one applied, a smaller one
    # plans another p* (on the front heel edge until that sole is nearly flat;
    # the region itself is checked in crates/sqd-sim/tests/spatial_pattern.rs),
    # a bad one is refused by name.
    angle = inspect.signature(sqd.plan_walk).parameters["zmp_support_rolling_angle"].default
    assert angle == 0.01
    np.testing.assert_array_equal(sqd.plan_walk(robot, zmp_support_rolling_angle=angle).px, plan.px)
    strict = sqd.plan_walk(robot, zmp_support_rolling_angle=0.0015)
    assert strict.converged and np.abs(plan.px - strict.px).max() > 0.01
    assert sqd.plan_walk(robot, zmp_support_rolling_angle=None).converged
    for bad in (-0.01, 1.5, float("nan")):
        with pytest.raises(sqd.InvalidInputError, match="zmp_support_rolling_angle"):
            sqd.plan_walk(robot, zmp_support_rolling_angle=bad)


def test_invalid_inputs(robot: sqd.Robot) -> None:
    with pytest.raises(sqd.InvalidInputError):
        sqd.plan_walk(robot, step_length=-0.5)
    with pytest.raises(ValueError):
        sqd.plan_walk(robot, double_support=0.3)
    # Half a step is already too long: the interval in the message is open there.
    with pytest.raises(sqd.InvalidInputError, match=r"`double_support` = 0.25 is outside \[0, 0.25\)"):
        sqd.plan_walk(robot, step_length=0.5, double_support=0.25)
    with pytest.raises(sqd.InvalidInputError, match="reach"):
        sqd.plan_walk(robot, n_steps=2, step_length=0.9)
    with pytest.raises(sqd.UrdfError):
        sqd.Robot.from_urdf("/nonexistent/robot.urdf")


def test_jvrc1_loads_with_package_dirs() -> None:
    models = shared_models()
    if models is None:
        pytest.skip("shared models not found (set SQD_SHARED_MODELS)")
    path = models / "jvrc_description" / "urdf" / "jvrc1.urdf"
    r = sqd.Robot.from_urdf(path, package_dirs=[models])
    root = ET.parse(path).getroot()
    total = sum(float(m.get("value")) for m in root.iter("mass"))
    assert r.mass == pytest.approx(total, abs=1e-9)
    assert r.foot_links == ("l_ankle", "r_ankle")
    with pytest.raises(sqd.UrdfError, match="package"):
        sqd.Robot.from_urdf(path, package_dirs=[REPO])


@pytest.mark.parametrize(("robot", "why"), [
    # Mesh feet.
    ("jvrc_description/urdf/jvrc1.urdf", "neither the foot link nor the links it is welded to have a collision box"),
    # A box 3 mm below the sole frame (bottom at z = -0.11 m in leg_left_6_link, the sole at -0.107).
    ("talos_data/urdf/talos_full_v2.urdf", "on `leg_left_6_link`, has its bottom face 3.0 mm below it"),
])
def test_a_robot_without_a_sole_box_cannot_be_planned_and_is_told_why(robot: str, why: str) -> None:
    models = shared_models()
    if models is None:
        pytest.skip("shared models not found (set SQD_SHARED_MODELS)")
    r = sqd.Robot.from_urdf(models / robot, package_dirs=[models])
    with pytest.raises(sqd.UrdfError, match="no sole collision box") as e:
        sqd.plan_walk(r)
    assert why in str(e.value)


def test_plot_helpers_return_artists(plan: sqd.SpatialPattern) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2)
    lines = sqd.plot.fig2_poses(plan, ax=a)
    assert len(lines) == 3 * 16  # poses every 0.1 m over 1.5 m: 16, three lines each
    hip, com = sqd.plot.fig3_heights(plan, ax=b)
    np.testing.assert_array_equal(hip.get_ydata(), plan.base_position[:, 2])
    np.testing.assert_array_equal(com.get_ydata(), plan.com[:, 2])
    plt.close(fig)
