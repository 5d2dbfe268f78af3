//! The adaptive main tick of the benchmarks: the controller and its seeded
//! inputs (`benches/core.rs`'s `tick/...`, `benches/link.rs`'s cycles).

use forcectl::adapt::Adaptive;
use forcectl::controller::{ControllerInput, ForceController, ForceControllerConfig};
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, GuardConfig, OuterLaw, OuterLawConfig, OutputLimits, Scalar, Selection,
    StiffnessEstimatorConfig,
};
use nalgebra::SVector;

use super::{TABLE, motion, uniform};

fn v<T: Scalar, const N: usize>(x: f64) -> SVector<T, N> {
    SVector::repeat(T::of(x))
}

/// Positions pressing into a 350 N/rad contact with enough motion for every
/// sample to update the estimator, and the forces they give.
pub fn contact_samples<T: Scalar, const N: usize>() -> (Vec<SVector<T, N>>, Vec<SVector<T, N>>) {
    let x = motion::<T, N>(6, 0.015, 0.002, 1e-6);
    let noise = uniform::<T, N>(7, -0.02, 0.02);
    let f = x.iter().zip(&noise).map(|(x, n)| x * T::of(350.0) + n).collect();
    (x, f)
}

/// The controller of `tests/no_alloc.rs`'s whole-tick test: conditioning,
/// FSEL routing, PIV behind the adaptive gain (estimator + gain), hybrid
/// combination and guard, on `N` axes and `N` sensor channels.
pub type Controller<T, const N: usize> = ForceController<T, Adaptive<T, OuterLaw<T, N>, N>, N, N>;

pub fn controller<T: Scalar, const N: usize>(fsel: [i8; N]) -> Controller<T, N> {
    let limits = OutputLimits { max: v(0.05), max_rate: v(0.5), period: T::of(0.01) };
    let piv = OuterLaw::new(OuterLawConfig::piv(v(0.001), v(0.0001), v(0.03), limits)).unwrap();
    let est = StiffnessEstimatorConfig::nominal(v(350.0), v(1e-4));
    let gain = AdaptiveGainConfig { k0: v(0.35), gain_min: v(1e-5), gain_max: v(0.01), initial_gain: v(0.001) };
    let mut law = Adaptive::new(piv, est, gain).unwrap();
    law.arm();
    let cfg = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: v(200.0),
            saturation: v(150.0),
            deadband: v(0.05),
            bias: v(0.1),
            stuck_samples: 50,
        },
        selection: Selection::new(fsel).unwrap(),
        guard: GuardConfig { max_speed: v(0.1), max_deviation: v(1.0), max_force: v(180.0), period: T::of(0.01) },
        contact_threshold: v(1.0),
    };
    ForceController::new(cfg, law).unwrap()
}

/// Inputs of a pressing, moving contact: every force channel reads
/// `350 x` + noise (about 5 N, above the 1 N contact threshold), so every
/// force axis is in contact and excited and adapts on every tick.
pub fn tick_inputs<T: Scalar, const N: usize>() -> Vec<ControllerInput<T, N, N>> {
    let (x, f) = contact_samples::<T, N>();
    let vel = uniform::<T, N>(11, -0.01, 0.01);
    (0..TABLE)
        .map(|k| ControllerInput {
            raw: f[k] + v(0.1),
            gravity: SVector::zeros(),
            force_ref: v(5.0),
            path: x[k],
            position: x[k],
            velocity: vel[k],
        })
        .collect()
}
