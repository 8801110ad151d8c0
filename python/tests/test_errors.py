"""The exception tree of DESIGN.md §2."""

import sqd


def test_exception_tree():
    assert issubclass(sqd.SqdError, Exception)
    assert issubclass(sqd.InvalidInputError, sqd.SqdError)
    assert issubclass(sqd.InvalidInputError, ValueError)
    for cls in (sqd.UrdfError, sqd.RiccatiError, sqd.PatternFileError, sqd.LogError, sqd.SimulationError):
        assert issubclass(cls, sqd.SqdError)
        assert not issubclass(cls, ValueError)


# ---------------------------------------------------------------------------
# The argument policy (python/sqd/__init__.py, crates/sqd-py/src/convert.rs),
# checked at every entry point that takes an array or an integer.

import numpy as np
import pytest

_P = np.zeros(11)
_V = np.full(11, 0.1)


def _tracker(**kw):
    args = dict(v_star=_V, p_star=_P)
    args.update(kw)
    return sqd.SqdTracker(args.pop("v_star"), args.pop("p_star"), com_height=0.8, dx=0.01, **args)


def _previewed(**kw):
    args = dict(v_star=_V, px_star=_P, py_star=_P, k=0)
    args.update(kw)
    return sqd.previewed_zmp(args.pop("v_star"), args.pop("px_star"), args.pop("py_star"),
                             t_k=0.0, v_k=0.1, t_now=0.0, com_height=0.8, dx=0.01, **args)


_SIM = None


_PLAN = None


def _simulate(**kw):
    """sqd.simulate on the default robot's walk (planned once); the bad
    keyword is refused before any simulation runs."""
    global _PLAN
    robot = sqd.Robot.default()
    if _PLAN is None:
        _PLAN = sqd.plan_walk(robot)
    return sqd.simulate(robot, _PLAN, progress=False, **kw)


def _sim():
    global _SIM
    if _SIM is None:
        _SIM = sqd.Simulator()
    return _SIM


def _nj():
    return len(_sim().joint_names)


#: (parameter, call taking the bad value). Every one of them converts through
#: convert.rs; the parameter name must appear in the error message.
ARRAY_PARAMS = [
    ("p_cmd", lambda a: sqd.local_optimization(a, _V, com_height=0.8, dx=0.01)),
    ("v_cmd", lambda a: sqd.local_optimization(_P, a, com_height=0.8, dx=0.01)),
    ("p_cmd", lambda a: sqd.optimize_pattern(a, _V, com_height=0.8, dx=0.01)),
    ("v_cmd", lambda a: sqd.optimize_pattern(_P, a, com_height=0.8, dx=0.01)),
    ("p_init", lambda a: sqd.optimize_pattern(_P, _V, com_height=0.8, dx=0.01, p_init=a)),
    ("v_star", lambda a: _tracker(v_star=a)),
    ("p_star", lambda a: _tracker(p_star=a)),
    ("q_star", lambda a: _tracker(q_star=a)),
    ("v_star", lambda a: _previewed(v_star=a)),
    ("px_star", lambda a: _previewed(px_star=a)),
    ("py_star", lambda a: _previewed(py_star=a)),
    ("p_ref", lambda a: sqd.PreviewController(com_height=0.8).step(a)),
    ("y", lambda a: sqd.PreviewController(com_height=0.8).reset(a)),
    ("q0", lambda a: _sim().reset(a)),
    ("base_position", lambda a: _sim().reset(base_position=a)),
    ("base_orientation", lambda a: _sim().reset(base_orientation=a)),
    ("q_target", lambda a: _sim().set_targets(a)),
    ("qd_target", lambda a: _sim().set_targets(np.zeros(_nj()), a)),
    ("q_target", lambda a: _sim().step(a)),
    ("targets", lambda a: _sim().run(2, a, progress=False)),
    ("footsteps", lambda a: _sim().set_footsteps(a)),
]

