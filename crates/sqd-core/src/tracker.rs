//! Algorithm 1 of the paper, "SQD gait control": the space-to-time conversion
//! that turns the spatial walking pattern `{p*_k, v*_k, q*_k}` (eq 10) into joint
//! targets once per control cycle `T`, with the sensor feedback of eqs 11–12.
//!
//! # The algorithm as implemented (DESIGN.md §3 item 7)
//!
//! The tracker keeps the state `(k, t_k, v_k)` between cycles. Cycle `n`
//! (counted from 0) has the time `t_now = n · T`, computed by multiplication,
//! never by accumulating `T`. On the first cycle `k = 0`, `t_0 = t_now = 0`,
//! `v_0 = eps` (lines 1–5). Then the loop of lines 6–22 runs, each pass being:
//!
//! ```text
//! v_cmd = v*_k + K_v   (v_sens − v*_k)                       (eq 11, line 8)
//! p_cmd = p*_k + K_zmp (p_sens − p*_k)                       (eq 12, line 9)
//! p_k   = eq 8 (x_k = dx·k, v_k, v_cmd, p_cmd)               (lines 7, 10–12)
//! Δt    = dx / v_k;  v_{k+1} = max(v_k + ω²(x_k − p_k) Δt, eps);
//! t_{k+1} = t_k + Δt                                         (lines 13–16)
//! if t_{k+1} >= t_now: break                                 (line 17, `>=`)
//! else: k ← k + 1, t_k ← t_{k+1}, v_k ← v_{k+1}              (line 20)
//! ```
//!
//! Lines 7–16 are exactly [`Sqd::local_step`] with [`SpeedFloor::Eps`].
//! `v_{k+1}` and `t_{k+1}` are tentative: they are recomputed, with that
//! cycle's sensor values, on every cycle until `k` advances past them; after
//! advancing, `v_k` is the clamped `v_{k+1}`. Then (lines 23–24)
//!
//! ```text
//! h = (t_now − t_k) / Δt                                     (eq 13)
//! q = (1 − h) q*_k + h q*_{k+1}                              (line 24)
//! ```
//!
//! with `0 <= h <= 1` (eq 14; `h = 0` on the first cycle because `t_0 = t_now`;
//! `h` is clamped into `[0, 1]` to absorb the rounding of `t_k + Δt`).
//!
//! **End of the walk.** When `k` would advance to `N`, the walk is finished:
//! `k = N`, and from then on `q = q*_N`, `h = 0` and the loop body is not
//! executed (0 iterations per cycle). The cycle that reaches `N` reports the
//! iterations it executed.
//!
//! **Terminal speed ramp** (an extension, off by default). With
//! [`TrackerSettings::terminal_ramp_nodes`] `= n > 0`, the pass at node `k`
//! uses the ZMP weight `β ((N − k)/n)²` over the last `n` nodes
//! ([`crate::terminal_ramp`]), so the speed command takes over from the ZMP
//! command and the speed error vanishes at the last node.
//!
//! **Iterations** count executions of the loop body, the one that breaks
//! included: 1 when `k` does not advance in this cycle, `m + 1` when it advances
//! by `m` nodes (`m` when the cap below stops the cycle).
//!
//! # Bound on the work per cycle
//!
//! Every pass either breaks or advances `k` by one, and `k` reaching `N` ends
//! the walk, so a cycle executes at most `N − k` passes (`k` at the start of
//! the cycle), and at most [`TrackerSettings::max_iterations`] when that cap is
//! lower. Each pass costs a constant handful of flops (one division for eq 8,
//! one for `Δt`). In normal walking the count is `≈ v T / dx + 1`: with
//! `dx = 1 mm`, `T = 2 ms`, that is 1 node per cycle at 0.5 m/s, so 1–2
//! iterations, 3 when the speed exceeds 0.5 m/s at the right phase (the paper's
//! Fig. 6 reports up to 5 on HRP-2Kai).
//!
//! When the cap is reached before line 17 breaks, the cycle stops at the last
//! computed node: its `m` passes advance `k` by `m` (the last one's `t_{k+1}`
//! is still before `t_now`), it reports [`TrackerFlags::iteration_limited`],
//! and holds `h = 0` at the new `k`. The tracker then lags real time by
//! `t_now − t_k` and catches up on the next cycles, even with a cap of 1. With
//! the default cap (`usize::MAX`) this never happens and the algorithm is
//! exactly Algorithm 1.
//!
//! # Sensor faults
//!
//! A non-finite `v_sens` (or `p_sens`) is treated as "no feedback this cycle":
//! eq 11 (or eq 12) uses `v_sens = v*_k` (`p_sens = p*_k`), and the status
//! reports it. A finite error beyond [`TrackerSettings::max_speed_error`]
//! (`max_zmp_error`) is saturated at that bound and reported: a wild ZMP
//! reading (a fall, a foot off the ground) then shifts the command by at most
//! `|K| · bound` instead of driving eq 6 to overflow. No sensor value can make
//! the state or `q` non-finite.

use crate::sqd::{NodeStep, SpeedFloor, Sqd};
use crate::terminal_ramp;
use crate::{Bounds, Error};
use core::ops::RangeInclusive;

/// Accepted control cycles `T`, s (the paper: 2 ms).
pub const DT_RANGE: RangeInclusive<f64> = 1e-6..=10.0;
/// Accepted feedback gains `K_v`, `K_zmp` of eqs 11–12 (the paper: −0.03, −1.5).
pub const GAIN_RANGE: RangeInclusive<f64> = -1e3..=1e3;
/// Accepted magnitudes of speeds (`v*_k`, `max_speed_error`), m/s.
pub const SPEED_RANGE: RangeInclusive<f64> = 0.0..=1e3;
/// Accepted magnitudes of positions (`p*_k`, `max_zmp_error`), m.
pub const POSITION_RANGE: RangeInclusive<f64> = -1e6..=1e6;

