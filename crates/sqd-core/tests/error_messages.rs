//! Error messages name the parameter and print numbers short: a range error
//! for 1e300 used to print its 301 digits.

use sqd_core::error::ShortFloat;
use sqd_core::walking_pattern::FootstepPlan;
use sqd_core::{Bounds, Error};

#[test]
fn range_errors_print_short_numbers() {
    let e = Error::OutOfRange {
        name: "dt",
        value: 1e300,
        min: 1e-6,
        max: 10.0,
        bounds: sqd_core::Bounds::Closed,
    };
    assert_eq!(e.to_string(), "`dt` = 1e300 is outside [1e-6, 10]");
    let strict = Error::OutOfRange {
        name: "com_height",
        value: -0.5,
        min: 0.0,
        max: f64::INFINITY,
        bounds: sqd_core::Bounds::Open,
    };
    assert_eq!(
        strict.to_string(),
        "`com_height` = -0.5 is outside (0, inf)"
    );
}

/// The double support must be shorter than half a step: at exactly L/2 the
/// message's interval excludes the value it rejects (it used to print
/// `[0, 0.25]` for 0.25).
#[test]
fn a_half_open_range_prints_its_open_end() {
    let plan = FootstepPlan {
        step_length: 0.5,
        double_support: 0.25,
        ..FootstepPlan::default()
    };
    let e = plan.validate().unwrap_err();
    assert_eq!(
        e,
        Error::OutOfRange {
            name: "double_support",
            value: 0.25,
            min: 0.0,
            max: 0.25,
            bounds: Bounds::ClosedOpen,
        }
    );
    assert_eq!(
        e.to_string(),
        "`double_support` = 0.25 is outside [0, 0.25)"
    );
    let open_closed = Error::OutOfRange {
        name: "x",
        value: 0.0,
        min: 0.0,
        max: 1.0,
        bounds: Bounds::OpenClosed,
    };
    assert_eq!(open_closed.to_string(), "`x` = 0 is outside (0, 1]");
}

#[test]
fn short_floats_switch_to_exponent_form_outside_1e_minus_4_to_1e16() {
    let cases = [
        (0.002, "0.002"),
        (20000.5, "20000.5"),
        (1e-4, "0.0001"),
        (9.9e-5, "9.9e-5"),
        (1e16, "1e16"),
        (-3e-320, "-3e-320"),
        (0.0, "0"),
        (f64::NEG_INFINITY, "-inf"),
        (f64::NAN, "NaN"),
    ];
    for (v, text) in cases {
        assert_eq!(ShortFloat(v).to_string(), text, "{v:e}");
    }
}
