//! The one scalar bound of the crate, and the scalar helpers the blocks
//! share (finiteness over many values, the clamp).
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
    ///
    /// As a compare of `|x|` with the largest finite value (NaN compares
    /// false) rather than `is_finite`, which LLVM lowers to integer tests of
    /// the exponent bits: a move to an integer register and four integer
    /// operations instead of one floating-point compare.
    #[inline(always)]
    fn finite(self) -> bool {
        self.abs() <= Self::max_value().unwrap_or_else(Self::zero)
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

/// `x` clamped to `[lo, hi]` (`lo <= hi`); a NaN `x` stays NaN. Unlike
/// `f64::clamp` it has no panic path.
#[inline(always)]
pub(crate) fn clamp<T: Scalar>(x: T, lo: T, hi: T) -> T {
    // The lower bound first, then the upper one on its result: the operand
    // order of SSE's `maxsd`/`minsd`, two instructions and no branch. With
    // `lo <= hi` this is the same as testing `x` against both.
    let y = if x < lo { lo } else { x };
    if y > hi { hi } else { y }
}

/// `x` clamped to `[-bound, bound]`.
#[inline(always)]
pub(crate) fn clamp_abs<T: Scalar>(x: T, bound: T) -> T {
    clamp(x, -bound, bound)
}

#[cfg(test)]
mod tests {
    use super::{Scalar, all_finite, clamp, clamp_abs};

    #[test]
    fn finite_is_is_finite_for_every_kind_of_value() {
        let special = [
            0.0,
            -0.0,
            1.0,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for x in special {
            assert_eq!(Scalar::finite(x), x.is_finite(), "{x:e}");
            assert_eq!(Scalar::finite(x as f32), (x as f32).is_finite(), "{x:e}");
        }
        // Bit patterns of every exponent and sign (splitmix64), NaN payloads
        // and subnormals included.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..200_000 {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            let (x, y) = (f64::from_bits(z), f32::from_bits(z as u32));
            assert_eq!(Scalar::finite(x), x.is_finite(), "{z:#x}");
            assert_eq!(Scalar::finite(y), y.is_finite(), "{:#x}", z as u32);
        }
    }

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

    #[test]
    fn clamp_limits_to_the_interval_and_keeps_nan_and_the_sign_of_zero() {
        for (x, want) in [
            (1.0, 1.0),
            (-1.0, -1.0),
            (3.0, 2.0),
            (-3.0, -1.0),
            (2.0, 2.0),
            (f64::INFINITY, 2.0),
            (f64::NEG_INFINITY, -1.0),
        ] {
            assert_eq!(clamp(x, -1.0, 2.0), want, "{x}");
        }
        assert!(clamp(f64::NAN, -1.0, 2.0).is_nan());
        assert!(clamp_abs(f32::NAN, 1.0).is_nan());
        assert!(clamp_abs(-0.0_f64, 1.0).is_sign_negative() && clamp_abs(0.0_f64, 1.0).is_sign_positive());
        // A zero bound pins every number to zero.
        assert_eq!(clamp_abs(5.0, 0.0), 0.0);
        assert_eq!(clamp_abs(-5.0, 0.0), 0.0);
    }
}
