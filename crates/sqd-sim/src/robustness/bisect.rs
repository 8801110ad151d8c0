//! The search of the largest survived magnitude on a grid.

/// Result of a [`bisect`] search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin {
    /// The value tested first (the target).
    pub target: f64,
    /// Whether the run at `target` survived.
    pub target_survived: bool,
    /// Largest value found to survive (0 when only the untested zero is
    /// left: zero is the unperturbed run, assumed to survive).
    pub largest_survived: f64,
    /// Smallest value found to fail (`None`: `upper` survived).
    pub smallest_failed: Option<f64>,
    /// The search's upper bracket.
    pub upper: f64,
    /// The grid step.
    pub resolution: f64,
    /// Runs made.
    pub runs: usize,
}

/// Largest magnitude in `[0, upper]` on the grid `resolution · i` for which
/// `survives` holds, assuming survival is monotone (holds below some
/// threshold, fails above) and that 0 survives. Tests `target` first, then
/// `upper` if `target` survived, then bisects the bracket: at most
/// `2 + ⌈log2(upper / resolution)⌉` calls.
///
/// # Errors
/// `OutOfRange` if `resolution <= 0`, `upper < resolution` or `target` is
/// outside `[0, upper]` (or any is non-finite); the errors of `survives`.
pub fn bisect<E: From<sqd_core::Error>>(
    target: f64,
    upper: f64,
    resolution: f64,
    mut survives: impl FnMut(f64) -> Result<bool, E>,
) -> Result<Margin, E> {
    let range = |name, value: f64, min: f64, max: f64| {
        if value.is_finite() && (min..=max).contains(&value) {
            Ok(())
        } else {
            Err(sqd_core::Error::OutOfRange {
                name,
                value,
                min,
                max,
                bounds: sqd_core::Bounds::Closed,
            })
        }
    };
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(sqd_core::Error::OutOfRange {
            name: "resolution",
            value: resolution,
            min: 0.0,
            max: f64::INFINITY,
            bounds: sqd_core::Bounds::Open,
        }
        .into());
    }
    range("upper", upper, resolution, f64::MAX)?;
    range("target", target, 0.0, upper)?;
    let n_upper = (upper / resolution).round() as u64;
    let n_target = ((target / resolution).round() as u64).min(n_upper);
    let mut runs = 0usize;
    let mut test = |n: u64| {
        runs += 1;
        survives(n as f64 * resolution)
    };
    let target_survived = test(n_target)?;
    let (mut lo, mut hi) = if target_survived {
        if n_target == n_upper || test(n_upper)? {
            (n_upper, None)
        } else {
            (n_target, Some(n_upper))
        }
    } else {
        (0, Some(n_target))
    };
    while let Some(h) = hi {
        if h <= lo + 1 {
            break;
        }
        let mid = lo + (h - lo) / 2;
        if test(mid)? {
            lo = mid;
        } else {
            hi = Some(mid);
        }
    }
    Ok(Margin {
        target,
        target_survived,
        largest_survived: lo as f64 * resolution,
        smallest_failed: hi.map(|h| h as f64 * resolution),
        upper,
        resolution,
        runs,
    })
}
#[cfg(test)]
mod tests {
    use super::*;

    /// Bisection against a known threshold: the result brackets it within
    /// one grid step, whatever the threshold's position.
    #[test]
    fn bisect_brackets_a_threshold() {
        for threshold in [0.0, 0.004, 0.05, 0.149, 0.15, 0.151, 0.37, 0.599, 0.6, 5.0] {
            let mut calls = 0;
            let m = bisect::<sqd_core::Error>(0.15, 0.6, 0.01, |x| {
                calls += 1;
                Ok(x <= threshold + 1e-12)
            })
            .unwrap();
            assert_eq!(m.runs, calls);
            // 60 grid steps: target, upper, then ⌈log2 60⌉ = 6 halvings at most.
            assert!(m.runs <= 8, "{threshold}: {} runs", m.runs);
            assert_eq!(m.target_survived, threshold >= 0.15);
            assert!(
                m.largest_survived <= threshold + 1e-12,
                "{threshold}: {m:?}"
            );
            match m.smallest_failed {
                Some(f) => {
                    assert!(f > threshold, "{threshold}: {m:?}");
                    assert!((f - m.largest_survived - 0.01).abs() < 1e-9, "{m:?}");
                }
                None => assert!(threshold >= 0.6 && m.largest_survived == 0.6),
            }
        }
    }

    #[test]
    fn bisect_rejects_bad_brackets() {
        let ok = |_: f64| Ok::<bool, sqd_core::Error>(true);
        assert!(bisect(0.15, 0.6, 0.0, ok).is_err());
        assert!(bisect(0.7, 0.6, 0.01, ok).is_err());
        assert!(bisect(0.1, f64::NAN, 0.01, ok).is_err());
    }
}
