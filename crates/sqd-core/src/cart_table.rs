//! The discrete cart-table model of the lateral CoM (Section III.B, eqs 15–18;
//! Kajita et al. ICRA 2003): state `y_k = [y, ẏ, ÿ]` at `t = kT` (eq 15; m,
//! m/s, m/s²), input the jerk `u_k` (eq 16; m/s³), output the ZMP (eq 18; m):
//!
//! ```text
//! y_{k+1} = A y_k + b u_k,     p_k = c y_k,
//! A = [[1, T, T²/2], [0, 1, T], [0, 0, 1]],   b = [T³/6, T²/2, T],
//! c = [1, 0, −z/g].
//! ```

use nalgebra::{Matrix3, RowVector3, Vector3};

use crate::Error;

/// Relative tolerance of the singular control period `T = √(6 z / g)`, at
/// which the ZMP gain of the jerk `c b = T (T²/6 − z/g)` ([`CartTable::zmp_jerk_gain`])
/// vanishes: [`CartTable::new`] refuses `|T²/6 − z/g| <= 1e-6 · z/g`, i.e. a
/// `T` within about `5e-7` (relative) of `√(6 z / g)` (0.6995 s for
/// `z = 0.8 m`, `g = 9.81 m/s²`). Beyond it `|c b| > 1e-6 · z T / g`: its two
/// terms carry a few ulps of rounding each, so `c b` is known to better than
/// `1e-9` (relative), and the jerk that puts the ZMP on a bound
/// ([`crate::preview::PreviewController::step_within`]) is at most `1e6` times
/// the one for `c b = −z T / g`.
pub const JERK_GAIN_TOLERANCE: f64 = 1e-6;

/// The validated cart-table model: control period `T` and `z/g`. Cheap to copy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartTable {
    dt: f64,
    zc_over_g: f64,
}

impl CartTable {
    /// Builds the model for the control period `dt` (`T`, s, `> 0`), the CoM
    /// height `com_height` (`z`, m, `> 0`) and gravity `g` (m/s², `> 0`).
    ///
    /// Errors: [`Error::NonFinite`] or [`Error::OutOfRange`] naming a bad
    /// parameter (or `com_height / g` if the quotient underflows to 0), and
    /// [`Error::Singular`] naming `dt` when `T` lies within
    /// [`JERK_GAIN_TOLERANCE`] of `√(6 z / g)`, where `c b` (eqs 17–18)
    /// vanishes.
    pub fn new(dt: f64, com_height: f64, g: f64) -> Result<Self, Error> {
        Error::check_positive("dt", dt)?;
        Error::check_positive("com_height", com_height)?;
        Error::check_positive("g", g)?;
        let zc_over_g = com_height / g;
        Error::check_positive("com_height / g", zc_over_g)?;
        // c b = T (T²/6 − z/g): compare the bracket, which does not underflow
        // with T (the factor T > 0 cannot make c b vanish in exact arithmetic).
        let gap = dt * dt / 6.0 - zc_over_g;
        if libm::fabs(gap) <= JERK_GAIN_TOLERANCE * zc_over_g {
            return Err(Error::Singular {
                name: "dt",
                value: dt,
                singular: libm::sqrt(6.0 * zc_over_g),
                what: "the ZMP gain of the jerk c·b = T³/6 − z T / g (eqs 17–18)",
            });
        }
        Ok(Self { dt, zc_over_g })
    }

    /// Control period `T` (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// `z / g` (s²), the ZMP offset of the acceleration in eq 18.
    pub fn zc_over_g(&self) -> f64 {
        self.zc_over_g
    }

    /// `A` of eq 17.
    pub fn a(&self) -> Matrix3<f64> {
        let t = self.dt;
        Matrix3::new(1.0, t, t * t / 2.0, 0.0, 1.0, t, 0.0, 0.0, 1.0)
    }

    /// `b` of eq 17.
    pub fn b(&self) -> Vector3<f64> {
        let t = self.dt;
        Vector3::new(t * t * t / 6.0, t * t / 2.0, t)
    }

    /// `c` of eq 18.
    pub fn c(&self) -> RowVector3<f64> {
        RowVector3::new(1.0, 0.0, -self.zc_over_g)
    }