/// Settings of [`SqdTracker`]: control cycle, feedback gains (eqs 11–12) and
/// the guards of the real-time loop. Plain data; `Default` gives the values
/// documented on each field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerSettings {
    /// Control cycle `T` (s), in [`DT_RANGE`]. Default 0.002 (the paper's 2 ms).
    pub dt: f64,
    /// Speed feedback gain `K_v` of eq 11 (dimensionless), in [`GAIN_RANGE`]. Default 0
    /// (the paper's experiment uses −0.03).
    pub kv: f64,
    /// ZMP feedback gain `K_zmp` of eq 12 (dimensionless), in [`GAIN_RANGE`]. Default 0
    /// (the paper's experiment uses −1.5).
    pub kzmp: f64,
    /// Saturation of the speed error `|v_sens − v*_k|` used in eq 11 (m/s),
    /// `> 0`. Default 1.0: twice the paper's top speed, never reached in a walk.
    pub max_speed_error: f64,
    /// Saturation of the ZMP error `|p_sens − p*_k|` used in eq 12 (m), `> 0`.
    /// Default 0.5: longer than a foot, never reached while a foot is on the
    /// ground.
    pub max_zmp_error: f64,
    /// Cap on the loop passes of one cycle, `>= 1`. Default `usize::MAX`: no cap
    /// beyond the structural bound `N − k` (exact Algorithm 1).
    pub max_iterations: usize,
    /// Length `n` of the terminal speed ramp (nodes, any value): over the
    /// last `n` nodes the ZMP weight `β` of eq 8 falls as `((N − k)/n)²`,
    /// so the speed error vanishes at the last node
    /// ([`crate::terminal_ramp`]). Default 0: no ramp (exact Algorithm 1).
    pub terminal_ramp_nodes: usize,
}

impl Default for TrackerSettings {
    fn default() -> Self {
        Self {
            dt: 0.002,
            kv: 0.0,
            kzmp: 0.0,
            max_speed_error: 1.0,
            max_zmp_error: 0.5,
            max_iterations: usize::MAX,
            terminal_ramp_nodes: 0,
        }
    }
}

impl TrackerSettings {
    /// Checks every field against the range documented on it.
    pub fn validate(&self) -> Result<(), Error> {
        Error::check_range("dt", self.dt, &DT_RANGE)?;
        Error::check_range("kv", self.kv, &GAIN_RANGE)?;
        Error::check_range("kzmp", self.kzmp, &GAIN_RANGE)?;
        Error::check_positive("max_speed_error", self.max_speed_error)?;
        Error::check_range("max_speed_error", self.max_speed_error, &SPEED_RANGE)?;
        Error::check_positive("max_zmp_error", self.max_zmp_error)?;
        Error::check_range("max_zmp_error", self.max_zmp_error, &POSITION_RANGE)?;
        Error::check_index("max_iterations", self.max_iterations, 1..=usize::MAX)
    }
}

/// Degraded modes met during one cycle. All `false` in a normal cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TrackerFlags {
    /// `v_sens` was NaN or infinite: eq 11 ran without feedback.
    pub speed_sensor_invalid: bool,
    /// `p_sens` was NaN or infinite: eq 12 ran without feedback.
    pub zmp_sensor_invalid: bool,
    /// `|v_sens − v*_k|` exceeded `max_speed_error` and was saturated.
    pub speed_error_saturated: bool,
    /// `|p_sens − p*_k|` exceeded `max_zmp_error` and was saturated.
    pub zmp_error_saturated: bool,
    /// The cycle hit `max_iterations` before line 17 broke the loop.
    pub iteration_limited: bool,
    /// Eq 12 would have commanded a ZMP outside the range set by
    /// [`SqdTracker::set_zmp_command_range`]; `p_cmd` was held at its edge.
    pub zmp_command_limited: bool,
}

impl TrackerFlags {
    /// `true` when any flag is set.
    pub fn any(&self) -> bool {
        self.speed_sensor_invalid
            || self.zmp_sensor_invalid
            || self.speed_error_saturated
            || self.zmp_error_saturated
            || self.iteration_limited
            || self.zmp_command_limited
    }
}

/// What one cycle of Algorithm 1 did (returned by [`SqdTracker::step`]).
/// `Default` is the all-zero status of no cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackerStatus {
    /// Cycle number `n` (0 on the first cycle).
    pub cycle: u64,
    /// `t_now = n · T` (s).
    pub t: f64,
    /// Current node `k` after the cycle (`N` once finished).
    pub k: usize,
    /// Hip position of node `k`, `x_k = dx · k` (m).
    pub x: f64,
    /// Interpolation parameter `h` of eq 13, in `[0, 1]` (0 once finished).
    pub h: f64,
    /// Loop passes executed in this cycle (the breaking one included; 0 once
    /// finished).
    pub iterations: usize,
    /// Node time `t_k` (s).
    pub node_time: f64,
    /// Node speed `v_k` (m/s).
    pub speed: f64,
    /// Node ZMP `p_k` of eq 8 in the last pass (m); `p*_N` once finished.
    /// (After a cycle stopped by the iteration cap, the last pass is the one
    /// from `k − 1` to `k`, and so are `next_speed` and `node_dt`.)
    pub zmp: f64,
    /// Tentative `v_{k+1}` of line 15 (m/s); `v_N` once finished.
    pub next_speed: f64,
    /// `Δt = dx / v_k` of line 14 (s) in the last pass; 0 once finished.
    pub node_dt: f64,
    /// `v_cmd` of eq 11 in the last pass (m/s); `v*_N` once finished.
    pub v_cmd: f64,
    /// `p_cmd` of eq 12 in the last pass (m); `p*_N` once finished.
    pub p_cmd: f64,
    /// `true` once `k` has reached `N`.
    pub finished: bool,
    /// Degraded modes of this cycle.
    pub flags: TrackerFlags,
}

/// The persistent state of Algorithm 1 between cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerState {
    /// Number of cycles already run (the next cycle is number `cycles`).
    pub cycles: u64,
    /// Current node `k`.
    pub k: usize,
    /// Node time `t_k` (s).
    pub node_time: f64,
    /// Node speed `v_k` (m/s), `>= eps`.
    pub speed: f64,
    /// Interpolation parameter `h` of the last cycle, in `[0, 1]`.
    pub h: f64,
    /// `true` once `k` has reached `N`.
    pub finished: bool,
}

