//! The hybrid position/force combination of Nemec & Zlajpah 1994 eq. 1 and the selection matrix.
//!
//! Nemec & Zlajpah 1994 (§2) controls force along the directions the environment
//! constrains and position along the free ones, all in the tool frame. The
//! force law's output `x_f` (eq. 2, `x_f = K_f (F_d - F)`) and the planned
//! displacement `x_p` are merged by the compliance selection matrix `S`:
//!
//! ```text
//! y_d = S x_f + (I - S) x_p          (Nemec & Zlajpah 1994 eq. 1)
//! ```
//!
//! `S` is the diagonal 0/1 matrix of the RRL command FSEL (Nemec & Zlajpah 1994 §3), which
//! also says on which sensor channel each force-controlled axis reads its
//! force: that is [`Selection`].

use nalgebra::{SMatrix, SVector};

use crate::Scalar;
use crate::error::{ConfigError, Interval, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("Selection");

/// The compliance selection of Nemec & Zlajpah 1994 §3 (`FSEL s1 .. sN`) for `N` task axes
/// in the tool frame (for `N = 6`: x, y, z, roll, pitch, yaw) and a sensor of
/// `M` channels.
///
/// Entry `k` of axis `i`:
/// - `k = 0`: axis `i` is position controlled;
/// - `k ≠ 0`: axis `i` is force controlled and reads its force on sensor
///   channel `|k|` (1-based, as in FSEL); `k < 0` reverses the sign of that
///   channel.
///
/// `S = diag(s_i)` with `s_i = 1` on force axes, 0 on position axes. Valid
/// when every `|k| <= M` and no channel is used by two axes. The sensor has
/// fewer than 255 channels (an `i8` entry names at most 128; a larger `M`
/// does not compile).
///
/// Nemec & Zlajpah's deburring program (Fig. 8) uses `FSEL 0 1 0 0 2 3` with a
/// three-channel wrist sensor: force along y from channel 1, the torques
/// about pitch and yaw from channels 2 and 3, position along x, z and roll:
///
/// ```
/// use forcectl::Selection;
/// use nalgebra::{SVector, Vector3};
/// let sel = Selection::<6, 3>::new([0, 1, 0, 0, 2, 3]).unwrap();
/// let wrist = Vector3::new(70.0, 0.4, -0.2); // channel 1: N; channels 2, 3: N m
/// assert_eq!(sel.forces(&wrist), SVector::<f64, 6>::new(0.0, 70.0, 0.0, 0.0, 0.4, -0.2));
///
/// let x_f = SVector::<f64, 6>::repeat(1.0); // force-law output
/// let x_p = SVector::<f64, 6>::repeat(2.0); // planned displacement
/// assert_eq!(sel.combine(&x_f, &x_p), SVector::<f64, 6>::new(2.0, 1.0, 2.0, 2.0, 1.0, 1.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Selection<const N: usize, const M: usize> {
    /// The FSEL vector, decoded once, not on every tick. `|fsel| − 1` per
    /// axis, wrapped: the 0-based channel of a force axis, `u8::MAX` on a
    /// position axis (not a channel: `M < 255`).
    channel: [u8; N],
    /// Whether the axis reverses its channel's sign (`fsel < 0`).
    reversed: [bool; N],
}

impl<const N: usize, const M: usize> Selection<N, M> {
    /// Validates an FSEL vector. Errors name field `fsel`, the axis (0-based)
    /// and the entry: [`Rule::Within`] `[-M, M]` for a channel the sensor
    /// does not have, [`Rule::Distinct`] for a channel already used by an
    /// earlier axis (in either sign).
    pub const fn new(fsel: [i8; N]) -> Result<Self, ConfigError> {
        let mut i = 0;
        while i < N {
            let k = fsel[i].unsigned_abs() as usize;
            if k > M {
                let m = M as f64;
                return Err(CHECK.error("fsel", fsel[i] as f64, Rule::Within(Interval::closed(-m, m))).at_axis(i));
            }
            let mut j = 0;
            while k != 0 && j < i {
                if fsel[j].unsigned_abs() as usize == k {
                    return Err(CHECK.error("fsel", fsel[i] as f64, Rule::Distinct).at_axis(i));
                }
                j += 1;
            }
            i += 1;
        }
        Ok(Self::decoded(fsel))
    }

    /// Pure position control on every axis (`S = 0`).
    pub const fn position_only() -> Self {
        Self::decoded([0; N])
    }

    /// The selection of a valid `fsel`, with its channels and signs.
    const fn decoded(fsel: [i8; N]) -> Self {
        // FSEL entries are `i8`: no entry names a channel past 128.
        const { assert!(M < u8::MAX as usize, "a Selection's sensor has fewer than 255 channels") };
        let (mut channel, mut reversed) = ([u8::MAX; N], [false; N]);
        let mut i = 0;
        while i < N {
            channel[i] = fsel[i].unsigned_abs().wrapping_sub(1);
            reversed[i] = fsel[i] < 0;
            i += 1;
        }
        Self { channel, reversed }
    }

    /// The FSEL vector.
    pub const fn fsel(&self) -> [i8; N] {
        let mut fsel = [0; N];
        let mut i = 0;
        while i < N {
            if self.channel[i] != u8::MAX {
                // `i16`: the channel of `-128` is 127, and `127 + 1` is no `i8`.
                let k = self.channel[i] as i16 + 1;
                fsel[i] = (if self.reversed[i] { -k } else { k }) as i8;
            }
            i += 1;
        }
        fsel
    }

    /// Whether `axis` (0-based) is force controlled; false for an axis `>= N`.
    pub const fn is_force(&self, axis: usize) -> bool {
        axis < N && self.channel[axis] != u8::MAX
    }

    /// The 0-based sensor channel and sign (`+1`/`-1`) that `axis` reads, or
    /// `None` for a position axis (or an axis `>= N`).
    pub const fn channel(&self, axis: usize) -> Option<(usize, i8)> {
        if !self.is_force(axis) {
            return None;
        }
        Some((self.channel[axis] as usize, if self.reversed[axis] { -1 } else { 1 }))
    }

    /// The per-axis forces routed from the conditioned sensor channels: on a
    /// force axis the selected channel with its sign, 0 on a position axis.
    /// Units those of the channels (N, N m).
    #[inline]
    pub fn forces<T: Scalar>(&self, channels: &SVector<T, M>) -> SVector<T, N> {
        SVector::from_fn(|i, _| match channels.get(usize::from(self.channel[i])) {
            Some(&v) if self.reversed[i] => -v,
            Some(&v) => v,
            None => T::zero(),
        })
    }

    /// The compliance selection matrix `S` of Nemec & Zlajpah 1994 eq. 1: diagonal, 1 on
    /// force axes, 0 on position axes.
    pub fn matrix<T: Scalar>(&self) -> SMatrix<T, N, N> {
        SMatrix::from_fn(|i, j| if i == j && self.is_force(i) { T::one() } else { T::zero() })
    }

    /// Nemec & Zlajpah 1994 eq. 1, `y_d = S x_f + (I - S) x_p`: `x_f` (force-law output) on
    /// force axes, `x_p` (planned displacement) on position axes, in the tool
    /// frame. Computed by selection, not by multiplication, so a non-finite
    /// entry on an unselected axis does not leak into `y_d`.
    #[inline]
    pub fn combine<T: Scalar>(&self, x_f: &SVector<T, N>, x_p: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| if self.is_force(i) { x_f[i] } else { x_p[i] })
    }
}
