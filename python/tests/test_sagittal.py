"""Offline sagittal planning: commands, local optimisation (eq 8) and the DDP
pattern of eq 9, checked against closed forms, numpy re-implementations of
eqs 6-8 and an independent NLP solver (casadi/IPOPT)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import sqd

G = 9.81
EPS = 0.005


def rollout(p, *, com_height, dx=0.001, eps=EPS):
    """Eq 6 from v_0 = eps, no floor (numpy, independent of sqd)."""
    v = np.empty(len(p) + 1)
    v[0] = eps
    for k, pk in enumerate(p):
        v[k + 1] = v[k] + G / com_height * (dx * k - pk) * dx / v[k]
    return v


def cost(p, p_cmd, v_cmd, *, com_height, dx=0.001, beta=1.0):
    """J_G of eq 9 (DESIGN.md §3 item 6) through the rollout."""
    v = rollout(p, com_height=com_height, dx=dx)
    return float(np.sum((v - v_cmd) ** 2) + beta * np.sum((p - p_cmd[:-1]) ** 2))


def ipopt_pattern(p_cmd, v_cmd, *, com_height, dx, beta=1.0, eps=EPS, p0, v0, zmp_bounds=None, weight=0.0):
    """Eq 9 by casadi/IPOPT in multiple-shooting form: variables p (N) and
    v_1..v_N with eq 6 (multiplied by v_k) as equality constraints and the
    bounds v_k >= eps, exact (bound_relax_factor = 0). With ``zmp_bounds``
    (lo, hi), the exterior penalty ``weight * sum d_k^2`` (d_k the distance of
    p_k outside [lo_k, hi_k]) as a smooth NLP: slacks s_k >= 0 with
    lo_k - s_k <= p_k <= hi_k + s_k and ``weight * sum s_k^2`` (at the optimum
    s_k = d_k)."""
    ca = pytest.importorskip("casadi")
    n = len(p_cmd) - 1
    p = ca.MX.sym("p", n)
    v_free = ca.MX.sym("v", n)
    s = ca.MX.sym("s", n)
    v = ca.vertcat(eps, v_free)
    x = dx * np.arange(n)
    w2 = G / com_height
    g = v[1:] * v[:-1] - v[:-1] ** 2 - w2 * (x - p) * dx
    j = ca.sumsqr(v - v_cmd) + beta * ca.sumsqr(p - p_cmd[:-1])
    xs, lbx, x0 = ca.vertcat(p, v_free), np.concatenate([np.full(n, -np.inf), np.full(n, eps)]), [p0, v0[1:]]
    lbg, ubg = np.zeros(n), np.zeros(n)
    if zmp_bounds is not None:
        j = j + weight * ca.sumsqr(s)
        xs, lbx = ca.vertcat(xs, s), np.concatenate([lbx, np.zeros(n)])
        # p + s - lo >= 0 and p - s - hi <= 0.
        lo, hi = zmp_bounds
        g = ca.vertcat(g, p + s - lo, p - s - hi)
        lbg = np.concatenate([lbg, np.zeros(n), np.full(n, -np.inf)])
        ubg = np.concatenate([ubg, np.full(n, np.inf), np.zeros(n)])
        x0.append(np.maximum(0.0, np.maximum(lo - p0, p0 - hi)))
    solver = ca.nlpsol(
        "s",
        "ipopt",
        {"x": xs, "f": j, "g": g},
        {
            "ipopt.print_level": 0,
            "print_time": 0,
            "ipopt.tol": 1e-12,
            "ipopt.acceptable_iter": 0,
            "ipopt.bound_relax_factor": 0.0,
            "ipopt.max_iter": 3000,
        },
    )
    res = solver(x0=np.concatenate(x0), lbx=lbx, ubx=np.inf, lbg=lbg, ubg=ubg)
    assert solver.stats()["success"], solver.stats()["return_status"]
    return float(res["f"]), np.asarray(res["x"]).ravel()[:n]


def test_commands_follow_the_design_formulas():
    x, p_cmd, v_cmd = sqd.sagittal_commands()
    k = np.arange(1501)
    assert x.shape == p_cmd.shape == v_cmd.shape == (1501,)
    assert x.dtype == np.float64
    np.testing.assert_array_equal(p_cmd, 0.5 * np.floor((k + 250) / 500))
    ramp = np.minimum(1.0, np.minimum(k, 1500 - k) / 250.0)
    # dx*k/(L/2) vs k/250: rounding only.
    np.testing.assert_allclose(v_cmd, EPS + (0.5 - EPS) * ramp, rtol=0, atol=1e-14)
    for arr in (x, p_cmd, v_cmd):
        assert not arr.flags.writeable
    x2, _, _ = sqd.sagittal_commands(step_length=0.3, n_steps=2, dx=0.01)
    assert x2.shape == (61,)


def test_local_optimization_is_eq8_with_the_floor_and_does_not_stop():
    x, p_cmd, v_cmd = sqd.sagittal_commands()
    v, p = sqd.local_optimization(p_cmd, v_cmd, com_height=0.8)
    assert v.shape == (1501,) and p.shape == (1500,)
    assert not v.flags.writeable and not p.flags.writeable
    w2 = G / 0.8
    a = -0.001 / v[:-1] * w2
    b = 0.001 / v[:-1] * w2 * x[:-1] + v[:-1]
    np.testing.assert_allclose(p, (p_cmd[:-1] - a * (b - v_cmd[:-1])) / (1.0 + a * a), rtol=1e-12, atol=1e-15)
    raw = v[:-1] + w2 * (x[:-1] - p) * 0.001 / v[:-1]
    np.testing.assert_allclose(v[1:], np.maximum(raw, EPS), rtol=1e-13)
    # The paper: "the speed still remains 0.2 m/s" at x = 1.5 m.
    assert v[-1] > 20 * EPS


def test_ddp_stops_at_eps_and_beats_the_local_optimisation():
    x, p_cmd, v_cmd = sqd.sagittal_commands()
    sol = sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8)
    assert isinstance(sol, sqd.PatternSolution)
    assert sol.converged and sol.status == "converged"
    assert sol.v.shape == (1501,) and sol.p.shape == (1500,) and sol.t.shape == (1501,)
    assert np.all(sol.v >= EPS)
    assert sol.v[-1] == pytest.approx(EPS, abs=1e-12)
    np.testing.assert_allclose(np.diff(sol.t), 0.001 / sol.v[:-1], rtol=1e-12)
    assert sol.cost == pytest.approx(cost(sol.p, p_cmd, v_cmd, com_height=0.8), rel=1e-10)
    _, p_loc = sqd.local_optimization(p_cmd, v_cmd, com_height=0.8)
    assert sol.cost < cost(p_loc, p_cmd, v_cmd, com_height=0.8)
    for arr in (sol.v, sol.p, sol.t):
        assert not arr.flags.writeable
    again = pickle.loads(pickle.dumps(sol))
    np.testing.assert_array_equal(again.v, sol.v)
    assert again.cost == sol.cost and again.status == sol.status
    assert not again.v.flags.writeable


@pytest.mark.parametrize("dx", [0.01, 0.001])
def test_ddp_optimum_matches_ipopt(dx):
    """Fig. 4 on a 1 cm grid (N = 150) and on the paper's 1 mm grid (N = 1500)."""
    _, p_cmd, v_cmd = sqd.sagittal_commands(dx=dx)
    sol = sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=dx)
    assert sol.converged
    v0, p0 = sqd.local_optimization(p_cmd, v_cmd, com_height=0.8, dx=dx)
    j_ipopt, p_ipopt = ipopt_pattern(p_cmd, v_cmd, com_height=0.8, dx=dx, p0=np.asarray(p0), v0=np.asarray(v0))
    # Both solvers converge to tight tolerances (DDP: predicted relative
    # decrease 1e-10, IPOPT: tol 1e-12), so J_G agrees to 1e-8 relative.
    assert sol.cost == pytest.approx(j_ipopt, rel=1e-8)
    np.testing.assert_allclose(sol.p, p_ipopt, atol=1e-5)


