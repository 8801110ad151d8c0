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
    fig.suptitle(f"ZMP and speed by SQD (Fig. 5 analogue), K_zmp={s['kzmp']}, K_v={s['kv']}")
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
    fig, a = plt.subplots(figsize=(7, 4))
    a.fill_between(t, sup[:, 0], sup[:, 1], color="0.85", label="support polygon")
    a.plot(t, r["com"][:, 0], "k-", lw=1.5, label="CoM")
    a.plot(t, r["zmp"][:, 0], "r-", lw=1, label="ZMP")
    a.set_xlabel("time (s)")
    a.set_ylabel("x (m)")
    a.legend(fontsize=8)
    a.set_title("CoM and ZMP in the walking direction (Fig. 7 analogue)")
    save(fig, "fig07_sagittal.png")

    # Fig. 9: previewed lateral ZMP.
    fig, a = plt.subplots(figsize=(7, 3))
    a.plot(t, r["zmp_preview_y"], "m-", lw=1, label="previewed ZMP p_y^prev[0]")
    a.set_xlabel("time (s)")
    a.set_ylabel("y (m)")
    a.legend(fontsize=8)
    a.set_title("Previewed lateral ZMP (Fig. 9 analogue)")
    save(fig, "fig09_previewed_zmp.png")

    # Fig. 10: lateral CoM and ZMP over time.
    fig, a = plt.subplots(figsize=(7, 3.5))
    a.plot(t, r["com"][:, 1], "k-", lw=1.5, label="CoM y")
    a.plot(t, r["com_ref"][:, 1], "k--", lw=0.8, label="CoM y (preview control)")
    a.plot(t, r["zmp"][:, 1], "r-", lw=1, label="ZMP y")
    a.set_xlabel("time (s)")
    a.set_ylabel("y (m)")
    a.legend(fontsize=8)
    a.set_title("CoM and ZMP in the lateral direction (Fig. 10 analogue)")
    save(fig, "fig10_lateral.png")

    # Fig. 11: vertical ground reaction forces.
    fig, a = plt.subplots(figsize=(7, 3))
    a.plot(t, r["foot_force"][:, 0], "b-", lw=1, label="left")
    a.plot(t, r["foot_force"][:, 1], "r-", lw=1, label="right")
    a.set_xlabel("time (s)")
    a.set_ylabel("F_z (N)")
    a.legend(fontsize=8)
    a.set_title("Vertical ground reaction force (Fig. 11 analogue)")
    save(fig, "fig11_forces.png")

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
            shift = 0.0
            for leg, color in ((0, "b"), (1, "r")):
                pts = p[4 * leg : 4 * leg + 4]
                a.plot(pts[:, 0] + shift, pts[:, 2], color + "-o", ms=2, lw=1.5)
            a.text(p[0, 0], 1.0, f"{legs_t[i]:.1f}s", fontsize=6, ha="center")
        a.set_aspect("equal")
        a.set_xlabel("x (m)")
        a.set_ylabel("z (m)")
        a.set_title("Leg posture snapshots (Fig. 13 analogue; blue left, red right)")
        save(fig, "fig13_filmstrip.png")
    return paths
