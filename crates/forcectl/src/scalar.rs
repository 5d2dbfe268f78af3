//! The one scalar bound of the crate.
//!
//! Every block is generic over `T: Scalar`, which is `f32` on a Cortex-M4F
//! (single-precision FPU) and `f64` on a PC. The bound is a blanket impl over
//! nalgebra's [`RealField`], so nothing outside this module names the two
//! concrete types.

use nalgebra::RealField;
use simba::scalar::SubsetOf;

/// A real scalar the controller computes in: `f32` or `f64`.
///
/// Conversions to and from `f64` exist so that configuration values, error
/// reports and the simulator (which works in `f64`) can talk to a block of
/// either precision.
///
/// ```
/// use forcectl::Scalar;
/// let x: f32 = Scalar::of(0.25);
/// assert_eq!(x.to_f64(), 0.25);
/// ```
pub trait Scalar: RealField + Copy + Default + SubsetOf<f64> {
    /// Converts an `f64` (a literal, a configuration value) to this scalar,
    /// rounding to nearest when `Self` is `f32`.
    #[inline(always)]
    fn of(x: f64) -> Self {
        nalgebra::convert(x)
    }

    /// Widens this scalar to `f64` (exact for both `f32` and `f64`).
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self.to_superset()
    }

    /// True when the value is neither NaN nor infinite.
    #[inline(always)]
    fn finite(self) -> bool {
        nalgebra::ComplexField::is_finite(&self)
    }
}

impl<T> Scalar for T where T: RealField + Copy + Default + SubsetOf<f64> {}

/// Whether every value is finite, without a branch per value: `x − x` is
/// zero for a finite `x` and NaN for an infinite or NaN one, so every
/// difference compares equal to zero exactly when all are finite. The
/// results are combined with `&`, not `&&`: on a vector this is a handful of
/// subtractions and compares, and the reduction of the booleans, unlike a
/// floating-point sum, may be done in any order (a tree over the lanes).
#[inline(always)]
#[allow(clippy::eq_op, reason = "`x - x` is the finiteness test: NaN unless `x` is finite")]
pub(crate) fn all_finite<'a, T: Scalar>(values: impl IntoIterator<Item = &'a T>) -> bool {
    values.into_iter().fold(true, |all, &x| all & (x - x == T::zero()))
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    #[test]
    fn all_finite_is_false_exactly_when_one_value_is_not_finite() {
        let finite = [0.0, -0.0, 1.0, -3.5, f64::MAX, -f64::MAX, f64::MIN_POSITIVE, 5e-324];
        assert!(all_finite(&finite));
        assert!(all_finite(&[] as &[f64]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            for i in 0..finite.len() {
                let mut v = finite;
                v[i] = bad;
                assert!(!all_finite(&v), "{v:?}");
            }
        }
        assert!(all_finite(&[f32::MAX, -f32::MAX, 1e-45]));
        assert!(!all_finite(&[1.0, f32::NAN]));
    }
}