def test_ddp_optimum_matches_ipopt_on_another_plan():
    """Two 0.3 m steps at 0.3 m/s, a lower CoM and a heavier ZMP weight."""
    kw = dict(com_height=0.6, dx=0.005, beta=2.0)
    _, p_cmd, v_cmd = sqd.sagittal_commands(step_length=0.3, n_steps=2, v_max=0.3, dx=0.005)
    sol = sqd.optimize_pattern(p_cmd, v_cmd, **kw)
    assert sol.converged
    v0, p0 = sqd.local_optimization(p_cmd, v_cmd, **kw)
    j_ipopt, _ = ipopt_pattern(p_cmd, v_cmd, p0=np.asarray(p0), v0=np.asarray(v0), **kw)
    assert sol.cost == pytest.approx(j_ipopt, rel=1e-8)
    assert sol.cost == pytest.approx(cost(sol.p, p_cmd, v_cmd, com_height=0.6, dx=0.005, beta=2.0), rel=1e-10)


def test_ddp_with_zmp_bounds_matches_ipopt():
    """Fig. 4's commands on a 1 cm grid with the ZMP held within 2 cm of the
    staircase command, which eq 9 alone leaves by up to several cm."""
    dx = 0.01
    _, p_cmd, v_cmd = sqd.sagittal_commands(dx=dx)
    lo, hi = p_cmd[:-1] - 0.02, p_cmd[:-1] + 0.02
    free = sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=dx)
    assert np.max(np.maximum(lo - free.p, free.p - hi)) > 0.03
    solutions = {}
    for weight in (100.0, 1000.0):
        sol = sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=dx, zmp_bounds=(lo, hi), zmp_bounds_weight=weight)
        assert sol.converged
        # The reported cost is J_G plus the penalty, recomputed here.
        d = np.maximum(0.0, np.maximum(lo - sol.p, sol.p - hi))
        j = cost(sol.p, p_cmd, v_cmd, com_height=0.8, dx=dx) + weight * np.sum(d**2)
        assert sol.cost == pytest.approx(j, rel=1e-10)
        solutions[weight] = (sol, d.max())
    # An exterior penalty: the excursion falls as 1/weight (6.9 mm at 100).
    assert 8 < solutions[100.0][1] / solutions[1000.0][1] < 12, solutions
    # The same optimum by IPOPT (skipped without casadi, a test dependency).
    v0, p0 = sqd.local_optimization(p_cmd, v_cmd, com_height=0.8, dx=dx)
    for weight, (sol, _) in solutions.items():
        j_ipopt, p_ipopt = ipopt_pattern(
            p_cmd, v_cmd, com_height=0.8, dx=dx, p0=np.asarray(p0), v0=np.asarray(v0), zmp_bounds=(lo, hi), weight=weight
        )
        # As for eq 9 alone: both converge tightly, so the costs agree to 1e-8.
        assert sol.cost == pytest.approx(j_ipopt, rel=1e-8)
        np.testing.assert_allclose(sol.p, p_ipopt, atol=1e-5)


