"""Lateral control (paper Section III): preview-servo gains against scipy,
the preview controller against a numpy replica, and Algorithm 2 against the
analytic time shift of a constant-speed pattern."""

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

import sqd
from reference_algorithm2 import reference_algorithm2

G = 9.81


def augmented(dt, com_height, g=G):
    """Kajita 2003 augmented system [e; Δy]: At = [[1, cA], [0, A]], bt = [cb; b]."""
    a = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([[dt**3 / 6], [dt * dt / 2], [dt]])
    c = np.array([[1.0, 0.0, -com_height / g]])
    at = np.block([[np.ones((1, 1)), c @ a], [np.zeros((3, 1)), a]])
    bt = np.vstack([c @ b, b])
    return a, b, c, at, bt


def reference_gains(dt, com_height, horizon, qe, r):
    """Gains from scipy's DARE and the formulas of Kajita 2003, eqs (13)-(15)."""
    _, _, _, at, bt = augmented(dt, com_height)
    q = np.diag([qe, 0.0, 0.0, 0.0])
    p = scipy.linalg.solve_discrete_are(at, bt, q, np.array([[r]]))
    s = r + (bt.T @ p @ bt).item()
    k = (bt.T @ p @ at) / s  # [G_I, G_x]
    ac = at - bt @ k
    n = int(np.floor(horizon / dt + 1e-9))
    gp = np.empty(n)
    x = p[:, [0]]  # P Ĩ
    for j in range(n):
        gp[j] = -(bt.T @ x).item() / s
        x = ac.T @ x
    return k[0, 0], k[0, 1:], gp, p


def assert_close(actual, expected, rtol, what):
    """Relative to the scale of the whole array: small entries (the tail of
    G_p, the small corners of P) are held to the precision of the largest."""
    actual, expected = np.atleast_1d(actual), np.atleast_1d(expected)
    assert actual.shape == expected.shape, what
    err = np.max(np.abs(actual - expected)) / np.max(np.abs(expected))
    assert err <= rtol, f"{what}: relative error {err:.2e} > {rtol:.0e}"


@pytest.mark.parametrize("dt", [0.002, 0.005, 0.01])
@pytest.mark.parametrize("r", [1e-6, 1e-8])
def test_gains_match_scipy(dt, r):
    gi, gx, gp, p = reference_gains(dt, 0.8, 1.6, 1.0, r)
    gains = sqd.preview_gains(com_height=0.8, dt=dt, horizon=1.6, qe=1.0, r=r)
    # scipy's QZ-based solver and SDA agree to ~1e-11 here; the bound
    # is 1e-8, relaxed to 1e-6 for the worst-conditioned case (T = 2 ms,
    # R = 1e-8, cond(P) ~ 1e12).
    rtol = 1e-6 if (dt, r) == (0.002, 1e-8) else 1e-8
    assert gains.l == len(gp) == int(np.floor(1.6 / dt + 1e-9))
    assert_close(gains.gi, gi, rtol, "gi")
    assert_close(gains.gx, gx, rtol, "gx")
    assert_close(gains.gp, gp, rtol, "gp")
    assert_close(gains.p, p, rtol, "p")
    assert gains.gx.shape == (3,) and gains.gp.shape == (gains.l,) and gains.p.shape == (4, 4)
    assert gains.gp.dtype == np.float64 and not gains.gp.flags.writeable
    assert gains.horizon == 1.6 and gains.dt == dt


def test_gains_depend_on_r_over_qe_only_and_p_scales():
    a = sqd.preview_gains(com_height=0.7, qe=1.0, r=1e-6)
    # A power-of-two factor keeps R / Qe bit-identical, so the result must be
    # too (another factor perturbs R / Qe by an ulp, which cond(P) amplifies).
    b = sqd.preview_gains(com_height=0.7, qe=4.0, r=4e-6)
    np.testing.assert_array_equal(b.gp, a.gp)
    np.testing.assert_array_equal(b.p, 4.0 * a.p)
    # And against scipy with a non-unit weight and another height/horizon.
    gi, gx, gp, p = reference_gains(0.005, 0.7, 1.0, 10.0, 1e-5)
    g = sqd.preview_gains(com_height=0.7, dt=0.005, horizon=1.0, qe=10.0, r=1e-5)
    assert_close(g.gi, gi, 1e-8, "gi")
    assert_close(g.gp, gp, 1e-8, "gp")
    assert_close(g.p, p, 1e-8, "p")


