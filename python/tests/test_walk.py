"""sqd.simulate (the closed-loop walk) and the `sqd walk` command: shapes,
units and errors on a short run (the full walk is in crates/sqd-sim/tests/walk.rs)."""

import json

import numpy as np
import pytest

import sqd


@pytest.fixture(scope="module")
def short_run():
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    return plan, sqd.simulate(robot, plan, progress=False, max_time=0.5)


def test_short_run_has_the_summary_fields_and_per_cycle_arrays(short_run):
    plan, run = short_run
    s = run["summary"]
    for key in ("fell", "distance_m", "walk_time_s", "final_com_speed_mps", "max_support_knee_deg",
                "zmp_inside_ratio", "min_zmp_margin_m", "max_foot_slip_m", "max_sqd_iterations",
                "sim_realtime_factor", "max_cycle_us"):
        assert key in s
    json.dumps(s)  # serialisable as summary.json
    # The pattern's own time is eq 4's t_N of its v*.
    assert s["pattern_time_s"] == pytest.approx(plan.t[-1], rel=1e-12)
    r = run["record"]
    n = len(r["t"])
    assert n == 250  # 0.5 s of 2 ms cycles
    np.testing.assert_allclose(np.diff(r["t"]), 0.002, rtol=0, atol=1e-12)  # t_now = n T
    assert r["com"].shape == (n, 3) and r["zmp"].shape == (n, 2) and r["foot_force"].shape == (n, 2)
    # Standing start: the robot carries its weight on both feet, within 5 % of m g
    # (the first cycles settle the contact).
    total = r["foot_force"][50:].sum(axis=1)
    m_g = robot_mass() * 9.81
    assert np.all(np.abs(total - m_g) < 0.05 * m_g)
    assert not r["com"].flags.writeable
    # Algorithm 1 starts at node 0 with h = 0 and never runs away in the first 0.5 s.
    assert r["k"][0] == 0 and r["h"][0] == 0.0
    assert r["iterations"].max() <= 3


def robot_mass():
    return sqd.Robot.default().mass


def test_bad_times_are_rejected():
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    with pytest.raises(sqd.InvalidInputError, match="max_time"):
        sqd.simulate(robot, plan, progress=False, max_time=-1.0)
    with pytest.raises(sqd.InvalidInputError, match="settle_time"):
        sqd.simulate(robot, plan, progress=False, settle_time=float("nan"))


def test_bad_margin_and_ankle_servo_are_rejected_naming_them():
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    with pytest.raises(sqd.InvalidInputError, match="zmp_command_margin"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1, zmp_command_margin=-0.01)
    with pytest.raises(sqd.InvalidInputError, match="ankle_roll_servo"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1, ankle_roll_servo=(float("nan"), 30.0))
    for bad in (0.0, -0.4, float("inf"), 11.0):
        with pytest.raises(sqd.InvalidInputError, match="com_bias_calibration"):
            sqd.simulate(robot, plan, progress=False, max_time=0.1, com_bias_calibration=bad)
    for bad in (-0.01, 1.5, float("nan")):
        with pytest.raises(sqd.InvalidInputError, match="rolling_edge_angle"):
            sqd.simulate(robot, plan, progress=False, max_time=0.1, rolling_edge_angle=bad)
        with pytest.raises(sqd.InvalidInputError, match="swing_pitch_gain"):
            sqd.simulate(robot, plan, progress=False, max_time=0.1, swing_pitch_gain=bad)
        with pytest.raises(sqd.InvalidInputError, match="swing_roll_gain"):
            sqd.simulate(robot, plan, progress=False, max_time=0.1, swing_roll_gain=bad)


def test_the_run_reports_its_settings():
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    s = sqd.simulate(robot, plan, progress=False, max_time=0.1, zmp_command_margin=None,
                     ankle_roll_servo=None, sole_anchor=False, com_bias_calibration=None,
                     rolling_edge_angle=None, swing_pitch_gain=0.5, swing_roll_gain=0.25)["summary"]
    assert s["zmp_command_margin"] is None and s["ankle_roll_servo"] is None
    assert s["rolling_edge_angle"] is None and s["swing_pitch_gain"] == 0.5
    assert s["swing_roll_gain"] == 0.25
    # The defaults: the swing soles levelled against the roll, not the pitch.
    import inspect

    defaults = inspect.signature(sqd.simulate).parameters
    assert defaults["swing_roll_gain"].default == 1.0 and defaults["swing_pitch_gain"].default == 0.0
    d = sqd.simulate(robot, plan, progress=False, max_time=0.1)["summary"]
    assert d["swing_roll_gain"] == 1.0 and d["swing_pitch_gain"] == 0.0
    assert s["sole_anchor"] is False and s["kzmp"] == -1.5
    assert s["com_bias_calibration"] is None and s["com_bias_m"] == [0.0, 0.0]
    # Not finished in 0.1 s: no speed "1 s after the last node" to report.
    assert s["finished"] is False and s["final_com_speed_mps"] is None


