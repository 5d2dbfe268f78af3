//! Sensor conditioning, tool gravity and CALIBRATE FS against hand-computed
//! values, closed-form wrenches and synthetic calibration data.

use std::f64::consts::{FRAC_PI_2, PI};

use forcectl::sensor::{
    BiasCalibration, BiasCalibrationConfig, CalibrationStatus, Conditioner, ConditionerConfig, Refusal,
    STANDARD_GRAVITY, SensorFault, ToolGravity, ToolGravityConfig, ToolIdentification, ToolIdentificationConfig,
    ToolModel,
};
use forcectl::{ConfigError, Interval, Rule, Scalar};
use nalgebra::{Matrix3, Rotation3, SVector, Vector3};
use proptest::prelude::*;

type V3 = Vector3<f64>;
type W6 = SVector<f64, 6>;

const G: f64 = STANDARD_GRAVITY;

fn assert_err(e: ConfigError, block: &str, field: &str, axis: Option<usize>, value: f64, rule: Rule) {
    assert_eq!((e.block, e.field, e.axis, e.rule), (block, field, axis, rule), "{e}");
    assert!(e.value == value || (e.value.is_nan() && value.is_nan()), "value {} != {value} ({e})", e.value);
}

/// A deterministic uniform sequence in [-1, 1] (64-bit LCG, top bits).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

// ---------------------------------------------------------------- conditioning

fn cfg3() -> ConditionerConfig<f64, 3> {
    ConditionerConfig {
        range: V3::new(200.0, 200.0, 10.0),
        saturation: V3::new(150.0, 150.0, 8.0),
        deadband: V3::zeros(),
        bias: V3::zeros(),
        stuck_samples: 0,
    }
}

#[test]
fn bias_is_subtracted() {
    let mut c = Conditioner::new(ConditionerConfig { bias: V3::new(1.5, -2.0, 0.25), ..cfg3() }).unwrap();
    let out = c.step(&V3::new(10.0, -10.0, 0.0), &V3::zeros());
    assert_eq!(out.fault, None);
    assert_eq!(out.value, V3::new(8.5, -8.0, -0.25));
}

#[test]
fn tool_gravity_is_subtracted_after_bias() {
    let mut c = Conditioner::new(ConditionerConfig { bias: V3::new(1.0, 0.0, 0.5), ..cfg3() }).unwrap();
    let out = c.step(&V3::new(20.0, 5.0, 1.0), &V3::new(4.0, -3.0, 0.25));
    assert_eq!(out.value, V3::new(15.0, 8.0, 0.25));
}

#[test]
fn saturation_clamps_the_compensated_value() {
    // Bias moves a reading inside the range past the saturation: 149 - (-2) = 151 -> 150.
    let mut c = Conditioner::new(ConditionerConfig { bias: V3::new(-2.0, 2.0, 0.0), ..cfg3() }).unwrap();
    let out = c.step(&V3::new(149.0, -190.0, -9.5), &V3::zeros());
    assert_eq!(out.fault, None);
    assert_eq!(out.value, V3::new(150.0, -150.0, -8.0));
    let out = c.step(&V3::new(147.0, -147.0, 7.0), &V3::zeros());
    assert_eq!(out.value, V3::new(149.0, -149.0, 7.0));
}

#[test]
fn deadband_is_continuous_soft_threshold() {
    let mut c = Conditioner::new(ConditionerConfig { deadband: V3::new(0.5, 0.5, 0.5), ..cfg3() }).unwrap();
    // (input, expected): zero inside [-d, d], shifted by d outside.
    let cases = [(0.3, 0.0), (0.5, 0.0), (-0.5, 0.0), (0.8, 0.3), (-2.0, -1.5), (100.0, 99.5)];
    for (x, y) in cases {
        let out = c.step(&V3::new(x, -x, 0.0), &V3::zeros());
        assert!((out.value[0] - y).abs() < 1e-12, "{x} -> {} (expected {y})", out.value[0]);
        assert!((out.value[1] + y).abs() < 1e-12);
    }
    // No step at the threshold: just above d the output is just above 0.
    let out = c.step(&V3::new(0.5 + 1e-9, 0.0, 0.0), &V3::zeros());
    assert!(out.value[0] > 0.0 && out.value[0] < 2e-9);
    // Saturation applies before the deadband: |y| <= saturation - d.
    let out = c.step(&V3::new(199.0, 0.0, 9.9), &V3::zeros());
    assert_eq!(out.value, V3::new(149.5, 0.0, 7.5));
}

#[test]
fn not_finite_is_detected_on_its_sample_and_held_out() {
    let mut c = Conditioner::new(cfg3()).unwrap();
    let z = V3::zeros();
    let good = c.step(&V3::new(1.0, 2.0, 3.0), &z);
    assert_eq!(good.fault, None);
    for (bad, ch) in [(f64::NAN, 1), (f64::INFINITY, 1), (f64::NEG_INFINITY, 1)] {
        let out = c.step(&V3::new(50.0, bad, 4.0), &z);
        assert_eq!(out.fault, Some(SensorFault::NotFinite { channel: ch }));
        // The whole sample is withheld, the good channels 0 and 2 too.
        assert_eq!(out.value, V3::new(1.0, 2.0, 3.0));
    }
    // Recovery on the next good sample.
    let out = c.step(&V3::new(5.0, 6.0, 7.0), &z);
    assert_eq!(out.fault, None);
    assert_eq!(out.value, V3::new(5.0, 6.0, 7.0));
}

#[test]
fn out_of_range_is_detected_beyond_the_range_only() {
    let mut c = Conditioner::new(cfg3()).unwrap();
    let z = V3::zeros();
    assert_eq!(c.step(&V3::new(200.0, -200.0, 10.0), &z).fault, None); // |x| = range is in range
    assert_eq!(c.output(), &V3::new(150.0, -150.0, 8.0));
    let out = c.step(&V3::new(0.0, 0.0, -10.001), &z);
    assert_eq!(out.fault, Some(SensorFault::OutOfRange { channel: 2 }));
    assert_eq!(out.value, V3::new(150.0, -150.0, 8.0));
    let out = c.step(&V3::new(200.5, 0.0, 0.0), &z);
    assert_eq!(out.fault, Some(SensorFault::OutOfRange { channel: 0 }));
    let out = c.step(&V3::new(1.0, 1.0, 1.0), &z);
    assert_eq!((out.fault, out.value), (None, V3::new(1.0, 1.0, 1.0)));
}

