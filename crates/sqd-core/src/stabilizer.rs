//! The ZMP stabilizer: LIPM tracking by state feedback on the CoM and ZMP
//! errors, realised on a position-controlled robot with stretched knees by a
//! horizontal CoM shift (through the leg IK) and ankle damping control.
//!
//! The paper only says its stabilizer "can overcome the mechanical singularity
//! at double support with fully stretched knees" and defers it to a later
//! paper. Ours follows the published designs of the same group:
//!
//! - S. Kajita et al., "Biped walking stabilization based on linear inverted
//!   pendulum tracking", IROS 2010 (the design model and the pole placement
//!   below, and the foot damping control);
//! - S. Kajita et al., "Position-Based Lateral Balance Control for
//!   Knee-Stretched Biped Robot", Humanoids 2019 (an added CoM acceleration as
//!   the input of a position-controlled robot whose knees cannot absorb
//!   corrections).
//!
//! # Design model (per horizontal axis; x sagittal, y lateral)
//!
//! Errors are measured minus reference: `Δc` CoM position, `Δċ` CoM velocity,
//! `Δp` ZMP (all m or m/s). The robot is a LIPM (eq 3) whose ZMP follows its
//! command `u` (the ZMP modification, m) with the lag `T_p` of the ZMP control:
//!
//! ```text
//! Δc̈ = ω² (Δc − Δp),        Δṗ = (u − Δp) / T_p,        ω² = g / z      (S1)
//! ```
//!
//! and the control law is a state feedback (Kajita 2010, eq 9 there):
//!
//! ```text
//! u = k₁ Δc + k₂ Δċ + k₃ Δp                                               (S2)
//! ```
//!
//! The closed loop of S1–S2 has the characteristic polynomial
//! `λ³ + a₂λ² + a₁λ + a₀` with `a₂ = (1 − k₃)/T_p`, `a₁ = ω²k₂/T_p − ω²`,
//! `a₀ = ω²(k₁ + k₃ − 1)/T_p`. Placing its roots at `−π₁, −π₂, −π₃` (rad/s)
//! gives the gains in closed form (`σ₁ = Σπᵢ`, `σ₂ = Σπᵢπⱼ`, `σ₃ = π₁π₂π₃`):
//!
//! ```text
//! k₃ = 1 − T_p σ₁,   k₂ = T_p (σ₂ + ω²) / ω²,   k₁ = T_p σ₃ / ω² + 1 − k₃     (S3)
//! ```
//!
//! **Default poles and why.** `π₁ = ω` keeps the LIPM's own stable mode (the
//! CoM converging onto the divergent component of motion), `π₂ = 4 rad/s`
//! makes the divergent component `Δξ = Δc + Δċ/ω` decay with a 0.25 s time
//! constant — about half a step, fast enough to absorb a landing error within
//! the step, slow enough that the ZMP modification of a 1 cm CoM error stays
//! a few cm —, and `π₃ = 20 rad/s` is the ZMP loop, at the rate `1/T_p` of
//! the modelled ZMP lag (`T_p = 0.05 s`) and twice the rate `k_p / D = 10/s`
//! of the ankle damping loop that realises it (the built-in robot's ankle
//! pitch servo `k_p = 3e4 N·m/rad` in the walk, `D = 3000 N·m·s/rad`; see
//! [`StabilizerSettings::ankle_damping_pitch`]).
//! With `z = 0.86 m` this gives `k ≈ (2.55, 0.76, −0.37)`.
//!
//! `u` is clamped so that `p_ref + u` stays inside the support polygon shrunk
//! by [`StabilizerSettings::zmp_margin`]; clamping is reported.
//!
//! # Realisation on a position-controlled robot with stretched knees
//!
//! The support knee is stretched, so no correction may come from it. The
//! ZMP modification `u` is realised by two position inputs:
//!
//! 1. **CoM shift (hip/ankle through the leg IK).** The ZMP of a LIPM moves by
//!    `u` when the CoM accelerates by `−ω² u` (eq 3 at a fixed CoM), so
//!    (Kajita 2019) the commanded CoM offset `δ` integrates the added CoM
//!    acceleration
//!
//!    ```text
//!    δ̈ = −ω² u − δ / T_δ² − 2 δ̇ / T_δ                                        (S4)
//!    ```
//!
//!    (the last two terms are a critically damped return to the pattern with
//!    time constant `T_δ`, so that a constant model error does not make `δ`
//!    drift). `δ` is clamped to `±max_com_offset`. The caller shifts the
//!    pelvis horizontally by `δ` and re-solves the legs so the feet stay put;
//!    with stiff joints the measured CoM moves with it, which closes S2.
//! 2. **Ankle damping control** (Kajita 2010, "foot damping control"). Each
//!    loaded foot's ankle pitch and roll get offsets that move its centre of
//!    pressure (CoP) by the ZMP correction still missing,
//!    `e = p_ref + u − p_meas`:
//!
//!    ```text
//!    Δθ̇_pitch = +F_z e_x / D_p − Δθ_pitch / T_c                             (S5)
//!    Δθ̇_roll  = −F_z e_y / D_r − Δθ_roll  / T_c
//!    ```
//!
//!    (toe down, positive pitch, moves the CoP forward; positive roll lifts the
//!    +y edge and moves it to −y.) `F_z e` is the moment error at the ankle,
//!    `D` a damping (N·m·s/rad), and the leak `T_c` returns an unloaded
//!    (swing) foot to the pattern's angle before landing. Shifting every
//!    loaded foot's CoP by the same `e` shifts the total ZMP by `e`, so the
//!    same law serves single and double support. It also makes the foot
//!    comply with the ground at heel-strike.
//!
//! The fraction of `u` taken by the CoM shift is
//! [`StabilizerSettings::com_share`]; the ankles see the full residual error
//! `e` either way.
//!
//! In the heel/toe double supports the two stretched legs would share the
//! load by chance (the singularity the paper mentions). The third part of the
//! stabilizer, Kajita 2010's foot force difference control, shares it as the
//! modified ZMP `p_ref + u` says, through the one loaded knee the merge lets
//! bend: [`crate::foot_force_control`], run by the controller after this
//! module.
//!
//! # Bound on the work per cycle
//! Constant: two axes × (S2, S4) and two feet × (S5); no loops over data.

