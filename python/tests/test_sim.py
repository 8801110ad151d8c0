"""sqd.Simulator and sqd.load_log (the rapier simulator of sqd-sim and its MCAP logs)."""

import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import sqd

G = 9.81


def shared_models():
    env = os.environ.get("SQD_SHARED_MODELS")
    if env and Path(env).is_dir():
        return Path(env)
    p = Path(__file__).resolve().parents[2] / ".." / "shared" / "models"
    return p if p.is_dir() else None


@pytest.fixture(scope="module")
def sim():
    return sqd.Simulator(None)


def test_builtin_robot_shapes_and_readonly_arrays(sim):
    n = len(sim.joint_names)
    assert n == 12
    assert sim.foot_links == ("L_SOLE", "R_SOLE")
    s = sim.reset()
    assert s.t == 0.0
    s = sim.step(np.zeros(n))
    assert s.t == pytest.approx(0.002)
    for name, shape in [("q", (n,)), ("qd", (n,)), ("tau", (n,)), ("base_position", (3,)),
                        ("base_orientation", (4,)), ("com", (3,)), ("com_velocity", (3,)),
                        ("zmp", (2,)), ("foot_wrenches", (2, 6)), ("foot_cop", (2, 3)),
                        ("angular_momentum", (3,)), ("base_angular_velocity", (3,))]:
        a = getattr(s, name)
        assert a.shape == shape and a.dtype == np.float64, name
        assert not a.flags.writeable, name
    assert s.foot_contact.dtype == np.bool_
    with pytest.raises(ValueError):
        s.q[0] = 1.0


def test_standing_balances_weight_and_zmp_under_com(sim):
    sim.reset()
    run = sim.run(750, progress=False)
    assert len(run) == 750
    fz = run.foot_wrenches[:, :, 2].sum(axis=1)
    late = slice(250, None)  # after the 0.5 s landing transient
    # Cycle-averaged contact forces: within 0.5 % of m g every cycle once settled.
    assert np.max(np.abs(fz[late] / (sim.mass * G) - 1)) < 5e-3
    assert np.max(np.linalg.norm(run.zmp[late] - run.com[late, :2], axis=1)) < 2e-3
    assert run.foot_contact[late].all()



def test_run_shows_its_progress_on_stderr(sim, capsys):
    # Shown although the captured stderr is not a TTY (a notebook's is not either).
    assert len(sim.run(3, progress=True)) == 3
    err = capsys.readouterr().err
    assert "sqd.Simulator.run" in err and "3/3" in err, err


def test_a_ctrl_c_in_the_bars_last_write_is_not_lost(sim):
    # The bar's close writes the final "10/10"; a KeyboardInterrupt raised by
    # the SIGINT handler inside that write must reach the caller.
    import contextlib

    class InterruptAtTheEnd:
        def write(self, text):
            if "10/10" in text:
                raise KeyboardInterrupt
            return len(text)

        def flush(self):
            pass

    with contextlib.redirect_stderr(InterruptAtTheEnd()), pytest.raises(KeyboardInterrupt):
        sim.run(10, progress=True)


def test_a_run_with_bad_targets_shows_no_bar(sim, capsys):
    with pytest.raises(sqd.InvalidInputError):
        sim.run(10, np.zeros((3, 3)), progress=True)
    assert capsys.readouterr().err == ""


def test_accepts_sqd_robot_and_urdf_path():
    robot = sqd.Robot.default()
    sim = sqd.Simulator(robot)
    assert sim.joint_names == robot.joint_names
    assert sim.mass == pytest.approx(robot.mass, rel=1e-6)
    assert sim.foot_links == tuple(robot.foot_links)
    urdf = Path(__file__).resolve().parents[2] / "crates/sqd-sim/robots/sqd_humanoid.urdf"
    assert sqd.Simulator(str(urdf)).joint_names == robot.joint_names


def test_targets_array_and_callable_agree(sim):
    n = len(sim.joint_names)
    names = sim.joint_names
    knee = names.index("L_KNEE")
    table = np.zeros((200, n))
    theta = np.linspace(0, 0.2, 200)
    for side in "LR":  # a small squat: hip and ankle pitch -knee/2 keep the feet flat
        table[:, names.index(f"{side}_KNEE")] = theta
        table[:, names.index(f"{side}_HIP_P")] = -theta / 2
        table[:, names.index(f"{side}_ANKLE_P")] = -theta / 2
    sim.reset()
    a = sim.run(200, table, progress=False)
    sim.reset()
    b = sim.run(200, lambda i, s: table[i], progress=False)
    # Same physics, same targets: bit-identical.
    assert np.array_equal(a.q, b.q)
    # The knee followed the ramp (stiff servo: within 0.01 rad).
    assert abs(a.q[-1, knee] - 0.2) < 0.01