#[test]
fn stuck_is_detected_on_the_nth_identical_reading() {
    let mut c = Conditioner::new(ConditionerConfig { stuck_samples: 4, ..cfg3() }).unwrap();
    let z = V3::zeros();
    let ch1 = [1.0, 2.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.5];
    let mut faults = Vec::new();
    let mut values = Vec::new();
    for (k, &x) in ch1.iter().enumerate() {
        // Channels 0 and 2 vary; channel 1 freezes at 3.0 from sample 2 on.
        let out = c.step(&V3::new(k as f64, x, -(k as f64) * 0.1), &z);
        faults.push(out.fault);
        values.push(out.value[0]);
    }
    let stuck = Some(SensorFault::Stuck { channel: 1 });
    // 3.0 arrives at samples 2..=6: the 4th identical reading is sample 5.
    assert_eq!(faults, vec![None, None, None, None, None, stuck, stuck, None]);
    // Samples 5 and 6 are withheld: the output stays at sample 4's.
    assert_eq!(values, vec![0.0, 1.0, 2.0, 3.0, 4.0, 4.0, 4.0, 7.0]);
}

#[test]
fn stuck_check_disabled_by_zero() {
    let mut c = Conditioner::new(cfg3()).unwrap();
    for _ in 0..1000 {
        assert_eq!(c.step(&V3::new(1.0, 1.0, 1.0), &V3::zeros()).fault, None);
    }
}

#[test]
fn first_faulted_channel_is_reported() {
    let mut c = Conditioner::new(cfg3()).unwrap();
    let out = c.step(&V3::new(1.0, 500.0, f64::NAN), &V3::zeros());
    assert_eq!(out.fault, Some(SensorFault::OutOfRange { channel: 1 }));
    // On one channel, not-finite before out-of-range.
    let out = c.step(&V3::new(f64::INFINITY, 500.0, 1.0), &V3::zeros());
    assert_eq!(out.fault, Some(SensorFault::NotFinite { channel: 0 }));
}

#[test]
fn non_finite_gravity_wrench_is_a_fault() {
    let mut c = Conditioner::new(cfg3()).unwrap();
    c.step(&V3::new(1.0, 1.0, 1.0), &V3::zeros());
    let out = c.step(&V3::new(2.0, 2.0, 2.0), &V3::new(0.0, 0.0, f64::NAN));
    assert_eq!(out.fault, Some(SensorFault::NotFinite { channel: 2 }));
    assert_eq!(out.value, V3::new(1.0, 1.0, 1.0));
}

#[test]
fn set_bias_validates_and_reset_forgets() {
    let mut c = Conditioner::new(ConditionerConfig { stuck_samples: 2, ..cfg3() }).unwrap();
    let e = c.set_bias(&V3::new(0.0, 250.0, 0.0)).unwrap_err();
    assert_err(e, "Conditioner", "bias", Some(1), 250.0, Rule::Within(Interval::closed(-200.0, 200.0)));
    assert_eq!(c.bias(), &V3::zeros());
    c.set_bias(&V3::new(1.0, 1.0, 1.0)).unwrap();
    assert_eq!(c.step(&V3::new(3.0, 3.0, 3.0), &V3::zeros()).value, V3::new(2.0, 2.0, 2.0));
    assert_eq!(c.step(&V3::new(3.0, 4.0, 5.0), &V3::zeros()).fault, Some(SensorFault::Stuck { channel: 0 }));
    c.reset();
    assert_eq!(c.output(), &V3::zeros());
    // The stuck run restarted: one more 3.0 is the first of a new run.
    assert_eq!(c.step(&V3::new(3.0, 4.0, 5.0), &V3::zeros()).fault, None);
}

fn condition_sequence<T: Scalar>() -> Vec<[f64; 6]> {
    let cfg = ConditionerConfig::<T, 6> {
        range: SVector::from_fn(|i, _| T::of(if i < 3 { 200.0 } else { 10.0 })),
        saturation: SVector::from_fn(|i, _| T::of(if i < 3 { 150.0 } else { 8.0 })),
        deadband: SVector::from_fn(|i, _| T::of(if i < 3 { 0.2 } else { 0.01 })),
        bias: SVector::from_fn(|i, _| T::of(0.3 * i as f64 - 0.7)),
        stuck_samples: 20,
    };
    let mut c = Conditioner::<T, 6>::new(cfg).unwrap();
    let mut rng = Lcg(7);
    (0..500)
        .map(|_| {
            let raw = SVector::<T, 6>::from_fn(|i, _| T::of(rng.next() * if i < 3 { 210.0 } else { 10.5 }));
            let g = SVector::<T, 6>::from_fn(|i, _| T::of(rng.next() * if i < 3 { 9.0 } else { 0.5 }));
            let out = c.step(&raw, &g);
            core::array::from_fn(|i| out.value[i].to_f64())
        })
        .collect()
}

#[test]
fn conditioning_f32_agrees_with_f64() {
    let (a, b) = (condition_sequence::<f32>(), condition_sequence::<f64>());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        for i in 0..6 {
            // f32 rounding: relative 1e-6 of the range.
            assert!((x[i] - y[i]).abs() <= 2e-4, "sample {k} channel {i}: {} vs {}", x[i], y[i]);
        }
    }
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -250.0..250.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => prop_oneof![Just(1e30), Just(-1e30), Just(f64::MAX), Just(f64::MIN), Just(1e300)],
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn conditioning_never_leaks_a_bad_sample(
        samples in proptest::collection::vec(proptest::array::uniform3(wild()), 1..40),
        gravity in proptest::array::uniform3(-20.0..20.0f64),
    ) {
        let cfg = ConditionerConfig { deadband: V3::new(0.5, 0.0, 0.1), bias: V3::new(3.0, -2.0, 0.5), ..cfg3() };
        let mut c = Conditioner::new(cfg).unwrap();
        let g = V3::from(gravity);
        for s in samples {
            let before = *c.output();
            let out = c.step(&V3::from(s), &g);
            let bad = (0..3).find(|&i| !s[i].is_finite() || s[i].abs() > cfg.range[i]);
            for i in 0..3 {
                prop_assert!(out.value[i].is_finite());
                prop_assert!(out.value[i].abs() <= cfg.saturation[i] - cfg.deadband[i]);
            }
            match bad {
                Some(i) => {
                    prop_assert_eq!(out.fault.map(|f| f.channel()), Some(i));
                    prop_assert_eq!(out.value, before);
                }
                None => {
                    prop_assert_eq!(out.fault, None);
                    for i in 0..3 {
                        let y = (s[i] - cfg.bias[i] - g[i]).clamp(-cfg.saturation[i], cfg.saturation[i]);
                        let d = cfg.deadband[i];
                        let y = y.signum() * (y.abs() - d).max(0.0);
                        prop_assert!((out.value[i] - y).abs() <= 1e-12);
                    }
                }
            }
        }
    }
}