use crate::sensor_reading::plausible;
use crate::{Bounds, Error};

/// Settings of [`Stabilizer`]. `Default` gives the values documented on each
/// field (see the module docs for why).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilizerSettings {
    /// CoM height `z` of the LIPM (m), `> 0`. Default 0.86.
    pub com_height: f64,
    /// Gravity `g` (m/s²), `> 0`. Default 9.81.
    pub g: f64,
    /// Control cycle `T` (s), `> 0`. Default 0.002.
    pub dt: f64,
    /// ZMP control lag `T_p` of the design model S1 (s), `> 0`. Default 0.05.
    pub zmp_lag: f64,
    /// Closed-loop pole `π₁` of S1–S2 (rad/s, placed at `−π₁`), `> 0`;
    /// `None` for `π₁ = ω`, the LIPM's own stable mode. Default `None`.
    pub lipm_pole: Option<f64>,
    /// Pole `π₂` (rad/s), `> 0`: the decay rate of the divergent component of
    /// motion. Default 4.0.
    pub dcm_pole: f64,
    /// Pole `π₃` (rad/s), `> 0`: the ZMP loop. Default 20.0.
    pub zmp_pole: f64,
    /// Fraction of the ZMP modification realised by the CoM shift (S4), in
    /// `[0, 1]`. Default 0: the ankles realise all of it (S5). Measured on
    /// the built-in robot (stiff servos, kp 3e4; `crates/sqd-sim/tests/walk.rs`):
    /// with 1 the walk falls in the first step (the pelvis shift excites the
    /// stiff body's pitch and roll), with 0 it walks, with 0.2 it walks but
    /// keeps the ZMP inside less often.
    pub com_share: f64,
    /// Return time constant `T_δ` of the CoM offset (s), `> 0`. Default 1.0.
    pub com_return_time: f64,
    /// Limit of the CoM offset `|δ|` per axis (m), `> 0`. Default 0.03.
    pub max_com_offset: f64,
    /// Ankle damping `D_p` (pitch) of S5 (N·m·s/rad), `> 0`. Default 3000.
    /// Why: with a stiff ankle servo `k_p` on rigid ground the CoP moves by
    /// `k_p Δθ / F_z` per ankle offset, so S5 closes a loop of rate
    /// `k_p / D` around the body's lightly damped rocking on its ankles;
    /// `D = 300` (100/s with `k_p = 3e4`) chatters the soles heel to toe
    /// from the first cycle and the robot falls, 2000–5000 walk (measured).
    pub ankle_damping_pitch: f64,
    /// Ankle damping `D_r` (roll) of S5 (N·m·s/rad), `> 0`. Default 3000
    /// (as the pitch).
    pub ankle_damping_roll: f64,
    /// Leak time constant `T_c` of S5 (s), `> 0`. Default 0.2.
    pub ankle_return_time: f64,
    /// Limit of each ankle offset (rad), `> 0`. Default 0.1.
    pub max_ankle_offset: f64,
    /// Vertical force above which a foot counts as loaded (N), `>= 0`.
    /// Default 30.
    pub contact_force: f64,
    /// Margin kept between the modified ZMP and the support polygon edge (m),
    /// `>= 0`. Default 0.01.
    pub zmp_margin: f64,
}

