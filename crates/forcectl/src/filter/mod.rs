//! Signal filters, discretised by the bilinear (Tustin) transform.
//!
//! - [`LowPass`]: the first-order anti-alias low-pass `a/(s+a)` that Nemec & Zlajpah 1994
//!   (§2) puts in the force feedback (a = 50 rad/s);
//! - [`StateVariableFilter`]: `s/(b s + 1)`, Nemec & Zlajpah 1994 eq. 16, which gives the
//!   filtered derivatives used by the stiffness estimator.
//!
//! Both map `s = (2/T)(z-1)/(z+1)`: the DC gain and stability are exact, no
//! sample of delay is added, and the frequency axis is warped as
//! `ω_c = (2/T) tan(ω T / 2)`, which is below 1 % for `ω T < 0.35`. Both
//! filters ignore a non-finite input sample (the output is held), so one NaN
//! never poisons their state. Both are one first-order section
//! `y(k) = p y(k-1) + n(u(k), u(k-1))` with their own numerator `n`.

mod lowpass;
mod section;
mod svf;

pub use lowpass::{LowPass, LowPassConfig};
pub use svf::{StateVariableFilter, StateVariableFilterConfig};
