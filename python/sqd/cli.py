"""The ``sqd`` command line.

``sqd fig4 --out DIR`` reproduces the paper's Fig. 4: the ZMP and speed of the
local optimisation (eq 8) and of the DDP-optimised global problem (eq 9) for
three 0.5 m steps at 0.5 m/s (CoM height 0.8 m), prints a summary and writes
``DIR/fig4.png``.

``sqd walk --out DIR`` runs the paper's closed-loop walk (three 0.5 m steps,
K_v = -0.03, K_zmp = -1.5, the paper's gains) on the
built-in robot in simulation and writes
``DIR/walk.mcap``, ``DIR/summary.json`` and ``DIR/figures/*.png``.

``sqd robustness --out DIR`` measures how robust that walk is (pushes, model
errors, sensor noise and delay, a fall) and writes ``DIR/robustness.md`` and
``DIR/robustness.json`` (``--out docs`` regenerates ``docs/robustness.md``).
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


PAPER_STEP_LENGTH = 0.5
"""The paper's step length (m): three steps, D = 1.5 m."""
WALK_STEP_LENGTH = PAPER_STEP_LENGTH
"""Default step length of ``sqd walk`` (m): the paper's."""


def walk(args: argparse.Namespace) -> int:
    """Runs the paper's walk on the built-in robot; writes walk.mcap, summary.json, figures/."""
    import json

    import sqd
    from sqd._walk_figures import write_walk_figures

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    robot = sqd.Robot.default()
    if args.step_length != PAPER_STEP_LENGTH:
        print(f"  step length {args.step_length} m (the paper's is {PAPER_STEP_LENGTH} m)")
    plan = sqd.plan_walk(robot, n_steps=3, step_length=args.step_length,
                         **({"zmp_support_margin": None} if args.eq9_zmp else {}))
    run = sqd.simulate(
        robot,
        plan,
        log=str(out / "walk.mcap"),
        progress=not args.quiet,
        kv=args.kv,
        kzmp=args.kzmp,
        terminal_ramp_nodes=args.terminal_ramp_nodes,
        stabilizer=not args.no_stabilizer,
        foot_force_control=not args.no_foot_force_control,
        sole_anchor=not args.world_frame,
        swing_pitch_gain=args.swing_pitch_gain,
        # None: simulate's default.
        **({"swing_roll_gain": args.swing_roll_gain} if args.swing_roll_gain is not None else {}),
        # None: every loaded sole counts whole; otherwise simulate's default.
        **({"rolling_edge_angle": None} if args.whole_rolling_soles else {}),
    )
    summary = run["summary"]
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    figures = write_walk_figures(run, plan, out / "figures")
    for key in ("fell", "distance_m", "walk_time_s", "pattern_time_s", "final_speed_error_mps", "final_com_speed_mps",
                "max_support_knee_deg", "zmp_inside_ratio", "min_zmp_margin_m", "max_foot_slip_m",
                "max_sqd_iterations", "sim_realtime_factor", "max_cycle_us"):
        print(f"  {key}: {summary[key]}")
    print(f"  wrote {out / 'walk.mcap'}, {out / 'summary.json'} and {len(figures)} figures in {out / 'figures'}")
    return 1 if summary["fell"] else 0


def robustness(args: argparse.Namespace) -> int:
    """Measures the robustness table of the default walk; writes robustness.md and robustness.json."""
    from sqd._robustness import write_robustness

    out = Path(args.out)
    report = write_robustness(out, step_length=args.step_length, n_steps=3, progress=not args.quiet)
    print(f"  {report['walks']} walks in {report['run']['cpu_s']:.0f} s CPU; "
          f"wrote {out / 'robustness.md'} and {out / 'robustness.json'}")
    return 0