def test_zmp_bounds_forms_and_documented_default_weight():
    import inspect

    _, p_cmd, v_cmd = sqd.sagittal_commands(dx=0.01)
    lo, hi = p_cmd[:-1] - 0.02, p_cmd[:-1] + 0.02
    call = lambda **kw: sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=0.01, **kw)  # noqa: E731
    ref = call(zmp_bounds=(lo, hi))
    # A list or a (2, N) array is the same pair; the signature's default
    # weight is the one applied.
    for same in (call(zmp_bounds=[lo, hi]), call(zmp_bounds=np.stack([lo, hi])), call(zmp_bounds=(lo, hi), zmp_bounds_weight=1000.0)):
        np.testing.assert_array_equal(same.p, ref.p)
    assert inspect.signature(sqd.optimize_pattern).parameters["zmp_bounds_weight"].default == 1000.0


def test_zmp_bounds_errors_name_the_keyword():
    _, p_cmd, v_cmd = sqd.sagittal_commands(dx=0.01)
    n = len(p_cmd) - 1
    lo, hi = np.zeros(n), np.ones(n)
    call = lambda **kw: sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=0.01, **kw)  # noqa: E731
    with pytest.raises(sqd.InvalidInputError, match=r"zmp_bounds\[0\]"):
        call(zmp_bounds=(lo[:-1], hi))
    with pytest.raises(sqd.InvalidInputError, match=r"zmp_bounds\[1\].*finite"):
        call(zmp_bounds=(lo, np.where(np.arange(n) == 3, np.nan, hi)))
    with pytest.raises(sqd.InvalidInputError, match="lo <= hi"):
        call(zmp_bounds=(hi, lo))
    with pytest.raises(sqd.InvalidInputError, match="zmp_bounds_weight"):
        call(zmp_bounds=(lo, hi), zmp_bounds_weight=0.0)
    with pytest.raises(sqd.InvalidInputError, match="zmp_bounds_weight"):
        call(zmp_bounds=(lo, hi), zmp_bounds_weight=float("inf"))
    with pytest.raises(sqd.InvalidInputError, match="zmp_bounds_weight"):
        call(zmp_bounds=(lo, hi), zmp_bounds_weight=2e12)
    # The weight is checked without bounds too.
    with pytest.raises(sqd.InvalidInputError, match="zmp_bounds_weight"):
        call(zmp_bounds_weight=0.0)
    with pytest.raises(sqd.InvalidInputError, match="zmp_bounds_weight"):
        call(zmp_bounds_weight=float("nan"))
    with pytest.raises(sqd.InvalidInputError, match="pair"):
        call(zmp_bounds=(lo, hi, hi))
    with pytest.raises(sqd.InvalidInputError, match="pair"):
        call(zmp_bounds=3.0)


