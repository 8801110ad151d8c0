//! The discrete algebraic Riccati equation (DARE) of infinite-horizon LQR,
//! solved on nalgebra static matrices without allocation.
//!
//! ```text
//! X = Aᵀ X A − Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q
//! ```
//!
//! for the stabilising solution `X = Xᵀ >= 0`, i.e. the one for which the
//! optimal feedback `K = (R + Bᵀ X B)⁻¹ Bᵀ X A` makes `A − B K` Schur stable.
//! The preview controller (Section III.B, Kajita 2003) takes its gains from it.
//!
//! Method: the structure-preserving doubling algorithm (SDA; Chu, Fan, Lin,
//! "A structure-preserving doubling algorithm for continuous-time algebraic
//! Riccati equations", and its discrete-time form, Lin & Xu 2006):
//!
//! ```text
//! A₀ = A,  G₀ = B R⁻¹ Bᵀ,  H₀ = Q,  W_j = I + G_j H_j,
//! A_{j+1} = A_j W_j⁻¹ A_j
//! G_{j+1} = G_j + A_j W_j⁻¹ G_j A_jᵀ
//! H_{j+1} = H_j + A_jᵀ H_j W_j⁻¹ A_j      → X
//! ```
//!
//! `H_j` is the Riccati solution of a horizon of `2^j` steps, so convergence is
//! quadratic: the error falls like `ρ(A − B K)^(2^(j+1))`. For the preview
//! servo at `T = 2 ms`, `z = 0.8 m` (closed-loop spectral radius 0.993) that
//! is 13 iterations at the default `R = 1e-6` and 14 at `R = 1e-8`. No
//! inverse of a possibly ill-conditioned matrix is formed: `W_j` has
//! eigenvalues `>= 1` (`G_j, H_j` are positive semidefinite), which is what
//! keeps SDA accurate when `R` is tiny and `X` has entries spanning seven
//! orders of magnitude. The result is checked by its residual and by the
//! stability of `A − B K`.

use nalgebra::{Cholesky, Const, SMatrix};

use crate::Error;

/// Relative tolerance of the symmetry check of `Q` and `R`:
/// `|M_ij − M_ji| <= 1e-12 · max |M|` (a few hundred roundings of the largest
/// entry; anything larger is a modelling error, not rounding).
const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// Relative tolerance of the semidefiniteness check of `Q`: `Q + δ I` must
/// admit a Cholesky factor with `δ = 1e-12 · ‖Q‖_F`, i.e. no eigenvalue below
/// `−δ`.
const SEMIDEFINITE_TOLERANCE: f64 = 1e-12;

/// Number of squarings of `A − B K` used to certify `ρ(A − B K) < 1`:
/// `ρ^(2^64)` is below the smallest normal f64 for any `ρ < 1 − 4e-17`.
const STABILITY_SQUARINGS: usize = 64;

/// Settings of [`solve_dare`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DareSettings {
    /// Maximum number of doubling iterations (default 100). Iteration `j`
    /// covers a horizon of `2^j` steps, so 100 is enough for any closed loop
    /// whose spectral radius is not within `1e-28` of 1.
    pub max_iterations: usize,
    /// Convergence test on the increment: stop when
    /// `‖H_{j+1} − H_j‖_F <= tolerance · ‖H_{j+1}‖_F` (default `1e-15`).
    pub tolerance: f64,
    /// The converged `X` is accepted only if its relative residual
    /// `‖Aᵀ X A − X − Aᵀ X B K + Q‖_F / max(‖X‖_F, ‖Q‖_F)` is at most this
    /// (default `1e-10`).
    pub residual_tolerance: f64,
}

impl Default for DareSettings {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-15,
            residual_tolerance: 1e-10,
        }
    }
}

/// The stabilising solution of the DARE and its optimal feedback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DareSolution<const N: usize, const M: usize> {
    /// `X` (`N × N`, symmetric positive semidefinite).
    pub x: SMatrix<f64, N, N>,
    /// Optimal feedback `K = (R + Bᵀ X B)⁻¹ Bᵀ X A` (`M × N`); `u = −K x`.
    pub gain: SMatrix<f64, M, N>,
    /// Doubling iterations performed.
    pub iterations: usize,
    /// Relative residual `‖Aᵀ X A − X − Aᵀ X B K + Q‖_F / max(‖X‖_F, ‖Q‖_F)`.
    pub residual: f64,
}