/// Algorithm 1 with the feedback of eqs 11–12, one control cycle per
/// [`step`](Self::step). Holds the model, the settings and the state
/// `(k, t_k, v_k)`, not the pattern: the spatial pattern (`v*`, `p*`, `q*`) is
/// passed to each call as slices of `N + 1` nodes, so the tracker owns nothing
/// and allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SqdTracker {
    sqd: Sqd,
    settings: TrackerSettings,
    intervals: usize,
    state: TrackerState,
    zmp_command_range: Option<[f64; 2]>,
}

/// Which way one cycle's loop ended.
enum LoopEnd {
    /// Line 17 broke the loop with this pass (and its `v_cmd`, `p_cmd`).
    Break(NodeStep, (f64, f64)),
    /// `k` reached `N`.
    Finished,
    /// `max_iterations` passes ran without a break; this was the last one.
    Limited(NodeStep, (f64, f64)),
}

impl SqdTracker {
    /// Validates the pattern and builds a tracker before its first cycle.
    ///
    /// - `sqd`: the SQD model (dx, com_height, beta, eps, g);
    /// - `settings`: control cycle and gains, checked by
    ///   [`TrackerSettings::validate`];
    /// - `v_star`: reference speed `v*_k` (m/s), length `N + 1`, `N >= 1`,
    ///   `> 0` and in [`SPEED_RANGE`];
    /// - `p_star`: reference ZMP `p*_k` (m), length `N + 1`, in [`POSITION_RANGE`].
    pub fn new(
        sqd: Sqd,
        settings: TrackerSettings,
        v_star: &[f64],
        p_star: &[f64],
    ) -> Result<Self, Error> {
        settings.validate()?;
        if v_star.len() < 2 {
            return Err(Error::TooFewNodes {
                name: "v_star",
                min: 2,
                got: v_star.len(),
            });
        }
        Error::check_len("p_star", v_star.len(), p_star.len())?;
        Error::check_all_in("v_star", v_star, &SPEED_RANGE)?;
        Error::check_all_in("p_star", p_star, &POSITION_RANGE)?;
        if let Some(index) = v_star.iter().position(|&v| v <= 0.0) {
            return Err(Error::OutOfRange {
                name: "v_star",
                value: v_star.get(index).copied().unwrap_or(0.0),
                min: 0.0,
                max: f64::INFINITY,
                bounds: Bounds::Open,
            });
        }
        Ok(Self {
            sqd,
            settings,
            intervals: v_star.len() - 1,
            state: Self::initial_state(&sqd),
            zmp_command_range: None,
        })
    }

    fn initial_state(sqd: &Sqd) -> TrackerState {
        TrackerState {
            cycles: 0,
            k: 0,
            node_time: 0.0,
            speed: sqd.eps(),
            h: 0.0,
            finished: false,
        }
    }

    /// Returns to the state before the first cycle (lines 1–5 run again).
    pub fn reset(&mut self) {
        self.state = Self::initial_state(&self.sqd);
    }

    /// Bounds the ZMP command of eq 12 from the next cycle on: `p_cmd` is
    /// held inside `[lo, hi]` (m) widened to contain `p*_k`, so the feedback
    /// never commands a ZMP beyond the range (the support polygon, say)
    /// while the pattern's own ZMP is never moved; reported as
    /// [`TrackerFlags::zmp_command_limited`]. `None` (the default) is eq 12
    /// as printed. Errors: a bound not finite, or `lo > hi`; the range is
    /// then left unchanged.
    pub fn set_zmp_command_range(&mut self, range: Option<[f64; 2]>) -> Result<(), Error> {
        if let Some([lo, hi]) = range {
            Error::check_range("zmp_command_range.lo", lo, &POSITION_RANGE)?;
            Error::check_range("zmp_command_range.hi", hi, &POSITION_RANGE)?;
            Error::check_at_least("zmp_command_range.hi", hi, lo)?;
        }
        self.zmp_command_range = range;
        Ok(())
    }

    /// The SQD model.
    pub fn sqd(&self) -> &Sqd {
        &self.sqd
    }

    /// The settings.
    pub fn settings(&self) -> &TrackerSettings {
        &self.settings
    }

    /// Number of grid intervals `N` (the pattern has `N + 1` nodes).
    pub fn intervals(&self) -> usize {
        self.intervals
    }

    /// The persistent state after the last cycle (Algorithm 2 starts from it).
    pub fn state(&self) -> &TrackerState {
        &self.state
    }

    /// `t_now = n · T` of the cycle that ran last (s); 0 before the first.
    pub fn time(&self) -> f64 {
        self.state.cycles.saturating_sub(1) as f64 * self.settings.dt
    }