def test_without_the_stabilizer_its_settings_are_refused_and_the_force_control_is_off(tmp_path):
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    with pytest.raises(sqd.InvalidInputError, match="stabilizer_gains"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1, stabilizer=False,
                     stabilizer_gains={"ankle_damping_pitch": 1000.0})
    run = sqd.simulate(robot, plan, progress=False, max_time=0.1, stabilizer=False,
                       log=str(tmp_path / "w.mcap"))
    # The foot force control is part of the stabilizer: the summary and the
    # log say it is off, as it is.
    assert run["summary"]["stabilizer"] is False
    assert run["summary"]["foot_force_control"] is False
    meta = sqd.load_log(tmp_path / "w.mcap").metadata["sqd_walk"]
    assert meta["foot_force_control"] == "None" and meta["stabilizer"] == "false"
    # Every controller setting is in the log (the simulator's are in sqd.sim).
    for key in ("sole_anchor", "zmp_command_margin", "rolling_edge_angle", "swing_pitch_gain", "swing_roll_gain",
                "com_bias_calibration", "ankle_roll_servo",
                "input_noise", "settle_time", "max_time", "dx", "kv", "kzmp"):
        assert key in meta, key


def test_the_com_bias_is_calibrated_while_the_robot_stands():
    # Plumbing only (the physics, a 2 cm offset recovered within 1 mm, is in
    # crates/sqd-sim/tests/walk.rs). After 0.4 s of calibration and 0.4 s of
    # fade the bias is in full effect; the built-in robot is its own model, so
    # it is the standing start's own dynamic CoM error (the lateral sway
    # begins): measured (-0.01, -0.9) mm, under 2 mm.
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    s = sqd.simulate(robot, plan, progress=False, max_time=1.0)["summary"]
    assert s["com_bias_calibration"] == 0.4
    b = s["com_bias_m"]
    assert len(b) == 2 and all(np.isfinite(b)) and all(abs(v) < 2e-3 for v in b)
    assert b != [0.0, 0.0]  # it ran: zero only without calibration (test above)

def test_stabilizer_gains_are_settable_and_checked_by_name():
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    with pytest.raises(sqd.InvalidInputError, match="ankle_damping"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1,
                     stabilizer_gains={"ankle_damping": 3000.0})
    with pytest.raises(sqd.InvalidInputError, match="ankle_damping_pitch"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1,
                     stabilizer_gains={"ankle_damping_pitch": -1.0})
    with pytest.raises(TypeError, match="dcm_pole"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1, stabilizer_gains={"dcm_pole": "4"})
    # A setting that changes the run: the same short walk with another ankle damping
    # moves the ankles differently (the record differs), with the defaults it repeats.
    a = sqd.simulate(robot, plan, progress=False, max_time=0.3)["record"]["zmp"]
    b = sqd.simulate(robot, plan, progress=False, max_time=0.3,
                     stabilizer_gains={"ankle_damping_pitch": 3000.0})["record"]["zmp"]
    c = sqd.simulate(robot, plan, progress=False, max_time=0.3,
                     stabilizer_gains={"ankle_damping_pitch": 1000.0})["record"]["zmp"]
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(np.nan_to_num(a), np.nan_to_num(c))


