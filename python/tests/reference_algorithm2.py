"""Algorithm 2 of the paper (previewed lateral ZMP) written out in Python from its
printed lines 1-14 and DESIGN.md §3 item 8, independently of sqd: the reference
the tests compare the Rust implementation with."""

import math

import numpy as np


def terminal_ramp_beta(beta, k, n, ramp):
    """The ZMP weight of eq 8 at node k of n intervals under a terminal speed ramp of
    `ramp` nodes (sqd_core::terminal_ramp): beta ((n - k)/ramp)^2 on the last `ramp`
    nodes, beta before (and always for ramp = 0)."""
    left = n - k
    if left < ramp:
        r = left / ramp
        return beta * (r * r)
    return beta


def reference_algorithm2(v_star, px_star, py_star, *, k, t_k, v_k, t_now, com_height, dt=0.002,
                         horizon=1.6, dx=0.001, beta=1.0, eps=0.005, g=9.81, ramp=0):
    """Integrates eq 8 + eq 6 (floored at eps) from node k at time t_k with speed v_k,
    storing every node time, until t_now + horizon or the last node, then samples
    p*_y linearly (np.interp, holding the end values) at t_now + j*dt, j = 0..L.
    With ramp > 0, eq 8 on the last `ramp` nodes uses the terminal speed ramp's
    weight (terminal_ramp_beta).

    Returns (previewed ZMP of shape (L+1,), the last node reached)."""
    n = len(py_star) - 1
    w2 = g / com_height
    s, v, times = k, v_k, [t_k]
    while times[-1] < t_now + horizon and s < n:
        x = dx * s
        a_ = -(dx / v) * w2
        b_ = (dx / v) * w2 * x + v
        beta_s = terminal_ramp_beta(beta, s, n, ramp)
        p = (beta_s * px_star[s] - a_ * (b_ - v_star[s])) / (beta_s + a_ * a_)
        acc = w2 * (x - p)
        step = dx / v
        v = max(v + acc * step, eps)
        times.append(times[-1] + step)
        s += 1
    length = math.floor(horizon / dt + 1e-9)
    tau = t_now + dt * np.arange(length + 1)
    return np.interp(tau, np.array(times), np.asarray(py_star)[k : s + 1]), s