    /// Runs one control cycle of Algorithm 1 with the measured CoM speed
    /// `v_sens` (m/s) and ZMP `p_sens` (m) along the walking direction.
    ///
    /// `v_star` and `p_star` are the pattern given to [`new`](Self::new)
    /// (length `N + 1` each; m/s and m). Any sensor value is accepted (see the
    /// module docs on faults). Errors only for a pattern of the wrong length or
    /// one that became non-finite; the state is then left unchanged.
    pub fn step(
        &mut self,
        v_star: &[f64],
        p_star: &[f64],
        v_sens: f64,
        p_sens: f64,
    ) -> Result<TrackerStatus, Error> {
        let n_nodes = self.intervals + 1;
        Error::check_len("v_star", n_nodes, v_star.len())?;
        Error::check_len("p_star", n_nodes, p_star.len())?;
        let s = self.settings;
        let cycle = self.state.cycles;
        let t_now = cycle as f64 * s.dt;
        let mut flags = TrackerFlags {
            speed_sensor_invalid: !v_sens.is_finite(),
            zmp_sensor_invalid: !p_sens.is_finite(),
            ..TrackerFlags::default()
        };

        if self.state.finished {
            self.state.cycles = cycle.saturating_add(1);
            let (v_end, p_end) = node_pattern(v_star, p_star, self.intervals)?;
            return Ok(self.finished_status(cycle, t_now, 0, v_end, p_end, flags));
        }

        // Work on copies; commit only when the cycle succeeded.
        let mut k = self.state.k;
        let mut t_k = self.state.node_time;
        let mut v_k = self.state.speed;
        // Structural bound: each pass breaks or advances k, and k < N here.
        let bound = (self.intervals - k).min(s.max_iterations);
        let mut iterations = 0usize;
        let end = loop {
            let (v_ref, p_ref) = node_pattern(v_star, p_star, k)?;
            let v_cmd = v_ref
                + s.kv
                    * feedback_error(
                        v_sens,
                        v_ref,
                        s.max_speed_error,
                        &mut flags.speed_error_saturated,
                    );
            let p_cmd = p_ref
                + s.kzmp
                    * feedback_error(
                        p_sens,
                        p_ref,
                        s.max_zmp_error,
                        &mut flags.zmp_error_saturated,
                    );
            let p_cmd = limit_command(
                p_cmd,
                p_ref,
                self.zmp_command_range,
                &mut flags.zmp_command_limited,
            );
            let cmd = (v_cmd, p_cmd);
            let sqd = terminal_ramp::model_at(&self.sqd, k, self.intervals, s.terminal_ramp_nodes);
            let step = sqd.local_step(k, v_k, v_cmd, p_cmd, SpeedFloor::Eps);
            iterations += 1;
            let t_next = t_k + step.dt;
            if !(step.zmp.is_finite() && step.next_speed.is_finite() && t_next.is_finite()) {
                return Err(Error::NonFinite {
                    name: "sqd step (pattern out of range)",
                    index: k,
                });
            }
            if t_next >= t_now {
                break LoopEnd::Break(step, cmd);
            }
            if k + 1 >= self.intervals {
                k = self.intervals;
                t_k = t_next;
                v_k = step.next_speed;
                break LoopEnd::Finished;
            }
            if iterations >= bound {
                // The pass computed node k + 1 and t_{k+1} < t_now: keep it, so
                // that a cap of m passes still advances m nodes.
                k += 1;
                t_k = t_next;
                v_k = step.next_speed;
                break LoopEnd::Limited(step, cmd);
            }
            k += 1;
            t_k = t_next;
            v_k = step.next_speed;
        };

        self.state.cycles = cycle.saturating_add(1);
        self.state.k = k;
        self.state.node_time = t_k;
        self.state.speed = v_k;
        let (step, cmd, h) = match end {
            LoopEnd::Finished => {
                self.state.finished = true;
                self.state.h = 0.0;
                let (v_end, p_end) = node_pattern(v_star, p_star, self.intervals)?;
                return Ok(self.finished_status(cycle, t_now, iterations, v_end, p_end, flags));
            }
            LoopEnd::Break(step, cmd) => (step, cmd, ((t_now - t_k) / step.dt).clamp(0.0, 1.0)),
            LoopEnd::Limited(step, cmd) => {
                flags.iteration_limited = true;
                (step, cmd, 0.0)
            }
        };
        self.state.h = h;
        Ok(TrackerStatus {
            cycle,
            t: t_now,
            k,
            x: self.sqd.position(k),
            h,
            iterations,
            node_time: t_k,
            speed: v_k,
            zmp: step.zmp,
            next_speed: step.next_speed,
            node_dt: step.dt,
            v_cmd: cmd.0,
            p_cmd: cmd.1,
            finished: false,
            flags,
        })
    }

    fn finished_status(
        &self,
        cycle: u64,
        t_now: f64,
        iterations: usize,
        v_end: f64,
        p_end: f64,
        flags: TrackerFlags,
    ) -> TrackerStatus {
        TrackerStatus {
            cycle,
            t: t_now,
            k: self.intervals,
            x: self.sqd.position(self.intervals),
            h: 0.0,
            iterations,
            node_time: self.state.node_time,
            speed: self.state.speed,
            zmp: p_end,
            next_speed: self.state.speed,
            node_dt: 0.0,
            v_cmd: v_end,
            p_cmd: p_end,
            finished: true,
            flags,
        }
    }

    /// Line 24 for any per-node table: `out = (1 − h) row_k + h row_{k+1}`
    /// with the state of the last cycle (`row_N` once finished, and before the
    /// first cycle `row_0`).
    ///
    /// - `name`: the table's name, used in errors;
    /// - `table`: `(N + 1) × width` values, row-major (row `k` is node `k`),
    ///   e.g. the joint angles `q*_k` (rad);
    /// - `width`: values per node, `>= 1`;
    /// - `out`: `width` values, written only on success.
    ///
    /// Errors: wrong lengths, or a non-finite value in the two rows read.
    pub fn interpolate(
        &self,
        name: &'static str,
        table: &[f64],
        width: usize,
        out: &mut [f64],
    ) -> Result<(), Error> {
        if width == 0 {
            return Err(Error::OutOfRange {
                name: "width",
                value: 0.0,
                min: 1.0,
                max: f64::INFINITY,
                bounds: Bounds::Closed,
            });
        }
        let n_nodes = self.intervals + 1;
        let expected = n_nodes.checked_mul(width).ok_or(Error::OutOfRange {
            name: "width",
            value: width as f64,
            min: 1.0,
            max: (usize::MAX / n_nodes) as f64,
            bounds: Bounds::Closed,
        })?;
        Error::check_len(name, expected, table.len())?;
        Error::check_len("out", width, out.len())?;
        let k = self.state.k.min(self.intervals);
        let k1 = (k + 1).min(self.intervals);
        let h = self.state.h;
        let row = |i: usize| table.get(i * width..(i + 1) * width).unwrap_or(&[]);
        let (a, b) = (row(k), row(k1));
        for (j, (&qa, &qb)) in a.iter().zip(b).enumerate() {
            if !qa.is_finite() {
                return Err(Error::NonFinite {
                    name,
                    index: k * width + j,
                });
            }
            if !qb.is_finite() {
                return Err(Error::NonFinite {
                    name,
                    index: k1 * width + j,
                });
            }
        }
        for (o, (&qa, &qb)) in out.iter_mut().zip(a.iter().zip(b)) {
            *o = (1.0 - h) * qa + h * qb;
        }
        Ok(())
    }
}

