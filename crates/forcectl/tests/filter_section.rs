//! The low-pass and the state-variable filter share one first-order section;
//! their outputs are, bit for bit, those of each filter's own recurrence as
//! its doc comment states it (`y = p y(k-1) + K u(k) + K u(k-1)` and
//! `y = p y(k-1) + g (u(k) - u(k-1))`, the previous output held where the new
//! one is not finite), in f32 and f64, on random inputs with non-finite and
//! huge samples among them.

use forcectl::Scalar;
use forcectl::filter::{LowPass, LowPassConfig, StateVariableFilter, StateVariableFilterConfig};
use nalgebra::SVector;
use proptest::prelude::*;

const N: usize = 3;

/// One filter's recurrence written out: `(p, y, u_prev) -> y(k)`.
struct Reference<T> {
    p: T,
    y: [T; N],
    u_prev: [T; N],
    numerator: fn(T, T, T, T) -> T,
    coefficient: T,
}

impl<T: Scalar> Reference<T> {
    fn step(&mut self, u: &[T; N]) -> [T; N] {
        for i in 0..N {
            let yi = (self.numerator)(self.p * self.y[i], self.coefficient, u[i], self.u_prev[i]);
            if yi.finite() {
                self.y[i] = yi;
                self.u_prev[i] = u[i];
            }
        }
        self.y
    }
}

fn lowpass_ref<T: Scalar>(pole: T, period: T) -> Reference<T> {
    let (two, at) = (T::of(2.0), pole * period);
    Reference {
        p: (two - at) / (two + at),
        y: [T::zero(); N],
        u_prev: [T::zero(); N],
        numerator: |py, k, u, up| py + k * u + k * up,
        coefficient: at / (two + at),
    }
}

fn svf_ref<T: Scalar>(b: T, period: T) -> Reference<T> {
    let two = T::of(2.0);
    Reference {
        p: (two * b - period) / (two * b + period),
        y: [T::zero(); N],
        u_prev: [T::zero(); N],
        numerator: |py, g, u, up| py + g * (u - up),
        coefficient: two / (period + two * b),
    }
}

/// An input sample: mostly ordinary, sometimes NaN, ±inf or near the
/// scalar's largest value.
fn sample() -> impl Strategy<Value = f64> {
    prop_oneof![
        20 => -1.0e3..1.0e3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => prop_oneof![Just(f64::MAX), Just(-f64::MAX), Just(3.0e38), Just(-3.0e38)],
    ]
}

fn inputs() -> impl Strategy<Value = Vec<[f64; N]>> {
    prop::collection::vec(prop::array::uniform3(sample()), 1..200)
}

fn bits<T: Scalar>(v: &[T]) -> Vec<u64> {
    v.iter().map(|x| x.to_f64().to_bits()).collect()
}

/// The two filters' common face.
trait Filter<T: Scalar> {
    fn step(&mut self, u: &SVector<T, N>) -> SVector<T, N>;
    fn reset(&mut self, v: &SVector<T, N>);
}

impl<T: Scalar> Filter<T> for LowPass<T, N> {
    fn step(&mut self, u: &SVector<T, N>) -> SVector<T, N> {
        LowPass::step(self, u)
    }
    fn reset(&mut self, v: &SVector<T, N>) {
        LowPass::reset(self, v)
    }
}

impl<T: Scalar> Filter<T> for StateVariableFilter<T, N> {
    fn step(&mut self, u: &SVector<T, N>) -> SVector<T, N> {
        StateVariableFilter::step(self, u)
    }
    fn reset(&mut self, v: &SVector<T, N>) {
        StateVariableFilter::reset(self, v)
    }
}

/// Runs `filter` and `reference` on `inputs` converted to `T`, with a reset
/// to the sample half-way (the reference's output then `reset_output` of
/// it), and compares every output bit for bit.
fn same_bits<T: Scalar>(
    filter: &mut impl Filter<T>,
    reference: &mut Reference<T>,
    reset_output: impl Fn(T) -> T,
    inputs: &[[f64; N]],
) -> Result<(), TestCaseError> {
    for (k, u) in inputs.iter().enumerate() {
        let u: [T; N] = u.map(T::of);
        if k == inputs.len() / 2 {
            filter.reset(&SVector::from(u));
            reference.u_prev = u;
            reference.y = u.map(&reset_output);
            continue;
        }
        let got = filter.step(&SVector::from(u));
        let want = reference.step(&u);
        prop_assert_eq!(bits(got.as_slice()), bits(&want), "sample {}", k);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn lowpass_is_its_recurrence_f64(pole in 0.1..900.0f64, period in 1e-4..2e-3f64, u in inputs()) {
        let mut f = LowPass::<f64, N>::new(LowPassConfig { pole, period }).unwrap();
        let mut r = lowpass_ref(pole, period);
        prop_assert_eq!(bits(&[f.coefficients().0, f.coefficients().1]), bits(&[r.coefficient, r.p]));
        same_bits(&mut f, &mut r, |v| v, &u)?;
    }

    #[test]
    fn lowpass_is_its_recurrence_f32(pole in 0.1..900.0f32, period in 1e-4..2e-3f32, u in inputs()) {
        let mut f = LowPass::<f32, N>::new(LowPassConfig { pole, period }).unwrap();
        let mut r = lowpass_ref(pole, period);
        prop_assert_eq!(bits(&[f.coefficients().0, f.coefficients().1]), bits(&[r.coefficient, r.p]));
        same_bits(&mut f, &mut r, |v| v, &u)?;
    }

    #[test]
    fn svf_is_its_recurrence_f64(b in 1e-3..10.0f64, period in 1e-4..2e-3f64, u in inputs()) {
        let cfg = StateVariableFilterConfig { time_constant: b, period };
        let mut f = StateVariableFilter::<f64, N>::new(cfg).unwrap();
        let mut r = svf_ref(b, period);
        prop_assert_eq!(bits(&[f.coefficients().0, f.coefficients().1]), bits(&[r.coefficient, r.p]));
        same_bits(&mut f, &mut r, |_| 0.0, &u)?;
    }

    #[test]
    fn svf_is_its_recurrence_f32(b in 1e-3..10.0f32, period in 1e-4..2e-3f32, u in inputs()) {
        let cfg = StateVariableFilterConfig { time_constant: b, period };
        let mut f = StateVariableFilter::<f32, N>::new(cfg).unwrap();
        let mut r = svf_ref(b, period);
        prop_assert_eq!(bits(&[f.coefficients().0, f.coefficients().1]), bits(&[r.coefficient, r.p]));
        same_bits(&mut f, &mut r, |_| 0.0, &u)?;
    }
}
