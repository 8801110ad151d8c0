"""python/sqd/_sqd.pyi matches the extension module (review item 11).

The stub said it was checked by mypy.stubtest, but `python3 -m mypy.stubtest
sqd._sqd` failed: SqdTracker and PreviewController were stubbed with __init__
(the runtime defines __new__), __all__ was missing, the pyclasses (which
cannot be subclassed) were not @final. Now stubtest runs here, against the
installed package, with an allowlist for what the stub cannot fix.

mypy comes with the test extras (pyproject.toml: ``pip install '.[test]'``,
as scripts/test.sh does); without it the check is skipped, saying so.
"""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

import sqd

ALLOWLIST = Path(__file__).with_name("stubtest_allowlist.txt")


def test_the_stub_matches_the_runtime(tmp_path):
    if importlib.util.find_spec("mypy") is None:
        pytest.skip("mypy is not installed, so `python3 -m mypy.stubtest sqd._sqd` cannot check "
                    "python/sqd/_sqd.pyi; install the test extras (pip install '.[test]') or mypy")
    # Run from an empty folder on the package this session imports, so that
    # neither the source tree nor a stale mypy cache is checked instead.
    package_root = str(Path(sqd.__file__).resolve().parent.parent)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([package_root, os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "sqd._sqd", "--allowlist", str(ALLOWLIST),
         "--mypy-config-file", os.devnull, "--concise"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, f"stubtest found differences:\n{out.stdout}\n{out.stderr}"


def test_the_stub_lists_what_the_module_exports():
    """The stub's __all__ is the runtime's (stubtest checks each name exists;
    this checks the list itself)."""
    import ast

    stub = ast.parse((Path(sqd.__file__).parent / "_sqd.pyi").read_text())
    names = next(ast.literal_eval(node.value) for node in stub.body
                 if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", None) == "__all__")
    assert sorted(names) == sorted(sqd._sqd.__all__)


@pytest.mark.parametrize("name,narrow,wide", [
    ("disturbances", [], ()),
    ("noise", {}, "mappingproxy"),
    ("joint_gains", {}, "mappingproxy"),
    ("log_metadata", {}, "mappingproxy"),
])
def test_simulator_containers_are_typed_as_the_runtime_takes_them(name, narrow, wide):
    """The stub said Sequence / Mapping for these, but the runtime takes only
    a list / dict (stubtest cannot see parameter types). The stub now says
    list / dict; should the runtime (crates/sqd-py/src/sim.rs) start taking
    any sequence or mapping, this fails: widen the stub to match."""
    import types

    sqd.Simulator(**{name: narrow})
    if wide == "mappingproxy":
        wide = types.MappingProxyType({})
    with pytest.raises(TypeError):
        sqd.Simulator(**{name: wide})
    stub = (Path(sqd.__file__).parent / "_sqd.pyi").read_text()
    kind = "list" if isinstance(narrow, list) else "dict"
    assert f"        {name}: {kind}[" in stub