#: Values no array parameter accepts: the wrong number of dimensions (or the
#: wrong width for q_star/targets/footsteps, which are 2-D), entries that are
#: not numbers, a dict, a string.
BAD_ARRAYS = {
    "3-D": np.zeros((2, 2, 2)),
    "strings": ["a", "b"],
    "dict": {"a": 1.0},
    "str": "abc",
}


@pytest.mark.parametrize("bad", list(BAD_ARRAYS), ids=list(BAD_ARRAYS))
@pytest.mark.parametrize("name,call_", ARRAY_PARAMS, ids=[f"{i}-{n}" for i, (n, _) in enumerate(ARRAY_PARAMS)])
def test_a_bad_array_is_invalid_input_naming_the_parameter(name, call_, bad):
    with pytest.raises(sqd.InvalidInputError, match=f"`{name}`"):
        call_(BAD_ARRAYS[bad])


@pytest.mark.parametrize("name,call_", [
    ("y", lambda a: sqd.PreviewController(com_height=0.8).reset(a)),
    ("q0", lambda a: _sim().reset(a)),
    ("base_position", lambda a: _sim().reset(base_position=a)),
    ("q_target", lambda a: _sim().set_targets(a)),
    ("p_ref", lambda a: sqd.PreviewController(com_height=0.8, horizon=0.01).step(a)),
], ids=["y", "q0", "base_position", "q_target", "p_ref"])
def test_a_wrong_length_is_invalid_input_naming_the_parameter(name, call_):
    with pytest.raises(sqd.InvalidInputError, match=name):
        call_(np.zeros(2))


def test_array_likes_convert_to_float64():
    """Lists and integer arrays are accepted wherever an array is (numpy's
    float64 conversion), for the tracker as for the others."""
    trk = sqd.SqdTracker([0.1] * 11, np.zeros(11, dtype=int), com_height=0.8, dx=0.01)
    assert trk.n == 10
    v, p = sqd.local_optimization(list(_P), np.full(11, 1, dtype=np.int32) * 0.1, com_height=0.8, dx=0.01)
    assert v.dtype == np.float64 and not v.flags.writeable


#: (parameter, call taking the bad integer).
INT_PARAMS = [
    ("n_steps", lambda n: sqd.sagittal_commands(n_steps=n)),
    ("max_iter", lambda n: sqd.optimize_pattern(_P, _V, com_height=0.8, dx=0.01, max_iter=n)),
    ("max_iterations", lambda n: _tracker(max_iterations=n)),
    ("terminal_ramp_nodes", lambda n: _tracker(terminal_ramp_nodes=n)),
    ("k", lambda n: _previewed(k=n)),
    ("terminal_ramp_nodes", lambda n: _previewed(terminal_ramp_nodes=n)),
    ("terminal_ramp_nodes", lambda n: _simulate(terminal_ramp_nodes=n)),
    ("n_steps", lambda n: sqd.plan_walk(sqd.Robot.default(), n_steps=n)),
    ("max_iter", lambda n: sqd.plan_walk(sqd.Robot.default(), max_iter=n)),
    ("seed", lambda n: sqd.Simulator(seed=n)),
    ("n_cycles", lambda n: _sim().run(n, progress=False)),
    ("delay_cycles", lambda n: sqd.Simulator(noise={"delay_cycles": n})),
]


@pytest.mark.parametrize("value", [10**30, -(10**30), -1, 2**64], ids=["1e30", "-1e30", "-1", "2**64"])
@pytest.mark.parametrize("name,call_", INT_PARAMS, ids=[f"{i}-{n}" for i, (n, _) in enumerate(INT_PARAMS)])
def test_an_out_of_range_int_is_invalid_input_naming_it(name, call_, value):
    """Never an OverflowError: the message names the parameter and the value."""
    with pytest.raises(sqd.InvalidInputError, match=name) as info:
        call_(value)
    assert str(value) in str(info.value)