/// Readings from a small pool, so that runs of identical readings (stuck
/// channels) are common: in range, out of range (|x| > 200 on channel 0),
/// and not finite.
fn pooled() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => Just(1.0),
        3 => Just(-2.5),
        1 => Just(250.0),
        1 => Just(f64::NAN),
        1 => Just(f64::NEG_INFINITY),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The fault of every sample is the one the documentation gives, found
    /// channel by channel with a model of the run counts: the first channel
    /// that is not finite (reading or corrected value), out of range, or
    /// stuck (`stuck_samples` identical readings, the run counted over every
    /// sample, faulted or not), in that order on the channel.
    #[test]
    fn the_fault_is_the_first_channel_by_the_documented_order(
        samples in proptest::collection::vec(proptest::array::uniform3(pooled()), 1..60),
        gravity in proptest::array::uniform3(prop_oneof![4 => Just(0.5), 1 => Just(f64::INFINITY)]),
    ) {
        let cfg = ConditionerConfig { stuck_samples: 3, deadband: V3::new(0.5, 0.0, 0.1), ..cfg3() };
        let mut c = Conditioner::new(cfg).unwrap();
        let g = V3::from(gravity);
        let (mut prev, mut run) = ([0.0f64; 3], [0u32; 3]);
        let mut last = V3::zeros();
        for s in samples {
            for i in 0..3 {
                run[i] = if run[i] > 0 && s[i] == prev[i] { run[i] + 1 } else { 1 };
                prev[i] = s[i];
            }
            let expected = (0..3).find_map(|i| {
                let y = s[i] - cfg.bias[i] - g[i];
                if !s[i].is_finite() || !y.is_finite() {
                    Some(SensorFault::NotFinite { channel: i })
                } else if s[i].abs() > cfg.range[i] {
                    Some(SensorFault::OutOfRange { channel: i })
                } else if run[i] >= 3 {
                    Some(SensorFault::Stuck { channel: i })
                } else {
                    None
                }
            });
            let out = c.step(&V3::from(s), &g);
            prop_assert_eq!(out.fault, expected);
            if expected.is_none() {
                last = V3::from_fn(|i, _| {
                    let y = (s[i] - cfg.bias[i] - g[i]).clamp(-cfg.saturation[i], cfg.saturation[i]);
                    y.signum() * (y.abs() - cfg.deadband[i]).max(0.0)
                });
            }
            prop_assert_eq!(out.value, last);
        }
    }
}

// ---------------------------------------------------------------- bad conditioner configuration