/// Solves `X = Aᵀ X A − Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q` for its stabilising
/// solution by the structure-preserving doubling algorithm (module docs).
///
/// - `a`: state matrix `A` (`N × N`);
/// - `b`: input matrix `B` (`N × M`);
/// - `q`: state weight `Q` (`N × N`), symmetric positive semidefinite;
/// - `r`: input weight `R` (`M × M`), symmetric positive definite.
///
/// Errors: [`Error::NonFinite`] (names `a`, `b`, `q`, `r`; index in column-major
/// order), [`Error::NotSymmetric`] (`q`, `r`), [`Error::NotPositiveDefinite`]
/// (`r`; `q` with `semidefinite = true`), [`Error::NoStabilizingSolution`]
/// (the iterates diverge, or the converged `X` leaves `A − B K` unstable),
/// [`Error::RiccatiNoConvergence`] (`max_iterations` reached, or the residual
/// exceeds `residual_tolerance`).
///
/// Work: at most `max_iterations` doubling steps of `O(N³)` each, plus
/// 64 matrix squarings (the stability certificate); no allocation.
pub fn solve_dare<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, M>,
    q: &SMatrix<f64, N, N>,
    r: &SMatrix<f64, M, M>,
    settings: &DareSettings,
) -> Result<DareSolution<N, M>, Error> {
    Error::check_all_finite("a", a.as_slice())?;
    Error::check_all_finite("b", b.as_slice())?;
    Error::check_all_finite("q", q.as_slice())?;
    Error::check_all_finite("r", r.as_slice())?;
    let q = symmetric_part::<N>("q", q)?;
    let r = symmetric_part::<M>("r", r)?;
    let delta = SEMIDEFINITE_TOLERANCE * q.norm() + f64::MIN_POSITIVE;
    if Cholesky::new(q + SMatrix::<f64, N, N>::identity() * delta).is_none() {
        return Err(Error::NotPositiveDefinite {
            name: "q",
            semidefinite: true,
        });
    }
    let r_chol = Cholesky::<f64, Const<M>>::new(r).ok_or(Error::NotPositiveDefinite {
        name: "r",
        semidefinite: false,
    })?;
    Error::check_finite("tolerance", settings.tolerance)?;
    Error::check_finite("residual_tolerance", settings.residual_tolerance)?;

    let identity = SMatrix::<f64, N, N>::identity();
    let mut ak = *a;
    let r_inv_bt: SMatrix<f64, M, N> = r_chol.solve(&b.transpose());
    let mut g = symmetrize(&(b * r_inv_bt));
    let mut h = q;
    let mut converged_at = None;
    for iteration in 1..=settings.max_iterations {
        // W = I + G H is nonsingular for G, H >= 0; a failure means the
        // iterates have lost that structure (overflow), i.e. they diverge.
        let (w_a, w_g) = solve_two(identity + g * h, ak, g).ok_or(Error::NoStabilizingSolution)?;
        let h_next = symmetrize(&(h + ak.transpose() * h * w_a));
        let g_next = symmetrize(&(g + ak * w_g * ak.transpose()));
        ak *= w_a;
        let increment = (h_next - h).norm();
        let size = h_next.norm();
        // ‖H_j‖ overflowing means the cost of some mode grows without bound.
        if !(increment.is_finite() && size.is_finite()) {
            return Err(Error::NoStabilizingSolution);
        }
        h = h_next;
        g = g_next;
        if increment <= settings.tolerance * size {
            converged_at = Some(iteration);
            break;
        }
        if !g.iter().all(|v| v.is_finite()) || !ak.iter().all(|v| v.is_finite()) {
            return Err(Error::NoStabilizingSolution);
        }
    }

    let x = h;
    let s: SMatrix<f64, M, M> = r + b.transpose() * x * b;
    let s_chol =
        Cholesky::<f64, Const<M>>::new(symmetrize::<M>(&s)).ok_or(Error::NoStabilizingSolution)?;
    let bt_x_a: SMatrix<f64, M, N> = b.transpose() * x * a;
    let gain: SMatrix<f64, M, N> = s_chol.solve(&bt_x_a);
    let residual_matrix = a.transpose() * x * a - x - bt_x_a.transpose() * gain + q;
    let scale = libm::fmax(libm::fmax(x.norm(), q.norm()), f64::MIN_POSITIVE);
    let residual = residual_matrix.norm() / scale;
    let Some(iterations) = converged_at else {
        return Err(Error::RiccatiNoConvergence {
            iterations: settings.max_iterations,
            residual,
        });
    };
    // NaN residuals fail too.
    if residual.is_nan() || residual > settings.residual_tolerance {
        return Err(Error::RiccatiNoConvergence {
            iterations,
            residual,
        });
    }
    if !is_schur_stable(&(a - b * gain)) {
        return Err(Error::NoStabilizingSolution);
    }
    Ok(DareSolution {
        x,
        gain,
        iterations,
        residual,
    })
}

