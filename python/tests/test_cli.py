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
