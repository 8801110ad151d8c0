"""No Rust panic crosses into Python as an abort: pyo3 turns a panic inside a
binding into ``pyo3_runtime.PanicException`` and the interpreter carries on.

The one panic the bindings could reach from Python (found by review, fixed):
``errors::invalid_input`` in crates/sqd-py/src/errors.rs looked up
``sqd._sqd.InvalidInputError`` and ``expect``ed a type, so rebinding that
attribute and passing a bad value made the binding panic. It now keeps the
class it created, so the error is still ``sqd.InvalidInputError``. Run in a
subprocess so that, if a panic ever did abort (e.g. ``panic = "abort"`` in a
Cargo profile), this test fails instead of killing pytest.
"""

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import sqd, sqd._sqd
    real = sqd._sqd.InvalidInputError
    sqd._sqd.InvalidInputError = None  # not a type any more
    try:
        sqd.sagittal_commands(dx=-1.0)
    except BaseException as e:  # PanicException derives from BaseException
        print("raised", type(e).__name__)
    else:
        print("no error")
    sqd._sqd.InvalidInputError = real
    # The interpreter and the extension still work after the panic.
    try:
        sqd.sagittal_commands(dx=-1.0)
    except sqd.InvalidInputError:
        print("recovered")
    x, p, v = sqd.sagittal_commands()
    print("len", len(x))
    """
)


def test_a_panic_in_a_binding_does_not_abort_the_interpreter():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, f"interpreter died (code {out.returncode}): {out.stderr[-2000:]}"
    lines = out.stdout.split("\n")
    assert lines[0].startswith("raised "), out.stdout
    # The binding raises the class it created, whatever the attribute holds.
    assert lines[0] == "raised InvalidInputError", out.stdout
    assert lines[1] == "recovered", out.stdout
    assert lines[2] == "len 1501", out.stdout