/// `(v*_k, p*_k)`, finite and `v*_k > 0` (the pattern was validated by `new`;
/// a caller that swaps in other slices of the right length gets an error, not
/// NaN).
fn node_pattern(v_star: &[f64], p_star: &[f64], k: usize) -> Result<(f64, f64), Error> {
    let v = v_star.get(k).copied().unwrap_or(f64::NAN);
    let p = p_star.get(k).copied().unwrap_or(f64::NAN);
    if !v.is_finite() {
        return Err(Error::NonFinite {
            name: "v_star",
            index: k,
        });
    }
    if v <= 0.0 {
        return Err(Error::OutOfRange {
            name: "v_star",
            value: v,
            min: 0.0,
            max: f64::INFINITY,
            bounds: Bounds::Open,
        });
    }
    if !p.is_finite() {
        return Err(Error::NonFinite {
            name: "p_star",
            index: k,
        });
    }
    Ok((v, p))
}

/// `p_cmd` held inside `range` widened to contain the pattern's `p_ref`: the
/// feedback may not command a ZMP beyond the range, and the pattern's own
/// ZMP is never moved.
fn limit_command(p_cmd: f64, p_ref: f64, range: Option<[f64; 2]>, limited: &mut bool) -> f64 {
    let Some([lo, hi]) = range else {
        return p_cmd;
    };
    let (lo, hi) = (lo.min(p_ref), hi.max(p_ref));
    if p_cmd < lo || p_cmd > hi {
        *limited = true;
    }
    p_cmd.clamp(lo, hi)
}

