//! The first-order section both filters are: `y(k) = p y(k-1) + n(u(k),
//! u(k-1))`, per channel, with the numerator `n` the filter's own.

use nalgebra::SVector;

use crate::Scalar;

/// The numerator of a first-order section: the output `y(k)` from the
/// pole's term `p y(k-1)`, the input `u(k)` and the last input `u(k-1)`.
pub(super) trait Numerator<T>: Copy {
    /// `y(k)`.
    fn output(&self, pole_term: T, u: T, u_prev: T) -> T;
}

/// A first-order section on `N` channels: the pole `p`, the numerator `Z`,
/// the last accepted input and the output. A sample whose output is not
/// finite leaves its channel untouched.
#[derive(Clone, Copy, Debug)]
pub(super) struct Section<T: Scalar, Z, const N: usize> {
    numerator: Z,
    p: T,
    u_prev: SVector<T, N>,
    y: SVector<T, N>,
}

impl<T: Scalar, Z: Numerator<T>, const N: usize> Section<T, Z, N> {
    /// At rest (all zero).
    pub(super) fn new(numerator: Z, p: T) -> Self {
        Self { numerator, p, u_prev: SVector::zeros(), y: SVector::zeros() }
    }

    /// One sample per channel; the output.
    #[inline]
    pub(super) fn step(&mut self, u: &SVector<T, N>) -> SVector<T, N> {
        for i in 0..N {
            let ui = u[i];
            let yi = self.numerator.output(self.p * self.y[i], ui, self.u_prev[i]);
            if yi.finite() {
                self.y[i] = yi;
                self.u_prev[i] = ui;
            }
        }
        self.y
    }

    /// The last output.
    #[inline]
    pub(super) fn output(&self) -> &SVector<T, N> {
        &self.y
    }

    /// Sets the last input and the output.
    pub(super) fn reset(&mut self, u_prev: &SVector<T, N>, y: &SVector<T, N>) {
        self.u_prev = *u_prev;
        self.y = *y;
    }

    /// The numerator.
    pub(super) fn numerator(&self) -> &Z {
        &self.numerator
    }

    /// The pole `p`.
    pub(super) fn pole(&self) -> T {
        self.p
    }
}
