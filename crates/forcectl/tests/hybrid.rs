//! The hybrid combination of Nemec & Zlajpah 1994 eq. 1 and the FSEL selection of Nemec & Zlajpah 1994 §3.

use forcectl::{ConfigError, Interval, Rule, Scalar, Selection};
use nalgebra::{SMatrix, SVector, Vector3};

type V6 = SVector<f64, 6>;

fn assert_err(e: ConfigError, axis: usize, value: f64, rule: Rule) {
    assert_eq!((e.block, e.field, e.axis, e.value, e.rule), ("Selection", "fsel", Some(axis), value, rule), "{e}");
}

#[test]
fn eq1_on_explicit_vectors() {
    let sel = Selection::<6, 3>::new([1, 0, -2, 0, 0, 3]).unwrap();
    let x_f = V6::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
    let x_p = V6::new(10.0, 20.0, 30.0, 40.0, 50.0, 60.0);
    // y_d = S x_f + (I - S) x_p with S = diag(1, 0, 1, 0, 0, 1).
    let y = sel.combine(&x_f, &x_p);
    assert_eq!(y, V6::new(0.1, 20.0, 0.3, 40.0, 50.0, 0.6));
    let s: SMatrix<f64, 6, 6> = sel.matrix();
    assert_eq!(s, SMatrix::<f64, 6, 6>::from_diagonal(&V6::new(1.0, 0.0, 1.0, 0.0, 0.0, 1.0)));
    assert_eq!(s * x_f + (SMatrix::<f64, 6, 6>::identity() - s) * x_p, y);
}

#[test]
fn combine_does_not_leak_non_finite_unselected_entries() {
    let sel = Selection::<3, 1>::new([0, 1, 0]).unwrap();
    let y = sel.combine(&Vector3::new(f64::NAN, 2.0, f64::INFINITY), &Vector3::new(1.0, f64::NAN, 3.0));
    assert_eq!(y, Vector3::new(1.0, 2.0, 3.0));
}

#[test]
fn fsel_of_the_deburring_program() {
    // Nemec & Zlajpah 1994 Fig. 8: FSEL 0 1 0 0 2 3, three-channel wrist sensor.
    let sel = Selection::<6, 3>::new([0, 1, 0, 0, 2, 3]).unwrap();
    let force: Vec<bool> = (0..6).map(|i| sel.is_force(i)).collect();
    assert_eq!(force, [false, true, false, false, true, true]);
    assert_eq!(sel.channel(1), Some((0, 1)));
    assert_eq!(sel.channel(4), Some((1, 1)));
    assert_eq!(sel.channel(5), Some((2, 1)));
    assert_eq!(sel.channel(0), None);
    // 70 N normal force on channel 1, wrist torques on channels 2 and 3.
    let f = sel.forces(&Vector3::new(70.0, 0.35, -0.12));
    assert_eq!(f, V6::new(0.0, 70.0, 0.0, 0.0, 0.35, -0.12));
    // FTRACK 10.0 70.0 0 0 0 0: x moves on the path, y/pitch/yaw follow the force law.
    let x_f = V6::new(9.0, -0.0004, 9.0, 9.0, 0.0001, -0.0002);
    let x_p = V6::new(0.1, 9.0, 0.0, 0.0, 9.0, 9.0);
    assert_eq!(sel.combine(&x_f, &x_p), V6::new(0.1, -0.0004, 0.0, 0.0, 0.0001, -0.0002));
}

#[test]
fn negative_entry_reverses_the_channel_sign() {
    let sel = Selection::<6, 3>::new([0, -1, 0, 0, 2, -3]).unwrap();
    assert_eq!(sel.channel(1), Some((0, -1)));
    let f = sel.forces(&Vector3::new(70.0, 0.35, -0.12));
    assert_eq!(f, V6::new(0.0, -70.0, 0.0, 0.0, 0.35, 0.12));
    // The sign routes the force; S itself is still 0/1.
    assert_eq!(sel.matrix::<f64>().diagonal(), V6::new(0.0, 1.0, 0.0, 0.0, 1.0, 1.0));
}