def test_invalid_inputs_raise_typed_errors(sim, tmp_path):
    with pytest.raises(sqd.InvalidInputError):
        sim.step(np.zeros(3))
    with pytest.raises(sqd.InvalidInputError):
        sim.run(10, np.zeros((5, 12)), progress=False)
    with pytest.raises(sqd.InvalidInputError):
        sqd.Simulator(None, dt=0.0025)
    with pytest.raises(sqd.UrdfError):
        sqd.Simulator("<robot name='x'><link name=")
    bad = tmp_path / "r.urdf"
    inertial = '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    bad.write_text('<robot name="r"><link name="a">' + inertial + '<collision><geometry><mesh filename="package://nope/m.stl"/>'
                   '</geometry></collision></link><link name="b">' + inertial + '</link><joint name="j" type="revolute"><parent link="a"/>'
                   '<child link="b"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')
    with pytest.raises(sqd.UrdfError, match="package://nope/m.stl"):
        sqd.Simulator(str(bad))
    with pytest.raises(FileNotFoundError):
        sqd.Simulator(str(tmp_path / "missing.urdf"))
    # The OSError subclass of the cause, not FileNotFoundError for every I/O
    # error, with errno and filename set.
    import errno

    with pytest.raises(IsADirectoryError) as info:
        sqd.Simulator(str(tmp_path))
    assert info.value.errno == errno.EISDIR and info.value.filename == str(tmp_path)
    with pytest.raises(FileNotFoundError) as info:
        sqd.Simulator(str(tmp_path / "missing.urdf"))
    assert info.value.errno == errno.ENOENT and info.value.filename == str(tmp_path / "missing.urdf")
    with pytest.raises(sqd.LogError):
        sim.set_gait("speed", 1.0)
    # An input that would be dropped is refused: mesh roots for a robot whose
    # meshes are resolved, a gait field the simulator writes itself (its
    # values would be overwritten), the simulator's own metadata record.
    with pytest.raises(sqd.InvalidInputError, match="package_dirs"):
        sqd.Simulator(None, package_dirs=[str(tmp_path)])
    with pytest.raises(sqd.InvalidInputError, match="package_dirs"):
        sqd.Simulator(sqd.Robot.default(), package_dirs=[str(tmp_path)])
    with pytest.raises(sqd.LogError, match="'zmp_x'"):
        sqd.Simulator(None, log=str(tmp_path / "a.mcap"), gait_fields=["zmp_x"])
    with pytest.raises(sqd.LogError, match="sqd.sim"):
        sqd.Simulator(None, log=str(tmp_path / "b.mcap"), log_metadata={"sqd.sim": {"dt": "1"}})
    logged = sqd.Simulator(None, log=str(tmp_path / "c.mcap"), gait_fields=["speed"])
    with pytest.raises(sqd.LogError, match="zmp_x"):
        logged.set_gait("zmp_x", 1.0)  # the simulator writes it every cycle
    logged.set_gait("speed", 1.0)
    with pytest.raises(sqd.InvalidInputError, match="close_log"):
        logged.reset()  # the log's time would run backwards
    logged.close_log()
    logged.reset()


def write_log(path, cycles=600, seed=0):
    sim = sqd.Simulator(None, log=str(path), gait_fields=["speed"], seed=seed,
                        log_metadata={"walk": {"step_length": "0.5"}})
    sim.set_footsteps(np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]))
    for i in range(cycles):
        sim.set_gait("speed", 0.001 * i)
        sim.step()
    sim.close_log()
    return sim


def test_log_round_trip_and_independent_mcap_decoding(tmp_path):
    path = tmp_path / "stand.mcap"
    sim = write_log(path)
    log = sqd.load_log(path)
    assert not log.truncated and log.error is None
    assert len(log) == 601
    assert log.q.shape == (601, 12) and log.base_position.shape == (601, 3)
    assert np.allclose(np.diff(log.t), 0.002)
    assert log.metadata["sqd.sim"]["dt"] == "0.002"
    assert log.metadata["walk"]["step_length"] == "0.5"
    assert log.joint_names == sim.joint_names
    assert np.isnan(log.gait["speed"][0]) and log.gait["speed"][-1] == pytest.approx(0.599)
    assert "<robot" in log.robot_description
    # Decode /joint_states with the mcap protobuf decoder (independent of our reader).
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        rows = [[j.position for j in msg.joints]
                for _, _, _, msg in reader.iter_decoded_messages(topics=["/joint_states"])]
        topics = {c.topic: (c.message_encoding, reader.get_summary().schemas[c.schema_id].name)
                  for c in reader.get_summary().channels.values()}
    assert np.array_equal(np.array(rows), log.q)
    assert topics["/tf"] == ("protobuf", "foxglove.FrameTransforms")
    assert topics["/sqd/scene"] == ("protobuf", "foxglove.SceneUpdate")
    assert topics["/robot_description"] == ("cdr", "std_msgs/msg/String")


