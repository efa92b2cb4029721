//! Approximate comparisons through one helper that, when it fails, says
//! what was compared: both values, their difference and the tolerance.
//!
//! ```text
//! assert_close!(b, 1.45, 1e-5, "{kernel:?}: B at the centre pixel");
//! // panics with: Simd: B at the centre pixel: 1.4500123 vs expected 1.45:
//! //              off by 1.23e-5, tolerance 1e-5
//! ```

use std::fmt;

/// A failed approximate comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotClose {
    /// The value found.
    pub actual: f64,
    /// The value expected.
    pub expected: f64,
    /// The largest difference allowed.
    pub tolerance: f64,
}

impl NotClose {
    /// `|actual - expected|` (NaN when either is NaN).
    pub fn difference(&self) -> f64 {
        (self.actual - self.expected).abs()
    }
}

impl fmt::Display for NotClose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:?} vs expected {:?}: off by {:e}, tolerance {:e}",
            self.actual,
            self.expected,
            self.difference(),
            self.tolerance
        )
    }
}

impl std::error::Error for NotClose {}

/// `Ok` when `actual` is within `tolerance` of `expected`; a NaN or an
/// infinity on either side is never close.
///
/// # Errors
/// [`NotClose`], which displays both values, the difference and the
/// tolerance.
pub fn close(
    actual: impl Into<f64>,
    expected: impl Into<f64>,
    tolerance: impl Into<f64>,
) -> Result<(), NotClose> {
    let (actual, expected, tolerance) = (actual.into(), expected.into(), tolerance.into());
    let fail = NotClose {
        actual,
        expected,
        tolerance,
    };
    if actual.is_finite() && expected.is_finite() && (actual - expected).abs() <= tolerance {
        Ok(())
    } else {
        Err(fail)
    }
}

/// Panics unless `$actual` is within `$tolerance` of `$expected` (see
/// [`close`](crate::compare::close)); the message starts with the
/// `format!` arguments that follow and goes on with both values, the
/// difference and the tolerance.
#[macro_export]
macro_rules! assert_close {
    ($actual:expr, $expected:expr, $tolerance:expr, $($what:tt)+) => {
        if let Err(e) = $crate::compare::close($actual, $expected, $tolerance) {
            panic!("{}: {}", format_args!($($what)+), e);
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_accepts_within_and_rejects_beyond_the_tolerance() {
        assert_eq!(close(1.0f32, 1.0, 0.0), Ok(()));
        assert_eq!(close(1.25, 1.0, 0.25), Ok(()));
        let e = close(1.5, 1.0, 0.25).unwrap_err();
        assert_eq!(e.difference(), 0.5);
        assert_eq!(
            e.to_string(),
            "1.5 vs expected 1.0: off by 5e-1, tolerance 2.5e-1"
        );
        assert!(close(f64::NAN, 1.0, 1.0).is_err());
        assert!(close(f32::INFINITY, f32::INFINITY, 1.0).is_err());
    }

    #[test]
    #[should_panic(expected = "pixel 3: 2.0 vs expected 1.0: off by 1e0, tolerance 1e-1")]
    fn assert_close_names_what_it_compared() {
        assert_close!(2.0, 1.0, 0.1, "pixel {}", 3);
    }
}
