"""Ctrl-C never reaches Python as a Rust panic (review item 2).

The numpy crate loads numpy's C-API capsule lazily, on the first array a
binding touches, and that runs Python code (an import). In a fresh process
whose first array came out of ``sqd.simulate`` (it takes no array), a SIGINT
arriving during the walk was pending at that moment: the import raised
KeyboardInterrupt and the numpy crate panicked ("Failed to access NumPy array
API capsule: PyErr { KeyboardInterrupt }"), a ``PanicException``. The module
now loads the capsule at import. Each case runs in a fresh child process (the
capsule is per process).
"""

import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent(
    """
    import os, signal, sys, threading
    import sqd
    # This child may inherit SIGINT ignored (test_walk.py's Ctrl-C test says
    # when); the case needs Python's KeyboardInterrupt handler.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot)
    threading.Timer(float(sys.argv[1]), lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    try:
        sqd.simulate(robot, plan, progress=False)
        print("finished")
    except KeyboardInterrupt:
        print("KeyboardInterrupt")
    except BaseException as e:  # PanicException derives from BaseException
        print("raised", type(e).__module__, type(e).__name__)
    """
)


@pytest.mark.parametrize("delay", [0.05, 0.3])
def test_ctrl_c_during_the_first_array_call_is_a_keyboard_interrupt(delay):
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(delay)], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, f"interpreter died (code {out.returncode}): {out.stderr[-2000:]}"
    assert out.stdout.strip() in ("KeyboardInterrupt", "finished"), out.stdout + out.stderr[-2000:]
    assert "PanicException" not in out.stdout + out.stderr, out.stderr[-2000:]