/// The feedback error `sensed − reference` of eqs 11–12: 0 for a non-finite
/// reading, saturated at `±bound` (setting `saturated`) otherwise.
fn feedback_error(sensed: f64, reference: f64, bound: f64, saturated: &mut bool) -> f64 {
    if !sensed.is_finite() {
        return 0.0;
    }
    let e = sensed - reference;
    if e > bound || e < -bound {
        *saturated = true;
    }
    e.clamp(-bound, bound)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;

    /// A model whose numbers are all dyadic, so that a pattern with the ZMP
    /// under the hip keeps the speed exactly at `eps` and every node time is
    /// exact: dx = 2⁻¹⁰ m, eps = 2⁻³ m/s (Δt = 2⁻⁷ s per node), ω² = 8,
    /// and T = 2.5 node times.
    fn dyadic() -> (Sqd, TrackerSettings, f64) {
        let dx = 1.0 / 1024.0;
        let sqd = Sqd::new(dx, 1.0, 1.0, 0.125, 8.0).unwrap();
        let node_dt = dx / 0.125;
        let settings = TrackerSettings {
            dt: 2.5 * node_dt,
            ..TrackerSettings::default()
        };
        (sqd, settings, node_dt)
    }

    /// `v* = eps`, `p*_k = x_k`: eq 8 gives `p_k = x_k`, so `v_k = eps` forever.
    fn still_pattern(sqd: &Sqd, n: usize) -> ([f64; 64], [f64; 64]) {
        let mut v = [0.0; 64];
        let mut p = [0.0; 64];
        for k in 0..=n {
            v[k] = sqd.eps();
            p[k] = sqd.position(k);
        }
        (v, p)
    }

    /// A ZMP offset fed back through eq 12 makes Algorithm 1 end a braking
    /// pattern too fast; the terminal ramp hands the last nodes to the speed
    /// command, so the speed error at the last node vanishes.
    #[test]
    fn the_terminal_ramp_removes_the_speed_error_at_the_last_node() {
        const N: usize = 600;
        let sqd = Sqd::new(0.001, 0.86, 1.0, 0.005, 9.81).unwrap();
        // 0.3 m/s, braking linearly to eps over the last 200 nodes, with the
        // ZMP under the hip (no acceleration at full weight).
        let v: std::vec::Vec<f64> = (0..=N)
            .map(|k| {
                if k + 200 < N {
                    0.3
                } else {
                    0.005 + 0.295 * (N - k) as f64 / 200.0
                }
            })
            .collect();
        let p: std::vec::Vec<f64> = (0..=N).map(|k| sqd.position(k)).collect();
        let final_error = |ramp: usize| {
            let settings = TrackerSettings {
                kzmp: -1.5,
                terminal_ramp_nodes: ramp,
                ..TrackerSettings::default()
            };
            let mut trk = SqdTracker::new(sqd, settings, &v, &p).unwrap();
            let mut last_speed = f64::NAN;
            // Bounded: about 6 s of cycles.
            for _ in 0..100_000 {
                let k = trk.state().k;
                // The measured ZMP 1 cm ahead of the pattern's: eq 12 moves
                // the command 1.5 cm behind the hip, and at full weight the
                // local optimisation follows it and accelerates.
                let st = trk.step(&v, &p, v[k], p[k] + 0.01).unwrap();
                if st.finished {
                    break;
                }
                last_speed = trk.state().speed;
            }
            assert!(trk.state().finished);
            // v_{N-1} against its command v*_{N-2} (eq 8 at node k targets
            // v_cmd_k for v_{k+1}, DESIGN.md §3 item 5).
            (last_speed - v[N - 2]).abs()
        };
        let without = final_error(0);
        let with = final_error(100);
        assert!(without > 0.02, "without the ramp: {without}");
        assert!(with < 1e-3, "with the ramp: {with}");
    }

    #[test]
    fn constant_speed_case_matches_the_hand_count() {
        let (sqd, settings, node_dt) = dyadic();
        let n = 20;
        let (v, p) = still_pattern(&sqd, n);
        let (v, p) = (&v[..=n], &p[..=n]);
        // q*_k = [k, -2k], so line 24 gives [k + h, -2(k + h)].
        let mut q_star = [0.0; 42];
        for k in 0..=n {
            q_star[2 * k] = k as f64;
            q_star[2 * k + 1] = -2.0 * k as f64;
        }
        let mut trk = SqdTracker::new(sqd, settings, v, p).unwrap();
        let mut q = [0.0; 2];
        let mut k_prev = 0usize;
        for cycle in 0..14u64 {
            // By hand: t_now = 2.5 n node times; node k+1 is at (k+1) node
            // times, so the loop breaks at the first k with k + 1 >= 2.5 n
            // (line 17 uses >=), i.e. k = ceil(2.5 n) − 1, and
            // h = 2.5 n − k. The walk ends when N < 2.5 n.
            let tau = 2.5 * cycle as f64;
            let st = trk.step(v, p, 0.3, 0.1).unwrap();
            assert_eq!(st.cycle, cycle);
            assert_eq!(st.t, cycle as f64 * settings.dt);
            trk.interpolate("q_star", &q_star, 2, &mut q).unwrap();
            if (n as f64) < tau {
                assert!(st.finished, "cycle {cycle}");
                assert_eq!(st.k, n);
                assert_eq!(st.h, 0.0);
                let expected = n.saturating_sub(k_prev);
                assert_eq!(st.iterations, expected, "cycle {cycle}");
                assert_eq!(q, [n as f64, -2.0 * n as f64]);
                k_prev = n;
                continue;
            }
            let k = if cycle == 0 {
                0
            } else {
                libm::ceil(tau) as usize - 1
            };
            let h = tau - k as f64;
            assert_eq!(st.k, k, "cycle {cycle}");
            assert_eq!(st.h, h, "cycle {cycle}");
            assert_eq!(st.iterations, k - k_prev + 1, "cycle {cycle}");
            assert_eq!(st.speed, sqd.eps());
            assert_eq!(st.zmp, sqd.position(k));
            assert_eq!(st.node_time, k as f64 * node_dt);
            assert_eq!(q, [k as f64 + h, -2.0 * (k as f64 + h)]);
            assert!(!st.finished && !st.flags.any());
            k_prev = k;
        }
        // Cycle 2 lands exactly on node 5's time: `>=` breaks at k = 4, h = 1.
        trk.reset();
        for _ in 0..3 {
            trk.step(v, p, 0.0, 0.0).unwrap();
        }
        assert_eq!((trk.state().k, trk.state().h), (4, 1.0));
    }

    #[test]
    fn first_cycle_has_h_zero_and_eps_speed() {
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let v = [0.3; 11];
        let p = [0.0; 11];
        let mut trk = SqdTracker::new(sqd, TrackerSettings::default(), &v, &p).unwrap();
        let st = trk.step(&v, &p, 0.0, 0.0).unwrap();
        assert_eq!((st.k, st.h, st.iterations, st.t), (0, 0.0, 1, 0.0));
        assert_eq!(st.speed, 0.005);
        // Lines 8–16 of that pass, evaluated independently.
        let x = 0.0;
        let c = 0.001 / 0.005 * (9.81 / 0.8);
        let p0 = (0.0 - (-c) * ((c * x + 0.005) - 0.3)) / (1.0 + c * c);
        assert!((st.zmp - p0).abs() < 1e-15);
        let v1 = 0.005 + (9.81 / 0.8) * (x - p0) * (0.001 / 0.005);
        assert!((st.next_speed - libm::fmax(v1, 0.005)).abs() < 1e-15);
    }

    #[test]
    fn feedback_enters_as_eqs_11_and_12() {
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let v = [0.2; 101];
        let p: [f64; 101] = core::array::from_fn(|k| 0.001 * k as f64 - 0.01);
        let settings = TrackerSettings {
            kv: -0.03,
            kzmp: -1.5,
            ..TrackerSettings::default()
        };
        let mut trk = SqdTracker::new(sqd, settings, &v, &p).unwrap();
        for n in 0..30 {
            let (vs, ps) = (0.1 + 0.01 * n as f64, -0.01 * n as f64);
            let st = trk.step(&v, &p, vs, ps).unwrap();
            let k = st.k;
            assert!(!st.flags.any());
            assert!((st.v_cmd - (v[k] - 0.03 * (vs - v[k]))).abs() < 1e-15);
            assert!((st.p_cmd - (p[k] - 1.5 * (ps - p[k]))).abs() < 1e-15);
            let expected = sqd.local_step(k, st.speed, st.v_cmd, st.p_cmd, SpeedFloor::Eps);
            assert_eq!(st.zmp, expected.zmp);
            assert_eq!(st.next_speed, expected.next_speed);
            assert!((0.0..=1.0).contains(&st.h));
        }
    }

    /// Fig. 4 commands: three 0.5 m steps, D = 1.5 m, dx = 1 mm (DESIGN §3
    /// items 2–3), with v_max = 0.5 m/s.
    fn fig4_commands() -> ([f64; 1501], [f64; 1501]) {
        let p = core::array::from_fn(|k| 0.5 * libm::floor((k as f64 + 250.0) / 500.0));
        let v = core::array::from_fn(|k| {
            let (eps, vmax) = (0.005, 0.5);
            let ramp = if k <= 250 {
                k as f64 / 250.0
            } else if k >= 1250 {
                (1500 - k) as f64 / 250.0
            } else {
                1.0
            };
            eps + (vmax - eps) * ramp
        });
        (v, p)
    }

    #[test]
    fn without_feedback_the_nodes_follow_the_offline_local_optimisation() {
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let (v_cmd, p_cmd) = fig4_commands();
        // Offline forward pass of eqs 8 and 6 (Fig. 4, bold lines).
        let mut speeds = [0.0; 1501];
        let mut times = [0.0; 1501];
        speeds[0] = 0.005;
        for k in 0..1500 {
            let s = sqd.local_step(k, speeds[k], v_cmd[k], p_cmd[k], SpeedFloor::Eps);
            speeds[k + 1] = s.next_speed;
            times[k + 1] = times[k] + s.dt;
        }
        let mut trk = SqdTracker::new(sqd, TrackerSettings::default(), &v_cmd, &p_cmd).unwrap();
        let mut k_prev = 0;
        let mut max_iterations = 0;
        let mut cycles = 0u64;
        loop {
            let st = trk.step(&v_cmd, &p_cmd, 0.7, 0.3).unwrap();
            cycles += 1;
            if st.finished {
                assert_eq!(st.iterations, 1500 - k_prev);
                break;
            }
            assert_eq!(st.speed, speeds[st.k]);
            assert_eq!(st.node_time, times[st.k]);
            // Eq 14: t_k <= t_now <= t_{k+1} (t_k < t_now after the first cycle).
            assert!(times[st.k] <= st.t && st.t <= times[st.k + 1]);
            assert_eq!(st.iterations, st.k - k_prev + 1);
            // Nodes crossed in one cycle are bounded by the speed: at most
            // ceil(v_max T / dx) + 1 passes.
            let vmax = speeds[k_prev..=st.k + 1]
                .iter()
                .fold(0.0f64, |a, &b| a.max(b));
            assert!(st.iterations as f64 <= libm::ceil(vmax * 0.002 / 0.001) + 1.0);
            max_iterations = max_iterations.max(st.iterations);
            k_prev = st.k;
        }
        // The walk took as long as the offline node times say (to one cycle).
        assert!((cycles as f64 - 1.0) * 0.002 > times[1500]);
        assert!((cycles as f64 - 2.0) * 0.002 <= times[1500]);
        // Fig. 6 at this speed: v ≈ 0.5 m/s is one node per 2 ms cycle.
        assert!((2..=3).contains(&max_iterations), "{max_iterations}");
    }

    /// The ZMP command range: without feedback (`p_sens = p*`) a range
    /// changes nothing, even one that excludes `p*` (the pattern's ZMP is
    /// never moved); with a feedback that pushes `p_cmd` out of the range,
    /// the nodes follow eq 8 with `p_cmd` on the range's edge. Bad ranges are
    /// errors that keep the last one.
    #[test]
    fn the_zmp_command_range_bounds_only_the_feedback() {
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let (v_cmd, p_cmd) = fig4_commands();
        let settings = TrackerSettings {
            kzmp: -1.5,
            ..TrackerSettings::default()
        };
        let mut free = SqdTracker::new(sqd, settings, &v_cmd, &p_cmd).unwrap();
        let mut ranged = free;
        ranged.set_zmp_command_range(Some([0.2, 0.3])).unwrap();
        for _ in 0..200 {
            let p_sens = p_cmd[free.state().k];
            let a = free.step(&v_cmd, &p_cmd, 0.1, p_sens).unwrap();
            let b = ranged.step(&v_cmd, &p_cmd, 0.1, p_sens).unwrap();
            assert_eq!(a, b);
            assert!(!b.flags.zmp_command_limited);
        }
        // A measured ZMP 5 cm behind p* = 0 makes eq 12 command 7.5 cm; the
        // range [-0.02, 0.02] holds it at 2 cm.
        let mut trk = SqdTracker::new(sqd, settings, &v_cmd, &p_cmd).unwrap();
        trk.set_zmp_command_range(Some([-0.02, 0.02])).unwrap();
        for _ in 0..20 {
            let st = trk.step(&v_cmd, &p_cmd, 0.1, -0.05).unwrap();
            assert!(st.flags.zmp_command_limited);
            assert_eq!(st.p_cmd, 0.02);
            // The node step of the breaking pass is eq 8/6 with that command.
            let step = sqd.local_step(st.k, st.speed, st.v_cmd, 0.02, SpeedFloor::Eps);
            assert_eq!((st.zmp, st.next_speed), (step.zmp, step.next_speed));
        }
        for range in [[0.1, 0.0], [f64::NAN, 0.0], [0.0, 2e6]] {
            assert!(trk.set_zmp_command_range(Some(range)).is_err());
        }
        assert!(
            trk.step(&v_cmd, &p_cmd, 0.1, -0.05)
                .unwrap()
                .flags
                .zmp_command_limited
        );
        trk.set_zmp_command_range(None).unwrap();
        assert!(
            !trk.step(&v_cmd, &p_cmd, 0.1, -0.05)
                .unwrap()
                .flags
                .zmp_command_limited
        );
    }

    #[test]
    fn finished_walk_holds_the_last_pose_with_zero_iterations() {
        let (sqd, settings, _) = dyadic();
        let n = 4;
        let (v, p) = still_pattern(&sqd, n);
        let (v, p) = (&v[..=n], &p[..=n]);
        let q_star: [f64; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];
        let mut trk = SqdTracker::new(sqd, settings, v, p).unwrap();
        let mut q = [f64::NAN];
        let mut finished_at = None;
        for cycle in 0..10 {
            let st = trk.step(v, p, f64::NAN, f64::INFINITY).unwrap();
            trk.interpolate("q_star", &q_star, 1, &mut q).unwrap();
            if st.finished {
                finished_at.get_or_insert(cycle);
                assert_eq!((st.k, st.h), (n, 0.0));
                assert_eq!(q, [4.0]);
                if Some(cycle) != finished_at {
                    assert_eq!(st.iterations, 0);
                }
            }
        }
        // N = 4 < 2.5 n first at n = 2.
        assert_eq!(finished_at, Some(2));
    }

    #[test]
    fn bad_sensor_values_drop_the_feedback_for_the_cycle() {
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let (v, p) = fig4_commands();
        let gains = TrackerSettings {
            kv: -0.03,
            kzmp: -1.5,
            ..TrackerSettings::default()
        };
        let mut with = SqdTracker::new(sqd, gains, &v, &p).unwrap();
        let mut without = SqdTracker::new(sqd, TrackerSettings::default(), &v, &p).unwrap();
        for _ in 0..500 {
            let a = with.step(&v, &p, f64::NAN, f64::NEG_INFINITY).unwrap();
            let b = without.step(&v, &p, 0.0, 0.0).unwrap();
            assert!(a.flags.speed_sensor_invalid && a.flags.zmp_sensor_invalid);
            assert_eq!((a.k, a.h, a.speed, a.zmp), (b.k, b.h, b.speed, b.zmp));
        }
        // A huge but finite ZMP is saturated at max_zmp_error.
        let st = with.step(&v, &p, 0.3, 1e300).unwrap();
        assert!(st.flags.zmp_error_saturated && !st.flags.zmp_sensor_invalid);
        assert!((st.p_cmd - (p[st.k] - 1.5 * 0.5)).abs() < 1e-12);
        assert!(st.zmp.is_finite() && st.next_speed.is_finite());
    }

    /// The dyadic model with the iteration cap `cap`, and its still pattern
    /// of 20 intervals (`v*`, `p*`).
    fn capped(cap: usize) -> (Sqd, TrackerSettings, std::vec::Vec<f64>, std::vec::Vec<f64>) {
        let (sqd, mut settings, _) = dyadic();
        settings.max_iterations = cap;
        let n = 20;
        let (v, p) = still_pattern(&sqd, n);
        (sqd, settings, v[..=n].to_vec(), p[..=n].to_vec())
    }

    #[test]
    fn the_iteration_cap_keeps_every_computed_node_and_lags() {
        let (sqd, settings, v, p) = capped(2);
        let (v, p) = (&v[..], &p[..]);
        let mut trk = SqdTracker::new(sqd, settings, v, p).unwrap();
        let uncapped = TrackerSettings {
            max_iterations: usize::MAX,
            ..settings
        };
        let mut free = SqdTracker::new(sqd, uncapped, v, p).unwrap();
        trk.step(v, p, 0.0, 0.0).unwrap();
        free.step(v, p, 0.0, 0.0).unwrap();
        // Cycle 1 needs 3 passes (see the hand count): the cap stops after
        // two, at k = 2, with t_2 and v_2 exactly those of the free tracker's
        // passes (the same arithmetic).
        let st = trk.step(v, p, 0.0, 0.0).unwrap();
        assert!(st.flags.iteration_limited);
        assert_eq!((st.k, st.h, st.iterations), (2, 0.0, 2));
        let free_st = free.step(v, p, 0.0, 0.0).unwrap();
        assert_eq!((free_st.k, free_st.iterations), (2, 3));
        assert!(!free_st.flags.iteration_limited);
        assert_eq!((st.node_time, st.speed), (free_st.node_time, free_st.speed));
    }

    #[test]
    fn a_cap_of_one_pass_still_walks_to_the_end() {
        let (sqd, settings, v, p) = capped(1);
        let n = v.len() - 1;
        let (v, p) = (&v[..], &p[..]);
        let mut trk = SqdTracker::new(sqd, settings, v, p).unwrap();
        let mut last_k = 0;
        let mut cycles = 0;
        while !trk.state().finished {
            let st = trk.step(v, p, 0.0, 0.0).unwrap();
            // One pass per cycle: k advances by at most one node.
            assert!(st.iterations <= 1 && st.k <= last_k + 1, "{st:?}");
            last_k = st.k;
            cycles += 1;
            assert!(cycles <= 10 * n, "stalled at k = {}", st.k);
        }
        assert_eq!(last_k, n);
    }

    #[test]
    fn invalid_patterns_and_settings_are_named() {
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let s = TrackerSettings::default();
        assert!(matches!(
            SqdTracker::new(sqd, s, &[0.1], &[0.0]),
            Err(Error::TooFewNodes { name: "v_star", .. })
        ));
        assert!(matches!(
            SqdTracker::new(sqd, s, &[0.1, 0.1], &[0.0]),
            Err(Error::LengthMismatch { name: "p_star", .. })
        ));
        assert!(matches!(
            SqdTracker::new(sqd, s, &[0.1, 0.0], &[0.0, 0.0]),
            Err(Error::OutOfRange { name: "v_star", .. })
        ));
        assert!(matches!(
            SqdTracker::new(sqd, s, &[0.1, 0.1], &[0.0, f64::NAN]),
            Err(Error::NonFinite {
                name: "p_star",
                index: 1
            })
        ));
        let bad = TrackerSettings { kv: f64::NAN, ..s };
        assert!(matches!(
            SqdTracker::new(sqd, bad, &[0.1, 0.1], &[0.0, 0.0]),
            Err(Error::NonFinite { name: "kv", .. })
        ));
        let bad = TrackerSettings { dt: 0.0, ..s };
        assert!(matches!(
            SqdTracker::new(sqd, bad, &[0.1, 0.1], &[0.0, 0.0]),
            Err(Error::OutOfRange { name: "dt", .. })
        ));
        let mut trk = SqdTracker::new(sqd, s, &[0.1, 0.1], &[0.0, 0.0]).unwrap();
        assert!(matches!(
            trk.step(&[0.1], &[0.0], 0.0, 0.0),
            Err(Error::LengthMismatch { name: "v_star", .. })
        ));
        // A swapped-in non-finite pattern is an error and leaves the state alone.
        let before = *trk.state();
        assert!(trk.step(&[f64::NAN, 0.1], &[0.0, 0.0], 0.0, 0.0).is_err());
        assert_eq!(*trk.state(), before);
        let mut out = [0.0; 2];
        assert!(matches!(
            trk.interpolate("q_star", &[0.0; 3], 2, &mut out),
            Err(Error::LengthMismatch { name: "q_star", .. })
        ));
        assert!(matches!(
            trk.interpolate("q_star", &[0.0, f64::NAN, 0.0, 0.0], 2, &mut out),
            Err(Error::NonFinite {
                name: "q_star",
                index: 1
            })
        ));
    }

    fn sensor() -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => -2.0..2.0f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(0.0),
            1 => prop::num::f64::NORMAL,
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn any_sensor_stream_keeps_the_invariants(
            v in prop::collection::vec(0.005..1.5f64, 2..80),
            p_seed in prop::collection::vec(-0.5..2.0f64, 80),
            kv in -2.0..2.0f64,
            kzmp in -3.0..3.0f64,
            sensors in prop::collection::vec((sensor(), sensor()), 1..400),
        ) {
            let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
            let p = &p_seed[..v.len()];
            let n = v.len() - 1;
            let settings = TrackerSettings { kv, kzmp, ..TrackerSettings::default() };
            let mut trk = SqdTracker::new(sqd, settings, &v, p).unwrap();
            let q_star: std::vec::Vec<f64> = (0..=n).map(|k| k as f64).collect();
            let mut q = [0.0];
            let mut k_prev = 0;
            for &(vs, ps) in &sensors {
                let st = trk.step(&v, p, vs, ps).unwrap();
                prop_assert!((0.0..=1.0).contains(&st.h));
                prop_assert!(st.k >= k_prev && st.k <= n);
                prop_assert!(st.iterations <= n - k_prev);
                prop_assert!(st.finished || st.iterations >= 1);
                prop_assert!(st.speed.is_finite() && st.speed >= 0.005);
                prop_assert!(st.zmp.is_finite() && st.next_speed.is_finite());
                prop_assert!(st.node_time <= st.t);
                trk.interpolate("q_star", &q_star, 1, &mut q).unwrap();
                prop_assert!(q[0].is_finite() && q[0] >= st.k as f64 && q[0] <= (st.k + 1) as f64);
                k_prev = st.k;
            }
        }
    }
}
