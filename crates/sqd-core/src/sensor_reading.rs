//! The one plausibility test of every sensor reading the controller feeds
//! back: a reading is used only when it is finite and of a magnitude a robot
//! can produce. A finite 1e300, say, would overflow a feedback to
//! `inf − inf = NaN` and latch it into an integrator.

/// Largest magnitude of a reading taken as a measurement (SI units: m, m/s,
/// N); beyond it the reading is a sensor fault, not a state.
pub const PLAUSIBLE_READING: f64 = 1e6;

/// `true` when `v` is finite and `|v| <= `[`PLAUSIBLE_READING`].
pub fn plausible(v: f64) -> bool {
    v.is_finite() && v.abs() <= PLAUSIBLE_READING
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_readings_up_to_the_bound_are_plausible() {
        for v in [0.0, -0.0, 1.5, -PLAUSIBLE_READING, PLAUSIBLE_READING] {
            assert!(plausible(v), "{v}");
        }
        for v in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, 1.0000001e6] {
            assert!(!plausible(v), "{v}");
        }
    }
}
