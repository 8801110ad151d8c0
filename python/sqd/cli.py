"""The ``sqd`` command line.

``sqd fig4 --out DIR`` reproduces the paper's Fig. 4: the ZMP and speed of the
local optimisation (eq 8) and of the DDP-optimised global problem (eq 9) for
three 0.5 m steps at 0.5 m/s (CoM height 0.8 m), prints a summary and writes
``DIR/fig4.png``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

#: CoM height of the Fig. 4 computation (m).
FIG4_COM_HEIGHT = 0.8


def fig4(args: argparse.Namespace) -> int:
    """Computes Fig. 4, prints a summary and writes ``<out>/fig4.png``."""
    import numpy as np

    import sqd

    x, p_cmd, v_cmd = sqd.sagittal_commands()
    v_loc, p_loc = sqd.local_optimization(p_cmd, v_cmd, com_height=args.com_height)
    sol = sqd.optimize_pattern(p_cmd, v_cmd, com_height=args.com_height)
    eps = float(v_cmd[0])
    print(f"Fig. 4: {len(x) - 1} grid intervals of {x[1] - x[0]:.4g} m, com_height = {args.com_height} m")
    print(f"  local optimisation (eq 8): v at x = {x[-1]:.3g} m is {v_loc[-1]:.4f} m/s ({v_loc[-1] / eps:.0f} eps)")
    print(
        f"  DDP (eq 9): v at x = {x[-1]:.3g} m is {sol.v[-1]:.4f} m/s; status {sol.status}, "
        f"{sol.iterations} iterations, J_G = {sol.cost:.10g}, residual {sol.residual:.2e}, "
        f"walk time {sol.t[-1]:.3f} s"
    )

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_p, ax_v) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    ax_p.plot(x, p_cmd, "k--", lw=1, label="commanded ZMP")
    ax_p.plot(x[:-1], p_loc, "r-", lw=2.5, label="local optimisation (eq 8)")
    ax_p.plot(x[:-1], sol.p, "r-", lw=0.8, label="DDP (eq 9)")
    ax_p.set_ylabel("ZMP p (m)")
    ax_p.legend(loc="upper left", fontsize=8)
    ax_v.plot(x, v_cmd, "k--", lw=1, label="commanded speed")
    ax_v.plot(x, v_loc, "b-", lw=2.5, label="local optimisation (eq 8)")
    ax_v.plot(x, sol.v, "g-", lw=0.8, label="DDP (eq 9)")
    ax_v.set_xlabel("hip position x (m)")
    ax_v.set_ylabel("speed v (m/s)")
    ax_v.set_ylim(bottom=0.0, top=max(1.0, float(np.max(v_loc)) * 1.05))
    ax_v.legend(loc="upper right", fontsize=8)
    fig.suptitle("ZMP and speed obtained by optimisation (Fig. 4)")
    fig.tight_layout()
    path = out / "fig4.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"  wrote {path}")
    return 0 if sol.converged else 1


def _parser() -> tuple[argparse.ArgumentParser, dict[str, Callable[[argparse.Namespace], int]]]:
    parser = argparse.ArgumentParser(prog="sqd", description="Biped gait control by Spatially Quantized Dynamics.")
    sub = parser.add_subparsers(dest="command", required=True)
    commands: dict[str, Callable[[argparse.Namespace], int]] = {}
    p = sub.add_parser("fig4", help="the paper's Fig. 4: local optimisation vs DDP (writes DIR/fig4.png)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--com-height", type=float, default=FIG4_COM_HEIGHT, help="CoM height z of eq 3 (m)")
    commands["fig4"] = fig4
    return parser, commands


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sqd`` command."""
    parser, commands = _parser()
    args = parser.parse_args(argv)
    return commands[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
