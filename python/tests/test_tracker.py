"""sqd.SqdTracker (Algorithm 1 with the feedback of eqs 11-12) against an
independent pure-Python re-implementation written from the paper's pseudo code
and DESIGN.md §3 item 7."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sqd
from reference_algorithm2 import reference_algorithm2, terminal_ramp_beta

Z = 0.8  # CoM height (m) of these tests; any positive value will do
DX, EPS, BETA, G, T = 0.001, 0.005, 1.0, 9.81, 0.002


def fig4_commands():
    """Three 0.5 m steps, D = 1.5 m (DESIGN §3 items 2-3), v_max = 0.5 m/s."""
    k = np.arange(1501)
    p = 0.5 * np.floor((k + 250) / 500)
    ramp = np.clip(np.minimum(k, 1500 - k) / 250.0, 0.0, 1.0)
    v = EPS + (0.5 - EPS) * ramp
    return v, p


def reference_algorithm1(v_star, p_star, sensors, *, kv, kzmp, max_dv=1.0, max_dp=0.5, zmp_range=None, ramp=0):
    """Algorithm 1, lines 1-24, one entry (k, h, iterations, v_k, finished) per cycle;
    with zmp_range = (lo, hi), p_cmd held in [min(lo, p*_k), max(hi, p*_k)];
    with ramp > 0, the terminal speed ramp's weight in line 12."""
    w2 = G / Z
    n_int = len(v_star) - 1
    k, tk, vk, finished = 0, 0.0, EPS, False
    out = []
    for n, (vs, ps) in enumerate(sensors):
        t_now = n * T
        if finished:
            out.append((n_int, 0.0, 0, vk, True))
            continue
        it = 0
        while True:
            x = DX * k
            ev = 0.0 if not math.isfinite(vs) else min(max(vs - v_star[k], -max_dv), max_dv)
            ep = 0.0 if not math.isfinite(ps) else min(max(ps - p_star[k], -max_dp), max_dp)
            v_cmd = v_star[k] + kv * ev
            p_cmd = p_star[k] + kzmp * ep
            if zmp_range is not None:
                p_cmd = min(max(p_cmd, min(zmp_range[0], p_star[k])), max(zmp_range[1], p_star[k]))
            a_ = -(DX / vk) * w2
            b_ = (DX / vk) * w2 * x + vk
            beta = terminal_ramp_beta(BETA, k, n_int, ramp)
            pk = (beta * p_cmd - a_ * (b_ - v_cmd)) / (beta + a_ * a_)
            acc = w2 * (x - pk)
            dt = DX / vk
            v_next = max(vk + acc * dt, EPS)
            t_next = tk + dt
            it += 1
            if t_next >= t_now:
                h = (t_now - tk) / dt
                break
            if k + 1 >= n_int:
                k, tk, vk, finished, h = n_int, t_next, v_next, True, 0.0
                break
            k, tk, vk = k + 1, t_next, v_next
        out.append((k, h, it, vk, finished))
    return out


def sensor_stream(n, seed):
    """Plausible readings around a walk, with NaN/inf dropouts."""
    rng = np.random.default_rng(seed)
    v = 0.3 + 0.2 * np.sin(np.arange(n) * 0.01) + 0.02 * rng.standard_normal(n)
    p = 0.5 * np.floor(np.arange(n) / 400) + 0.03 * rng.standard_normal(n)
    v[rng.integers(0, n, 20)] = np.nan
    p[rng.integers(0, n, 20)] = np.inf
    return list(zip(v.tolist(), p.tolist()))