/// Whether every eigenvalue of `m` lies strictly inside the unit circle,
/// certified by `‖m^(2^j)‖_∞ < 1` for some `j <= 64` (then
/// `ρ(m)^(2^j) = ρ(m^(2^j)) <= ‖m^(2^j)‖ < 1`). Exact up to a margin of
/// `4e-17` below `ρ = 1` and no eigen-decomposition needed. A matrix with a
/// non-finite entry, or whose powers overflow (to `inf` or `inf − inf = NaN`)
/// before the certificate holds, is reported unstable.
pub fn is_schur_stable<const N: usize>(m: &SMatrix<f64, N, N>) -> bool {
    let mut power = *m;
    for _ in 0..=STABILITY_SQUARINGS {
        let norm = infinity_norm(&power);
        if norm < 1.0 {
            return true;
        }
        if !norm.is_finite() {
            return false;
        }
        power = power * power;
    }
    false
}

/// `(W⁻¹ X, W⁻¹ Y)` by Gaussian elimination with partial pivoting (nalgebra's
/// LU needs type-level dimension bounds that const generics cannot express);
/// `None` when a pivot is zero or not finite.
fn solve_two<const N: usize>(
    mut w: SMatrix<f64, N, N>,
    mut x: SMatrix<f64, N, N>,
    mut y: SMatrix<f64, N, N>,
) -> Option<(SMatrix<f64, N, N>, SMatrix<f64, N, N>)> {
    for col in 0..N {
        let pivot_row =
            (col..N).max_by(|&i, &j| w[(i, col)].abs().total_cmp(&w[(j, col)].abs()))?;
        let pivot = w[(pivot_row, col)];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        w.swap_rows(col, pivot_row);
        x.swap_rows(col, pivot_row);
        y.swap_rows(col, pivot_row);
        for row in col + 1..N {
            let f = w[(row, col)] / pivot;
            for k in col..N {
                w[(row, k)] -= f * w[(col, k)];
            }
            for k in 0..N {
                x[(row, k)] -= f * x[(col, k)];
                y[(row, k)] -= f * y[(col, k)];
            }
        }
    }
    for col in (0..N).rev() {
        let pivot = w[(col, col)];
        for k in 0..N {
            x[(col, k)] /= pivot;
            y[(col, k)] /= pivot;
        }
        for row in 0..col {
            let f = w[(row, col)];
            for k in 0..N {
                x[(row, k)] -= f * x[(col, k)];
                y[(row, k)] -= f * y[(col, k)];
            }
        }
    }
    Some((x, y))
}

/// `max_i Σ_j |m_ij|`, NaN when any entry is NaN (a NaN row sum is kept, not
/// dropped as `fmax` would, so [`is_schur_stable`] never certifies it).
fn infinity_norm<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    m.row_iter()
        .map(|row| row.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, |norm, row| {
            if row > norm || row.is_nan() {
                row
            } else {
                norm
            }
        })
}

/// `(m + mᵀ) / 2`.
fn symmetrize<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    (m + m.transpose()) * 0.5
}

