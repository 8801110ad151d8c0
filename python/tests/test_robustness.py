"""sqd.push_walks / sqd.robustness and `sqd robustness` (issue 7), reduced for CI:
a push that must make the robot fall is detected as a fall by the walk's criterion
and by the controller, with finite targets; a mild push and the issue's 0.15 m/s
to the right in single support are survived; bad arguments raise. The full table is docs/robustness.md (`sqd robustness --out docs`).
Runs four walks of the `sqd walk` default (a few seconds in release)."""

import pytest

import sqd
from sqd.cli import WALK_STEP_LENGTH

#: Well under the smallest margin measured for a forward push in single support
#: (0.34 m/s on the default 0.5 m walk, docs/robustness.md).
MILD_DV = 0.1

#: The issue's target: a push to the right in single support of this much is
#: survived since the swing soles are levelled against the trunk roll (0.24 m/s
#: measured, docs/robustness.md; 0.08 m/s without the levelling).
TARGET_DV = 0.15


@pytest.fixture(scope="module")
def pushed():
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot, n_steps=3, step_length=WALK_STEP_LENGTH)
    return sqd.push_walks(robot, plan, pushes=[("left", "single_support", 1.0),
                                               ("forward", "single_support", MILD_DV),
                                               ("right", "single_support", TARGET_DV)])


def test_a_hard_sideways_push_is_detected_as_a_fall(pushed):
    fall = pushed[0]
    assert fall["fell"] and not fall["survived"]
    # The push lands before the fall, and the controller reports it (its CoM
    # error > 0.15 m flag) by the time the walk's criterion fires or within
    # the 0.5 s the walk keeps running after it.
    assert fall["push_time_s"] < fall["fall_time_s"]
    assert fall["controller_fall_time_s"] is not None
    assert fall["push_time_s"] < fall["controller_fall_time_s"] <= fall["fall_time_s"] + 0.5
    assert fall["nonfinite_target_cycles"] == 0
    # The impulse is 1.0 m/s times the robot's mass, to the left (the push is
    # a 1 ms force pulse: the impulse is exact up to rounding).
    jx, jy, jz = fall["impulse_ns"]
    assert jx == 0.0 and jz == 0.0 and jy == pytest.approx(1.0 * sqd.Robot.default().mass, rel=1e-9)


def test_a_mild_push_is_survived(pushed):
    mild = pushed[1]
    assert mild["survived"] and not mild["fell"] and mild["finished"]
    assert mild["controller_fall_time_s"] is None
    assert mild["nonfinite_target_cycles"] == 0


def test_the_target_push_to_the_right_in_single_support_is_survived(pushed):
    right = pushed[2]
    assert right["survived"] and not right["fell"] and right["finished"]
    assert right["nonfinite_target_cycles"] == 0


def test_bad_pushes_raise():
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot, n_steps=3, step_length=WALK_STEP_LENGTH)
    with pytest.raises(sqd.InvalidInputError, match="direction"):
        sqd.push_walks(robot, plan, pushes=[("up", "single_support", 0.1)])
    with pytest.raises(sqd.InvalidInputError, match="phase"):
        sqd.push_walks(robot, plan, pushes=[("left", "flight", 0.1)])


@pytest.mark.parametrize("dv", [1e34, 10.5, float("nan"), -0.1])
def test_a_push_outside_the_range_is_rejected_before_any_walk(dv, capsys):
    # 1e34 m/s used to vanish in the simulator's f32 and "survive"; NaN was
    # rejected only after the unpushed walk. Now both fail at once: a valid
    # push listed first is not walked either (its progress line would show).
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot, n_steps=3, step_length=WALK_STEP_LENGTH)
    with pytest.raises(sqd.InvalidInputError, match="dv"):
        sqd.push_walks(robot, plan, pushes=[("left", "single_support", 0.1), ("left", "single_support", dv)],
                       progress=True)
    assert "push_walks" not in capsys.readouterr().err


def test_push_walks_reports_each_walk(capsys):
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot, n_steps=3, step_length=WALK_STEP_LENGTH)
    sqd.push_walks(robot, plan, pushes=[("forward", "single_support", MILD_DV)], progress=True)
    err = capsys.readouterr().err
    assert "sqd push_walks: 1/1: forward in single support, dv 0.1 m/s: survived true" in err


def test_the_robustness_command_is_registered():
    from sqd.cli import _parser

    parser, commands = _parser()
    args = parser.parse_args(["robustness", "--out", "x"])
    assert commands[args.command].__name__ == "robustness"
    assert args.step_length == WALK_STEP_LENGTH
