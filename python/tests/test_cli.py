"""The ``sqd`` command's bad-usage exits (review item 13).

Bad values used to end in a full traceback with exit code 1, the code of "the
walk fell": ``fig4 --com-height -1``, ``walk --step-length 0``, ``--out``
naming an existing file (FileExistsError). Now argparse's usage error: one
line on stderr naming the problem, exit code 2.
"""

import subprocess
import sys

import pytest

from sqd.cli import main


def _usage_error(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2, err
    assert "Traceback" not in err
    assert err.startswith("usage: sqd"), err
    return err


def test_a_value_sqd_refuses_is_a_usage_error(tmp_path, capsys):
    err = _usage_error(["fig4", "--out", str(tmp_path), "--com-height", "-1"], capsys)
    assert "sqd: error: fig4: `com_height` = -1 is outside [0.001, 1000]" in err
    err = _usage_error(["walk", "--out", str(tmp_path / "w"), "--step-length", "0", "--quiet"], capsys)
    assert "sqd: error: walk: `step_length`" in err
    err = _usage_error(["robustness", "--out", str(tmp_path / "r"), "--step-length", "-0.5", "--quiet"], capsys)
    assert "sqd: error: robustness: `step_length`" in err


@pytest.mark.parametrize("command", ["fig4", "walk", "robustness"])
def test_an_output_path_that_is_a_file_is_a_usage_error(tmp_path, capsys, command):
    path = tmp_path / "taken"
    path.write_text("not a folder")
    err = _usage_error([command, "--out", str(path), "--quiet"] if command != "fig4" else
                       [command, "--out", str(path)], capsys)
    assert f"sqd: error: {command}: " in err and "File exists" in err
    assert path.read_text() == "not a folder"


def test_the_installed_entry_point_exits_2_without_a_traceback(tmp_path):
    out = subprocess.run([sys.executable, "-m", "sqd.cli", "fig4", "--out", str(tmp_path), "--com-height", "-1"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr
    assert out.stderr.strip().splitlines()[-1].startswith("sqd: error: fig4: `com_height`"), out.stderr


def test_sqd_walk_writes_the_log_the_summary_and_the_figures(tmp_path):
    # The main job, as a user runs it: exit 0 (no fall), the files the issue
    # lists, and a summary that says the robot walked the paper's 1.5 m
    # (±3 cm) without falling, with the settings of sqd.simulate's defaults.
    import json

    import numpy as np

    import sqd

    out = tmp_path / "walk"
    assert main(["walk", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["fell"] is False
    assert abs(summary["distance_m"] - 1.5) <= 0.03
    assert (summary["kv"], summary["kzmp"]) == (-0.03, -1.5)
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    for fig in ("fig04", "fig05", "fig06", "fig07", "fig09", "fig10", "fig11", "fig12", "fig13"):
        assert any(name.startswith(fig) for name in figures), (fig, figures)
    log = sqd.load_log(out / "walk.mcap")
    assert not log.truncated
    np.testing.assert_allclose(log.t[-1], summary["sim_time_s"], atol=0.002)


def test_the_installed_sqd_script_runs():
    import shutil

    script = shutil.which("sqd")
    if script is None:
        pytest.skip("the `sqd` script of [project.scripts] is not on PATH (package not pip-installed)")
    out = subprocess.run([script, "walk", "--help"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "--out" in out.stdout


def test_the_ablation_flags_reach_simulate(tmp_path, monkeypatch):
    # Each ablation flag of `sqd walk` sets its keyword of sqd.simulate; without
    # the flags simulate's own defaults apply.
    import sqd

    class Stop(Exception):
        pass

    seen = []
    planned = []
    plan_walk = sqd.plan_walk

    def fake_simulate(robot, plan, **kwargs):
        seen.append(kwargs)
        raise Stop

    def spy_plan_walk(robot, **kwargs):
        planned.append(kwargs)
        return plan_walk(robot, **kwargs)

    monkeypatch.setattr(sqd, "simulate", fake_simulate)
    monkeypatch.setattr(sqd, "plan_walk", spy_plan_walk)
    with pytest.raises(Stop):
        main(["walk", "--out", str(tmp_path / "a"), "--quiet", "--no-stabilizer", "--no-foot-force-control",
              "--world-frame", "--whole-rolling-soles", "--swing-pitch-gain", "0.5", "--swing-roll-gain", "0",
              "--kv", "0", "--kzmp", "0",
              "--terminal-ramp-nodes", "0", "--eq9-zmp"])
    with pytest.raises(Stop):
        main(["walk", "--out", str(tmp_path / "b"), "--quiet"])
    ablated, default = seen
    # --eq9-zmp plans by eq 9 as printed; by default plan_walk's own margin applies.
    assert planned[0]["zmp_support_margin"] is None and "zmp_support_margin" not in planned[1]
    assert ablated["stabilizer"] is False and ablated["foot_force_control"] is False
    assert ablated["sole_anchor"] is False and ablated["rolling_edge_angle"] is None
    assert ablated["swing_pitch_gain"] == 0.5 and ablated["swing_roll_gain"] == 0.0
    assert (ablated["kv"], ablated["kzmp"], ablated["terminal_ramp_nodes"]) == (0.0, 0.0, 0)
    assert default["stabilizer"] and default["foot_force_control"] and default["sole_anchor"]
    assert "rolling_edge_angle" not in default and default["swing_pitch_gain"] == 0.0
    assert "swing_roll_gain" not in default