impl Default for StabilizerSettings {
    fn default() -> Self {
        Self {
            com_height: 0.86,
            g: 9.81,
            dt: 0.002,
            zmp_lag: 0.05,
            lipm_pole: None,
            dcm_pole: 4.0,
            zmp_pole: 20.0,
            com_share: 0.0,
            com_return_time: 1.0,
            max_com_offset: 0.03,
            ankle_damping_pitch: 3000.0,
            ankle_damping_roll: 3000.0,
            ankle_return_time: 0.2,
            max_ankle_offset: 0.1,
            contact_force: 30.0,
            zmp_margin: 0.01,
        }
    }
}

/// `[lo + margin, hi − margin]`, or the interval's centre (twice) when it is
/// narrower than two margins: a support range kept `margin` (m) inside its
/// edges.
pub fn shrunk_range(lo: f64, hi: f64, margin: f64) -> [f64; 2] {
    let mid = 0.5 * (lo + hi);
    [(lo + margin).min(mid), (hi - margin).max(mid)]
}

impl StabilizerSettings {
    /// Checks every field against the range documented on it.
    pub fn validate(&self) -> Result<(), Error> {
        Error::check_positive("com_height", self.com_height)?;
        Error::check_positive("g", self.g)?;
        Error::check_positive("dt", self.dt)?;
        Error::check_positive("zmp_lag", self.zmp_lag)?;
        if let Some(p) = self.lipm_pole {
            Error::check_positive("lipm_pole", p)?;
        }
        Error::check_positive("dcm_pole", self.dcm_pole)?;
        Error::check_positive("zmp_pole", self.zmp_pole)?;
        Error::check_at_least("com_share", self.com_share, 0.0)?;
        if self.com_share > 1.0 {
            return Err(Error::OutOfRange {
                name: "com_share",
                value: self.com_share,
                min: 0.0,
                max: 1.0,
                bounds: Bounds::Closed,
            });
        }
        Error::check_positive("com_return_time", self.com_return_time)?;
        Error::check_positive("max_com_offset", self.max_com_offset)?;
        Error::check_positive("ankle_damping_pitch", self.ankle_damping_pitch)?;
        Error::check_positive("ankle_damping_roll", self.ankle_damping_roll)?;
        Error::check_positive("ankle_return_time", self.ankle_return_time)?;
        Error::check_positive("max_ankle_offset", self.max_ankle_offset)?;
        Error::check_at_least("contact_force", self.contact_force, 0.0)?;
        Error::check_at_least("zmp_margin", self.zmp_margin, 0.0)?;
        Ok(())
    }

    /// `ω = sqrt(g / z)` (rad/s).
    pub fn omega(&self) -> f64 {
        libm::sqrt(self.g / self.com_height)
    }

    /// The gains `[k₁, k₂, k₃]` of S2 by the pole placement S3
    /// (k₁ dimensionless, k₂ in s, k₃ dimensionless).
    pub fn gains(&self) -> [f64; 3] {
        let w2 = self.g / self.com_height;
        let p1 = self.lipm_pole.unwrap_or_else(|| libm::sqrt(w2));
        let (p2, p3) = (self.dcm_pole, self.zmp_pole);
        let s1 = p1 + p2 + p3;
        let s2 = p1 * p2 + p2 * p3 + p1 * p3;
        let s3 = p1 * p2 * p3;
        let tp = self.zmp_lag;
        let k3 = 1.0 - tp * s1;
        let k2 = tp * (s2 + w2) / w2;
        let k1 = tp * s3 / w2 + 1.0 - k3;
        [k1, k2, k3]
    }
}

