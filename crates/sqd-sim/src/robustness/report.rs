//! Everything [`super::robustness`] measured, as JSON and markdown tables.

use std::fmt::Write as _;

use serde_json::{json, Value};

use super::bisect::Margin;
use super::instant::PushInstant;
use super::model_error::ModelErrorKind;
use super::options::RobustnessOptions;
use super::outcome::{survived, Outcome};
use super::push::{Direction, Phase};
use super::trial::SensorError;
use crate::walk::WalkSummary;

/// One push search of the report.
#[derive(Debug, Clone)]
pub struct PushMargin {
    /// Direction.
    pub direction: Direction,
    /// Phase.
    pub phase: Phase,
    /// Search result (Δv, m/s).
    pub margin: Margin,
    /// The run at [`Margin::smallest_failed`].
    pub failed: Option<Outcome>,
}

/// One model-error search of the report.
#[derive(Debug, Clone)]
pub struct ModelMargin {
    /// What differs.
    pub kind: ModelErrorKind,
    /// `+1` or `−1`: the sign of the error searched.
    pub sign: f64,
    /// Search result (magnitude).
    pub margin: Margin,
    /// The run at [`Margin::smallest_failed`].
    pub failed: Option<Outcome>,
}

/// Everything [`robustness`](super::robustness) measured.
#[derive(Debug, Clone)]
pub struct RobustnessReport {
    /// The options.
    pub options: RobustnessOptions,
    /// Total mass of the simulated robot (kg).
    pub mass: f64,
    /// The push instants (single, double support).
    pub instants: [PushInstant; 2],
    /// The pattern's support phases `(phase, first node, last node)`.
    pub phases: Vec<(Phase, usize, usize)>,
    /// The unpushed walk.
    pub nominal: WalkSummary,
    /// The eight push searches (direction-major).
    pub pushes: Vec<PushMargin>,
    /// The model-error searches (each kind, + then −).
    pub model: Vec<ModelMargin>,
    /// The sensor-error runs.
    pub sensors: Vec<(SensorError, Outcome)>,
    /// The fall push.
    pub fall: Outcome,
    /// Walks run, the unpushed one included.
    pub walks: usize,
}

fn margin_json(m: &Margin) -> Value {
    json!({
        "target": m.target,
        "target_survived": m.target_survived,
        "largest_survived": m.largest_survived,
        "smallest_failed": m.smallest_failed,
        "upper": m.upper,
        "resolution": m.resolution,
        "runs": m.runs,
    })
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_owned(), |x| format!("{x:.digits$}"))
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

impl RobustnessReport {
    /// How a failed run failed: its fall time, Algorithm 1's node and the
    /// pattern phase it is in, or "did not finish".
    fn failure(&self, o: Option<&Outcome>) -> String {
        let Some(o) = o else {
            return "—".to_owned();
        };
        let Some(t) = o.summary.fall_time_s else {
            return "did not finish".to_owned();
        };
        let Some(k) = o.fall_node else {
            return format!("{t:.2}");
        };
        match self
            .phases
            .iter()
            .position(|&(_, a, b)| (a..=b).contains(&k))
        {
            Some(i) => {
                let (p, a, b) = self.phases[i];
                let last = if i + 1 == self.phases.len() {
                    ", the last"
                } else {
                    ""
                };
                format!("{t:.2} (node {k}: {} {a}–{b}{last})", p.name())
            }
            None => format!("{t:.2} (node {k})"),
        }
    }