def test_gain_errors():
    with pytest.raises(sqd.InvalidInputError):
        sqd.preview_gains(com_height=0.8, r=0.0)
    with pytest.raises(sqd.InvalidInputError):
        sqd.preview_gains(com_height=-0.8)
    with pytest.raises(sqd.InvalidInputError):
        sqd.preview_gains(com_height=0.8, horizon=float("nan"))
    with pytest.raises(TypeError):
        sqd.preview_gains(0.8)  # keyword-only
    with pytest.raises(sqd.InvalidInputError, match="limit"):
        sqd.preview_gains(com_height=0.8, dt=1e-8, horizon=1.0)
    # R / Qe so small that (At, bt) is numerically unstabilisable: the doubling
    # iterates overflow, which is a Riccati failure, not bad input.
    with pytest.raises(sqd.RiccatiError):
        sqd.preview_gains(com_height=0.8, r=1e-300)


def numpy_controller(gains, refs, com_height, dt, n):
    """Eqs 17-20 (Kajita 2003 signs), written out in numpy."""
    a, b, c, _, _ = augmented(dt, com_height)
    y, esum, out = np.zeros(3), 0.0, []
    for k in range(n):
        window = refs[k : k + gains.l + 1]
        e = (c @ y).item() - window[0]
        esum += e
        u = -gains.gi * esum - gains.gx @ y - gains.gp @ window[1:]
        y = a @ y + b[:, 0] * u
        out.append(y.copy())
    return np.array(out)


def test_controller_matches_numpy_and_tracks_steps():
    dt, zc = 0.002, 0.8
    gains = sqd.preview_gains(com_height=zc, dt=dt)
    n = 2500
    t = np.arange(n + gains.l + 1) * dt
    # 0 until the preview horizon, then alternating ±0.1 m steps of 0.8 s.
    refs = np.where(t < 1.6, 0.0, np.where(np.floor((t - 1.6) / 0.8) % 2 == 0, 0.1, -0.1))
    ctl = sqd.PreviewController(gains)
    states = np.array([ctl.step(refs[k : k + gains.l + 1]) for k in range(n)])
    expected = numpy_controller(gains, refs, zc, dt, n)
    # Same law, different summation order of the 800-term dot product.
    assert np.max(np.abs(states - expected)) < 1e-10
    zmp = states[:, 0] - zc / G * states[:, 2]
    # ZMP of y_{k+1} against the reference at t_{k+1}, more than 0.1 s from a jump.
    tk1 = t[1 : n + 1]
    away = np.min(np.abs(tk1[:, None] - (1.6 + 0.8 * np.arange(5))[None, :]), axis=1) > 0.1
    assert np.max(np.abs(zmp - refs[1 : n + 1])[away]) < 2e-3
    assert ctl.zmp == pytest.approx(zmp[-1], abs=1e-15)
    assert ctl.window_len == gains.l + 1
    # Keyword construction gives the same gains.
    ctl2 = sqd.PreviewController(com_height=zc, dt=dt)
    np.testing.assert_array_equal(ctl2.gains.gp, gains.gp)


def test_controller_errors_and_reset():
    ctl = sqd.PreviewController(com_height=0.8, dt=0.01)
    with pytest.raises(sqd.InvalidInputError):
        ctl.step(np.zeros(ctl.window_len - 1))
    bad = np.zeros(ctl.window_len)
    bad[3] = np.nan
    with pytest.raises(sqd.InvalidInputError, match="p_ref"):
        ctl.step(bad)
    with pytest.raises(sqd.InvalidInputError):
        ctl.step(np.zeros((2, ctl.window_len)))
    with pytest.raises(sqd.InvalidInputError):
        sqd.PreviewController()
    with pytest.raises(sqd.InvalidInputError):
        ctl.reset([0.0, 1.0])
    ctl.reset([0.05, 0.0, 0.0])
    np.testing.assert_array_equal(ctl.y, [0.05, 0.0, 0.0])
    assert ctl.error_sum == 0.0
    ctl.step(np.full(ctl.window_len, 0.05))
    assert ctl.error_sum == 0.0  # at rest on the reference: no error yet


def triangle(x):
    """Piecewise linear in x with kinks every 0.25 m (on the 1 mm grid)."""
    u = x / 0.25
    f = u - np.floor(u)
    tri = np.where(np.floor(u) % 2 == 0, f, 1 - f)
    return 0.1 * (2 * tri - 1)