@pytest.mark.parametrize("kv,kzmp,ramp", [(0.0, 0.0, 0), (-0.03, -1.5, 0), (0.5, 1.0, 0), (-0.03, -1.5, 400)])
def test_matches_the_reference_implementation(kv, kzmp, ramp):
    v_star, p_star = fig4_commands()
    sensors = sensor_stream(3000, seed=1)
    ref = reference_algorithm1(v_star, p_star, sensors, kv=kv, kzmp=kzmp, ramp=ramp)
    if ramp:
        # The ramp is exercised: the node speeds differ from the paper's loop.
        plain = reference_algorithm1(v_star, p_star, sensors, kv=kv, kzmp=kzmp)
        assert max(abs(a[3] - b[3]) for a, b in zip(ref, plain)) > 1e-3
    trk = sqd.SqdTracker(v_star, p_star, com_height=Z, kv=kv, kzmp=kzmp, terminal_ramp_nodes=ramp)
    for n, ((vs, ps), (k, h, it, vk, fin)) in enumerate(zip(sensors, ref)):
        s = trk.step(vs, ps)
        assert (s.k, s.iterations, s.finished) == (k, it, fin), f"cycle {n}"
        # The re-implementation evaluates the same expressions in the same
        # order, so the state agrees bit for bit; h to rounding of one division.
        assert s.speed == vk
        assert s.h == pytest.approx(min(max(h, 0.0), 1.0), abs=1e-12)
    assert trk.finished == ref[-1][4]
    assert ref[-1][0] > 300  # the stream covers a good part of the walk


def test_first_cycle_and_finished_state_and_line_24():
    v_star, p_star = fig4_commands()
    rng = np.random.default_rng(0)
    q_star = rng.standard_normal((1501, 6))
    trk = sqd.SqdTracker(v_star, p_star, com_height=Z, kv=-0.03, kzmp=-1.5, q_star=q_star)
    s = trk.step(0.0, 0.0)
    assert (s.k, s.h, s.iterations, s.t) == (0, 0.0, 1, 0.0)
    np.testing.assert_array_equal(s.q, q_star[0])
    with pytest.raises(ValueError):
        s.q[0] = 1.0  # outputs are read-only copies
    for _ in range(20000):
        s = trk.step(s.speed, s.zmp)
        assert 0.0 <= s.h <= 1.0
        if s.finished:
            np.testing.assert_array_equal(s.q, q_star[-1])
            break
        k, h = s.k, s.h
        np.testing.assert_allclose(s.q, (1 - h) * q_star[k] + h * q_star[k + 1], rtol=0, atol=1e-14)
    assert s.finished and s.k == 1500
    for _ in range(5):
        s = trk.step(float("nan"), 1e9)
        assert (s.k, s.h, s.iterations, s.finished) == (1500, 0.0, 0, True)
        np.testing.assert_array_equal(s.q, q_star[-1])


def test_fig6_iterations_follow_the_speed():
    """Iterations per cycle = nodes crossed + 1, and nodes crossed ~ v T / dx:
    at 0.5 m/s with dx = 1 mm, T = 2 ms that is one node per cycle."""
    v_star, p_star = fig4_commands()
    trk = sqd.SqdTracker(v_star, p_star, com_height=Z)
    iters, speeds = [], []
    while not trk.finished:
        s = trk.step(0.0, 0.0)
        if not s.finished:
            iters.append(s.iterations)
            speeds.append(s.speed)
    iters, speeds = np.array(iters[1:]), np.array(speeds[1:])
    slow = speeds < 0.1
    fast = speeds > 0.45
    assert iters[slow].max() <= 2
    assert np.all(iters[fast] >= 1) and np.all(iters[fast] <= 3)
    # Over the fast part the mean is 1 + v T / dx (nodes crossed per cycle + the break).
    assert iters[fast].mean() == pytest.approx(1 + speeds[fast].mean() * T / DX, rel=0.05)