def _parser() -> tuple[argparse.ArgumentParser, dict[str, Callable[[argparse.Namespace], int]]]:
    parser = argparse.ArgumentParser(prog="sqd", description="Biped gait control by Spatially Quantized Dynamics.")
    sub = parser.add_subparsers(dest="command", required=True)
    commands: dict[str, Callable[[argparse.Namespace], int]] = {}
    p = sub.add_parser("fig4", help="the paper's Fig. 4: local optimisation vs DDP (writes DIR/fig4.png)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--com-height", type=float, default=FIG4_COM_HEIGHT, help="CoM height z of eq 3 (m)")
    commands["fig4"] = fig4
    w = sub.add_parser("walk", help="the paper's closed-loop walk in simulation (writes DIR/walk.mcap, summary.json, figures/)")
    w.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    w.add_argument("--kv", type=float, default=-0.03, help="speed feedback gain K_v of eq 11")
    w.add_argument("--kzmp", type=float, default=-1.5,
                   help="ZMP feedback gain K_zmp of eq 12 (default: the paper's -1.5)")
    w.add_argument("--terminal-ramp-nodes", type=int, default=100, metavar="N",
                   help="terminal speed ramp (nodes): the ZMP weight of eq 8 falls to zero over the last N "
                        "nodes, so the speed error vanishes at the end (0: the paper's Algorithm 1 exactly)")
    w.add_argument("--step-length", type=float, default=WALK_STEP_LENGTH,
                   help=f"step length (m); three steps. Default {WALK_STEP_LENGTH} (the paper's)")
    w.add_argument("--no-stabilizer", action="store_true",
                   help="run without the stabilizer (an ablation)")
    w.add_argument("--no-foot-force-control", action="store_true",
                   help="run the stabilizer without its foot force control in the heel/toe double supports "
                        "(an ablation)")
    w.add_argument("--world-frame", action="store_true",
                   help="compare the measured CoM and ZMP with the pattern in the world frame, "
                        "not relative to the loaded soles (an ablation)")
    w.add_argument("--swing-pitch-gain", type=float, default=0.0, metavar="G",
                   help="solve the swing legs in the pelvis frame pitched by G (0-1) times the measured trunk "
                        "pitch (1: swing soles placed in the world frame; a higher ZMP ratio, lower push margins)")
    w.add_argument("--swing-roll-gain", type=float, default=None, metavar="G",
                   help="turn the swing soles back to level by G (0-1) times the measured trunk roll "
                        "(default 1; 0 is the ablation: a sideways push then lands the swing foot on its edge)")
    w.add_argument("--whole-rolling-soles", action="store_true",
                   help="let a sole rolling on its heel or toe bound the ZMP commands with its whole length, "
                        "not only its rolling edge (an ablation)")
    w.add_argument("--eq9-zmp", action="store_true",
                   help="plan the ZMP by eq 9 as printed, without keeping it inside the planned support region "
                        "(an ablation)")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    commands["walk"] = walk
    r = sub.add_parser("robustness", help="robustness of the walk: pushes, model errors, sensor noise, a fall "
                                          "(writes DIR/robustness.md, robustness.json)")
    r.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    r.add_argument("--step-length", type=float, default=WALK_STEP_LENGTH,
                   help=f"step length (m) of the walk; default that of `sqd walk` ({WALK_STEP_LENGTH})")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    commands["robustness"] = robustness
    return parser, commands


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sqd`` command.

    Exit codes: 0 done; 1 the result failed (the walk fell, the DDP of Fig. 4
    did not converge; a simulation that diverges raises ``sqd.SimulationError``
    with its traceback, also exit 1); 2 bad usage: an argument argparse or sqd
    refuses (``sqd.InvalidInputError``, e.g. ``--com-height -1``) or an output
    that cannot be written (``OSError`` or ``sqd.LogError``, e.g. ``--out``
    naming a file), reported as one line by ``parser.error``, not a traceback.
    """
    import sqd

    parser, commands = _parser()
    args = parser.parse_args(argv)
    try:
        return commands[args.command](args)
    except (sqd.InvalidInputError, sqd.LogError, OSError) as e:
        parser.error(f"{args.command}: {e}")


if __name__ == "__main__":
    sys.exit(main())
