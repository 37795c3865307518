//! The rules every number basepose takes must follow, one helper per rule, so that each rule is
//! worded the same wherever it applies.

use crate::error::{Error, Result};

/// `value` is finite and > 0.
pub(crate) fn positive(what: &str, value: f64) -> Result<()> {
    require(
        what,
        value,
        value.is_finite() && value > 0.0,
        "must be positive and finite",
    )
}

/// `value` is finite and >= 0.
pub(crate) fn non_negative(what: &str, value: f64) -> Result<()> {
    require(
        what,
        value,
        value.is_finite() && value >= 0.0,
        "must be finite and >= 0",
    )
}

/// `value` is finite.
pub(crate) fn finite_value(what: &str, value: f64) -> Result<()> {
    require(what, value, value.is_finite(), "must be finite")
}

/// `value` is > 0; +inf is allowed (it disables a limit).
pub(crate) fn positive_or_infinite(what: &str, value: f64) -> Result<()> {
    require(what, value, value > 0.0, "must be positive (inf disables it)")
}

/// Every element is finite and > 0, naming the first that is not (`what[i]`).
pub(crate) fn each_positive(what: &str, values: &[f64]) -> Result<()> {
    values
        .iter()
        .enumerate()
        .try_for_each(|(i, &v)| positive(&format!("{what}[{i}]"), v))
}

/// Every element is finite and >= 0, naming the first that is not (`what[i]`).
pub(crate) fn each_non_negative(what: &str, values: &[f64]) -> Result<()> {
    values
        .iter()
        .enumerate()
        .try_for_each(|(i, &v)| non_negative(&format!("{what}[{i}]"), v))
}

/// Checks that every value is finite, naming the first one that is not.
pub(crate) fn finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

fn require(what: &str, value: f64, ok: bool, requirement: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidValue {
            what: what.to_string(),
            value,
            requirement: requirement.to_string(),
        })
    }
}

/// `angle` wrapped into `(-pi, pi]`.
pub fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(std::f64::consts::TAU);
    if wrapped > std::f64::consts::PI {
        wrapped - std::f64::consts::TAU
    } else {
        wrapped
    }
}

/// The farthest a target may be from the world origin (m): beyond it, squared errors overflow
/// and single-precision map frames have long lost centimetres. Use a local frame.
pub const MAX_TARGET_DISTANCE: f64 = 1e6;

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrapping_lands_in_the_half_open_interval() {
        for (angle, wrapped) in [
            (0.0, 0.0),
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (4.7, 4.7 - 2.0 * PI),
        ] {
            assert!((wrap_angle(angle) - wrapped).abs() < 1e-12, "{angle}");
        }
        assert!(wrap_angle(f64::NAN).is_nan());
    }

    #[test]
    fn each_rule_names_the_value_and_the_element() {
        assert!(positive("dt", 0.5).is_ok());
        let err = positive("dt", 0.0).unwrap_err();
        assert_eq!(err.to_string(), "dt is 0, but must be positive and finite");
        let err = each_positive("weights", &[1.0, f64::NAN]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "weights[1] is NaN, but must be positive and finite"
        );
        assert!(positive_or_infinite("max_joint_step", f64::INFINITY).is_ok());
        assert!(positive_or_infinite("max_joint_step", f64::NAN).is_err());
        assert!(non_negative("margin", 0.0).is_ok() && non_negative("margin", -1e-9).is_err());
        assert!(each_non_negative("k", &[0.0, 2.0]).is_ok());
        assert!(matches!(
            finite("q", &[0.0, f64::INFINITY]),
            Err(Error::NonFinite { index: 1, .. })
        ));
    }
}