#[test]
fn channels_may_be_routed_in_any_order() {
    let sel = Selection::<3, 6>::new([6, 0, 2]).unwrap();
    let f = sel.forces(&SVector::<f64, 6>::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
    assert_eq!(f, Vector3::new(6.0, 0.0, 2.0));
}

#[test]
fn position_only_and_out_of_range_axes() {
    let sel = Selection::<6, 6>::position_only();
    assert_eq!(sel.fsel(), [0; 6]);
    assert_eq!(sel.matrix::<f64>(), SMatrix::<f64, 6, 6>::zeros());
    assert_eq!(sel.forces(&V6::repeat(5.0)), V6::zeros());
    assert!(!Selection::<6, 3>::new([1, 2, 3, 0, 0, 0]).unwrap().is_force(6));
    assert_eq!(Selection::<6, 3>::new([1, 2, 3, 0, 0, 0]).unwrap().channel(17), None);
}

#[test]
fn every_valid_fsel_routes_its_channel_with_its_sign() {
    // All 7^3 FSEL vectors of three axes on a three-channel sensor: a valid
    // one gives axis i the channel |k| - 1, negated where k < 0 (0 on a
    // position axis, whatever the channels hold); one is refused only for a
    // repeated channel.
    let channels = Vector3::new(3.5, -0.25, 1e300);
    let awkward = Vector3::new(f64::NAN, f64::INFINITY, -0.0);
    let mut valid = 0;
    for code in 0..343 {
        let fsel: [i8; 3] = core::array::from_fn(|i| (code / 7_i32.pow(i as u32) % 7 - 3) as i8);
        let distinct = (0..3).all(|i| (0..i).all(|j| fsel[i] == 0 || fsel[i].abs() != fsel[j].abs()));
        let Ok(sel) = Selection::<3, 3>::new(fsel) else {
            assert!(!distinct, "{fsel:?} refused");
            continue;
        };
        assert!(distinct, "{fsel:?} accepted");
        assert_eq!(sel.fsel(), fsel);
        valid += 1;
        for ch in [channels, awkward] {
            let f = sel.forces(&ch);
            for (i, &k) in fsel.iter().enumerate() {
                let want = match k {
                    0 => 0.0,
                    k if k < 0 => -ch[k.unsigned_abs() as usize - 1],
                    k => ch[k as usize - 1],
                };
                assert_eq!(f[i].to_bits(), want.to_bits(), "{fsel:?} axis {i} on {ch:?}");
                assert_eq!(sel.channel(i), (k != 0).then(|| (k.unsigned_abs() as usize - 1, k.signum())));
            }
        }
    }
    // 1 + 3 * 6 + 3 * 6 * 4 + 6 * 4 * 2: by how many axes are force axes.
    assert_eq!(valid, 1 + 18 + 72 + 48);
    // The ends of an `i8` entry on a sensor that has those channels.
    let wide = Selection::<3, 128>::new([-128, 127, 0]).unwrap();
    assert_eq!(wide.fsel(), [-128, 127, 0]);
    assert_eq!((wide.channel(0), wide.channel(1), wide.channel(2)), (Some((127, -1)), Some((126, 1)), None));
}

#[test]
fn selection_is_usable_in_const_context() {
    const DEBURR: Selection<6, 3> = match Selection::new([0, 1, 0, 0, 2, 3]) {
        Ok(s) => s,
        Err(_) => panic!("bad FSEL"),
    };
    assert!(DEBURR.is_force(1));
}

#[test]
fn channel_beyond_the_sensor_is_refused() {
    let e = Selection::<6, 3>::new([0, 4, 0, 0, 2, 3]).unwrap_err();
    assert_err(e, 1, 4.0, Rule::Within(Interval::closed(-3.0, 3.0)));
    assert_eq!(e.to_string(), "Selection: `fsel[1]` = 4 must lie in [-3, 3]");
    let e = Selection::<6, 3>::new([0, 1, 0, 0, 2, -5]).unwrap_err();
    assert_err(e, 5, -5.0, Rule::Within(Interval::closed(-3.0, 3.0)));
    let e = Selection::<2, 6>::new([1, i8::MIN]).unwrap_err();
    assert_err(e, 1, -128.0, Rule::Within(Interval::closed(-6.0, 6.0)));
}

#[test]
fn repeated_channel_is_refused() {
    let e = Selection::<6, 3>::new([0, 1, 0, 0, 1, 3]).unwrap_err();
    assert_err(e, 4, 1.0, Rule::Distinct);
    // The same channel with the opposite sign is still the same channel.
    let e = Selection::<6, 3>::new([0, 2, 0, 0, -2, 3]).unwrap_err();
    assert_err(e, 4, -2.0, Rule::Distinct);
    assert_eq!(e.to_string(), "Selection: `fsel[4]` = -2 must not repeat another entry");
    // Zeros (position axes) may repeat.
    assert!(Selection::<6, 3>::new([0, 0, 0, 0, 0, 0]).is_ok());
}

fn routed<T: Scalar>() -> [f64; 6] {
    let sel = Selection::<6, 3>::new([0, -1, 0, 0, 2, 3]).unwrap();
    let f = sel.forces(&Vector3::new(T::of(70.123_456_7), T::of(0.345_678), T::of(-0.123_456)));
    let y = sel.combine(&(f * T::of(1e-3)), &SVector::from_fn(|i, _| T::of(0.01 * i as f64)));
    core::array::from_fn(|i| y[i].to_f64())
}

#[test]
fn f32_agrees_with_f64() {
    let (a, b) = (routed::<f32>(), routed::<f64>());
    for i in 0..6 {
        assert!((a[i] - b[i]).abs() <= 1e-6 * b[i].abs().max(1e-3), "axis {i}: {} vs {}", a[i], b[i]);
    }
}