@pytest.mark.parametrize("v", [0.005, 0.3, 0.7])
def test_previewed_zmp_is_the_time_shift_of_the_pattern(v):
    n, dx, dt = 1500, 0.001, 0.002
    x = dx * np.arange(n + 1)
    v_star = np.full(n + 1, v)
    # p*_x = x: eq 8 then chooses p = x and eq 6 keeps the speed constant.
    py_star = triangle(x)
    k, t_k = 200, 1.234
    t_now = t_k + 0.6 * dx / v
    out = sqd.previewed_zmp(
        v_star, x, py_star, k=k, t_k=t_k, v_k=v, t_now=t_now, com_height=0.8, dt=dt
    )
    tau = t_now + dt * np.arange(801)
    expected = triangle(np.minimum(x[k] + v * (tau - t_k), x[-1]))
    assert out.shape == (801,) and not out.flags.writeable
    # Linear interpolation of a function linear between nodes is exact; the
    # only error is the rounding of ~1000 summed node times (~1e-13 s).
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-10)


def test_previewed_zmp_errors():
    n = 100
    ok = dict(k=0, t_k=0.0, v_k=0.1, t_now=0.0, com_height=0.8)
    args = (np.full(n + 1, 0.1), 0.001 * np.arange(n + 1), np.zeros(n + 1))
    assert sqd.previewed_zmp(*args, **ok).shape == (801,)
    with pytest.raises(sqd.InvalidInputError, match="k"):
        sqd.previewed_zmp(*args, **{**ok, "k": n + 1})
    with pytest.raises(sqd.InvalidInputError, match="k"):
        sqd.previewed_zmp(*args, **{**ok, "k": -1})
    with pytest.raises(sqd.InvalidInputError, match="limit"):
        sqd.previewed_zmp(*args, **{**ok, "dt": 1e-8, "horizon": 1.0})
    with pytest.raises(sqd.InvalidInputError, match="v_k"):
        sqd.previewed_zmp(*args, **{**ok, "v_k": -1.0})
    with pytest.raises(sqd.InvalidInputError, match="v_star"):
        sqd.previewed_zmp(np.ones(n), *args[1:], **ok)
    with pytest.raises(sqd.InvalidInputError, match="`py_star` has length 11, expected 101"):
        sqd.previewed_zmp(*args[:2], np.zeros(11), **ok)
    with pytest.raises(sqd.InvalidInputError, match="`v_k` = 0.001 is outside \\[0.005, inf\\]"):
        sqd.previewed_zmp(*args, **{**ok, "v_k": 0.001})
    with pytest.raises(sqd.InvalidInputError, match="com_height"):
        sqd.previewed_zmp(*args, **{**ok, "com_height": 0.0})
    with pytest.raises(sqd.InvalidInputError, match="py_star"):
        sqd.previewed_zmp(*args[:2], np.full(n + 1, np.inf), **ok)


def consistent_pattern(n=1500, dx=0.001, zc=0.8):
    """A dynamically consistent pattern with a varying speed: the sagittal ZMP
    p*_x = x - 0.05 sin(2 pi x / 0.5) integrated by eq 6 from 0.4 m/s gives the
    speeds v_k (about 0.3 to 0.5 m/s); v*_s = v_{s+1} is what eq 8 must reach
    from node s, so on the pattern eq 8 returns p*_x exactly. The lateral ZMP
    switches feet every 0.5 m."""
    x = dx * np.arange(n + 1)
    px_star = x - 0.05 * np.sin(2 * np.pi * x / 0.5)
    v = np.empty(n + 2)
    v[0] = 0.4
    for s in range(n + 1):
        v[s + 1] = v[s] + G / zc * (x[s] - px_star[s]) * dx / v[s]
    py_star = 0.09 * (-1.0) ** np.floor(x / 0.5 + 0.5)
    return x, v, v[1:], px_star, py_star