@pytest.mark.parametrize("name,call_", INT_PARAMS, ids=[f"{i}-{n}" for i, (n, _) in enumerate(INT_PARAMS)])
def test_a_non_integer_is_a_type_error(name, call_):
    """A float or a string where an integer is expected is a TypeError (as
    for Python's own functions), not an InvalidInputError."""
    for bad in (1.5, "3"):
        with pytest.raises(TypeError) as info:
            call_(bad)
        assert not isinstance(info.value, sqd.SqdError)


def test_the_largest_seed_is_accepted():
    assert sqd.Simulator(seed=2**64 - 1).t == 0.0


@pytest.mark.parametrize("kw,match", [
    (dict(n_steps=100_000), "n_steps"),        # 5*10^7 nodes: refused at once, not planned for minutes
    (dict(step_length=5.0), "reach"),          # beyond the legs
    (dict(step_length=1e-9, double_support=0.0, n_steps=10), "step_length"),  # shorter than dx
], ids=["too_many_nodes", "beyond_reach", "shorter_than_dx"])
def test_impossible_step_plans_are_invalid_input(kw, match):
    with pytest.raises(sqd.InvalidInputError, match=match):
        sqd.plan_walk(sqd.Robot.default(), **kw)


# ---------------------------------------------------------------------------
# Every exception and warning class lives in module `sqd` (review item 6):
# pickle finds a class by `__module__` + `__qualname__`, so a class whose
# `__module__` was `_sqd` could not be pickled, a worker process raising it
# gave the parent a PicklingError, and tracebacks printed `_sqd.SqdError`.

import concurrent.futures
import multiprocessing
import pickle

#: Every exception or warning class the package exports.
EXCEPTION_CLASSES = sorted(
    (getattr(sqd, n) for n in sqd.__all__
     if isinstance(getattr(sqd, n), type) and issubclass(getattr(sqd, n), BaseException)),
    key=lambda c: c.__name__,
)

def test_every_error_class_is_listed():
    names = {c.__name__ for c in EXCEPTION_CLASSES}
    assert names == {"SqdError", "InvalidInputError", "UrdfError", "RiccatiError", "PatternFileError",
                     "LogError", "SimulationError", "LogTruncatedWarning"}


@pytest.mark.parametrize("cls", [
    pytest.param(c, id=c.__name__) for c in EXCEPTION_CLASSES
])
def test_every_error_class_is_in_module_sqd_and_pickles(cls):
    assert cls.__module__ == "sqd"
    assert f"{cls.__module__}.{cls.__qualname__}" == f"sqd.{cls.__name__}"
    err = cls("bad `dx` = -1")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is cls
    assert back.args == err.args


def _raise_from_rust(which):
    """Runs in a worker process: raises an sqd error from the bindings."""
    if which == "urdf":
        sqd.Robot.from_urdf("/nonexistent/robot.urdf")
    sqd.sagittal_commands(dx=-1.0)


@pytest.mark.parametrize("which,cls", [("urdf", sqd.UrdfError), ("invalid", sqd.InvalidInputError)])
def test_an_error_raised_in_a_worker_process_reaches_the_parent(which, cls):
    ctx = multiprocessing.get_context("fork")
    with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
        with pytest.raises(cls) as info:
            pool.submit(_raise_from_rust, which).result(timeout=60)
    assert "nonexistent" in str(info.value) or "`dx`" in str(info.value)


def test_tracebacks_name_the_class_in_module_sqd():
    import traceback

    try:
        sqd.sagittal_commands(dx=-1.0)
    except sqd.InvalidInputError as e:
        text = "".join(traceback.format_exception_only(type(e), e))
    assert text.startswith("sqd.InvalidInputError: ")
    try:
        sqd.Robot.from_urdf("/nonexistent/robot.urdf")
    except sqd.UrdfError as e:
        text = "".join(traceback.format_exception_only(type(e), e))
    assert text.startswith("sqd.UrdfError: ")