/// Measurements and references of one cycle, in the world frame (x forward,
/// y left, z up), all finite for the stabilizer to act (see
/// [`Stabilizer::step`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StabilizerInput {
    /// Reference CoM `[x, y]` of the pattern (m).
    pub com_ref: [f64; 2],
    /// Reference CoM velocity `[ẋ, ẏ]` (m/s).
    pub com_velocity_ref: [f64; 2],
    /// Reference ZMP `[x, y]` (m).
    pub zmp_ref: [f64; 2],
    /// Measured CoM `[x, y]` (m).
    pub com: [f64; 2],
    /// Measured CoM velocity `[ẋ, ẏ]` (m/s).
    pub com_velocity: [f64; 2],
    /// Measured ZMP `[x, y]` (m).
    pub zmp: [f64; 2],
    /// Measured vertical force of the left and right foot (N).
    pub foot_force: [f64; 2],
    /// Support polygon as an axis-aligned box `[x_min, x_max, y_min, y_max]`
    /// (m), `min <= max` (the union of the loaded soles; straight walking).
    pub support: [f64; 4],
}

/// Corrections of one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StabilizerOutput {
    /// ZMP modification `u` of S2 per axis (m), after clamping.
    pub zmp_offset: [f64; 2],
    /// Modified ZMP `p_ref + u` (m).
    pub zmp_desired: [f64; 2],
    /// Commanded CoM offset `δ` of S4 per axis (m): shift the pelvis by it.
    pub com_offset: [f64; 2],
    /// Ankle offsets `[pitch, roll]` of the left foot (rad), added to the
    /// pattern's ankle joints.
    pub ankle_left: [f64; 2],
    /// Ankle offsets `[pitch, roll]` of the right foot (rad).
    pub ankle_right: [f64; 2],
    /// `u` was clamped to keep the ZMP inside the support polygon.
    pub zmp_saturated: bool,
    /// `δ` hit `max_com_offset`.
    pub com_saturated: bool,
    /// An ankle offset hit `max_ankle_offset`.
    pub ankle_saturated: bool,
    /// A measurement was not [`plausible`]: the
    /// feedback was skipped this cycle (the corrections decay towards zero).
    pub sensor_invalid: bool,
}

/// Per-axis state of S4.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct ComState {
    offset: f64,
    rate: f64,
}

/// The stabilizer of the module docs. Holds the gains and the integrator
/// states (CoM offsets and ankle offsets); allocation-free, constant work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stabilizer {
    settings: StabilizerSettings,
    gains: [f64; 3],
    omega2: f64,
    com: [ComState; 2],
    /// `[left, right] × [pitch, roll]` (rad).
    ankle: [[f64; 2]; 2],
}

impl Stabilizer {
    /// Validates the settings and computes the gains (S3).
    pub fn new(settings: StabilizerSettings) -> Result<Self, Error> {
        settings.validate()?;
        let gains = settings.gains();
        Error::check_all_finite("stabilizer gains", &gains)?;
        Ok(Self {
            settings,
            gains,
            omega2: settings.g / settings.com_height,
            com: [ComState::default(); 2],
            ankle: [[0.0; 2]; 2],
        })
    }

    /// The settings.
    pub fn settings(&self) -> &StabilizerSettings {
        &self.settings
    }

    /// The gains `[k₁, k₂, k₃]` of S2.
    pub fn gains(&self) -> [f64; 3] {
        self.gains
    }

    /// Clears the integrator states.
    pub fn reset(&mut self) {
        self.com = [ComState::default(); 2];
        self.ankle = [[0.0; 2]; 2];
    }

    /// The ZMP modification of S2 for one axis, before clamping (m).
    pub fn zmp_modification(&self, com_error: f64, velocity_error: f64, zmp_error: f64) -> f64 {
        let [k1, k2, k3] = self.gains;
        k1 * com_error + k2 * velocity_error + k3 * zmp_error
    }