def test_bad_input_is_rejected_with_the_parameter_named():
    v, p = fig4_commands()
    with pytest.raises(sqd.InvalidInputError, match="com_height"):
        sqd.SqdTracker(v, p, com_height=-1.0)
    with pytest.raises(sqd.InvalidInputError, match="p_star"):
        sqd.SqdTracker(v, p[:-1], com_height=Z)
    with pytest.raises(sqd.InvalidInputError, match="v_star"):
        sqd.SqdTracker(np.where(np.arange(1501) == 7, np.nan, v), p, com_height=Z)
    with pytest.raises(sqd.InvalidInputError, match="v_star"):
        sqd.SqdTracker(v.reshape(1, -1), p, com_height=Z)
    with pytest.raises(sqd.InvalidInputError, match="q_star"):
        sqd.SqdTracker(v, p, com_height=Z, q_star=np.zeros((1500, 3)))
    with pytest.raises(sqd.InvalidInputError, match="kzmp"):
        sqd.SqdTracker(v, p, com_height=Z, kzmp=math.inf)
    with pytest.raises(sqd.InvalidInputError, match="dt"):
        sqd.SqdTracker(v, p, com_height=Z, dt=0.0)


@settings(max_examples=30, deadline=None)
@given(
    readings=st.lists(
        st.tuples(
            st.floats(allow_nan=True, allow_infinity=True),
            st.floats(allow_nan=True, allow_infinity=True),
        ),
        min_size=1,
        max_size=300,
    ),
    kv=st.floats(-2, 2),
    kzmp=st.floats(-3, 3),
)
def test_any_readings_keep_h_in_unit_interval_and_state_finite(readings, kv, kzmp):
    v, p = fig4_commands()
    trk = sqd.SqdTracker(v[:60], p[:60], com_height=Z, kv=kv, kzmp=kzmp, q_star=np.arange(60.0)[:, None])
    k_prev = 0
    for vs, ps in readings:
        s = trk.step(vs, ps)
        assert 0.0 <= s.h <= 1.0
        assert math.isfinite(s.speed) and s.speed >= EPS and math.isfinite(s.zmp)
        assert np.all(np.isfinite(s.q))
        assert s.iterations <= 59 - k_prev
        k_prev = s.k


@pytest.mark.parametrize("ramp", [0, 300])
def test_tracker_previewed_zmp_is_algorithm2_from_its_state(ramp):
    v_cmd, p_cmd = fig4_commands()
    n = len(v_cmd) - 1
    x = 0.001 * np.arange(n + 1)
    py_star = 0.09 * np.sin(2 * np.pi * x)
    trk = sqd.SqdTracker(v_cmd, p_cmd, com_height=0.8, kv=-0.03, kzmp=-1.5, terminal_ramp_nodes=ramp)
    rng = np.random.default_rng(3)
    checked = 0
    ramp_mattered = False
    for cycle in range(3000):
        st = trk.step(float(v_cmd[trk.k]) + 0.02 * rng.standard_normal(), float(p_cmd[trk.k]))
        if cycle % 250 != 0:
            continue
        out = trk.previewed_zmp(py_star, horizon=1.6)
        assert out.shape == (801,) and not out.flags.writeable
        # The standalone binding from the same state: the same core code.
        same = sqd.previewed_zmp(v_cmd, p_cmd, py_star, k=st.k, t_k=st.node_time, v_k=st.speed,
                                 t_now=st.t, com_height=0.8, terminal_ramp_nodes=ramp)
        np.testing.assert_array_equal(out, same)
        # The paper's loop in Python: only the rounding of the summed node
        # times (~1000 terms) differs, ~1e-13 s, times a ZMP slope < 1 m/s.
        ref, _ = reference_algorithm2(v_cmd, p_cmd, py_star, k=st.k, t_k=st.node_time, v_k=st.speed,
                                      t_now=st.t, com_height=0.8, ramp=ramp)
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-9)
        plain, _ = reference_algorithm2(v_cmd, p_cmd, py_star, k=st.k, t_k=st.node_time, v_k=st.speed,
                                        t_now=st.t, com_height=0.8)
        ramp_mattered |= bool(np.max(np.abs(ref - plain)) > 1e-3)
        checked += 1
    assert checked == 12
    # With a ramp, some preview reaches into it (and the ramp changes it).
    assert ramp_mattered == (ramp > 0)
    # The lateral pattern is named against the tracker's (review: it was
    # reported as `v_star`).
    with pytest.raises(sqd.InvalidInputError, match="`py_star` has length 1500, expected 1501"):
        trk.previewed_zmp(py_star[:-1])
    with pytest.raises(sqd.InvalidInputError):
        trk.previewed_zmp(py_star, horizon=-1.0)


