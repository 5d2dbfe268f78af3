//! `Stroke::new` accepts exactly the strokes it documents and names the
//! field and the value of every other.

use forcectl::Rule;
use forcectl_sim::scenario::ur3::Stroke;
use proptest::prelude::*;

#[test]
fn refusals_name_field_value_and_rule() {
    let e = |from, to, speed| Stroke::new(from, to, speed).unwrap_err();
    let r = e(f64::NAN, 0.1, 0.002);
    assert_eq!((r.block, r.field, r.rule), ("Stroke", "from", Rule::Finite));
    let r = e(0.0, f64::INFINITY, 0.002);
    assert_eq!((r.field, r.rule), ("to", Rule::Finite));
    let r = e(0.0, 0.1, 0.0);
    assert_eq!((r.field, r.value, r.rule), ("speed", 0.0, Rule::Positive));
    let r = e(0.0, 0.1, -1.0);
    assert_eq!((r.field, r.value), ("speed", -1.0));
    let r = e(0.2, 0.2 + 5e-5, 0.002);
    assert_eq!((r.field, r.rule), ("length", Rule::AtLeast(Stroke::MIN_LENGTH)));
    assert!((r.value - 5e-5).abs() < 1e-12);
}

proptest! {
    #[test]
    fn accepts_what_it_documents(from in -1.0..1.0f64, to in -1.0..1.0f64, speed in -0.1..0.1f64) {
        let ok = speed > 0.0 && (to - from).abs() >= Stroke::MIN_LENGTH;
        match Stroke::new(from, to, speed) {
            Ok(s) => {
                prop_assert!(ok);
                prop_assert_eq!(s, Stroke { from, to, speed });
            }
            Err(_) => prop_assert!(!ok),
        }
    }
}
