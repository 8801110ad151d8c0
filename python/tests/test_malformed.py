"""The malformed-input corpus (tests/data/malformed/, see its README.md and
manifest.json) through the Python API: every file raises the exception class
the manifest names, and the message names the damaged element (the same
``names`` as the Rust robot-model loader, whose message the binding carries).

The loaders these tests need (``sqd.Robot.from_urdf``, ``sqd.load_log``) are
public API of DESIGN.md §4; where one is not built yet the test is skipped with
that reason.
"""

import json
import pathlib

import pytest

import sqd

CORPUS = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "malformed"
MANIFEST = json.loads((CORPUS / "manifest.json").read_text())


def cases(kind):
    return sorted(MANIFEST[kind].items())


def test_manifest_lists_every_file():
    for kind in ("urdf", "log", "pattern"):
        assert set(MANIFEST[kind]) == {p.name for p in (CORPUS / kind).iterdir()}, kind


@pytest.mark.parametrize("name,entry", cases("urdf"), ids=[n for n, _ in cases("urdf")])
def test_malformed_urdf(name, entry):
    robot = getattr(sqd, "Robot", None)
    if robot is None or not hasattr(robot, "from_urdf"):
        pytest.skip("sqd.Robot.from_urdf is not built yet")
    cls = getattr(sqd, entry["python"])
    with pytest.raises(cls) as info:
        robot.from_urdf(str(CORPUS / "urdf" / name))
    assert not isinstance(info.value, ValueError) or cls is sqd.InvalidInputError
    for n in entry["robot_model"]["names"]:
        assert n in str(info.value), f"{name}: message does not name {n!r}: {info.value}"


@pytest.mark.parametrize("name,entry", cases("log"), ids=[n for n, _ in cases("log")])
def test_malformed_log(name, entry):
    load_log = getattr(sqd, "load_log", None)
    if load_log is None:
        pytest.skip("sqd.load_log is not built yet")
    cls = getattr(sqd, entry["python"])
    with pytest.raises(cls) as info:
        load_log(str(CORPUS / "log" / name))
    for n in entry["rust"]["names"]:
        assert n in str(info.value), f"{name}: message does not name {n!r}: {info.value}"


def test_python_mcap_rejects_the_garbage_logs_too():
    """Sanity of the corpus itself, independently of sqd: the `mcap` package
    cannot read a message from the non-MCAP files."""
    mcap_reader = pytest.importorskip("mcap.reader")
    for name in ("empty.mcap", "garbage.mcap"):
        with open(CORPUS / "log" / name, "rb") as f, pytest.raises(Exception):
            list(mcap_reader.NonSeekingReader(f).iter_messages())


@pytest.mark.parametrize("name,entry", cases("pattern"), ids=[n for n, _ in cases("pattern")])
def test_malformed_pattern(name, entry):
    pattern = getattr(sqd, "SpatialPattern", None)
    if pattern is None or not hasattr(pattern, "load"):
        pytest.skip("sqd.SpatialPattern.load is not built yet")
    robot = sqd.Robot.default()
    path = str(CORPUS / "pattern" / name)
    if entry["python"] is None:  # the control file
        assert pattern.load(path, robot=robot) is not None
        return
    with pytest.raises(getattr(sqd, entry["python"])) as info:
        pattern.load(path, robot=robot)
    for n in entry["rust"]["names"]:
        assert n in str(info.value), f"{name}: message does not name {n!r}: {info.value}"
