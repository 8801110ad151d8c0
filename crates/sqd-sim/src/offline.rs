//! Allocating convenience wrappers over the offline sagittal planning of
//! sqd-core: the commands of a step plan, the whole-grid local optimisation
//! (eq 8) and the DDP-optimised spatial walking pattern (eq 9, eq 10).
//!
//! Each wrapper sizes the buffers, calls the in-place core function and
//! returns owned vectors. Buffers are reserved fallibly, so a grid too large
//! for memory is an [`OfflineError::Allocation`] rather than an abort.

use sqd_core::commands::StepPlan;
use sqd_core::ddp::{
    optimize_pattern, optimize_pattern_within, DdpResult, DdpSettings, DdpWorkspace, ZmpSupport,
};
use sqd_core::sqd::Sqd;

/// Errors of the offline wrappers.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OfflineError {
    /// Bad input, as reported by sqd-core.
    #[error(transparent)]
    Core(#[from] sqd_core::Error),
    /// A buffer of `len` f64 values could not be allocated.
    #[error("cannot allocate a buffer of {len} values")]
    Allocation {
        /// Number of f64 values requested.
        len: usize,
    },
}

/// A zero-filled vector of `len` values, or [`OfflineError::Allocation`].
fn zeros(len: usize) -> Result<Vec<f64>, OfflineError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| OfflineError::Allocation { len })?;
    v.resize(len, 0.0);
    Ok(v)
}

/// The grid and commands of a step plan ([`StepPlan::commands`]), each of
/// length `N + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Commands {
    /// Hip positions `x_k = dx·k` (m).
    pub x: Vec<f64>,
    /// Commanded sagittal ZMP staircase (m).
    pub p_cmd: Vec<f64>,
    /// Commanded trapezoidal speed (m/s).
    pub v_cmd: Vec<f64>,
}

/// Computes the commands of `plan` (DESIGN.md §3 items 1–3).
pub fn sagittal_commands(plan: &StepPlan) -> Result<Commands, OfflineError> {
    let len = plan.node_len()?;
    let (mut x, mut p_cmd, mut v_cmd) = (zeros(len)?, zeros(len)?, zeros(len)?);
    plan.commands(&mut x, &mut p_cmd, &mut v_cmd)?;
    Ok(Commands { x, p_cmd, v_cmd })
}

/// The whole-grid local optimisation
/// ([`sqd_core::local_optimization::local_optimization`]): returns `(v, p)`
/// with `v` of length `N + 1` (m/s) and `p` of length `N` (m), for commands
/// `p_cmd`, `v_cmd` of length `N + 1`.
pub fn local_optimization(
    sqd: &Sqd,
    p_cmd: &[f64],
    v_cmd: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), OfflineError> {
    let len = v_cmd.len();
    let mut v = zeros(len)?;
    let mut p = zeros(len.saturating_sub(1))?;
    sqd_core::local_optimization::local_optimization(sqd, p_cmd, v_cmd, &mut v, &mut p)?;
    Ok((v, p))
}

/// A spatial walking pattern optimised by DDP (eq 10, sagittal part).
#[derive(Debug, Clone, PartialEq)]
pub struct PatternSolution {
    /// Speeds `v*_0..v*_N` (m/s), length `N + 1`, all `>= eps`.
    pub v: Vec<f64>,
    /// ZMP `p*_0..p*_{N-1}` (m), length `N`.
    pub p: Vec<f64>,
    /// Node times `t_0..t_N` of eq 4 (s), length `N + 1`.
    pub t: Vec<f64>,
    /// Status, cost, iterations and optimality residual of the DDP run.
    pub result: DdpResult,
}

/// Owns the DDP workspace of a grid of `N` intervals, so repeated
/// optimisations of that size allocate only their results.
#[derive(Debug, Clone)]
pub struct PatternOptimizer {
    intervals: usize,
    buffer: Vec<f64>,
}

