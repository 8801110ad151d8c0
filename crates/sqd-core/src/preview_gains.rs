//! Gains of the ZMP preview servo (Section III.B, eqs 19–20), computed as in
//! Kajita et al. ICRA 2003 after Katayama et al. 1985 (DESIGN.md §3 item 9).
//!
//! The cart-table model ([`CartTable`], eqs 17–18) is augmented with the ZMP
//! error `e_k = c y_k − p_ref,k` and written in increments `Δy_k = y_k − y_{k−1}`,
//! `Δu_k = u_k − u_{k−1}`:
//!
//! ```text
//! [e; Δy]_{k+1} = Ã [e; Δy]_k + b̃ Δu_k − Ĩ Δp_ref,k+1,
//! Ã = [[1, cA], [0, A]],  b̃ = [cb; b],  Ĩ = [1, 0, 0, 0]ᵀ,
//! J = Σ Qe e_k² + R Δu_k²,  i.e. Q = diag(Qe, 0, 0, 0).
//! ```
//!
//! With `P` the stabilising solution of the DARE of `(Ã, b̃, Q, R)` ([`solve_dare`]),
//! `S = R + b̃ᵀ P b̃` and `Ã_c = Ã − b̃ [G_I, G_x]`:
//!
//! ```text
//! [G_I, G_x] = S⁻¹ b̃ᵀ P Ã,                          (G_x has 3 entries)
//! G_p(j)     = −S⁻¹ b̃ᵀ (Ã_cᵀ)^(j−1) P Ĩ,   j = 1..L,  (so G_p(1) = −G_I)
//! u_k = −G_I Σ_{i<=k} e_i − G_x y_k − Σ_{j=1..L} G_p(j) p_ref,k+j.
//! ```
//!
//! In the paper's symbols (eq 19): `K = G_x`, `K_s = −G_I`, `g_j = −G_p(j)`.
//! The preview length is `L = floor(T_prev / T + 1e-9)` (DESIGN.md §3 item 8).

use nalgebra::{Matrix1, Matrix4, Vector4};

use crate::cart_table::CartTable;
use crate::dare::{solve_dare, DareSettings};
use crate::Error;

/// Default control period `T` (s).
pub const DEFAULT_DT: f64 = 0.002;
/// Default preview horizon `T_prev` (s), as in the paper.
pub const DEFAULT_HORIZON: f64 = 1.6;
/// Default ZMP-error weight `Qe`.
pub const DEFAULT_QE: f64 = 1.0;
/// Default jerk-increment weight `R`.
pub const DEFAULT_R: f64 = 1e-6;

/// Parameters of the preview servo. Build with [`PreviewParams::new`], which
/// fills the defaults, then override fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewParams {
    /// CoM height `z` of the cart-table model (m), `> 0`. No default.
    pub com_height: f64,
    /// Control period `T` (s), `> 0`. Default [`DEFAULT_DT`] = 0.002.
    pub dt: f64,
    /// Preview horizon `T_prev` (s), `>= 0`. Default [`DEFAULT_HORIZON`] = 1.6.
    pub horizon: f64,
    /// Weight `Qe` of the squared ZMP error (1/m²), `> 0`. Default 1.
    pub qe: f64,
    /// Weight `R` of the squared jerk increment (s⁶/m²), `> 0`. Default 1e-6.
    pub r: f64,
    /// Gravity `g` (m/s²), `> 0`. Default 9.81.
    pub g: f64,
}

impl PreviewParams {
    /// The defaults for a CoM at `com_height` (m).
    pub fn new(com_height: f64) -> Self {
        Self {
            com_height,
            dt: DEFAULT_DT,
            horizon: DEFAULT_HORIZON,
            qe: DEFAULT_QE,
            r: DEFAULT_R,
            g: crate::sqd::DEFAULT_GRAVITY,
        }
    }
}

/// Preview length `L = floor(T_prev / T + 1e-9)` (DESIGN.md §3 item 8; the
/// `1e-9` keeps `1.6 / 0.002` at 800) for `horizon` `T_prev >= 0` (s) and
/// `dt` `T > 0` (s). Errors: non-finite or out-of-range inputs, or
/// `L > u32::MAX`.
pub fn preview_len(dt: f64, horizon: f64) -> Result<usize, Error> {
    crate::sqd::whole_steps(("horizon", horizon), ("dt", dt), "horizon / dt")
}

/// The scalar gains of the preview servo; the preview gains `G_p(1..=L)` are in
/// the caller's buffer filled by [`preview_gains`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewGains {
    /// The cart-table model the gains were computed for.
    pub cart: CartTable,
    /// Integral gain `G_I` on `Σ e_i` (1/(m s³)·m = 1/s³); `K_s = −G_I`.
    pub gi: f64,
    /// State gain `G_x` on `[y, ẏ, ÿ]` (1/s³, 1/s², 1/s); the paper's `K`.
    pub gx: [f64; 3],
    /// Stabilising solution `P` of the DARE of the augmented system (4 × 4).
    pub p: Matrix4<f64>,
    /// Preview length `L` (number of entries of `G_p`).
    pub len: usize,
    /// Doubling iterations of the DARE solver.
    pub dare_iterations: usize,
    /// Relative residual of `P` in the DARE.
    pub dare_residual: f64,
}