    /// `c b = T³/6 − (z/g) T` (eqs 17–18; m of ZMP per m/s³ of jerk, i.e.
    /// s³): how much one cycle of jerk `u` moves the ZMP of the next state,
    /// `c y_{k+1} = c A y_k + c b u_k`. Never zero ([`CartTable::new`] refuses
    /// the `T` near `√(6 z / g)` where it vanishes); negative for
    /// `T < √(6 z / g)`, as for every practical control period.
    pub fn zmp_jerk_gain(&self) -> f64 {
        let t = self.dt;
        t * t * t / 6.0 - self.zc_over_g * t
    }

    /// ZMP `p = c y = y − (z/g) ÿ` of state `y` (`[m, m/s, m/s²]`), eq 18, m.
    pub fn zmp(&self, y: &[f64; 3]) -> f64 {
        y[0] - self.zc_over_g * y[2]
    }

    /// `A y + b u` (eq 17) for state `y` (`[m, m/s, m/s²]`) and jerk `u` (m/s³).
    pub fn next_state(&self, y: &[f64; 3], u: f64) -> [f64; 3] {
        let t = self.dt;
        let (t2, t3) = (t * t / 2.0, t * t * t / 6.0);
        [
            y[0] + t * y[1] + t2 * y[2] + t3 * u,
            y[1] + t * y[2] + t2 * u,
            y[2] + t * u,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_jerk_reproduces_the_cubic() {
        // y(t) = y0 + v0 t + a0 t²/2 + u t³/6 exactly (polynomial, no truncation error).
        let m = CartTable::new(0.01, 0.8, 9.81).unwrap();
        let (y0, v0, a0, u) = (0.1, -0.2, 0.5, 3.0);
        let mut y = [y0, v0, a0];
        for _ in 0..100 {
            y = m.next_state(&y, u);
        }
        let t: f64 = 1.0;
        let exact = y0 + v0 * t + a0 * t * t / 2.0 + u * t.powi(3) / 6.0;
        assert!((y[0] - exact).abs() < 1e-12, "{} vs {exact}", y[0]);
        assert!((y[2] - (a0 + u * t)).abs() < 1e-12);
        // The matrix form agrees with the scalar update.
        let yv = m.a() * Vector3::new(y0, v0, a0) + m.b() * u;
        let ys = m.next_state(&[y0, v0, a0], u);
        assert!((yv - Vector3::from(ys)).amax() < 1e-15);
        assert!((m.c() * Vector3::new(y0, v0, a0))[(0, 0)] - m.zmp(&[y0, v0, a0]) == 0.0);
    }

    #[test]
    fn the_period_where_the_jerk_cannot_move_the_zmp_is_refused() {
        // T² = 6 z / g makes c b = T³/6 − z T / g exactly 0 (z = 1, g = 6, T = 1).
        assert_eq!(
            CartTable::new(1.0, 1.0, 6.0),
            Err(Error::Singular {
                name: "dt",
                value: 1.0,
                singular: 1.0,
                what: "the ZMP gain of the jerk c·b = T³/6 − z T / g (eqs 17–18)",
            })
        );
        // Rounded versions of it with g = 9.81 (T ≈ 0.6995 s for z = 0.8 m),
        // within the documented 1e-6 on T²/6 − z/g, i.e. ~5e-7 relative in T.
        let singular = libm::sqrt(6.0 * 0.8 / 9.81);
        for rel in [0.0, 1e-12, -3e-7, 4e-7] {
            assert!(
                matches!(
                    CartTable::new(singular * (1.0 + rel), 0.8, 9.81),
                    Err(Error::Singular { name: "dt", .. })
                ),
                "{rel}"
            );
        }
        // Outside the band the model is accepted and c b is what its
        // definition gives, with the sign of T²/6 − z/g.
        for (t, sign) in [
            (singular * (1.0 - 1e-6), -1.0),
            (singular * 1.01, 1.0),
            (0.002, -1.0),
        ] {
            let m = CartTable::new(t, 0.8, 9.81).unwrap();
            let cb = m.zmp_jerk_gain();
            assert!(cb * sign > 0.0, "T = {t}: c b = {cb}");
            let exact = t * (t * t / 6.0 - 0.8 / 9.81);
            assert!(libm::fabs(cb - exact) <= 1e-9 * libm::fabs(exact));
            assert_eq!(cb, m.zmp(&m.next_state(&[0.0; 3], 1.0)));
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        assert!(matches!(
            CartTable::new(0.0, 0.8, 9.81),
            Err(Error::OutOfRange { name: "dt", .. })
        ));
        assert!(matches!(
            CartTable::new(0.002, f64::NAN, 9.81),
            Err(Error::NonFinite {
                name: "com_height",
                ..
            })
        ));
    }
}
