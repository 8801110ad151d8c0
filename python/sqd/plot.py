"""Matplotlib helpers reproducing the paper's figures of the kinematic pattern.

- :func:`fig2_poses`: Fig. 2, stick-figure poses in the sagittal plane.
- :func:`fig3_heights`: Fig. 3, hip and CoM heights against the hip position x.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _sqd


def _axes(ax: Any) -> Any:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.figure().add_subplot(1, 1, 1)


def fig2_poses(plan: Any, ax: Any = None, *, every: float = 0.1, trunk: float = 0.5) -> list:
    """Draws the kinematic walking pattern as sagittal stick figures (Fig. 2).

    Args:
        plan: a :class:`sqd.SpatialPattern` from :func:`sqd.plan_walk`.
        ax: matplotlib axes (default: a new figure).
        every: hip travel between drawn poses, m (> 0).
        trunk: length of the drawn trunk line above the hip, m.

    Returns:
        The list of ``Line2D`` artists (per pose: left leg, right leg, trunk).

    Raises:
        sqd.InvalidInputError: ``every`` is not positive (a ValueError).
    """
    if not every > 0:
        raise _sqd.InvalidInputError(f"`every` = {every} must be > 0")
    ax = _axes(ax)
    pts = np.asarray(plan.leg_points)  # (N+1, 2, 4, 3)
    base = np.asarray(plan.base_position)
    stride = max(1, int(round(every / plan.dx)))
    idx = list(range(0, len(pts), stride))
    if idx[-1] != len(pts) - 1:
        idx.append(len(pts) - 1)
    artists = []
    for k in idx:
        for leg, color in ((0, "tab:blue"), (1, "tab:red")):
            p = pts[k, leg]
            artists += ax.plot(p[:, 0], p[:, 2], color=color, lw=1.0)
        artists += ax.plot([base[k, 0]] * 2, [base[k, 2], base[k, 2] + trunk], color="k", lw=1.0)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title("Kinematic walking pattern")
    return artists


def fig3_heights(plan: Any, ax: Any = None) -> list:
    """Plots the hip and CoM heights against the hip position x (Fig. 3).

    Args:
        plan: a :class:`sqd.SpatialPattern`.
        ax: matplotlib axes (default: a new figure).

    Returns:
        ``[hip_line, com_line]`` (``Line2D`` artists).

    Raises:
        Nothing beyond matplotlib's own errors.
    """
    ax = _axes(ax)
    x = np.asarray(plan.x)
    hip = ax.plot(x, np.asarray(plan.base_position)[:, 2], label="hip")[0]
    com = ax.plot(x, np.asarray(plan.com)[:, 2], label="CoM")[0]
    ax.set_xlabel("x [m]")
    ax.set_ylabel("height [m]")
    ax.set_title("Hip and CoM heights")
    ax.legend()
    return [hip, com]
