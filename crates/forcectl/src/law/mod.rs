//! Outer force laws: Pérez-Ubeda et al. 2020 Table 1 and the incremental PI of Nemec & Zlajpah 1994 eq. 9.
//!
//! An outer force law turns the force error `e = f_d - f` (N) of each
//! force-controlled axis into a command `u` for the robot's own motion loop
//! (a position offset, a position increment or a velocity, depending on the
//! inner loop; Pérez-Ubeda et al. 2020 Fig. 1, Nemec & Zlajpah 1994 eq. 2).
//!
//! - [`OuterLaw`]: the general law of Pérez-Ubeda et al. 2020 Table 1,
//!   `u = K_p e + K_d de/dt + K_i ∫e dt − K_v ẋ + K_ff f_d`, with named
//!   configurations for P, PD (eq. 6), PV (eq. 7), PI, PID (eq. 8), PIV (eq. 9)
//!   and P+FF (eq. 10); anti-windup, bumpless gain change and bumpless engage.
//! - [`IncrementalPi`]: Nemec & Zlajpah 1994 eq. 9, `q_d(k) = q_d(k-1) + K_f (e(k) − ξ e(k-1))`,
//!   the law the adaptive gain of Nemec & Zlajpah 1994 §2.3 retunes every tick.
//! - [`ForceLaw`] and [`AdaptableGain`]: what the composed controller
//!   ([`crate::controller`]) needs of a law, implemented by both laws.
//! - [`OutputLimits`] and [`Limiter`]: the magnitude and rate limits every law
//!   applies to its output, reporting per axis which side saturated
//!   ([`Saturation`]) for anti-windup.
//!
//! # Sign convention (all laws)
//!
//! A positive error means too little force. Every law's output `u` is
//! positive in the direction that increases the measured force (into the
//! environment), so all gains are non-negative; a velocity `ẋ` is measured
//! along the same direction as `u`.
//!
//! # Robustness (all laws)
//!
//! A non-finite input entry (NaN or ±inf) never reaches the state: its axis
//! holds its last output for that step. For any input whatsoever every output
//! is finite and within its magnitude and rate limits: where a sum of terms
//! would overflow (only for absurd inputs or gains), each term is clamped to
//! `±MAX/8` of the scalar type (about `±4e37` in `f32`) first, so no `inf −
//! inf` can make a NaN; the transfer offset, the integral bound and the
//! coefficients `K_d/T` and `K_i T` are kept within the same `±MAX/8` (a
//! subnormal period would otherwise make `1/T` infinite).
//!
//! # Cost
//!
//! The step path has no division, square root or loop other than over the
//! `N` axes; everything that depends only on the configuration (`K_d/T`,
//! `K_i T`, `K_f ξ`, `max_rate T`, `exp(−T/τ)`) is computed in `new` and
//! `set_gains`/`set_gain`. The rarely taken paths (saturated integration,
//! clamped terms) are kept out of line.

mod incremental_pi;
pub(crate) mod interface;
mod limits;
mod outer;

pub use incremental_pi::{IncrementalPi, IncrementalPiConfig};
pub use interface::{AdaptableGain, ForceLaw, LawInput, ScaledLaw};
pub use limits::{Limiter, OutputLimits, Saturation};
pub use outer::{DEFAULT_TRANSFER_TIME_CONSTANT, OuterGains, OuterInput, OuterLaw, OuterLawConfig};

use crate::Scalar;
use crate::scalar::clamp_abs;

/// The bound `MAX/8` of the scalar type that intermediate terms are clamped
/// to: eight such terms sum to a finite value.
#[inline(always)]
fn big<T: Scalar>() -> T {
    T::max_value().map_or(T::of(1e30), |m| m * T::of(0.125))
}