def test_the_foot_force_control_acts_in_heel_toe_double_support_and_is_checked_by_name(tmp_path):
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    # The first heel/toe double support starts at about 2.49 s.
    on = sqd.simulate(robot, plan, progress=False, max_time=3.0, log=str(tmp_path / "w.mcap"))
    off = sqd.simulate(robot, plan, progress=False, max_time=3.0, foot_force_control=False)
    assert on["summary"]["foot_force_control"] is True
    assert off["summary"]["foot_force_control"] is False
    z_on, z_off = on["record"]["foot_height_offset"], off["record"]["foot_height_offset"]
    assert z_on.shape == (1500, 2) and not z_on.flags.writeable
    np.testing.assert_array_equal(z_off, 0.0)
    # F2: the soles move apart symmetrically, z/2 and -z/2, within max_offset/2.
    np.testing.assert_array_equal(z_on[:, 0], -z_on[:, 1])
    assert np.abs(z_on).max() <= 0.0025
    t = on["record"]["t"]
    assert np.abs(z_on[t < 2.4]).max() == 0.0  # nothing before the first heel strike
    assert np.abs(z_on[t > 2.4]).max() > 1e-4  # it acts in the double support
    # The log carries z = z_L - z_R on /sqd/gait (row 0 is the state before the
    # first cycle) and the settings in its metadata, for tuning in Foxglove.
    log = sqd.load_log(tmp_path / "w.mcap")
    np.testing.assert_array_equal(log.gait["foot_height_difference"][1:], z_on[:, 0] - z_on[:, 1])
    assert log.metadata["sqd_walk"]["foot_force_control"].startswith("Some(FootForceSettings")
    # Its settings ride in stabilizer_gains, prefixed foot_force_, checked by name.
    with pytest.raises(sqd.InvalidInputError, match="foot_force_damping"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1,
                     stabilizer_gains={"foot_force_damping": 0.0})
    with pytest.raises(sqd.InvalidInputError, match="foot_force_min_separation"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1,
                     stabilizer_gains={"foot_force_min_separation": float("nan")})
    with pytest.raises(sqd.InvalidInputError, match="foot_force_gain"):
        sqd.simulate(robot, plan, progress=False, max_time=0.1,
                     stabilizer_gains={"foot_force_gain": 1.0})


def test_progress_goes_to_sys_stderr():
    # Through Python's sys.stderr (a notebook shows it, redirect_stderr catches it),
    # not the process's fd 2.
    import contextlib
    import io

    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    buf = io.StringIO()
    with contextlib.redirect_stderr(buf):
        sqd.simulate(robot, plan, progress=True, max_time=0.6)
    # A tqdm bar (in percent of the run); it reaches 100 % although max_time
    # stopped the walk before the pattern's end.
    assert "sqd walk" in buf.getvalue() and "100/100" in buf.getvalue()


def test_ctrl_c_interrupts_a_long_walk():
    # A walk that would run 600 s of simulated time (about 40 s here) stops
    # within a control-cycle batch of the SIGINT.
    #
    # The test installs Python's KeyboardInterrupt handler itself: a process
    # started with SIGINT ignored (a background job of a non-interactive
    # shell, as `(bash .ci/run &)` starts one) keeps it ignored, and the
    # signal is lost. Two clean-checkout CI runs started that way failed here
    # (simulate() ran its 600 s to the end).
    import os
    import signal
    import threading
    import time

    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sqd.simulate(robot, plan, progress=False, settle_time=600.0, max_time=600.0)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # Interrupted after 0.5 s; the check runs every 250 cycles (tens of ms).
    assert time.perf_counter() - start < 10.0


def test_ctrl_c_inside_a_progress_write_is_not_lost():
    # Python runs the SIGINT handler inside sys.stderr.write when stderr is
    # Python code (a notebook's stream): the KeyboardInterrupt it raises there
    # used to be swallowed with the write's errors, and the walk ran on.
    import contextlib

    import re

    class Interrupting:
        def __init__(self):
            self.texts = []

        def write(self, text):
            self.texts.append(text)
            # The bar's first write after its 0 %: tqdm writes at most every
            # 0.1 s, and the walk (7.7 s at about 20x real time) can be over
            # by the write after it.
            if len(self.texts) == 2:
                raise KeyboardInterrupt
            return len(text)

        def flush(self):
            pass

    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    stream = Interrupting()
    with contextlib.redirect_stderr(stream), pytest.raises(KeyboardInterrupt):
        sqd.simulate(robot, plan, progress=True)
    # The walk stopped at the interrupting write: closing the bar afterwards
    # only repeats the progress that write showed.
    shown = [int(n) for t in stream.texts for n in re.findall(r"(\d+)/100", t)]
    assert len(shown) >= 2 and shown[-1] == shown[1] < 100, stream.texts


def test_the_walk_figures_are_written_from_a_run(short_run, tmp_path):
    """`sqd walk`'s figures (Figs 4-7, 9-13 analogues) from a simulate() result:
    every one is written as a PNG, so a renamed record or summary field fails
    here rather than in a user's `sqd walk`."""
    from sqd._walk_figures import write_walk_figures

    plan, run = short_run
    paths = write_walk_figures(run, plan, tmp_path / "figures")
    names = sorted(p.name for p in paths)
    assert names == ["fig04_pattern.png", "fig05_sqd_zmp_speed.png", "fig06_iterations.png",
                     "fig07_sagittal.png", "fig09_previewed_zmp.png", "fig10_lateral.png",
                     "fig11_forces.png", "fig12_ground.png", "fig13_filmstrip.png"]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, p