    /// The report as JSON (SI units; every number the tables show, and the
    /// search settings).
    pub fn to_json(&self) -> Value {
        let o = &self.options;
        json!({
            "mass_kg": self.mass,
            "survival_rule": "no fall (base height within 10 cm of the pattern's, trunk tilt < 10 deg, until the end of the settle time) and Algorithm 1 reached the last node",
            "nominal": {
                "survived": survived(&self.nominal),
                "distance_m": self.nominal.distance_m,
                "walk_time_s": self.nominal.walk_time_s,
                "fell": self.nominal.fell,
            },
            "phases": self.phases.iter().map(|(p, a, b)| json!([p.name(), a, b])).collect::<Vec<_>>(),
            "instants": self.instants.iter().map(|i| json!({
                "phase": i.phase.name(),
                "node": i.node,
                "phase_nodes": [i.first_node, i.last_node],
                "occurrence": i.occurrence,
                "of": i.of,
                "time_s": i.time_s,
                "foot_force_n": i.foot_force,
            })).collect::<Vec<_>>(),
            "pushes": self.pushes.iter().map(|p| json!({
                "direction": p.direction.name(),
                "phase": p.phase.name(),
                "dv_mps": margin_json(&p.margin),
                "largest_impulse_ns": p.margin.largest_survived * self.mass,
                "failed_run": p.failed.as_ref().map(Outcome::to_json),
            })).collect::<Vec<_>>(),
            "model_errors": self.model.iter().map(|m| json!({
                "kind": m.kind.name(),
                "unit": m.kind.unit(),
                "sign": m.sign,
                "magnitude": margin_json(&m.margin),
                "failed_run": m.failed.as_ref().map(Outcome::to_json),
            })).collect::<Vec<_>>(),
            "sensor_errors": self.sensors.iter().map(|(s, out)| json!({
                "zmp_std_m": s.zmp_std,
                "speed_std_mps": s.speed_std,
                "delay_s": s.delay,
                "seed": s.seed,
                "outcome": out.to_json(),
            })).collect::<Vec<_>>(),
            "fall_push": {
                "direction": o.fall_push.direction.name(),
                "phase": o.fall_push.phase.name(),
                "dv_mps": o.fall_push.dv,
                "outcome": self.fall.to_json(),
            },
            "walks": self.walks,
        })
    }