/// `(m + mᵀ) / 2` after checking `|m_ij − m_ji| <= SYMMETRY_TOLERANCE · max |m|`.
fn symmetric_part<const N: usize>(
    name: &'static str,
    m: &SMatrix<f64, N, N>,
) -> Result<SMatrix<f64, N, N>, Error> {
    let largest = m.amax();
    let asymmetry = (m - m.transpose()).amax();
    if asymmetry > SYMMETRY_TOLERANCE * largest {
        return Err(Error::NotSymmetric { name });
    }
    Ok(symmetrize(m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix2, Matrix4, Normed, Vector2, Vector4};

    /// The augmented cart-table system of the preview servo (DESIGN.md §3
    /// item 9), written out independently of `preview_gains`.
    fn servo(t: f64, zc: f64) -> (Matrix4<f64>, Vector4<f64>) {
        let c = [1.0, 0.0, -zc / 9.81];
        let a3 = [[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]];
        let b3 = [t * t * t / 6.0, t * t / 2.0, t];
        let mut a = Matrix4::zeros();
        a[(0, 0)] = 1.0;
        for j in 0..3 {
            a[(0, j + 1)] = (0..3).map(|i| c[i] * a3[i][j]).sum::<f64>();
            for i in 0..3 {
                a[(i + 1, j + 1)] = a3[i][j];
            }
        }
        let cb = (0..3).map(|i| c[i] * b3[i]).sum::<f64>();
        (a, Vector4::new(cb, b3[0], b3[1], b3[2]))
    }

    fn spectral_radius(m: &Matrix4<f64>) -> f64 {
        m.complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max)
    }

    #[test]
    fn scalar_dare_matches_its_closed_form() {
        // x = a²x − a²b²x²/(r + b²x) + q  ⇔  b²x² + (r − a²r − qb²)x − qr = 0.
        let (a, b, q, r): (f64, f64, f64, f64) = (1.2, 0.5, 2.0, 0.3);
        let p = r - a * a * r - q * b * b;
        let x = (-p + (p * p + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        let s = solve_dare(
            &Matrix1::new(a),
            &Matrix1::new(b),
            &Matrix1::new(q),
            &Matrix1::new(r),
            &DareSettings::default(),
        )
        .unwrap();
        // Rounding only: the closed form itself is good to ~1e-15.
        assert!(
            (s.x[(0, 0)] - x).abs() <= 1e-13 * x,
            "{} vs {x}",
            s.x[(0, 0)]
        );
        assert!((s.gain[(0, 0)] - a * b * x / (r + b * b * x)).abs() < 1e-13);
    }

    #[test]
    fn servo_residual_is_tiny_and_the_loop_is_stable_down_to_r_1e_8() {
        for &t in &[0.002, 0.005, 0.01] {
            for &r in &[1e-6, 1e-8] {
                let (a, b) = servo(t, 0.8);
                let q = Matrix4::from_diagonal(&Vector4::new(1.0, 0.0, 0.0, 0.0));
                let s = solve_dare(&a, &b, &q, &Matrix1::new(r), &DareSettings::default()).unwrap();
                // Residual recomputed here, independently of the solver's own figure,
                // with the gain formed from X by a plain scalar division.
                let x = s.x;
                let btxb = (b.transpose() * x * b)[(0, 0)];
                let bxa = b.transpose() * x * a;
                let res = a.transpose() * x * a - x - bxa.transpose() * bxa / (r + btxb) + q;
                // X has entries up to ~6e6; 1e-12 of that is a few hundred roundings.
                assert!(
                    res.norm() <= 1e-12 * x.norm(),
                    "t={t} r={r} res={}",
                    res.norm()
                );
                assert!(s.residual <= 1e-12);
                assert!(s.iterations <= 20, "{} iterations", s.iterations);
                // Symmetric and positive semidefinite.
                assert!((x - x.transpose()).amax() == 0.0);
                assert!(x.symmetric_eigenvalues().min() > -1e-9 * x.norm());
                let rho = spectral_radius(&(a - b * s.gain));
                assert!(rho < 1.0, "t={t} r={r} rho={rho}");
                assert!(rho > 0.9, "the servo poles are slow: rho={rho}");
            }
        }
    }

    #[test]
    fn stability_certificate_agrees_with_the_eigenvalues() {
        let m = |d: f64, off: f64| Matrix2::new(d, off, 0.0, d);
        assert!(is_schur_stable(&m(0.999, 100.0)));
        assert!(!is_schur_stable(&m(1.0, 0.0)));
        assert!(!is_schur_stable(&m(1.0001, 0.0)));
        assert!(!is_schur_stable(&m(-1.0, 1.0)));
        assert!(is_schur_stable(&Matrix2::zeros()));
    }

    #[test]
    fn a_non_finite_matrix_or_power_is_never_certified_stable() {
        // A NaN entry makes its row sum NaN; the norm must not drop that row.
        assert!(!is_schur_stable(&Matrix2::new(2.0, f64::NAN, 0.0, 0.5)));
        assert!(!is_schur_stable(&Matrix2::repeat(f64::NAN)));
        assert!(!is_schur_stable(&Matrix2::new(
            0.5,
            f64::INFINITY,
            0.0,
            0.5
        )));
        // Finite, eigenvalues ±√2·1e200: the first squaring overflows to
        // inf − inf = NaN in every row, which must not read as norm 0.
        assert!(!is_schur_stable(&Matrix2::new(1e200, 1e200, 1e200, -1e200)));
    }

    fn q2() -> Matrix2<f64> {
        Matrix2::identity()
    }

    #[test]
    fn bad_weights_are_rejected() {
        let a = Matrix2::new(1.0, 0.1, 0.0, 1.0);
        let b = Vector2::new(0.0, 0.1);
        let set = DareSettings::default();
        let r = Matrix1::new(1.0);
        assert_eq!(
            solve_dare(&a, &b, &q2(), &Matrix1::new(0.0), &set),
            Err(Error::NotPositiveDefinite {
                name: "r",
                semidefinite: false
            })
        );
        assert_eq!(
            solve_dare(&a, &b, &q2(), &Matrix1::new(-1e-8), &set),
            Err(Error::NotPositiveDefinite {
                name: "r",
                semidefinite: false
            })
        );
        assert_eq!(
            solve_dare(&a, &b, &Matrix2::new(1.0, 0.5, 0.0, 1.0), &r, &set),
            Err(Error::NotSymmetric { name: "q" })
        );
        assert_eq!(
            solve_dare(&a, &b, &Matrix2::new(1.0, 0.0, 0.0, -1e-6), &r, &set),
            Err(Error::NotPositiveDefinite {
                name: "q",
                semidefinite: true
            })
        );
        let mut bad = a;
        bad[(1, 0)] = f64::NAN;
        assert_eq!(
            solve_dare(&bad, &b, &q2(), &r, &set),
            Err(Error::NonFinite {
                name: "a",
                index: 1
            })
        );
        assert_eq!(
            solve_dare(&a, &b, &q2(), &Matrix1::new(f64::INFINITY), &set),
            Err(Error::NonFinite {
                name: "r",
                index: 0
            })
        );
        let r2 = Matrix2::new(1.0, 2.0, 2.0, 1.0); // symmetric, eigenvalues 3 and −1
        let b2 = Matrix2::identity();
        assert_eq!(
            solve_dare(&a, &b2, &q2(), &r2, &set),
            Err(Error::NotPositiveDefinite {
                name: "r",
                semidefinite: false
            })
        );
    }

    #[test]
    fn an_uncontrollable_unstable_mode_has_no_stabilizing_solution() {
        // Mode 2.0 is unstable, penalised by Q and not reachable from B.
        let a = Matrix2::new(2.0, 0.0, 0.0, 0.5);
        let b = Vector2::new(0.0, 1.0);
        assert_eq!(
            solve_dare(&a, &b, &q2(), &Matrix1::new(1.0), &DareSettings::default()),
            Err(Error::NoStabilizingSolution)
        );
    }

    #[test]
    fn an_undetectable_unstable_mode_has_no_stabilizing_solution() {
        // Controllable, but Q does not see the unstable mode 1.5: the LQR optimum
        // is to leave it alone, so A − B K stays unstable.
        let a = Matrix2::new(1.5, 0.0, 0.0, 0.5);
        let b = Vector2::new(1.0, 1.0);
        let q = Matrix2::new(0.0, 0.0, 0.0, 1.0);
        assert_eq!(
            solve_dare(&a, &b, &q, &Matrix1::new(1.0), &DareSettings::default()),
            Err(Error::NoStabilizingSolution)
        );
        // A marginal (|λ| = 1) unobserved mode: not detectable either.
        let a = Matrix2::new(1.0, 0.0, 0.0, 0.5);
        assert_eq!(
            solve_dare(&a, &b, &q, &Matrix1::new(1.0), &DareSettings::default()),
            Err(Error::NoStabilizingSolution)
        );
    }

    #[test]
    fn too_few_iterations_report_no_convergence_with_the_residual() {
        let (a, b) = servo(0.002, 0.8);
        let q = Matrix4::from_diagonal(&Vector4::new(1.0, 0.0, 0.0, 0.0));
        let set = DareSettings {
            max_iterations: 3,
            ..DareSettings::default()
        };
        match solve_dare(&a, &b, &q, &Matrix1::new(1e-6), &set) {
            Err(Error::RiccatiNoConvergence {
                iterations,
                residual,
            }) => {
                assert_eq!(iterations, 3);
                assert!(residual > 1e-6, "a 8-step horizon is far from stationary");
            }
            other => panic!("{other:?}"),
        }
        let set = DareSettings {
            residual_tolerance: 0.0,
            ..DareSettings::default()
        };
        assert!(matches!(
            solve_dare(&a, &b, &q, &Matrix1::new(1e-6), &set),
            Err(Error::RiccatiNoConvergence { .. })
        ));
    }
}