/// Computes `G_I`, `G_x`, `P` (returned) and `G_p(j)`, `j = 1..L`, written to
/// `gp[j − 1]` (`gp` must have length `L = preview_len(dt, horizon)`; units
/// 1/(m s³)·m = 1/s³ per metre of previewed ZMP).
///
/// Errors: invalid parameters (`com_height`, `dt`, `g`, `horizon`, `qe`, `r`
/// not finite or out of range), [`Error::LengthMismatch`] for `gp`, and the
/// DARE errors of [`solve_dare`] ([`Error::NoStabilizingSolution`],
/// [`Error::RiccatiNoConvergence`]).
///
/// Work: the DARE (about 13 doubling steps of 4 × 4 algebra) plus `L`
/// multiplications by the 4 × 4 matrix `Ã_cᵀ`; no allocation.
pub fn preview_gains(params: &PreviewParams, gp: &mut [f64]) -> Result<PreviewGains, Error> {
    let cart = CartTable::new(params.dt, params.com_height, params.g)?;
    let len = preview_len(params.dt, params.horizon)?;
    Error::check_positive("qe", params.qe)?;
    Error::check_positive("r", params.r)?;
    Error::check_len("gp", len, gp.len())?;

    let (a, b, c) = (cart.a(), cart.b(), cart.c());
    let ca = c * a;
    let cb = (c * b)[(0, 0)];
    let mut at = Matrix4::zeros();
    at[(0, 0)] = 1.0;
    at.fixed_view_mut::<1, 3>(0, 1).copy_from(&ca);
    at.fixed_view_mut::<3, 3>(1, 1).copy_from(&a);
    let bt = Vector4::new(cb, b[0], b[1], b[2]);
    // The gains depend on R / Qe only (scaling Q and R by α scales P by α), so
    // the DARE is solved for Q = diag(1, 0, 0, 0), R / Qe and P scaled back:
    // the solver then sees the same conditioning whatever the units of Qe.
    let r = params.r / params.qe;
    Error::check_positive("r / qe", r)?;
    let q = Matrix4::from_diagonal(&Vector4::new(1.0, 0.0, 0.0, 0.0));
    let sol = solve_dare(&at, &bt, &q, &Matrix1::new(r), &DareSettings::default())?;

    let p = sol.x;
    let k = sol.gain;
    let s = r + (bt.transpose() * p * bt)[(0, 0)];
    let ac_t = (at - bt * k).transpose();
    let mut x: Vector4<f64> = p.column(0).into_owned();
    for g in gp.iter_mut() {
        *g = -bt.dot(&x) / s;
        x = ac_t * x;
    }
    let p = p * params.qe;
    Error::check_all_finite("p", p.as_slice())?;
    Ok(PreviewGains {
        cart,
        gi: k[(0, 0)],
        gx: [k[(0, 1)], k[(0, 2)], k[(0, 3)]],
        p,
        len,
        dare_iterations: sol.iterations,
        dare_residual: sol.residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preview_length_follows_the_design_rounding() {
        assert_eq!(preview_len(0.002, 1.6), Ok(800));
        assert_eq!(preview_len(0.005, 1.6), Ok(320));
        assert_eq!(preview_len(0.01, 1.6), Ok(160));
        assert_eq!(preview_len(0.002, 0.0), Ok(0));
        assert!(matches!(
            preview_len(0.002, -1.0),
            Err(Error::OutOfRange {
                name: "horizon",
                ..
            })
        ));
        assert!(matches!(
            preview_len(1e-300, 1e10),
            Err(Error::OutOfRange {
                name: "horizon / dt",
                ..
            })
        ));
    }

    #[test]
    fn first_preview_gain_is_minus_the_integral_gain() {
        // G_p(1) = −S⁻¹ b̃ᵀ P Ĩ and G_I = S⁻¹ b̃ᵀ P Ã Ĩ with Ã Ĩ = Ĩ.
        let mut gp = [0.0; 800];
        let g = preview_gains(&PreviewParams::new(0.8), &mut gp).unwrap();
        assert!((gp[0] + g.gi).abs() <= 1e-12 * g.gi.abs());
        // The preview gains decay (Ã_c is stable) and all have the sign of −G_I
        // for the first few dozen samples (Kajita 2003, Fig. 6).
        assert!(gp[799].abs() < 0.02 * gp[0].abs());
        assert!(gp[..50].iter().all(|&v| v < 0.0));
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut gp = [0.0; 800];
        let bad = |f: fn(&mut PreviewParams)| {
            let mut p = PreviewParams::new(0.8);
            f(&mut p);
            p
        };
        assert!(matches!(
            preview_gains(&bad(|p| p.r = 0.0), &mut gp),
            Err(Error::OutOfRange { name: "r", .. })
        ));
        assert!(matches!(
            preview_gains(&bad(|p| p.qe = -1.0), &mut gp),
            Err(Error::OutOfRange { name: "qe", .. })
        ));
        assert!(matches!(
            preview_gains(&bad(|p| p.com_height = f64::NAN), &mut gp),
            Err(Error::NonFinite {
                name: "com_height",
                ..
            })
        ));
        assert_eq!(
            preview_gains(&PreviewParams::new(0.8), &mut gp[..799]),
            Err(Error::LengthMismatch {
                name: "gp",
                expected: 800,
                got: 799
            })
        );
    }
}