    /// The report as markdown tables (pushes, model errors, sensor errors,
    /// fall push).
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let n = &self.nominal;
        let _ = writeln!(
            s,
            "Unpushed walk: survived {}, CoM travel {:.3} m, Algorithm 1 done at {:.2} s. \
             Robot mass M = {:.2} kg; impulse J = Δv · M on the root link in one 1-physics-step pulse.\n",
            yes(survived(n)),
            n.distance_m,
            n.walk_time_s,
            self.mass
        );
        let phases: Vec<String> = self
            .phases
            .iter()
            .map(|(p, a, b)| {
                let tag = match p {
                    Phase::SingleSupport => "SS",
                    Phase::DoubleSupport => "DS",
                };
                format!("{tag} {a}–{b}")
            })
            .collect();
        let _ = writeln!(
            s,
            "Pattern support phases (nodes; SS single, DS double support): {}; {} nodes in all.\n",
            phases.join(", "),
            self.phases.last().map_or(0, |p| p.2 + 1)
        );
        for i in &self.instants {
            let _ = writeln!(
                s,
                "- {} push: t = {:.3} s of the unpushed walk, Algorithm 1 at node {} of the pattern's \
                 {} phase {} of {} (nodes {}–{}), measured foot forces L/R {:.0} / {:.0} N",
                i.phase.name(),
                i.time_s,
                i.node,
                i.phase.name(),
                i.occurrence,
                i.of,
                i.first_node,
                i.last_node,
                i.foot_force[0],
                i.foot_force[1]
            );
        }
        let o = &self.options;
        let _ = writeln!(
            s,
            "\n### Pushes (bisection on Δv, grid {} m/s, bracket [0, {}] m/s; target ≥ {} m/s)\n",
            o.push_resolution, o.push_upper, o.push_target
        );
        let _ = writeln!(
            s,
            "| direction | phase | survives {} m/s | largest survived Δv (m/s) | impulse (N·s) | smallest failed Δv (m/s) | that run fell at (s, node: phase) | runs |",
            o.push_target
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for p in &self.pushes {
            let m = &p.margin;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2}{} | {:.1} | {} | {} | {} |",
                p.direction.name(),
                p.phase.name(),
                yes(m.target_survived),
                m.largest_survived,
                if m.smallest_failed.is_none() {
                    " (= bracket)"
                } else {
                    ""
                },
                m.largest_survived * self.mass,
                fmt_opt(m.smallest_failed, 2),
                self.failure(p.failed.as_ref()),
                m.runs
            );
        }
        let met = self
            .pushes
            .iter()
            .filter(|p| p.margin.target_survived)
            .count();
        let _ = writeln!(
            s,
            "\nTarget Δv ≥ {} m/s met in {met} of {} cases.",
            o.push_target,
            self.pushes.len()
        );
        let _ = writeln!(
            s,
            "\n### Model errors (simulated robot vs the controller's model)\n"
        );
        let _ = writeln!(
            s,
            "| error | sign | issue's value | survives it | largest survived | smallest failed | that run fell at (s, node: phase) | grid, bracket | runs |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        for m in &self.model {
            let g = &m.margin;
            let (scale, unit) = match m.kind.unit() {
                "m" => (100.0, "cm"),
                _ => (100.0, "%"),
            };
            let v = |x: f64| format!("{:.1} {unit}", x * scale);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {}{} | {} | {} | {}, {} | {} |",
                m.kind.name(),
                if m.sign > 0.0 { "+" } else { "−" },
                v(g.target),
                yes(g.target_survived),
                v(g.largest_survived),
                if g.smallest_failed.is_none() {
                    " (= bracket)"
                } else {
                    ""
                },
                g.smallest_failed.map_or_else(|| "—".to_owned(), v),
                self.failure(m.failed.as_ref()),
                v(g.resolution),
                v(g.upper),
                g.runs
            );
        }
        let _ = writeln!(s, "\n### Sensor noise and delay\n");
        let _ = writeln!(
            s,
            "| ZMP σ (mm) | speed σ (m/s) | delay (ms) | seed | survived | CoM travel (m) | fell at (s) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for (e, out) in &self.sensors {
            let _ = writeln!(
                s,
                "| {:.1} | {:.3} | {:.0} | {} | {} | {:.3} | {} |",
                e.zmp_std * 1e3,
                e.speed_std,
                e.delay * 1e3,
                e.seed,
                yes(out.survived),
                out.summary.distance_m,
                fmt_opt(out.summary.fall_time_s, 2)
            );
        }
        let f = &self.fall;
        let fp = &o.fall_push;
        let _ = writeln!(s, "\n### A push that must make it fall\n");
        let _ = writeln!(
            s,
            "| push | fell (walk criterion) at (s) | controller `fall_detected` first at (s) | cycles with non-finite targets |"
        );
        let _ = writeln!(s, "|---|---|---|---|");
        let _ = writeln!(
            s,
            "| {} m/s {} in {} (t = {}) | {} | {} | {} |",
            fp.dv,
            fp.direction.name(),
            fp.phase.name(),
            fmt_opt(f.push_time_s, 3),
            fmt_opt(f.summary.fall_time_s, 3),
            fmt_opt(f.summary.controller_fall_time_s, 3),
            f.summary.nonfinite_target_cycles
        );
        let _ = writeln!(s, "\n{} walks in all.", self.walks);
        s
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    /// Every markdown table row has as many cells as its header.
    #[test]
    fn markdown_tables_are_rectangular() {
        let margin = Margin {
            target: 0.15,
            target_survived: false,
            largest_survived: 0.05,
            smallest_failed: Some(0.06),
            upper: 0.6,
            resolution: 0.01,
            runs: 4,
        };
        let outcome = Outcome {
            survived: false,
            push_time_s: Some(1.0),
            impulse: Some([0.0, 62.4, 0.0]),
            fall_node: Some(4),
            summary: WalkSummary {
                fell: true,
                fall_time_s: Some(1.2),
                ..WalkSummary::default()
            },
        };
        let instant = PushInstant {
            phase: Phase::SingleSupport,
            node: 3,
            first_node: 1,
            last_node: 5,
            occurrence: 1,
            of: 2,
            time_s: 1.0,
            foot_force: [600.0, 0.0],
        };
        let options = RobustnessOptions::default();
        let report = RobustnessReport {
            mass: 62.4,
            instants: [instant; 2],
            phases: vec![(Phase::DoubleSupport, 0, 2), (Phase::SingleSupport, 3, 5)],
            nominal: WalkSummary::default(),
            pushes: vec![PushMargin {
                direction: Direction::Left,
                phase: Phase::DoubleSupport,
                margin,
                failed: Some(outcome.clone()),
            }],
            model: vec![ModelMargin {
                kind: ModelErrorKind::ComX,
                sign: -1.0,
                margin,
                failed: None,
            }],
            sensors: vec![(options.sensors[0], outcome.clone())],
            fall: outcome,
            walks: 7,
            options,
        };
        let md = report.markdown();
        let mut header = None;
        let mut rows = 0;
        for line in md.lines() {
            if !line.starts_with('|') {
                header = None;
                continue;
            }
            let cells = line.matches('|').count();
            match header {
                None => header = Some(cells),
                Some(h) => {
                    assert_eq!(cells, h, "{line}");
                    rows += 1;
                }
            }
        }
        // Four tables: separator + one data row each.
        assert_eq!(rows, 8, "{md}");
        assert!(report.to_json()["pushes"][0]["failed_run"]["fell"] == true);
    }
}