#[test]
fn conditioner_range_must_be_positive() {
    let e = Conditioner::new(ConditionerConfig { range: V3::new(200.0, 0.0, 10.0), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "range", Some(1), 0.0, Rule::Positive);
}

#[test]
fn conditioner_range_must_be_finite() {
    let e = Conditioner::new(ConditionerConfig { range: V3::new(200.0, 200.0, f64::INFINITY), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "range", Some(2), f64::INFINITY, Rule::Finite);
}

#[test]
fn conditioner_saturation_must_be_positive() {
    let e = Conditioner::new(ConditionerConfig { saturation: V3::new(-1.0, 150.0, 8.0), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "saturation", Some(0), -1.0, Rule::Positive);
}

#[test]
fn conditioner_saturation_must_not_exceed_range() {
    let e = Conditioner::new(ConditionerConfig { saturation: V3::new(150.0, 150.0, 12.0), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "saturation", Some(2), 12.0, Rule::AtMost(10.0));
}

#[test]
fn conditioner_deadband_must_be_non_negative() {
    let e = Conditioner::new(ConditionerConfig { deadband: V3::new(0.0, -0.1, 0.0), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "deadband", Some(1), -0.1, Rule::NonNegative);
}

#[test]
fn conditioner_deadband_must_be_below_saturation() {
    let e = Conditioner::new(ConditionerConfig { deadband: V3::new(0.0, 0.0, 8.0), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "deadband", Some(2), 8.0, Rule::BelowField("saturation"));
}

#[test]
fn conditioner_bias_must_be_finite() {
    let e = Conditioner::new(ConditionerConfig { bias: V3::new(f64::NAN, 0.0, 0.0), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "bias", Some(0), f64::NAN, Rule::Finite);
}

#[test]
fn conditioner_bias_must_lie_within_range() {
    let e = Conditioner::new(ConditionerConfig { bias: V3::new(0.0, 0.0, -10.5), ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "bias", Some(2), -10.5, Rule::Within(Interval::closed(-10.0, 10.0)));
}

#[test]
fn conditioner_stuck_samples_must_be_zero_or_at_least_two() {
    let e = Conditioner::new(ConditionerConfig { stuck_samples: 1, ..cfg3() }).unwrap_err();
    assert_err(e, "Conditioner", "stuck_samples", None, 1.0, Rule::AtLeast(2.0));
    assert!(Conditioner::new(ConditionerConfig { stuck_samples: 2, ..cfg3() }).is_ok());
}

// ---------------------------------------------------------------- tool gravity

fn tool_gravity(mass: f64, com: V3) -> ToolGravity<f64> {
    ToolGravity::new(ToolGravityConfig { tool: ToolModel { mass, com }, gravity: V3::new(0.0, 0.0, -G) }).unwrap()
}

fn close6(a: &W6, b: &W6, tol: f64) {
    assert!((a - b).amax() < tol, "\n{a}\nvs\n{b}");
}

#[test]
fn wrench_with_sensor_z_up_and_down() {
    let c = V3::new(0.02, -0.01, 0.1);
    let grav = tool_gravity(1.5, c);
    let w = 1.5 * G; // 14.709975 N
    // Sensor aligned with the base (z up): the weight pulls along -z.
    // τ = c × (0, 0, -w) = (cy·(-w), -cx·(-w), 0) = (0.01 w, 0.02 w, 0).
    close6(&grav.wrench(&Rotation3::identity()), &W6::new(0.0, 0.0, -w, 0.14709975, 0.2941995, 0.0), 1e-12);
    // Sensor z down (half-turn about x): the weight pulls along +z, torques reverse.
    let down = Rotation3::from_axis_angle(&Vector3::x_axis(), PI);
    close6(&grav.wrench(&down), &W6::new(0.0, 0.0, w, -0.14709975, -0.2941995, 0.0), 1e-12);
}

#[test]
fn wrench_with_sensor_tilted_90_degrees() {
    let c = V3::new(0.02, -0.01, 0.1);
    let grav = tool_gravity(1.5, c);
    let w = 1.5 * G;
    // +90° about base y: the sensor x axis points down, f = (w, 0, 0);
    // τ = c × f = (0, cz w, -cy w).
    let tilt = Rotation3::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2);
    close6(&grav.wrench(&tilt), &W6::new(w, 0.0, 0.0, 0.0, 0.1 * w, 0.01 * w), 1e-12);
    // +90° about base x: the sensor y axis points up, f = (0, -w, 0); τ = (cz w, 0, -cx w).
    let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
    close6(&grav.wrench(&tilt), &W6::new(0.0, -w, 0.0, 0.1 * w, 0.0, -0.02 * w), 1e-12);
}

#[test]
fn wrench_at_arbitrary_rotation_matches_independent_computation() {
    let (m, c) = (0.73, V3::new(-0.031, 0.047, 0.118));
    let grav = tool_gravity(m, c);
    let (roll, pitch, yaw) = (0.3_f64, -0.7_f64, 1.9_f64);
    // R = Rz(yaw) Ry(pitch) Rx(roll), written out by hand.
    let (cr, sr, cp, sp, cy, sy) = (roll.cos(), roll.sin(), pitch.cos(), pitch.sin(), yaw.cos(), yaw.sin());
    let r = Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    );
    // f = R^T (0, 0, -m g): minus m g times the third row of R.
    let f = [-m * G * r[(2, 0)], -m * G * r[(2, 1)], -m * G * r[(2, 2)]];
    let t = [c.y * f[2] - c.z * f[1], c.z * f[0] - c.x * f[2], c.x * f[1] - c.y * f[0]];
    let got = grav.wrench(&Rotation3::from_euler_angles(roll, pitch, yaw));
    close6(&got, &W6::new(f[0], f[1], f[2], t[0], t[1], t[2]), 1e-12);
    // Invariants: |f| = m g; the torque is orthogonal to the force.
    let fv = got.fixed_rows::<3>(0).into_owned();
    let tv = got.fixed_rows::<3>(3).into_owned();
    assert!((fv.norm() - m * G).abs() < 1e-12);
    assert!(fv.dot(&tv).abs() < 1e-12);
}

#[test]
fn massless_tool_has_no_wrench() {
    let grav = tool_gravity(0.0, V3::new(0.0, 0.0, 0.2));
    assert_eq!(grav.wrench(&Rotation3::from_euler_angles(0.4, 0.2, -1.0)), W6::zeros());
}

#[test]
fn gravity_f32_agrees_with_f64() {
    let c = V3::new(-0.031, 0.047, 0.118);
    let g64 = tool_gravity(0.73, c);
    let g32 = ToolGravity::new(ToolGravityConfig {
        tool: ToolModel { mass: 0.73_f32, com: c.cast::<f32>() },
        gravity: Vector3::new(0.0, 0.0, -G as f32),
    })
    .unwrap();
    for k in 0..50 {
        let (a, b, y) = (0.13 * k as f64, -0.07 * k as f64, 0.29 * k as f64);
        let w64 = g64.wrench(&Rotation3::from_euler_angles(a, b, y));
        let w32 = g32.wrench(&Rotation3::from_euler_angles(a as f32, b as f32, y as f32));
        assert!((w32.cast::<f64>() - w64).amax() < 1e-5, "{k}");
    }
}

#[test]
fn tool_gravity_mass_must_be_non_negative() {
    let cfg = ToolGravityConfig { tool: ToolModel { mass: -0.1, com: V3::zeros() }, gravity: V3::new(0.0, 0.0, -G) };
    assert_err(ToolGravity::new(cfg).unwrap_err(), "ToolGravity", "mass", None, -0.1, Rule::NonNegative);
}

#[test]
fn tool_gravity_com_must_be_finite() {
    let cfg = ToolGravityConfig {
        tool: ToolModel { mass: 1.0, com: V3::new(0.0, f64::NAN, 0.0) },
        gravity: V3::new(0.0, 0.0, -G),
    };
    assert_err(ToolGravity::new(cfg).unwrap_err(), "ToolGravity", "com", Some(1), f64::NAN, Rule::Finite);
}

#[test]
fn tool_gravity_vector_must_be_finite_and_non_zero() {
    let tool = ToolModel { mass: 1.0, com: V3::zeros() };
    let cfg = ToolGravityConfig { tool, gravity: V3::new(0.0, 0.0, f64::NEG_INFINITY) };
    assert_err(ToolGravity::new(cfg).unwrap_err(), "ToolGravity", "gravity", Some(2), f64::NEG_INFINITY, Rule::Finite);
    let cfg = ToolGravityConfig { tool, gravity: V3::zeros() };
    assert_err(ToolGravity::new(cfg).unwrap_err(), "ToolGravity", "gravity", None, 0.0, Rule::Positive);
}

// ---------------------------------------------------------------- bias calibration

fn bias_cfg(samples: u32) -> BiasCalibrationConfig<f64, 6> {
    BiasCalibrationConfig { samples, max_spread: W6::new(0.2, 0.2, 0.2, 0.02, 0.02, 0.02) }
}

const BIAS: [f64; 6] = [1.7, -3.2, 12.5, 0.11, -0.06, 0.031];

#[test]
fn bias_calibration_removes_the_known_tool_weight() {
    let bias = W6::from(BIAS);
    let grav = tool_gravity(0.9, V3::new(0.01, 0.0, 0.08));
    let pose = Rotation3::from_euler_angles(0.4, -0.3, 0.2);
    let load = grav.wrench(&pose);
    let mut cal = BiasCalibration::new(bias_cfg(200)).unwrap();
    let mut rng = Lcg(3);
    let mut status = cal.status();
    assert_eq!(status, CalibrationStatus::Collecting { have: 0, need: 200 });
    for k in 0..200 {
        let noise = W6::from_fn(|i, _| rng.next() * if i < 3 { 0.05 } else { 0.005 });
        status = cal.step(&(bias + load + noise), None, &load, false);
        if k == 99 {
            assert_eq!(status, CalibrationStatus::Collecting { have: 100, need: 200 });
        }
    }
    let CalibrationStatus::Done(done) = status else { panic!("{status:?}") };
    assert_eq!(done.tool, None);
    // Uniform noise ±0.05 N (σ = 0.029) averaged over 200 samples: σ_mean = 0.002 N.
    for i in 0..6 {
        let tol = if i < 3 { 0.01 } else { 0.001 };
        assert!((done.bias[i] - BIAS[i]).abs() < tol, "channel {i}: {}", done.bias[i]);
    }
    // Without the tool model the weight would have ended up in the bias.
    assert!((bias + load - done.bias).amax() > 1.0);
    // Done is final: further samples are ignored.
    assert_eq!(cal.step(&W6::repeat(100.0), None, &load, true), status);
}

#[test]
fn bias_calibration_refuses_in_contact_spread_and_faults() {
    let z = W6::zeros();
    let mut cal = BiasCalibration::new(bias_cfg(10)).unwrap();
    cal.step(&W6::from(BIAS), None, &z, false);
    assert_eq!(cal.step(&W6::from(BIAS), None, &z, true), CalibrationStatus::Refused(Refusal::InContact));
    assert_eq!(cal.step(&W6::from(BIAS), None, &z, false), CalibrationStatus::Refused(Refusal::InContact));

    cal.restart();
    cal.step(&W6::from(BIAS), None, &z, false);
    let mut touched = W6::from(BIAS);
    touched[2] += 0.25; // 0.25 N > 0.2 N spread bound on Fz
    assert_eq!(cal.step(&touched, None, &z, false), CalibrationStatus::Refused(Refusal::Spread { channel: 2 }));

    cal.restart();
    let fault = SensorFault::Stuck { channel: 4 };
    assert_eq!(cal.step(&W6::from(BIAS), Some(fault), &z, false), CalibrationStatus::Refused(Refusal::Fault(fault)));

    cal.restart();
    let mut nan = W6::from(BIAS);
    nan[5] = f64::NAN;
    let r = cal.step(&nan, None, &z, false);
    assert_eq!(r, CalibrationStatus::Refused(Refusal::Fault(SensorFault::NotFinite { channel: 5 })));

    cal.restart();
    let r = cal.step(&W6::from(BIAS), None, &W6::repeat(f64::INFINITY), false);
    assert_eq!(r, CalibrationStatus::Refused(Refusal::NonFiniteInput));
}

#[test]
fn bias_calibration_samples_must_be_at_least_one() {
    let e = BiasCalibration::new(bias_cfg(0)).unwrap_err();
    assert_err(e, "BiasCalibration", "samples", None, 0.0, Rule::AtLeast(1.0));
}

#[test]
fn bias_calibration_spread_bound_must_be_positive() {
    let mut cfg = bias_cfg(10);
    cfg.max_spread[3] = 0.0;
    assert_err(BiasCalibration::new(cfg).unwrap_err(), "BiasCalibration", "max_spread", Some(3), 0.0, Rule::Positive);
}

// ---------------------------------------------------------------- tool identification

const MASS: f64 = 0.85;
const COM: [f64; 3] = [0.012, -0.007, 0.065];

fn ident_cfg(poses: u32, samples_per_pose: u32) -> ToolIdentificationConfig<f64> {
    ToolIdentificationConfig {
        poses,
        samples_per_pose,
        max_spread: W6::new(0.1, 0.1, 0.1, 0.01, 0.01, 0.01),
        gravity: V3::new(0.0, 0.0, -G),
    }
}

/// Runs an identification over `poses` with synthetic readings `bias +
/// wrench(R) + noise` (uniform, ±`amp` N and ±`amp`/20 N m).
fn identify(poses: &[Rotation3<f64>], per_pose: u32, mass: f64, amp: f64) -> CalibrationStatus<f64, 6> {
    let grav = tool_gravity(mass, V3::from(COM));
    let mut id = ToolIdentification::new(ident_cfg(poses.len() as u32, per_pose)).unwrap();
    let mut rng = Lcg(11);
    let mut status = id.status();
    for (p, r) in poses.iter().enumerate() {
        for k in 0..per_pose {
            let noise = W6::from_fn(|i, _| rng.next() * amp * if i < 3 { 1.0 } else { 0.05 });
            status = id.step(&(W6::from(BIAS) + grav.wrench(r) + noise), None, r, false);
            let have = p as u32 * per_pose + k + 1;
            if have < poses.len() as u32 * per_pose {
                assert_eq!(status, CalibrationStatus::Collecting { have, need: poses.len() as u32 * per_pose });
            }
        }
    }
    status
}

fn four_poses() -> [Rotation3<f64>; 4] {
    [
        Rotation3::identity(),
        Rotation3::from_euler_angles(FRAC_PI_2, 0.0, 0.0),
        Rotation3::from_euler_angles(0.0, FRAC_PI_2, 0.3),
        Rotation3::from_euler_angles(2.5, -0.6, 1.0),
    ]
}

#[test]
fn identification_recovers_bias_mass_and_com_exactly_without_noise() {
    let CalibrationStatus::Done(done) = identify(&four_poses(), 5, MASS, 0.0) else { panic!() };
    let tool = done.tool.unwrap();
    assert!((done.bias - W6::from(BIAS)).amax() < 1e-9, "{}", done.bias);
    assert!((tool.mass - MASS).abs() < 1e-10);
    assert!((tool.com - V3::from(COM)).amax() < 1e-10);
}

#[test]
fn identification_recovers_bias_mass_and_com_from_noisy_samples() {
    // Noise ±0.02 N, ±0.001 N m, 50 samples per pose: the per-pose means are
    // good to ~0.002 N, so the bias to 0.01 N / 0.001 N m, the mass to 1 g and
    // the centre of mass (torque / 8.3 N) to 0.5 mm.
    let CalibrationStatus::Done(done) = identify(&four_poses(), 50, MASS, 0.02) else { panic!() };
    let tool = done.tool.unwrap();
    for i in 0..6 {
        let tol = if i < 3 { 0.01 } else { 0.001 };
        assert!((done.bias[i] - BIAS[i]).abs() < tol, "bias[{i}] = {}", done.bias[i]);
    }
    assert!((tool.mass - MASS).abs() < 1e-3, "mass {}", tool.mass);
    assert!((tool.com - V3::from(COM)).amax() < 5e-4, "com {}", tool.com);
}

#[test]
fn identification_with_three_axis_poses_is_accepted() {
    // Sensor z, x, y axes pointing down in turn: the minimal informative set.
    let poses = [
        Rotation3::from_axis_angle(&Vector3::x_axis(), PI),
        Rotation3::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
        Rotation3::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2),
    ];
    let CalibrationStatus::Done(done) = identify(&poses, 3, MASS, 0.0) else { panic!() };
    assert!((done.tool.unwrap().mass - MASS).abs() < 1e-10);
}

#[test]
fn identification_refuses_uninformative_orientations() {
    // Rotations about the vertical leave the gravity direction in the sensor unchanged.
    let about_vertical: Vec<_> = (0..4).map(|k| Rotation3::from_euler_angles(0.0, 0.0, 0.8 * k as f64)).collect();
    assert_eq!(identify(&about_vertical, 5, MASS, 0.0), CalibrationStatus::Refused(Refusal::NotInformative));
    // Only two distinct gravity directions: the centre of mass is not determined.
    let two = [
        Rotation3::identity(),
        Rotation3::from_euler_angles(0.0, 1.0, 0.0),
        Rotation3::from_euler_angles(0.0, 0.0, 2.0),
    ];
    assert_eq!(identify(&two, 5, MASS, 0.0), CalibrationStatus::Refused(Refusal::NotInformative));
    // Three directions 3° apart: refused too (MIN_RELATIVE_PIVOT: within about 5°).
    let d = 3_f64.to_radians();
    let close =
        [Rotation3::identity(), Rotation3::from_euler_angles(d, 0.0, 0.0), Rotation3::from_euler_angles(0.0, d, 0.0)];
    assert_eq!(identify(&close, 5, MASS, 0.0), CalibrationStatus::Refused(Refusal::NotInformative));
    // 10° apart: accepted.
    let d = 10_f64.to_radians();
    let wide =
        [Rotation3::identity(), Rotation3::from_euler_angles(d, 0.0, 0.0), Rotation3::from_euler_angles(0.0, d, 0.0)];
    assert!(matches!(identify(&wide, 5, MASS, 0.0), CalibrationStatus::Done(_)));
}

#[test]
fn identification_refuses_a_massless_tool() {
    assert_eq!(identify(&four_poses(), 5, 0.0, 0.0), CalibrationStatus::Refused(Refusal::NoToolWeight));
}

#[test]
fn identification_refuses_contact_spread_fault_and_bad_orientation() {
    let r = Rotation3::identity();
    let raw = W6::from(BIAS);
    let mut id = ToolIdentification::new(ident_cfg(3, 4)).unwrap();
    for _ in 0..5 {
        id.step(&raw, None, &r, false);
    }
    // Contact at the second pose: refused, and stays refused.
    assert_eq!(id.step(&raw, None, &r, true), CalibrationStatus::Refused(Refusal::InContact));
    assert_eq!(id.step(&raw, None, &r, false), CalibrationStatus::Refused(Refusal::InContact));

    id.restart();
    assert_eq!(id.status(), CalibrationStatus::Collecting { have: 0, need: 12 });
    id.step(&raw, None, &r, false);
    let mut bumped = raw;
    bumped[4] += 0.02;
    assert_eq!(id.step(&bumped, None, &r, false), CalibrationStatus::Refused(Refusal::Spread { channel: 4 }));

    id.restart();
    let f = SensorFault::OutOfRange { channel: 0 };
    assert_eq!(id.step(&raw, Some(f), &r, false), CalibrationStatus::Refused(Refusal::Fault(f)));

    id.restart();
    let bad = Rotation3::from_matrix_unchecked(Matrix3::from_element(f64::NAN));
    assert_eq!(id.step(&raw, None, &bad, false), CalibrationStatus::Refused(Refusal::NonFiniteInput));
}

#[test]
fn identification_spread_restarts_at_each_pose() {
    // Readings change by several newtons between poses; only the spread within a pose counts.
    let status = identify(&four_poses(), 10, MASS, 0.02);
    assert!(matches!(status, CalibrationStatus::Done(_)), "{status:?}");
}

fn identify_generic<T: Scalar>() -> ([f64; 6], f64, [f64; 3]) {
    let grav = ToolGravity::new(ToolGravityConfig {
        tool: ToolModel { mass: T::of(MASS), com: V3::from(COM).cast::<T>() },
        gravity: Vector3::new(T::zero(), T::zero(), T::of(-G)),
    })
    .unwrap();
    let cfg = ToolIdentificationConfig {
        poses: 4,
        samples_per_pose: 20,
        max_spread: SVector::<T, 6>::from_fn(|i, _| T::of(if i < 3 { 0.1 } else { 0.01 })),
        gravity: Vector3::new(T::zero(), T::zero(), T::of(-G)),
    };
    let mut id = ToolIdentification::<T>::new(cfg).unwrap();
    let mut rng = Lcg(5);
    let mut status = id.status();
    for r in four_poses() {
        let r = r.cast::<T>();
        for _ in 0..20 {
            let raw = SVector::<T, 6>::from_fn(|i, _| T::of(BIAS[i] + rng.next() * if i < 3 { 0.02 } else { 0.001 }))
                + grav.wrench(&r);
            status = id.step(&raw, None, &r, false);
        }
    }
    let CalibrationStatus::Done(done) = status else { panic!("{status:?}") };
    let tool = done.tool.unwrap();
    (
        core::array::from_fn(|i| done.bias[i].to_f64()),
        tool.mass.to_f64(),
        core::array::from_fn(|i| tool.com[i].to_f64()),
    )
}

#[test]
fn identification_f32_agrees_with_f64() {
    let (b32, m32, c32) = identify_generic::<f32>();
    let (b64, m64, c64) = identify_generic::<f64>();
    for i in 0..6 {
        assert!((b32[i] - b64[i]).abs() < 1e-4, "bias[{i}] {} vs {}", b32[i], b64[i]);
    }
    assert!((m32 - m64).abs() < 1e-5, "{m32} vs {m64}");
    for i in 0..3 {
        assert!((c32[i] - c64[i]).abs() < 1e-5, "com[{i}] {} vs {}", c32[i], c64[i]);
    }
}

#[test]
fn identification_needs_three_poses() {
    let e = ToolIdentification::new(ident_cfg(2, 10)).unwrap_err();
    assert_err(e, "ToolIdentification", "poses", None, 2.0, Rule::AtLeast(3.0));
}

#[test]
fn identification_needs_a_sample_per_pose() {
    let e = ToolIdentification::new(ident_cfg(3, 0)).unwrap_err();
    assert_err(e, "ToolIdentification", "samples_per_pose", None, 0.0, Rule::AtLeast(1.0));
}

#[test]
fn identification_spread_bound_must_be_positive() {
    let mut cfg = ident_cfg(3, 10);
    cfg.max_spread[1] = -0.1;
    let e = ToolIdentification::new(cfg).unwrap_err();
    assert_err(e, "ToolIdentification", "max_spread", Some(1), -0.1, Rule::Positive);
}

#[test]
fn identification_gravity_must_be_finite_and_non_zero() {
    let mut cfg = ident_cfg(3, 10);
    cfg.gravity = V3::new(f64::NAN, 0.0, -G);
    let e = ToolIdentification::new(cfg).unwrap_err();
    assert_err(e, "ToolIdentification", "gravity", Some(0), f64::NAN, Rule::Finite);
    cfg.gravity = V3::zeros();
    let e = ToolIdentification::new(cfg).unwrap_err();
    assert_err(e, "ToolIdentification", "gravity", None, 0.0, Rule::Positive);
}

// ------------------------------------------------- sequence numbers (dropout)

#[test]
fn a_repeated_sequence_number_is_stale_on_its_own_sample() {
    let mut c = Conditioner::new(cfg3()).unwrap();
    let z = V3::zeros();
    // The first sample is never stale, whatever its number.
    assert_eq!(c.step_sequenced(&V3::new(1.0, 2.0, 3.0), &z, 0).fault, None);
    // The driver re-delivers sample 0 (any value: it is not looked at).
    let out = c.step_sequenced(&V3::new(f64::NAN, 999.0, 3.0), &z, 0);
    assert_eq!(out.fault, Some(SensorFault::Stale { channel: 0 }));
    assert_eq!(out.value, V3::new(1.0, 2.0, 3.0), "the last good value is held");
    assert_eq!(c.stale_samples(), 1);
    assert_eq!(c.step_sequenced(&V3::new(1.0, 2.0, 3.0), &z, 0).fault, Some(SensorFault::Stale { channel: 0 }));
    assert_eq!(c.stale_samples(), 2);
    // A jump of the number is not a fault (samples not read), nor is the
    // wrap of the counter.
    assert_eq!(c.step_sequenced(&V3::new(4.0, 5.0, 6.0), &z, u32::MAX).fault, None);
    assert_eq!(c.stale_samples(), 0);
    assert_eq!(c.step_sequenced(&V3::new(4.5, 5.0, 6.0), &z, 0).value, V3::new(4.5, 5.0, 6.0));
    // A new number with a bad value is that value's fault.
    assert_eq!(c.step_sequenced(&V3::new(4.5, 500.0, 6.0), &z, 1).fault, Some(SensorFault::OutOfRange { channel: 1 }));
}

#[test]
fn stale_samples_do_not_count_towards_stuck() {
    // stuck_samples = 3: three new samples with the same value are stuck;
    // re-deliveries of one sample in between are no readings.
    let mut c = Conditioner::new(ConditionerConfig { stuck_samples: 3, ..cfg3() }).unwrap();
    let (x, z) = (V3::new(1.0, 2.0, 3.0), V3::zeros());
    assert_eq!(c.step_sequenced(&x, &z, 10).fault, None);
    for _ in 0..5 {
        assert_eq!(c.step_sequenced(&x, &z, 10).fault, Some(SensorFault::Stale { channel: 0 }));
    }
    assert_eq!(c.step_sequenced(&x, &z, 11).fault, None, "the second identical reading");
    assert_eq!(c.step_sequenced(&x, &z, 12).fault, Some(SensorFault::Stuck { channel: 0 }));
}

#[test]
fn reset_forgets_the_sequence_number() {
    let mut c = Conditioner::new(cfg3()).unwrap();
    let (x, z) = (V3::new(1.0, 2.0, 3.0), V3::zeros());
    c.step_sequenced(&x, &z, 7);
    assert!(c.step_sequenced(&x, &z, 7).fault.is_some());
    c.reset();
    assert_eq!(c.stale_samples(), 0);
    assert_eq!(c.step_sequenced(&x, &z, 7).fault, None);
    // Plain steps neither read nor change the number.
    c.step(&V3::new(5.0, 5.0, 5.0), &z);
    assert_eq!(c.step_sequenced(&x, &z, 7).fault, Some(SensorFault::Stale { channel: 0 }));
    assert_eq!(c.output(), &V3::new(5.0, 5.0, 5.0));
}

fn sequenced_run<T: Scalar>() -> Vec<(f64, bool)> {
    let cfg = ConditionerConfig::<T, 1> {
        range: SVector::repeat(T::of(200.0)),
        saturation: SVector::repeat(T::of(150.0)),
        deadband: SVector::repeat(T::of(0.1)),
        bias: SVector::repeat(T::of(0.3)),
        stuck_samples: 0,
    };
    let mut c = Conditioner::<T, 1>::new(cfg).unwrap();
    let mut rng = Lcg(11);
    (0..400u32)
        .map(|k| {
            // Every 7th sample is a re-delivery of the previous one.
            let seq = k - u32::from(k % 7 == 6);
            let out = c.step_sequenced(&SVector::repeat(T::of(rng.next() * 180.0)), &SVector::zeros(), seq);
            (out.value[0].to_f64(), out.fault.is_some())
        })
        .collect()
}

#[test]
fn sequenced_conditioning_f32_agrees_with_f64() {
    let (a, b) = (sequenced_run::<f32>(), sequenced_run::<f64>());
    assert_eq!(a.iter().filter(|s| s.1).count(), 57, "one stale sample in seven");
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x.1, y.1, "sample {k}");
        assert!((x.0 - y.0).abs() <= 1e-4, "sample {k}: {} vs {}", x.0, y.0);
    }
}

// ------------------------------------------------------------- cross-check

use forcectl::sensor::{CrossCheck, CrossCheckConfig};

#[test]
fn cross_check_flags_the_first_channel_that_disagrees_long_enough() {
    let cfg = CrossCheckConfig { tolerance: V3::new(5.0, 5.0, 0.5), samples: 3 };
    let mut c = CrossCheck::<f64, 3>::new(cfg).unwrap();
    let est = V3::new(60.0, 0.0, 1.0);
    // Exactly at the tolerance agrees; beyond it counts.
    assert_eq!(c.step(&V3::new(65.0, 0.0, 1.5), &est), None);
    assert_eq!(c.disagreeing(), &[0, 0, 0]);
    let off = V3::new(60.0, 5.01, 1.6);
    assert_eq!(c.step(&off, &est), None);
    assert_eq!(c.step(&off, &est), None);
    assert_eq!(c.disagreeing(), &[0, 2, 2]);
    // The third step in a row: both channels 1 and 2 are at 3; the first is named.
    assert_eq!(c.step(&off, &est), Some(SensorFault::Inconsistent { channel: 1 }));
    // One agreeing step restarts a channel's count.
    assert_eq!(c.step(&V3::new(60.0, 0.0, 1.6), &est), Some(SensorFault::Inconsistent { channel: 2 }));
    assert_eq!(c.disagreeing(), &[0, 0, 4]);
    c.reset();
    assert_eq!(c.disagreeing(), &[0, 0, 0]);
    assert_eq!(c.step(&V3::new(60.0, 0.0, 1.6), &est), None);
}

#[test]
fn cross_check_takes_a_non_finite_difference_for_a_disagreement() {
    let mut c = CrossCheck::<f64, 1>::new(CrossCheckConfig { tolerance: SVector::repeat(1e300), samples: 1 }).unwrap();
    let one = SVector::<f64, 1>::repeat;
    for (m, e) in [(f64::NAN, 0.0), (0.0, f64::INFINITY), (f64::INFINITY, f64::INFINITY), (f64::MAX, -f64::MAX)] {
        assert_eq!(c.step(&one(m), &one(e)), Some(SensorFault::Inconsistent { channel: 0 }), "{m} vs {e}");
    }
    assert_eq!(c.step(&one(1e299), &one(-1e299)), None);
}

#[test]
fn cross_check_refuses_a_bad_tolerance_or_no_samples() {
    let ok = CrossCheckConfig { tolerance: V3::new(1.0, 1.0, 1.0), samples: 1 };
    for (bad, rule) in
        [(0.0, Rule::Positive), (-2.0, Rule::Positive), (f64::NAN, Rule::Finite), (f64::INFINITY, Rule::Finite)]
    {
        let mut cfg = ok;
        cfg.tolerance[2] = bad;
        let e = CrossCheck::<f64, 3>::new(cfg).unwrap_err();
        assert_err(e, "CrossCheck", "tolerance", Some(2), bad, rule);
    }
    let e = CrossCheck::<f64, 3>::new(CrossCheckConfig { samples: 0, ..ok }).unwrap_err();
    assert_err(e, "CrossCheck", "samples", None, 0.0, Rule::AtLeast(1.0));
    assert_eq!(e.to_string(), "CrossCheck: `samples` = 0 must be >= 1");
}

fn cross_check_run<T: Scalar>() -> Vec<Option<SensorFault>> {
    let cfg = CrossCheckConfig::<T, 2> { tolerance: SVector::repeat(T::of(10.0)), samples: 2 };
    let mut c = CrossCheck::<T, 2>::new(cfg).unwrap();
    // A bias drifting at 0.2 N per step against a fixed estimate of 60 N.
    (0..80)
        .map(|k| {
            let drift = T::of(-0.2 * k as f64);
            c.step(
                &SVector::from_fn(|i, _| T::of(60.0 + i as f64) + drift),
                &SVector::from_fn(|i, _| T::of(60.0 + i as f64)),
            )
        })
        .collect()
}

#[test]
fn cross_check_f32_agrees_with_f64_and_trips_where_the_drift_passes_the_tolerance() {
    let (a, b) = (cross_check_run::<f32>(), cross_check_run::<f64>());
    assert_eq!(a, b);
    // |−0.2 k| > 10 from k = 51 on; the second step in a row is k = 52.
    let first = b.iter().position(Option::is_some);
    assert_eq!(first, Some(52));
    assert!(b[52..].iter().all(|f| *f == Some(SensorFault::Inconsistent { channel: 0 })));
}

#[test]
fn new_sensor_faults_name_their_channel() {
    let f = SensorFault::Stale { channel: 0 };
    assert_eq!((f.channel(), f.to_string()), (0, "sensor sample is stale (no new sample since the last one)".into()));
    let f = SensorFault::Inconsistent { channel: 4 };
    assert_eq!(
        (f.channel(), f.to_string()),
        (4, "sensor channel 4 disagrees with the independent force estimate".into())
    );
}
