"""``sqd robustness --out DIR``: the robustness table of the walk (issue 7).

Runs :func:`sqd.robustness` on the walk ``sqd walk`` runs by default (the
built-in robot, three steps of the default step length, the walk's default
gains and servos) and writes ``DIR/robustness.json`` (every measurement) and
``DIR/robustness.md`` (the tables with the method, the machine and the date).
``sqd robustness --out docs`` regenerates ``docs/robustness.md``.
"""

from __future__ import annotations

import datetime
import inspect
import json
import os
import platform
import time
from pathlib import Path
from typing import Any

METHOD = """\
How each figure is measured (crates/sqd-sim/src/robustness/): every run is
the closed-loop walk of `sqd walk` (same pattern, same settings) with one
change.

- **Survived** = the walk's own criterion never fires (base height within
  10 cm of the pattern's, trunk tilt below 10°, checked every 2 ms cycle up to
  the end of the 1.5 s settle time) **and** Algorithm 1 reaches the last node
  within the 30 s run limit. The distance walked is reported, not required
  (the distance criterion of the walk, D ± 3 cm, is relaxed).
- **Pushes**: an impulse J = Δv · M (M the robot's total mass) on the root
  link, horizontal, delivered as a constant force J / 1 ms during one physics
  step. Instants are taken from the pattern's phases and placed on the
  unpushed (deterministic) walk: *single support* = the cycle at which
  Algorithm 1 reaches the middle node of the pattern's middle single-support
  phase; *double support* = among the cycles in which Algorithm 1 is in the
  pattern's next double-support phase, the one with both feet most loaded.
  Bisection on Δv on a 0.01 m/s grid: Δv = 0.15 m/s (the target) first, then
  the upper bracket 0.6 m/s if 0.15 survived, then halving the bracket; it
  assumes survival is monotone in Δv (not checked).
- **Model errors**: the simulated robot differs from the model the pattern
  and the controller use: *mass* = every link's mass and inertia × (1 ± e);
  *com_x / com_y* = the whole-body CoM moved by e along x (forward) / y (left)
  by moving the root link's CoM by e · M / m_root; *inertia* = every link's
  inertia tensor × (1 ± e), masses unchanged. The issue's value first, then
  bisection as for the pushes.
- **Sensor noise and delay**: seeded Gaussian noise on the ZMP (x, y) and the
  CoM velocity (x, y) the controller reads, and the simulator's sensor delay
  (whole 2 ms cycles) on everything it reads.
- **Fall push**: 1.0 m/s to the left in single support; "fell" is the walk's
  criterion, "controller fall_detected" the first cycle in which
  `GaitController` raised `GaitFlags::fall_detected` (measured CoM farther
  than 0.15 m from its reference).
"""


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def write_robustness(out: Path, *, step_length: float, n_steps: int, progress: bool) -> dict[str, Any]:
    """Measures the table and writes ``out/robustness.json`` and ``out/robustness.md``.

    Args:
        out: output folder (created if missing).
        step_length: step length of the walk (m).
        n_steps: number of steps.
        progress: print one line per finished search on stderr.

    Returns:
        The report dict (``robustness.json``'s content).

    Raises:
        SimulationError: the walk does not match the robot or diverged.
    """
    import sqd

    out.mkdir(parents=True, exist_ok=True)
    robot = sqd.Robot.default()
    plan = sqd.plan_walk(robot, n_steps=n_steps, step_length=step_length)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    result = sqd.robustness(robot, plan, progress=progress)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    report = result["report"]
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    machine = f"{_cpu_model()}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}"
    margin = inspect.signature(sqd.plan_walk).parameters["zmp_support_margin"].default
    report["walk"] = {"robot": "built-in", "n_steps": n_steps, "step_length_m": step_length,
                      "plan": f"sqd.plan_walk defaults (zmp_support_margin {margin} m)",
                      "settings": "sqd-sim WalkSettings::default()"}
    report["run"] = {"date": date, "machine": machine, "cpu_s": cpu, "wall_s": wall, "sqd_version": sqd.__version__}
    (out / "robustness.json").write_text(json.dumps(report, indent=2) + "\n")
    default_note = " (the default of `sqd walk`)" if (n_steps, step_length) == (3, 0.5) else ""
    text = (
        "# Robustness of the walk\n\n"
        f"Measured {date} on {machine} (sqd {sqd.__version__}), by `sqd robustness --out docs`: "
        f"{report['walks']} walks, {cpu:.0f} s CPU, {wall:.0f} s wall. "
        f"Walk: the built-in robot, {n_steps} steps of {step_length} m{default_note}, "
        f"planned by `sqd.plan_walk`'s defaults (the ZMP kept {margin} m inside the planned support region), "
        "the walk's default settings (`WalkSettings::default()`). Every number is in `robustness.json`.\n\n"
        f"{METHOD}\n## Results\n\n{result['markdown']}"
    )
    (out / "robustness.md").write_text(text)
    return report