def test_zmp_command_range_matches_the_reference():
    v_star, p_star = fig4_commands()
    sensors = sensor_stream(3000, seed=2)
    rng = (0.1, 0.6)  # excludes p* on the last two footprints: p* is never moved
    ref = reference_algorithm1(v_star, p_star, sensors, kv=-0.03, kzmp=-1.5, zmp_range=rng)
    free = reference_algorithm1(v_star, p_star, sensors, kv=-0.03, kzmp=-1.5)
    trk = sqd.SqdTracker(v_star, p_star, com_height=Z, kv=-0.03, kzmp=-1.5)
    trk.set_zmp_command_range(rng)
    limited = 0
    for n, ((vs, ps), (k, h, it, vk, fin)) in enumerate(zip(sensors, ref)):
        s = trk.step(vs, ps)
        assert (s.k, s.iterations, s.finished, s.speed) == (k, it, fin, vk), f"cycle {n}"
        limited += s.flags["zmp_command_limited"]
    assert limited > 0 and ref != free  # the range did act
    with pytest.raises(sqd.InvalidInputError, match="zmp_command_range"):
        trk.set_zmp_command_range((0.5, 0.1))
    with pytest.raises(sqd.InvalidInputError, match="zmp_command_range"):
        trk.set_zmp_command_range((math.nan, 0.1))
    trk.set_zmp_command_range(None)


def test_previewed_zmp_refuses_a_horizon_beyond_the_preview_limit():
    """Review item 1: SqdTracker.previewed_zmp allocated L + 1 samples without
    the 10**7-sample cap of sqd.previewed_zmp / sqd.preview_gains, so a huge
    horizon aborted the interpreter on the failed allocation. Now the same
    InvalidInputError naming `horizon`, before anything is allocated."""
    v_star, p_star = fig4_commands()
    trk = sqd.SqdTracker(v_star, p_star, com_height=Z)
    py_star = np.zeros_like(v_star)
    # One sample past the limit (L = 10**7 + 1 at dt = 2 ms), and absurd.
    for horizon in (T * (10**7 + 1), 1e6, 1e300):
        with pytest.raises(sqd.InvalidInputError, match="`horizon`") as info:
            trk.previewed_zmp(py_star, horizon=horizon)
        assert "10000000" in str(info.value)
    # The same limit as the standalone binding, which already had it.
    with pytest.raises(sqd.InvalidInputError, match="`horizon`"):
        sqd.previewed_zmp(v_star, p_star, py_star, k=0, t_k=0.0, v_k=EPS, t_now=0.0, com_height=Z,
                          horizon=1e6)
    assert trk.previewed_zmp(py_star, horizon=1.6).shape == (801,)


def test_previewed_zmp_with_a_huge_horizon_does_not_abort_under_a_memory_limit():
    """The review's repro: under a 3 GB address-space limit, horizon = 1e6 s
    (5e8 samples, 4 GB) used to kill the interpreter (rc 134). Run in a child
    so that a regression fails this test instead of killing pytest."""
    import resource
    import subprocess
    import sys
    import textwrap

    script = textwrap.dedent("""
        import numpy as np, sqd
        v = np.full(101, 0.1)
        tr = sqd.SqdTracker(v, np.zeros(101), com_height=0.8, dx=0.01)
        try:
            tr.previewed_zmp(np.zeros(101), horizon=1e6)
        except sqd.InvalidInputError as e:
            print("InvalidInputError", e)
    """)

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (3_000_000_000, 3_000_000_000))

    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                         preexec_fn=limit)
    assert out.returncode == 0, f"interpreter died (code {out.returncode}): {out.stderr[-2000:]}"
    assert out.stdout.startswith("InvalidInputError `horizon`"), out.stdout
