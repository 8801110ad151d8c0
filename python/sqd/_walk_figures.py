"""Figures of the closed-loop walk (analogues of the paper's Figs 4-7, 9-13)
from the record returned by :func:`sqd.simulate`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def write_walk_figures(run: dict[str, Any], plan: Any, out: Path) -> list[Path]:
    """Writes the walk figures as PNG files into ``out`` and returns their paths.

    Args:
        run: the dict returned by :func:`sqd.simulate` ("record" arrays, SI units).
        plan: the :class:`sqd.SpatialPattern` that was walked.
        out: folder (created if missing).

    Raises:
        OSError: a file cannot be written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    r = run["record"]
    t = r["t"]
    paths: list[Path] = []

    def save(fig: Any, name: str) -> None:
        fig.tight_layout()
        p = out / name
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)

    def time_figure(
        name: str,
        title: str,
        height: float,
        ylabel: str,
        lines: list[tuple[Any, str, float, str]],
        fill: tuple[Any, Any, str] | None = None,
    ) -> None:
        """One axes over time ``t``: the band ``fill`` = (lower, upper, label)
        if given, then each of ``lines`` = (values, style, line width, label)."""
        fig, a = plt.subplots(figsize=(7, height))
        if fill is not None:
            a.fill_between(t, fill[0], fill[1], color="0.85", label=fill[2])
        for y, style, lw, label in lines:
            a.plot(t, y, style, lw=lw, label=label)
        a.set_xlabel("time (s)")
        a.set_ylabel(ylabel)
        a.legend(fontsize=8)
        a.set_title(title)
        save(fig, name)

    # Fig. 4: the spatial pattern's ZMP and speed (DDP) over x.
    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    a.plot(plan.x, plan.px, "r-", lw=1, label="p*_x (pattern)")
    a.set_ylabel("ZMP (m)")
    a.legend(fontsize=8)
    b.plot(plan.x, plan.v, "g-", lw=1, label="v* (pattern)")
    b.set_xlabel("hip position x (m)")
    b.set_ylabel("speed (m/s)")
    b.legend(fontsize=8)
    fig.suptitle("Spatial walking pattern (Fig. 4 analogue)")
    save(fig, "fig04_pattern.png")

    # Fig. 5: ZMP and speed by SQD with feedback, over x.
    x = r["x"]
    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    a.plot(x, r["zmp_ref_x"], "k--", lw=1, label="p* (pattern)")
    a.plot(x, r["zmp"][:, 0], "r-", lw=1.5, label="measured ZMP")
    a.set_ylabel("ZMP x (m)")
    a.legend(fontsize=8)
    b.plot(x, r["speed_ref"], "k--", lw=1, label="v* (pattern)")
    b.plot(x, r["com_velocity"][:, 0], "b-", lw=1.5, label="measured CoM speed")
    b.plot(x, r["speed"], "c-", lw=0.8, label="SQD node speed v_k")
    b.set_xlabel("x_k (m)")
    b.set_ylabel("speed (m/s)")
    b.legend(fontsize=8)
    s = run["summary"]
    fig.suptitle(f"ZMP and speed by SQD (Fig. 5 analogue), K_zmp={s['kzmp']}, K_v={s['kv']}, "
                 f"terminal ramp {s['terminal_ramp_nodes']} nodes")
    save(fig, "fig05_sqd_zmp_speed.png")

    # Fig. 6: SQD iterations per cycle.
    fig, a = plt.subplots(figsize=(7, 3))
    a.plot(x, r["iterations"], "k.", ms=2)
    a.set_xlabel("x_k (m)")
    a.set_ylabel("iterations / cycle")
    a.set_title("SQD iterations of Algorithm 1 (Fig. 6 analogue)")
    save(fig, "fig06_iterations.png")

    # Fig. 7: CoM, ZMP and support polygon along x, over time.
    sup = r["support"]
    time_figure(
        "fig07_sagittal.png",
        "CoM and ZMP in the walking direction (Fig. 7 analogue)",
        4,
        "x (m)",
        [(r["com"][:, 0], "k-", 1.5, "CoM"), (r["zmp"][:, 0], "r-", 1, "ZMP")],
        fill=(sup[:, 0], sup[:, 1], "support polygon"),
    )

    # Fig. 9: previewed lateral ZMP.
    time_figure(
        "fig09_previewed_zmp.png",
        "Previewed lateral ZMP (Fig. 9 analogue)",
        3,
        "y (m)",
        [(r["zmp_preview_y"], "m-", 1, "previewed ZMP p_y^prev[0]")],
    )

    # Fig. 10: lateral CoM and ZMP over time.
    time_figure(
        "fig10_lateral.png",
        "CoM and ZMP in the lateral direction (Fig. 10 analogue)",
        3.5,
        "y (m)",
        [
            (r["com"][:, 1], "k-", 1.5, "CoM y"),
            (r["com_ref"][:, 1], "k--", 0.8, "CoM y (preview control)"),
            (r["zmp"][:, 1], "r-", 1, "ZMP y"),
        ],
    )

    # Fig. 11: vertical ground reaction forces.
    time_figure(
        "fig11_forces.png",
        "Vertical ground reaction force (Fig. 11 analogue)",
        3,
        "F_z (N)",
        [(r["foot_force"][:, 0], "b-", 1, "left"), (r["foot_force"][:, 1], "r-", 1, "right")],
    )

    # Fig. 12: lateral CoM and ZMP against x with the support polygon.
    fig, a = plt.subplots(figsize=(7, 3.5))
    ok = np.isfinite(sup[:, 0])
    for i in np.flatnonzero(ok)[::25]:
        a.add_patch(
            matplotlib.patches.Rectangle(
                (sup[i, 0], sup[i, 2]), sup[i, 1] - sup[i, 0], sup[i, 3] - sup[i, 2], color="0.9", lw=0
            )
        )
    a.plot(r["com"][:, 0], r["com"][:, 1], "k-", lw=1.5, label="CoM")
    a.plot(r["zmp"][:, 0], r["zmp"][:, 1], "r-", lw=1, label="ZMP")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_aspect("equal", adjustable="datalim")
    a.legend(fontsize=8)
    a.set_title("CoM and ZMP on the ground with the support polygon (Fig. 12 analogue)")
    save(fig, "fig12_ground.png")

    # Fig. 13: filmstrip of the leg posture (side view).
    legs, legs_t = r["legs"], r["legs_t"]
    if len(legs):
        idx = np.linspace(0, len(legs) - 1, min(12, len(legs))).astype(int)
        fig, a = plt.subplots(figsize=(10, 3.2))
        for j, i in enumerate(idx):
            p = legs[i]
            for leg, color in ((0, "b"), (1, "r")):
                pts = p[4 * leg : 4 * leg + 4]
                a.plot(pts[:, 0], pts[:, 2], color + "-o", ms=2, lw=1.5)
            a.text(p[0, 0], 1.0, f"{legs_t[i]:.1f}s", fontsize=6, ha="center")
        a.set_aspect("equal")
        a.set_xlabel("x (m)")
        a.set_ylabel("z (m)")
        a.set_title("Leg posture snapshots (Fig. 13 analogue; blue left, red right)")
        save(fig, "fig13_filmstrip.png")
    return paths
