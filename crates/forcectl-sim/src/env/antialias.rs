//! The analog anti-alias filter in front of the force sampler.

use forcectl::ConfigError;
use forcectl::validate::Check;

const CHECK: Check = Check::new("AntiAlias");

/// The analog first-order anti-alias filter `a/(s+a)` of Nemec & Zlajpah 1994 §2 (a = 50
/// rad/s) on the measured force, integrated with the plant at the fine step.
///
/// It is the analog circuit before the A/D converter, so it runs on the
/// plant's fine time grid, not at the sampler's rate. (The core's
/// `forcectl::filter::LowPass` is a digital Tustin filter that runs at the
/// controller's sampling rate: another thing.)
///
/// Discretisation: exact for an input that is linear over each step
/// (first-order hold between the force at the step's start and end), with
/// `p = e^{−a h}`:
///
/// ```text
/// y(k+1) = p y(k) + (1 − p) u(k) + (u(k+1) − u(k)) (1 − (1 − p)/(a h))
/// ```
///
/// so a constant force is followed exactly and a ramp with an error of the
/// order of `h²`.
///
/// ```
/// use forcectl_sim::env::AntiAlias;
/// let mut f = AntiAlias::new(50.0, 100_000).unwrap();
/// for _ in 0..200 { f.step(1.0, 1.0); } // 20 ms = one time constant
/// assert!((f.output() - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct AntiAlias {
    pole: f64,
    p: f64,
    ramp: f64,
    y: f64,
}

impl AntiAlias {
    /// The filter with pole `pole` (rad/s, > 0) stepped every `step_ns`
    /// (> 0), at rest.
    pub fn new(pole: f64, step_ns: u64) -> Result<Self, ConfigError> {
        let a = CHECK.positive("pole", pole)?;
        let h = CHECK.positive("step_ns", step_ns as f64)? * 1e-9;
        let ah = a * h;
        let p = (-ah).exp();
        // 1 − (1 − p)/(ah), by expm1 to keep its precision for small ah.
        let ramp = 1.0 + (-ah).exp_m1() / ah;
        Ok(Self { pole: a, p, ramp, y: 0.0 })
    }

    /// The pole `a`, rad/s.
    pub fn pole(&self) -> f64 {
        self.pole
    }

    /// One fine step with the input going linearly from `u_start` to `u_end`.
    pub fn step(&mut self, u_start: f64, u_end: f64) -> f64 {
        self.y = self.p * self.y + (1.0 - self.p) * u_start + (u_end - u_start) * self.ramp;
        self.y
    }

    /// The present output.
    pub fn output(&self) -> f64 {
        self.y
    }

    /// Steady state at `value`.
    pub fn reset(&mut self, value: f64) {
        self.y = value;
    }
}