def test_truncated_log_warns_and_returns_complete_chunks(tmp_path):
    path = tmp_path / "full.mcap"
    write_log(path, cycles=1600)
    full = sqd.load_log(path)
    cut = tmp_path / "cut.mcap"
    data = path.read_bytes()
    cut.write_bytes(data[: int(len(data) * 0.8)])
    with pytest.warns(sqd.LogTruncatedWarning):
        log = sqd.load_log(cut)
    assert log.truncated and log.error
    # Chunks close every 1 s (500 cycles): at least the whole chunks before the cut (the
    # complete messages of the cut chunk's readable prefix may come too), identical to
    # the full file's.
    assert 1001 <= len(log) < len(full)
    assert np.array_equal(log.q, full.q[: len(log)])
    with pytest.raises(sqd.LogError) as e:
        sqd.load_log(cut, strict=True)
    assert len(e.value.partial) == len(log)
    with pytest.raises(FileNotFoundError):
        sqd.load_log(tmp_path / "nope.mcap")


def test_same_seed_gives_identical_log_bytes(tmp_path):
    write_log(tmp_path / "a.mcap", cycles=300, seed=3)
    write_log(tmp_path / "b.mcap", cycles=300, seed=3)
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


def test_jvrc1_loads_with_its_mass_and_mimic_joints():
    models = shared_models()
    if models is None:
        pytest.skip("../shared/models not found (set SQD_SHARED_MODELS)")
    sim = sqd.Simulator(str(models / "jvrc_description/urdf/jvrc1.urdf"), package_dirs=[str(models)])
    assert sim.mass == pytest.approx(62.4, abs=1e-4)
    assert len(sim.joint_names) == 44
    assert any("convex hulls" in n for n in sim.load_report)


def test_talos_with_point_mass_frames_loads_with_its_mass():
    # Three of TALOS's sensor frames are 1-10 g point masses (all-zero inertia
    # tensors), welded to bodies with inertia: valid, and once refused.
    models = shared_models()
    if models is None:
        pytest.skip("../shared/models not found (set SQD_SHARED_MODELS)")
    path = str(models / "talos_data/urdf/talos_full_v2.urdf")
    robot = sqd.Robot.from_urdf(path, package_dirs=[str(models)])
    sim = sqd.Simulator(path, package_dirs=[str(models)])
    assert robot.mass == pytest.approx(93.33572, abs=1e-5)
    assert sim.mass == pytest.approx(robot.mass, abs=1e-4)
    assert any("fixed joints welded" in n for n in sim.load_report)


def test_foxglove_layout_refers_to_logged_topics_and_fields(tmp_path):
    import json
    layout = json.loads((Path(__file__).resolve().parents[2] / "foxglove" / "sqd_layout.json").read_text())
    path = tmp_path / "l.mcap"
    write_log(path, cycles=5)
    fields = set(sqd.load_log(path).gait_fields)
    panels = layout["configById"]
    plots = [p for k, p in panels.items() if k.startswith("Plot!")]
    assert plots
    for p in plots:
        for s in p["paths"]:
            topic, field = s["value"].split(".", 1)
            assert topic == "/sqd/gait" and field in fields, s["value"]
    three_d = next(p for k, p in panels.items() if k.startswith("3D!"))
    urdf = [layer for layer in three_d["layers"].values() if layer["layerId"] == "foxglove.Urdf"]
    assert urdf and urdf[0]["topic"] == "/robot_description"
    assert "/sqd/scene" in three_d["topics"]


@pytest.mark.parametrize("bad", [
    {"time": float("nan"), "impulse": [100.0, 0.0, 0.0]},
    {"time": -1.0, "impulse": [100.0, 0.0, 0.0]},
    {"time": 0.1, "impulse": [float("nan"), 0.0, 0.0]},
    {"start": 0.1, "duration": -1.0, "force": [10.0, 0.0, 0.0]},
    {"start": 0.1, "duration": 0.1, "force": [10.0, 0.0, 0.0], "impulse": [1.0, 0.0, 0.0]},
    {"time": 0.1, "impulse": [1.0, 0.0, 0.0], "duraton": 0.1},
])
def test_a_bad_disturbance_is_rejected_naming_it(bad):
    # These were accepted: the push never happened, or the run diverged later,
    # or a key was silently dropped.
    with pytest.raises(sqd.InvalidInputError, match="disturbance"):
        sqd.Simulator(disturbances=[bad])


def test_time_steps_are_bounded():
    with pytest.raises(sqd.InvalidInputError, match="physics_dt"):
        sqd.Simulator(physics_dt=1e-9)
    with pytest.raises(sqd.InvalidInputError, match="dt"):
        sqd.Simulator(dt=1e6, physics_dt=1e3)


def test_run_length_is_bounded(sim):
    # One past the documented 2_000_000 (its arrays would take over 1 GB):
    # an error before anything runs, not an out-of-memory abort.
    with pytest.raises(sqd.InvalidInputError, match="n_cycles"):
        sim.run(2_000_001, progress=False)
    assert sim.run(0, progress=False).t.shape == (0,)