    /// One control cycle: S2 per axis, clamped into the support polygon, then
    /// S4 and S5 integrated over `T` (semi-implicit Euler). Any input is
    /// accepted; a non-finite measurement or reference skips the feedback
    /// (the states only decay) and is reported.
    pub fn step(&mut self, input: &StabilizerInput, out: &mut StabilizerOutput) {
        let s = self.settings;
        let dt = s.dt;
        let all = [
            input.com_ref,
            input.com_velocity_ref,
            input.zmp_ref,
            input.com,
            input.com_velocity,
            input.zmp,
            input.foot_force,
        ];
        let finite = all.iter().flatten().all(|v| plausible(*v))
            && input.support.iter().all(|v| plausible(*v))
            && input.support[0] <= input.support[1]
            && input.support[2] <= input.support[3];
        *out = StabilizerOutput {
            sensor_invalid: !finite,
            ..StabilizerOutput::default()
        };
        let mut residual = [0.0; 2];
        for (axis, res) in residual.iter_mut().enumerate() {
            let (lo, hi) = (input.support[2 * axis], input.support[2 * axis + 1]);
            let u = if finite {
                let raw = self.zmp_modification(
                    input.com[axis] - input.com_ref[axis],
                    input.com_velocity[axis] - input.com_velocity_ref[axis],
                    input.zmp[axis] - input.zmp_ref[axis],
                );
                // Keep p_ref + u inside the support shrunk by the margin.
                let [a, b] = shrunk_range(lo, hi, s.zmp_margin);
                let target = (input.zmp_ref[axis] + raw).clamp(a, b);
                if target != input.zmp_ref[axis] + raw {
                    out.zmp_saturated = true;
                }
                target - input.zmp_ref[axis]
            } else {
                0.0
            };
            out.zmp_offset[axis] = u;
            out.zmp_desired[axis] = input.zmp_ref[axis] + u;
            if finite {
                *res = out.zmp_desired[axis] - input.zmp[axis];
            }
            // S4: added CoM acceleration with a critically damped return.
            let c = &mut self.com[axis];
            let tr = s.com_return_time;
            let acc = -self.omega2 * s.com_share * u - c.offset / (tr * tr) - 2.0 * c.rate / tr;
            c.rate += acc * dt;
            c.offset += c.rate * dt;
            if !(c.offset.is_finite() && c.rate.is_finite()) {
                // Unreachable with plausible inputs and validated settings;
                // kept so that no state can ever latch a NaN.
                *c = Default::default();
                out.sensor_invalid = true;
            }
            if c.offset.abs() > s.max_com_offset {
                c.offset = c.offset.clamp(-s.max_com_offset, s.max_com_offset);
                c.rate = 0.0;
                out.com_saturated = true;
            }
            out.com_offset[axis] = c.offset;
        }
        // S5 for each foot: [pitch from e_x, roll from e_y].
        let damping = [s.ankle_damping_pitch, -s.ankle_damping_roll];
        for (foot, angles) in self.ankle.iter_mut().enumerate() {
            let fz = input.foot_force[foot];
            let loaded = finite && fz > s.contact_force;
            for (j, angle) in angles.iter_mut().enumerate() {
                let drive = if loaded {
                    fz * residual[j] / damping[j]
                } else {
                    0.0
                };
                *angle += (drive - *angle / s.ankle_return_time) * dt;
                if !angle.is_finite() {
                    *angle = 0.0;
                    out.sensor_invalid = true;
                }
                if angle.abs() > s.max_ankle_offset {
                    *angle = angle.clamp(-s.max_ankle_offset, s.max_ankle_offset);
                    out.ankle_saturated = true;
                }
            }
        }
        out.ankle_left = self.ankle[0];
        out.ankle_right = self.ankle[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact zero-order-hold discretisation of S1 over `T` by a fine Euler
    /// sum of the matrix exponential series (independent of the controller
    /// code): returns `(Φ, Γ)` for the state `[Δc, Δċ, Δp]` and input `u`.
    fn discretise(w2: f64, tp: f64, t: f64) -> ([[f64; 3]; 3], [f64; 3]) {
        let a = [[0.0, 1.0, 0.0], [w2, 0.0, -w2], [0.0, 0.0, -1.0 / tp]];
        let b = [0.0, 0.0, 1.0 / tp];
        // Φ = exp(A T) and Γ = ∫ exp(A s) ds b by the Taylor series.
        let mut phi = [[0.0; 3]; 3];
        let mut term = [[0.0; 3]; 3];
        let mut integral = [[0.0; 3]; 3];
        for i in 0..3 {
            phi[i][i] = 1.0;
            term[i][i] = 1.0;
            integral[i][i] = t;
        }
        let mut iterm = term;
        for n in 1..30 {
            let mut next = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    for l in 0..3 {
                        next[i][j] += term[i][l] * a[l][j];
                    }
                    next[i][j] *= t / n as f64;
                }
            }
            term = next;
            let mut inext = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    for l in 0..3 {
                        inext[i][j] += iterm[i][l] * a[l][j];
                    }
                    inext[i][j] *= t / (n + 1) as f64;
                }
            }
            iterm = inext;
            for i in 0..3 {
                for j in 0..3 {
                    phi[i][j] += term[i][j];
                    integral[i][j] += iterm[i][j];
                }
            }
        }
        let mut gamma = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                gamma[i] += integral[i][j] * b[j];
            }
        }
        (phi, gamma)
    }

    /// Spectral radius of a 3×3 matrix: the roots of its characteristic
    /// polynomial by a fixed number of Durand–Kerner iterations.
    fn spectral_radius(m: [[f64; 3]; 3]) -> f64 {
        // λ³ − tr λ² + c2 λ − det = 0
        let tr = m[0][0] + m[1][1] + m[2][2];
        let c2 = m[0][0] * m[1][1] - m[0][1] * m[1][0] + m[0][0] * m[2][2] - m[0][2] * m[2][0]
            + m[1][1] * m[2][2]
            - m[1][2] * m[2][1];
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        // Roots of the cubic by a bounded Durand–Kerner iteration on complex numbers.
        let f = |re: f64, im: f64| -> (f64, f64) {
            // z³ − tr z² + c2 z − det
            let (r2, i2) = (re * re - im * im, 2.0 * re * im);
            let (r3, i3) = (r2 * re - i2 * im, r2 * im + i2 * re);
            (r3 - tr * r2 + c2 * re - det, i3 - tr * i2 + c2 * im)
        };
        let mut z = [(0.4, 0.9), (-0.7, 0.3), (0.2, -0.8)];
        for _ in 0..500 {
            for i in 0..3 {
                let (fr, fi) = f(z[i].0, z[i].1);
                let mut den = (1.0, 0.0);
                for j in 0..3 {
                    if i != j {
                        let d = (z[i].0 - z[j].0, z[i].1 - z[j].1);
                        den = (den.0 * d.0 - den.1 * d.1, den.0 * d.1 + den.1 * d.0);
                    }
                }
                let n2 = den.0 * den.0 + den.1 * den.1;
                let q = (
                    (fr * den.0 + fi * den.1) / n2,
                    (fi * den.0 - fr * den.1) / n2,
                );
                z[i] = (z[i].0 - q.0, z[i].1 - q.1);
            }
        }
        z.iter()
            .map(|&(r, i)| libm::sqrt(r * r + i * i))
            .fold(0.0, f64::max)
    }

    #[test]
    fn pole_placement_gives_the_requested_characteristic_polynomial() {
        let s = StabilizerSettings::default();
        let [k1, k2, k3] = s.gains();
        let w2 = s.g / s.com_height;
        let tp = s.zmp_lag;
        // Evaluate det(λI − A_cl) at the requested poles: it must vanish.
        let a = [
            [0.0, 1.0, 0.0],
            [w2, 0.0, -w2],
            [k1 / tp, k2 / tp, (k3 - 1.0) / tp],
        ];
        for lam in [-s.omega(), -s.dcm_pole, -s.zmp_pole] {
            let m = [
                [lam - a[0][0], -a[0][1], -a[0][2]],
                [-a[1][0], lam - a[1][1], -a[1][2]],
                [-a[2][0], -a[2][1], lam - a[2][2]],
            ];
            let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
            // Scale: the polynomial's terms are ~|λ|³ ≈ 8e3 at λ = −20.
            assert!(det.abs() < 1e-9 * 8e3, "det at {lam} = {det}");
        }
        // The documented values at z = 0.86 m, (2.55, 0.76, −0.37): each
        // within half a unit of its last digit, as a rounding must be.
        for (k, doc) in [(k1, 2.55), (k2, 0.76), (k3, -0.37)] {
            assert!((k - doc).abs() <= 0.005, "{k} vs the documented {doc}");
        }
        // π₃ against the rates the docs compare it with: 1/T_p and twice the
        // ankle damping loop's k_p / D with the built-in robot's k_p = 3e4.
        assert_eq!(s.zmp_pole, 1.0 / s.zmp_lag);
        assert_eq!(s.zmp_pole, 2.0 * 3e4 / s.ankle_damping_pitch);
    }

    #[test]
    fn discrete_closed_loop_is_inside_the_unit_circle() {
        for com_height in [0.6, 0.86, 1.0] {
            let s = StabilizerSettings {
                com_height,
                ..StabilizerSettings::default()
            };
            let k = s.gains();
            let (phi, gamma) = discretise(s.g / s.com_height, s.zmp_lag, s.dt);
            let mut cl = phi;
            for i in 0..3 {
                for j in 0..3 {
                    cl[i][j] += gamma[i] * k[j];
                }
            }
            let rho = spectral_radius(cl);
            // Continuous poles map to about exp(−π T): the slowest, π = ω ≥ 3.1
            // rad/s vs the DCM pole 4 rad/s, gives ρ ≈ exp(−3.1 · 0.002) ≈ 0.994.
            // The sampled (zero-order-hold) feedback moves the poles by
            // O((π₃ T)²) relative to the continuous design: 1e-3 is ample.
            let expected = libm::exp(-s.omega().min(s.dcm_pole) * s.dt);
            assert!(rho < 1.0, "rho = {rho}");
            assert!(
                (rho - expected).abs() < 1e-3,
                "rho = {rho}, expected {expected}"
            );
        }
        // Open loop (k = 0) is unstable: the LIPM mode exp(ω T) > 1.
        let s = StabilizerSettings::default();
        let (phi, _) = discretise(s.g / s.com_height, s.zmp_lag, s.dt);
        assert!(spectral_radius(phi) > 1.0);
    }

    /// The design model S1 integrated finely (RK4 at T/20), closed by the
    /// stabilizer's own `zmp_modification` at T: a pushed LIPM returns.
    #[test]
    fn a_pushed_lipm_converges() {
        let s = StabilizerSettings::default();
        let stab = Stabilizer::new(s).unwrap();
        let w2 = s.g / s.com_height;
        // Push: 0.15 m/s, and a 1 cm CoM offset.
        let mut x = [0.01, 0.15, 0.0];
        let deriv = |x: [f64; 3], u: f64| [x[1], w2 * (x[0] - x[2]), (u - x[2]) / s.zmp_lag];
        let mut peak_zmp: f64 = 0.0;
        for _ in 0..1500 {
            let u = stab.zmp_modification(x[0], x[1], x[2]);
            let h = s.dt / 20.0;
            for _ in 0..20 {
                let k1 = deriv(x, u);
                let k2 = deriv(core::array::from_fn(|i| x[i] + 0.5 * h * k1[i]), u);
                let k3 = deriv(core::array::from_fn(|i| x[i] + 0.5 * h * k2[i]), u);
                let k4 = deriv(core::array::from_fn(|i| x[i] + h * k3[i]), u);
                x = core::array::from_fn(|i| {
                    x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                });
            }
            peak_zmp = peak_zmp.max(x[2].abs());
        }
        // After 3 s (12 DCM time constants) the errors are gone; without the
        // stabilizer the CoM would have run away by exp(3ω) ≈ 2e4 times.
        assert!(x.iter().all(|v| v.abs() < 1e-3), "{x:?}");
        // The ZMP excursion stays within a foot's half length.
        assert!(peak_zmp < 0.125, "{peak_zmp}");
    }

    fn standing_input() -> StabilizerInput {
        StabilizerInput {
            foot_force: [300.0, 300.0],
            support: [-0.125, 0.125, -0.15, 0.15],
            ..StabilizerInput::default()
        }
    }

    #[test]
    fn no_error_means_no_correction() {
        let mut stab = Stabilizer::new(StabilizerSettings::default()).unwrap();
        let mut out = StabilizerOutput::default();
        for _ in 0..100 {
            stab.step(&standing_input(), &mut out);
        }
        assert_eq!(out, StabilizerOutput::default());
    }

    #[test]
    fn com_shift_moves_against_a_forward_error() {
        // CoM 2 cm ahead of the reference: u > 0 moves the ZMP forward,
        // which S4 realises by accelerating the CoM offset backwards.
        let mut stab = Stabilizer::new(StabilizerSettings {
            com_share: 1.0,
            ..StabilizerSettings::default()
        })
        .unwrap();
        let mut out = StabilizerOutput::default();
        let mut input = standing_input();
        input.com = [0.02, 0.0];
        input.zmp = [0.0, 0.0];
        for _ in 0..50 {
            stab.step(&input, &mut out);
        }
        assert!(out.zmp_offset[0] > 0.0 && out.com_offset[0] < 0.0);
        assert_eq!(out.zmp_offset[1], 0.0);
        // Ankles: the ZMP is behind the desired one, so toes press down
        // (positive pitch) on both loaded feet.
        assert!(out.ankle_left[0] > 0.0 && out.ankle_right[0] > 0.0);
    }

    /// S5 on a compliant-ground foot (the CoP moves by `K_g` per rad of
    /// ankle offset): the CoP settles where S5's drive balances its leak.
    #[test]
    fn ankle_damping_moves_the_cop_towards_the_desired_one() {
        let s = StabilizerSettings::default();
        let mut stab = Stabilizer::new(s).unwrap();
        let mut out = StabilizerOutput::default();
        let kg = 0.5; // m of CoP per rad: a stiff sole on compliant ground
        let fz = 600.0;
        let mut input = standing_input();
        input.foot_force = [fz, 0.0];
        // Ask for the ZMP 3 cm forward and 2 cm left by a reference shift.
        let r = [0.03, 0.02];
        input.zmp_ref = r;
        for _ in 0..2000 {
            input.zmp = [kg * stab.ankle[0][0], -kg * stab.ankle[0][1]];
            stab.step(&input, &mut out);
        }
        // With Δc = Δċ = 0, S2 gives u = k₃ (p − r), so the residual is
        // e = (1 − k₃)(r − p); S5's fixed point F_z e / D = θ / T_c with
        // p = K_g θ (pitch) and p = −K_g θ (roll) is
        // |θ| = F_z (1 − k₃) r / (D / T_c + F_z (1 − k₃) K_g).
        let g = 1.0 - stab.gains()[2];
        let theta = |r: f64, d: f64| fz * g * r / (d / s.ankle_return_time + fz * g * kg);
        // Converged: the loop's time constant is < 0.2 s, the run is 4 s.
        assert!((out.ankle_left[0] - theta(r[0], s.ankle_damping_pitch)).abs() < 1e-9);
        assert!((out.ankle_left[1] + theta(r[1], s.ankle_damping_roll)).abs() < 1e-9);
        // The CoP moved towards the desired one on both axes.
        assert!(input.zmp[0] > 0.0 && input.zmp[1] > 0.0);
        // The unloaded right foot stays at the pattern's angle.
        assert_eq!(out.ankle_right, [0.0, 0.0]);
    }

    #[test]
    fn wild_inputs_are_clamped_or_skipped() {
        let mut stab = Stabilizer::new(StabilizerSettings {
            com_share: 1.0,
            ..StabilizerSettings::default()
        })
        .unwrap();
        let mut out = StabilizerOutput::default();
        let mut input = standing_input();
        input.com = [5.0, -5.0];
        input.zmp = [1e6, -1e6];
        for _ in 0..5000 {
            stab.step(&input, &mut out);
        }
        assert!(out.zmp_saturated && out.com_saturated && out.ankle_saturated);
        assert!(out.zmp_desired[0] <= 0.125 - 0.01 + 1e-12);
        assert!(out.com_offset.iter().all(|v| v.abs() <= 0.03));
        input.zmp = [f64::NAN, 0.0];
        for _ in 0..5000 {
            stab.step(&input, &mut out);
            assert!(out.sensor_invalid);
        }
        // States decayed towards the pattern while the sensor was invalid.
        assert!(out.com_offset.iter().all(|v| v.abs() < 1e-3));
        assert!(out.ankle_left.iter().all(|v| v.abs() < 1e-3));
        assert_eq!(out.zmp_offset, [0.0, 0.0]);
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = StabilizerSettings {
            zmp_lag: 0.0,
            ..StabilizerSettings::default()
        };
        assert!(matches!(
            Stabilizer::new(bad),
            Err(Error::OutOfRange {
                name: "zmp_lag",
                ..
            })
        ));
        let bad = StabilizerSettings {
            com_share: 1.5,
            ..StabilizerSettings::default()
        };
        assert!(matches!(
            Stabilizer::new(bad),
            Err(Error::OutOfRange {
                name: "com_share",
                ..
            })
        ));
    }
}