def test_p_init_restarts_and_infeasible_starts_are_errors():
    _, p_cmd, v_cmd = sqd.sagittal_commands(dx=0.01)
    sol = sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=0.01)
    _, p_loc = sqd.local_optimization(p_cmd, v_cmd, com_height=0.8, dx=0.01)
    from_loc = sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=0.01, p_init=p_loc)
    assert from_loc.cost == pytest.approx(sol.cost, rel=1e-9)
    with pytest.raises(sqd.InvalidInputError, match="infeasible"):
        sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=0.01, p_init=np.ones(len(p_cmd) - 1))
    capped = sqd.optimize_pattern(p_cmd, v_cmd, com_height=0.8, dx=0.01, max_iter=1)
    assert capped.status == "max_iterations" and not capped.converged and capped.iterations == 1


@pytest.mark.parametrize(
    "call",
    [
        lambda: sqd.sagittal_commands(dx=0.0),
        lambda: sqd.sagittal_commands(eps=-1.0),
        lambda: sqd.sagittal_commands(n_steps=0),
        lambda: sqd.sagittal_commands(v_max=float("nan")),
        lambda: sqd.sagittal_commands(dx=10.0),
        lambda: sqd.local_optimization([0.0, 0.0], [EPS, EPS], com_height=0.0),
        lambda: sqd.local_optimization([0.0, 0.0], [EPS, EPS], com_height=0.8, eps=0.0),
        lambda: sqd.local_optimization([0.0], [EPS], com_height=0.8),
        lambda: sqd.local_optimization([0.0, 0.0, 0.0], [EPS, EPS], com_height=0.8),
        lambda: sqd.local_optimization([0.0, np.nan], [EPS, EPS], com_height=0.8),
        lambda: sqd.local_optimization(np.zeros((2, 2)), np.zeros((2, 2)), com_height=0.8),
        lambda: sqd.local_optimization(["a", "b"], [EPS, EPS], com_height=0.8),
        lambda: sqd.optimize_pattern([0.0, 0.0], [EPS, EPS], com_height=0.8, dx=-1.0),
        lambda: sqd.optimize_pattern([0.0, 0.0], [EPS, np.inf], com_height=0.8),
        lambda: sqd.optimize_pattern([0.0, 0.0], [EPS, EPS], com_height=0.8, p_init=[0.0, 0.0]),
        lambda: sqd.optimize_pattern([0.0, 0.0], [EPS, EPS], com_height=0.8, tol=0.0),
        lambda: sqd.optimize_pattern([0.0, 0.0], [EPS, EPS], com_height=0.8, max_iter=-1),
    ],
)
def test_bad_input_raises_invalid_input_error(call):
    with pytest.raises(sqd.InvalidInputError) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, sqd.SqdError)


