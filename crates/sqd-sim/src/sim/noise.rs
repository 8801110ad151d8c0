//! A small seeded Gaussian generator for sensor noise (SplitMix64 + Box–Muller).
//!
//! Deterministic for a given seed on every platform (integer arithmetic and
//! `f64::ln`/`sqrt`/`cos`), so the same seed gives the same noisy sensors.

/// SplitMix64 (Steele, Lea, Flood 2014) with a Box–Muller Gaussian.
#[derive(Clone, Debug)]
pub(crate) struct Gaussian {
    state: u64,
    spare: Option<f64>,
}

impl Gaussian {
    pub(crate) fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A zero-mean Gaussian sample with standard deviation `std` (0 → exactly 0, no draw).
    pub(crate) fn sample(&mut self, std: f64) -> f64 {
        if std == 0.0 {
            return 0.0;
        }
        if let Some(s) = self.spare.take() {
            return s * std;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        self.spare = Some(r * a.sin());
        r * a.cos() * std
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_match_a_standard_gaussian() {
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.sample(2.0)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard error of the mean is 2/sqrt(n) ≈ 0.0045; of the variance ≈ 4*sqrt(2/n) ≈ 0.013.
        assert!(mean.abs() < 0.02, "mean {mean}");
        assert!((var - 4.0).abs() < 0.06, "var {var}");
        let mut h = Gaussian::new(7);
        assert_eq!(h.sample(2.0), xs[0]);
    }
}