impl PatternOptimizer {
    /// A workspace for `n >= 1` grid intervals (`N + 1` nodes).
    pub fn new(n: usize) -> Result<Self, OfflineError> {
        if n < 1 {
            return Err(sqd_core::Error::TooFewNodes {
                name: "grid",
                min: 2,
                got: n + 1,
            }
            .into());
        }
        let len = n
            .checked_mul(5)
            .and_then(|l| l.checked_add(2))
            .ok_or(OfflineError::Allocation { len: usize::MAX })?;
        debug_assert_eq!(len, DdpWorkspace::required_len(n));
        Ok(Self {
            intervals: n,
            buffer: zeros(len)?,
        })
    }

    /// Number of grid intervals `N`.
    pub fn intervals(&self) -> usize {
        self.intervals
    }

    /// Solves eq 9 by control-limited DDP
    /// ([`sqd_core::ddp::optimize_pattern`]): `p_cmd`, `v_cmd` of length
    /// `N + 1`, `p_init` of length `N` or `None` (start from the local
    /// optimisation).
    pub fn optimize(
        &mut self,
        sqd: &Sqd,
        p_cmd: &[f64],
        v_cmd: &[f64],
        p_init: Option<&[f64]>,
        settings: &DdpSettings,
    ) -> Result<PatternSolution, OfflineError> {
        self.optimize_within(sqd, p_cmd, v_cmd, None, p_init, settings)
    }

    /// As [`PatternOptimizer::optimize`], with the support-region term of
    /// [`sqd_core::ddp::optimize_pattern_within`] when `support` is given.
    pub fn optimize_within(
        &mut self,
        sqd: &Sqd,
        p_cmd: &[f64],
        v_cmd: &[f64],
        support: Option<ZmpSupport<'_>>,
        p_init: Option<&[f64]>,
        settings: &DdpSettings,
    ) -> Result<PatternSolution, OfflineError> {
        let mut ws = DdpWorkspace::new(&mut self.buffer, self.intervals)?;
        let result = match support {
            None => optimize_pattern(sqd, p_cmd, v_cmd, p_init, settings, &mut ws)?,
            Some(s) => optimize_pattern_within(sqd, p_cmd, v_cmd, s, p_init, settings, &mut ws)?,
        };
        let v = ws.v().to_vec();
        let p = ws.p().to_vec();
        let mut t = zeros(v.len())?;
        sqd.node_times(&v, &mut t)?;
        Ok(PatternSolution { v, p, t, result })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig4_through_the_wrappers() {
        let c = sagittal_commands(&StepPlan::default()).unwrap();
        assert_eq!(c.x.len(), 1501);
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let (v_loc, p_loc) = local_optimization(&sqd, &c.p_cmd, &c.v_cmd).unwrap();
        assert_eq!((v_loc.len(), p_loc.len()), (1501, 1500));
        let mut opt = PatternOptimizer::new(1500).unwrap();
        let sol = opt
            .optimize(&sqd, &c.p_cmd, &c.v_cmd, None, &DdpSettings::default())
            .unwrap();
        assert_eq!(sol.result.status, sqd_core::ddp::DdpStatus::Converged);
        assert_eq!((sol.v.len(), sol.p.len(), sol.t.len()), (1501, 1500, 1501));
        // Eq 4 independently: the walk takes the sum of dx / v_k over k < N.
        let duration: f64 = sol.v[..1500].iter().map(|v| 0.001 / v).sum();
        assert!((sol.t[1500] - duration).abs() < 1e-9 * duration);
        assert!(matches!(
            opt.optimize(
                &sqd,
                &c.p_cmd[..10],
                &c.v_cmd[..10],
                None,
                &DdpSettings::default()
            ),
            Err(OfflineError::Core(sqd_core::Error::LengthMismatch { .. }))
        ));
        assert!(PatternOptimizer::new(0).is_err());
        assert!(matches!(
            PatternOptimizer::new(usize::MAX / 2),
            Err(OfflineError::Allocation { .. })
        ));
    }
}