def test_options_are_keyword_only():
    _, p_cmd, v_cmd = sqd.sagittal_commands(dx=0.01)
    with pytest.raises(TypeError):
        sqd.local_optimization(p_cmd, v_cmd, 0.8)  # type: ignore[misc]
    with pytest.raises(TypeError):
        sqd.sagittal_commands(0.5)  # type: ignore[misc]


def test_cli_fig4_writes_the_figure(tmp_path, capsys):
    from sqd.cli import main

    assert main(["fig4", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "converged" in out
    png = tmp_path / "fig4.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


#: The node cap of sqd.plan_walk (sqd_sim::spatial_pattern::MAX_PLAN_NODES).
MAX_PLAN_NODES = 10**6

#: Grids beyond the cap: the review's repro dx = 1e-9 (a MemoryError before,
#: or at N ~ 1e9 the OOM killer), beyond the core's u32 count, 5e7 nodes at the
#: default dx, one interval too many.
_TOO_FINE = {
    "1e-9": dict(dx=1e-9),
    "1e-12": dict(dx=1e-12),
    "n_steps": dict(n_steps=100_000),
    "limit+1": dict(step_length=1.5, n_steps=1, dx=1.5 / (MAX_PLAN_NODES + 1)),
}


def test_sagittal_commands_refuses_more_nodes_than_plan_walk():
    """Review item 10: sagittal_commands had no node cap. Now the cap of
    plan_walk, an InvalidInputError naming `dx`. Run in a child under a 2 GB
    address-space limit: without the cap these grids allocate gigabytes (the
    OOM killer took pytest when this was first tried in-process)."""
    import resource
    import subprocess
    import sys
    import textwrap

    script = textwrap.dedent(f"""
        import sqd
        for name, kw in {_TOO_FINE!r}.items():
            try:
                sqd.sagittal_commands(**kw)
                print(name, "accepted")
            except Exception as e:
                print(name, type(e).__name__, e)
    """)

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (2_000_000_000, 2_000_000_000))

    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                         preexec_fn=limit)
    assert out.returncode == 0, f"interpreter died (code {out.returncode}): {out.stderr[-2000:]}"
    lines = out.stdout.splitlines()
    assert [line.split()[0] for line in lines] == list(_TOO_FINE), out.stdout
    for line in lines:
        name, cls, message = line.split(" ", 2)
        assert cls == "InvalidInputError", line
        assert message.startswith("`dx` = "), line
        assert str(MAX_PLAN_NODES) in message, line
        assert len(message) < 200, line  # short numbers, never 300 digits
    # In-process, the error is in the documented tree.
    with pytest.raises(sqd.InvalidInputError, match="`dx`"):
        sqd.sagittal_commands(**_TOO_FINE["limit+1"])


def test_sagittal_commands_accepts_the_largest_grid():
    # Exactly MAX_PLAN_NODES intervals (1e6 * 1.5e-6 = 1.5 m; the 1e-9 of
    # DESIGN §3 item 1 keeps the ratio whole).
    x, p_cmd, v_cmd = sqd.sagittal_commands(step_length=1.5, n_steps=1, dx=1.5 / MAX_PLAN_NODES)
    assert len(x) == len(p_cmd) == len(v_cmd) == MAX_PLAN_NODES + 1
