"""Property-based robustness of the Python API (hypothesis): any value —
NaN, ±inf, huge, tiny, zero, negative, wrong shapes and lengths — gives either a
result of finite float64 arrays that meets the documented invariants, or
``sqd.InvalidInputError`` (also a ``ValueError``). Never a crash, never a
``pyo3_runtime.PanicException``, never another exception type.

Grids are kept small (at most ~10^4 nodes) so every example is cheap; case
counts are modest so the whole file runs in a few seconds.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import sqd

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: Floats weighted towards the values that break code.
wild = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324, 2.2e-308, 1e300, -1e300, 1.7e308]),
    st.floats(-10.0, 10.0),
    st.floats(1e-6, 1.0),
    st.floats(allow_nan=True, allow_infinity=True),
)


def param(lo, hi):
    """Usually a plausible value in [lo, hi], sometimes a wild one."""
    return st.one_of(st.floats(lo, hi), st.floats(lo, hi), st.floats(lo, hi), wild)


def arrays(lo, hi, max_len=40):
    """1-D float arrays, mostly in [lo, hi] with occasional wild entries, sometimes 2-D or empty."""
    elem = st.one_of(*([st.floats(lo, hi)] * 15), wild)
    one_d = st.lists(elem, min_size=0, max_size=max_len).map(lambda v: np.array(v, dtype=float))
    two_d = st.lists(elem, min_size=4, max_size=8).map(lambda v: np.array(v[:4], dtype=float).reshape(2, 2))
    return st.one_of(one_d, one_d, one_d, two_d)


def paired_arrays(a, b, max_len=40):
    """Two 1-D arrays: usually of one length (2..max_len) with entries in the
    ranges ``a`` and ``b`` (so an API that needs matching arrays runs its full
    path in most examples), sometimes two independent :func:`arrays` draws."""
    same = st.integers(2, max_len).flatmap(lambda n: st.tuples(
        st.lists(st.floats(*a), min_size=n, max_size=n).map(lambda v: np.array(v, dtype=float)),
        st.lists(st.floats(*b), min_size=n, max_size=n).map(lambda v: np.array(v, dtype=float))))
    return st.one_of(same, same, same, st.tuples(arrays(*a, max_len=max_len), arrays(*b, max_len=max_len)))


def call(fn, *args, **kwargs):
    """Calls `fn`; returns its result, or None if it raised InvalidInputError.
    Any other exception fails the test (a PanicException is a BaseException)."""
    try:
        return fn(*args, **kwargs)
    except sqd.InvalidInputError as e:
        assert isinstance(e, ValueError) and isinstance(e, sqd.SqdError)
        assert str(e), "an error must say what is wrong"
        return None


def finite(*arrays_):
    return all(np.all(np.isfinite(a)) for a in arrays_)


@SETTINGS
@given(step_length=param(0.05, 0.6), n_steps=st.integers(-3, 6), v_max=param(0.01, 1.0),
       dx=param(1e-3, 0.05), eps=param(1e-3, 0.05))
def test_sagittal_commands(step_length, n_steps, v_max, dx, eps):
    # Keep valid grids small: N = n_steps * step_length / dx nodes are allocated.
    if all(map(math.isfinite, (step_length, dx))) and dx > 0 and step_length > 0:
        assume(n_steps * step_length / dx < 2e4)
    out = call(sqd.sagittal_commands, step_length=step_length, n_steps=n_steps, v_max=v_max, dx=dx, eps=eps)
    if out is None:
        return
    x, p, v = out
    assert x.dtype == p.dtype == v.dtype == np.float64
    assert x.shape == p.shape == v.shape and len(x) >= 2
    assert finite(x, p, v)
    assert not x.flags.writeable
    # DESIGN.md §3 items 2-3: p within the walked distance, v in [eps, v_max].
    end = n_steps * step_length
    tol = 1e-9 * (1 + end)  # grid and staircase are built from dx*k and j*L
    assert p.min() >= -tol and p.max() <= end + tol
    assert v.min() >= eps * (1 - 1e-12) and v.max() <= v_max * (1 + 1e-12)


@SETTINGS
@given(cmds=paired_arrays((-1.0, 2.0), (0.0, 1.0)), com_height=param(0.3, 1.2),
       dx=param(1e-3, 0.05), beta=param(0.0, 10.0), eps=param(1e-3, 0.05), g=param(1.0, 20.0))
def test_local_optimization(cmds, com_height, dx, beta, eps, g):
    p_cmd, v_cmd = cmds
    out = call(sqd.local_optimization, p_cmd, v_cmd, com_height=com_height, dx=dx, beta=beta, eps=eps, g=g)
    if out is None:
        return
    v, p = out
    assert len(v) == len(v_cmd) and len(p) == len(v_cmd) - 1
    assert finite(v, p)
    assert v.min() >= eps


@SETTINGS
@given(cmds=paired_arrays((-1.0, 2.0), (0.0, 1.0), 25), p_init=st.one_of(st.none(), arrays(-1.0, 2.0, 25)),
       com_height=param(0.3, 1.2), max_iter=st.integers(-2, 15), tol=param(1e-12, 1e-3))
def test_optimize_pattern(cmds, p_init, com_height, max_iter, tol):
    p_cmd, v_cmd = cmds
    sol = call(sqd.optimize_pattern, p_cmd, v_cmd, com_height=com_height, dx=0.01, p_init=p_init,
               max_iter=max_iter, tol=tol)
    if sol is None:
        return
    assert sol.iterations <= max_iter
    assert sol.status in ("converged", "max_iterations", "line_search_failed", "non_finite")
    assert finite(sol.v, sol.p, sol.t)
    assert sol.v.min() >= 0.005 * (1 - 1e-9)  # v >= eps up to the rounding of eq 6 inverted


@SETTINGS
@given(pattern=paired_arrays((0.01, 1.0), (-0.5, 2.0)), com_height=param(0.3, 1.2), dt=param(1e-4, 0.05),
       kv=param(-1.0, 1.0), kzmp=param(-3.0, 1.0), max_speed_error=param(0.01, 2.0),
       max_iterations=st.one_of(st.none(), st.integers(0, 5)),
       sensors=st.lists(st.tuples(wild, wild), min_size=1, max_size=60))
def test_tracker(pattern, com_height, dt, kv, kzmp, max_speed_error, max_iterations, sensors):
    v_star, p_star = pattern
    trk = call(sqd.SqdTracker, v_star, p_star, com_height=com_height, dx=0.01, dt=dt, kv=kv, kzmp=kzmp,
               max_speed_error=max_speed_error, max_iterations=max_iterations)
    if trk is None:
        return
    n = trk.n
    for v_sens, p_sens in sensors:
        k = trk.k
        # Sensor values never raise (the docstring's contract).
        st_ = trk.step(v_sens, p_sens)
        assert 0.0 <= st_.h <= 1.0
        assert math.isfinite(st_.speed) and st_.speed > 0 and math.isfinite(st_.zmp)
        cap = n - k + 1 if max_iterations is None else min(n - k + 1, max_iterations)
        assert st_.iterations <= cap


def test_integer_options_out_of_range_are_invalid_input():
    """Integers that are negative or too large are InvalidInputError where the
    binding converts them itself."""
    with pytest.raises(sqd.InvalidInputError, match="n_steps"):
        sqd.sagittal_commands(n_steps=-1)
    with pytest.raises(sqd.InvalidInputError, match="max_iter"):
        sqd.optimize_pattern(np.zeros(3), np.full(3, 0.1), com_height=0.8, max_iter=-1)


@pytest.mark.parametrize("call_", [
    lambda: sqd.sagittal_commands(n_steps=2**70),
    lambda: sqd.sagittal_commands(n_steps=10**30),
    lambda: sqd.SqdTracker(np.full(3, 0.1), np.zeros(3), com_height=0.8, max_iterations=-1),
], ids=["n_steps_2**70", "n_steps_10**30", "tracker_max_iterations_-1"])
def test_integer_overflow_is_invalid_input(call_):
    """A Python int of any size reaches the binding's range check (convert.rs
    `Int`), which names the parameter; no OverflowError."""
    with pytest.raises(sqd.InvalidInputError, match="n_steps|max_iterations"):
        call_()