@pytest.mark.parametrize(
    "k, dv, lag",
    [(0, 0.0, 0.0), (300, 0.0, 0.3), (700, -0.1, 0.9), (1100, 0.15, 0.2), (1490, 0.0, 0.5)],
)
def test_previewed_zmp_matches_the_printed_algorithm(k, dv, lag):
    n, dx, eps, zc = 1500, 0.001, 0.005, 0.8
    x, v, v_star, px_star, py_star = consistent_pattern(n, dx, zc)
    v_k = v[k] + dv  # off the pattern by dv, as feedback would leave it
    t_k = 0.002 * k
    t_now = t_k + lag * dx / v_k
    kw = dict(k=k, t_k=t_k, v_k=v_k, t_now=t_now, com_height=zc, dx=dx, beta=1.0, eps=eps)
    out = sqd.previewed_zmp(v_star, px_star, py_star, **kw)
    expected, s_end = reference_algorithm2(
        v_star, px_star, py_star, k=k, t_k=t_k, v_k=v_k, t_now=t_now, com_height=zc, dx=dx,
        beta=1.0, eps=eps, g=G, dt=0.002, horizon=1.6,
    )
    assert s_end > min(k + 400, n) - 1  # hundreds of nodes, or to the end
    assert np.ptp(out) > 0.1 or k >= 1490  # crosses at least one foot switch
    # The core evaluates eq 8 + eq 6 in a one-division closed form: speeds
    # agree to a few ulps, node times to ~1e-13 s, and p*_y jumps by 0.18 m
    # within one node (1e-3 m / 0.3 m/s = 3 ms), so 1e-9 m is generous.
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-9)


def test_controller_zmp_range_holds_the_new_zmp():
    dt, zc = 0.002, 0.8
    gains = sqd.preview_gains(com_height=zc, dt=dt)
    t = np.arange(1500 + gains.l + 1) * dt
    refs = np.where(t < 1.0, 0.0, 0.1)
    free, ranged = sqd.PreviewController(gains), sqd.PreviewController(gains)
    for k in range(1500):
        w = refs[k : k + gains.l + 1]
        a = free.step(w)
        b = ranged.step(w, zmp_range=(-0.02, 0.05))
        # The cart-table ZMP of the new state (eq 18) stays in the range.
        zmp = b[0] - zc / G * b[2]
        assert -0.02 - 1e-12 <= zmp <= 0.05 + 1e-12
        assert ranged.zmp == pytest.approx(zmp, abs=1e-15)
    # Unbounded, the same window drives the ZMP to the 0.1 m reference.
    assert free.zmp == pytest.approx(0.1, abs=2e-3) and a[0] > 0.09
    with pytest.raises(sqd.InvalidInputError, match="zmp_range"):
        ranged.step(refs[: gains.l + 1], zmp_range=(0.1, 0.0))


_CONTROLLER_KEYWORDS = dict(dt=0.01, horizon=3.0, qe=5.0, r=1e-5, g=9.7)


@settings(max_examples=40, deadline=None)
@given(st.sets(st.sampled_from(sorted(_CONTROLLER_KEYWORDS)), min_size=1))
def test_controller_refuses_keywords_it_would_ignore_with_gains(names):
    """Review item 8: PreviewController(g, dt=0.01, horizon=3.0, qe=5.0) ran
    with the gains' dt 0.002, horizon 1.6, qe 1 and said nothing. Any of those
    keywords next to `gains` is now an InvalidInputError naming each."""
    gains = _default_gains()
    kw = {n: _CONTROLLER_KEYWORDS[n] for n in names}
    with pytest.raises(sqd.InvalidInputError) as info:
        sqd.PreviewController(gains, **kw)
    for n in names:
        assert f"`{n}`" in str(info.value)
    with pytest.raises(sqd.InvalidInputError, match="not both"):
        sqd.PreviewController(gains, com_height=0.8)


def test_controller_keywords_are_used_and_default_as_preview_gains():
    ctl = sqd.PreviewController(com_height=0.7, **_CONTROLLER_KEYWORDS)
    g = ctl.gains
    assert (g.com_height, g.dt, g.horizon, g.qe, g.r, g.g) == (0.7, 0.01, 3.0, 5.0, 1e-5, 9.7)
    assert g.l == 300 and ctl.window_len == 301
    # The same gains as sqd.preview_gains with those keywords.
    np.testing.assert_array_equal(g.gp, sqd.preview_gains(com_height=0.7, **_CONTROLLER_KEYWORDS).gp)
    # Left out, each keyword takes sqd.preview_gains' default.
    d, ref = sqd.PreviewController(com_height=0.7).gains, sqd.preview_gains(com_height=0.7)
    assert (d.dt, d.horizon, d.qe, d.r, d.g) == (ref.dt, ref.horizon, ref.qe, ref.r, ref.g)
    # From gains, the controller uses them unchanged.
    assert sqd.PreviewController(g).gains.dt == 0.01


_GAINS = []


def _default_gains():
    if not _GAINS:
        _GAINS.append(sqd.preview_gains(com_height=0.8))
    return _GAINS[0]
