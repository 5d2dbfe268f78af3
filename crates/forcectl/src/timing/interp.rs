//! The axis-CPU interpolator: cubic Hermite segments between main-loop
//! set-points, evaluated at arbitrary times.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::ConfigError;
use crate::scalar::all_finite;
use crate::validate::Check;

const CHECK: Check = Check::new("Interpolator");

/// Where the knot velocities of the [`Interpolator`] come from.
///
/// The estimates are backward differences over the last knots at the nominal
/// spacing `T` (the main period): a knot's velocity is needed when the segment
/// that ends in it starts, before any later knot exists, so a centred
/// difference is not causal. Order `p` is exact for polynomials of degree `p`:
///
/// | variant | knot velocity `v_k` | unit step: knot velocities from the step on (1/T) | excursions |
/// |---|---|---|---|
/// | [`Backward1`](Self::Backward1) | `(q_k - q_{k-1}) / T` | `1, 0` | 4/27 = 14.8 %, no undershoot |
/// | [`Backward2`](Self::Backward2) | `(3 q_k - 4 q_{k-1} + q_{k-2}) / 2T` | `1.5, -0.5, 0` | 26 %, then −7.4 % |
/// | [`Backward3`](Self::Backward3) | `(11 q_k - 18 q_{k-1} + 9 q_{k-2} - 2 q_{k-3}) / 6T` | `1.83, -1.17, 0.33, 0` | 38 %, then −20 %, +4.9 % |
///
/// The default is [`Backward1`](Self::Backward1): exact for
/// ramps (constant-velocity motion, what a force loop mostly commands), and
/// on a step a single bump of 4/27 of the step that is gone one main period
/// later, against the ringing of the higher orders.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KnotVelocity {
    /// The caller supplies the velocity with each knot ([`SetPoint::velocity`]);
    /// a non-finite entry counts as zero. With exact velocities, cubics are
    /// reproduced exactly.
    Supplied,
    /// First-order backward difference (exact for ramps). The default.
    #[default]
    Backward1,
    /// Second-order backward difference (exact for parabolas).
    Backward2,
    /// Third-order backward difference (exact for cubics).
    Backward3,
}

/// A set-point of `N` axes: position (rad or m) and velocity (per second).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetPoint<T: Scalar, const N: usize> {
    /// Position of each axis.
    pub position: SVector<T, N>,
    /// Velocity of each axis, position units per second.
    pub velocity: SVector<T, N>,
}

impl<T: Scalar, const N: usize> SetPoint<T, N> {
    /// A set-point with the given position and velocity.
    pub const fn new(position: SVector<T, N>, velocity: SVector<T, N>) -> Self {
        Self { position, velocity }
    }

    /// A set-point at `position` with zero velocity.
    pub fn at_rest(position: SVector<T, N>) -> Self {
        Self { position, velocity: SVector::zeros() }
    }
}

/// Configuration of an [`Interpolator`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InterpolatorConfig {
    /// Duration of one segment in ns: the main period (Nemec & Zlajpah 1994: 10 ms).
    pub period_ns: u64,
    /// Where knot velocities come from.
    pub velocity: KnotVelocity,
}

impl Default for InterpolatorConfig {
    /// 10 ms segments, first-order backward-difference velocities.
    fn default() -> Self {
        Self { period_ns: 10_000_000, velocity: KnotVelocity::Backward1 }
    }
}

/// The axis-CPU set-point generator of Nemec & Zlajpah 1994 §3 ("trajectory with sampling
/// time 0.0016 s by polynomial interpolation"): between successive main-loop
/// set-points, a cubic Hermite polynomial, continuous in position and
/// velocity, evaluated at any time.
///
/// A knot [`push`](Self::push)ed at time `t_p` starts a segment of duration
/// `T` (the main period) from the set-point at `t_p` (position `q_0`,
/// velocity `v_0`, as [`evaluate`](Self::evaluate) gives them) to the knot
/// (`q_1`, `v_1`). With `u = (t - t_p) / T` in `[0, 1]`:
///
/// ```text
/// q(t) = (2u³ - 3u² + 1) q_0 + (u³ - 2u² + u) T v_0 + (3u² - 2u³) q_1 + (u³ - u²) T v_1
/// ```
///
/// When knots arrive every `T` (the nominal case), `(q_0, v_0)` is the previous
/// knot and the set-point reaches each knot one period after it is pushed. A
/// knot arriving early or late starts from wherever the set-point is at that
/// instant, so position stays continuous whatever the arrival times.
///
/// Outside the segment:
/// - before its start (an evaluation time earlier than the last push), the
///   start set-point `(q_0, v_0)`;
/// - after its end (no new knot arrived in time), the last knot's position
///   held with **zero velocity**. The set-point stops where the main CPU last
///   asked it to be instead of extrapolating; velocity jumps to zero there, the
///   one place the output is not C1.
///
/// The cubic is stored in the power basis when the segment starts,
/// `q(u) = q_0 + u (c_1 + u (c_2 + u c_3))` with `c_1 = T v_0`,
/// `c_2 = 3 (q_1 - q_0) - 2 T v_0 - T v_1` and
/// `c_3 = 2 (q_0 - q_1) + T v_0 + T v_1`, so that an evaluation is three
/// multiply-adds per axis for the position and two for the velocity
/// `v(u) = (c_1 + u (2 c_2 + 3 u c_3)) / T`.
///
/// Non-finite inputs never reach the state: a non-finite knot position repeats
/// that axis's previous knot, a non-finite velocity (supplied or estimated)
/// counts as zero. If the cubic overflows (set-points near the float range)
/// the position falls back to linear interpolation between the finite end
/// points and the velocity to zero, so every output is finite.
///
/// ```
/// use forcectl::timing::{Interpolator, InterpolatorConfig, KnotVelocity, SetPoint};
/// use nalgebra::Vector1;
/// let cfg = InterpolatorConfig { period_ns: 10_000_000, velocity: KnotVelocity::Backward1 };
/// let mut ip = Interpolator::<f64, 1>::new(cfg).unwrap();
/// // A ramp of 1 unit/s, one knot every 10 ms: reproduced exactly, 10 ms late.
/// for k in 0..5u64 {
///     ip.push(k * 10_000_000, &SetPoint::at_rest(Vector1::new(0.01 * k as f64)));
/// }
/// let s = ip.evaluate(44_800_000); // an axis tick at 44.8 ms
/// assert!((s.position[0] - 0.0348).abs() < 1e-15);
/// assert!((s.velocity[0] - 1.0).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Interpolator<T: Scalar, const N: usize> {
    period_ns: u64,
    /// `T` in seconds.
    period: T,
    /// `1 / T` in 1/s.
    rate: T,
    /// `1 / period_ns`, for the segment fraction `u`.
    inv_period: T,
    velocity: KnotVelocity,
    /// Start time of the current segment.
    t0: u64,
    start: SetPoint<T, N>,
    end: SetPoint<T, N>,
    /// The current segment's `[c_1, c_2, c_3]` (see the type's documentation).
    cubic: [SVector<T, N>; 3],
    /// The last knot positions, newest first (`knots[0]` is `end.position`).
    knots: [SVector<T, N>; 4],
}

impl<T: Scalar, const N: usize> Interpolator<T, N> {
    /// Validates the period (non-zero) and starts at rest at zero, at time 0.
    pub fn new(cfg: InterpolatorConfig) -> Result<Self, ConfigError> {
        CHECK.positive("period_ns", cfg.period_ns as f64)?;
        let secs = cfg.period_ns as f64 * 1e-9;
        let rest = SetPoint::at_rest(SVector::zeros());
        Ok(Self {
            period_ns: cfg.period_ns,
            period: T::of(secs),
            rate: T::of(1.0 / secs),
            inv_period: T::of(1.0 / cfg.period_ns as f64),
            velocity: cfg.velocity,
            t0: 0,
            start: rest,
            end: rest,
            cubic: [SVector::zeros(); 3],
            knots: [SVector::zeros(); 4],
        })
    }

    /// Puts the interpolator at rest at `position` from time `t_ns` on, with
    /// a knot history that is constant at `position` (so the estimated
    /// velocities start at zero). Non-finite entries keep their previous value.
    pub fn reset(&mut self, t_ns: u64, position: &SVector<T, N>) {
        let q = self.sanitise(position);
        self.knots = [q; 4];
        self.t0 = t_ns;
        self.start = SetPoint::at_rest(q);
        self.end = self.start;
        self.cubic = [SVector::zeros(); 3];
    }

    /// Starts a new segment at time `t_ns`, from the current set-point to
    /// `knot`. `knot.velocity` is used with [`KnotVelocity::Supplied`] and
    /// ignored otherwise.
    pub fn push(&mut self, t_ns: u64, knot: &SetPoint<T, N>) {
        let now = self.evaluate(t_ns);
        let q = self.sanitise(&knot.position);
        let [k0, k1, k2, _] = self.knots;
        self.knots = [q, k0, k1, k2];
        let [q0, q1, q2, q3] = self.knots;
        let mut v = match self.velocity {
            KnotVelocity::Supplied => knot.velocity,
            KnotVelocity::Backward1 => (q0 - q1) * self.rate,
            KnotVelocity::Backward2 => (q0 * T::of(3.0) - q1 * T::of(4.0) + q2) * (self.rate * T::of(0.5)),
            KnotVelocity::Backward3 => {
                (q0 * T::of(11.0) - q1 * T::of(18.0) + q2 * T::of(9.0) - q3 * T::of(2.0)) * (self.rate / T::of(6.0))
            }
        };
        for vi in v.iter_mut() {
            if !vi.finite() {
                *vi = T::zero();
            }
        }
        self.t0 = t_ns;
        self.start = now;
        self.end = SetPoint::new(q, v);
        let (a, b) = (now.velocity * self.period, v * self.period);
        let step = q - now.position;
        self.cubic = [a, step * T::of(3.0) - a * T::of(2.0) - b, a + b - step * T::of(2.0)];
    }

    /// The set-point at time `t_ns` (any time; see the type's documentation
    /// for times outside the current segment). Always finite.
    #[inline]
    pub fn evaluate(&self, t_ns: u64) -> SetPoint<T, N> {
        let dt = t_ns.saturating_sub(self.t0);
        if t_ns <= self.t0 {
            return self.start;
        }
        if dt == self.period_ns {
            return self.end;
        }
        if dt > self.period_ns {
            return SetPoint::at_rest(self.end.position);
        }
        // 0 < dt < period: only this difference becomes a scalar, in the
        // scalar type (no double-precision arithmetic on a single-precision
        // FPU), from a `u32` when it fits: a hardware conversion there, for
        // every period up to 4.29 s.
        let dt = match u32::try_from(dt) {
            Ok(dt) => T::from_u32(dt),
            Err(_) => T::from_u64(dt),
        };
        let u = dt.unwrap_or_else(T::zero) * self.inv_period;
        self.hermite(u)
    }

    /// The end time (ns) of the current segment: the set-point holds the last
    /// knot after it.
    pub const fn segment_end_ns(&self) -> u64 {
        self.t0.saturating_add(self.period_ns)
    }

    /// How far past the end of its segment `t_ns` is, in ns, when no new
    /// knot has arrived since: `Some(t_ns − segment_end_ns)` for `t_ns >
    /// segment_end_ns`, `None` within the segment (its end included). From
    /// the end of the segment on the set-point holds the last knot with zero
    /// velocity (see the type's docs), so `Some` means the axis is
    /// **starved**: the main side's next knot is lost or late. With knots
    /// every `T` it is `None` at every evaluation time up to the next push.
    ///
    /// ```
    /// use forcectl::timing::{Interpolator, InterpolatorConfig, SetPoint};
    /// use nalgebra::Vector1;
    /// let mut ip = Interpolator::<f64, 1>::new(InterpolatorConfig::default()).unwrap();
    /// ip.push(0, &SetPoint::at_rest(Vector1::new(1.0)));
    /// assert_eq!(ip.starved_ns(10_000_000), None); // the segment's end
    /// assert_eq!(ip.starved_ns(11_200_000), Some(1_200_000)); // no knot at 10 ms
    /// ```
    #[inline]
    pub const fn starved_ns(&self, t_ns: u64) -> Option<u64> {
        let end = self.segment_end_ns();
        if t_ns > end { Some(t_ns - end) } else { None }
    }

    /// The last knot (position and the velocity in use for it).
    pub const fn last_knot(&self) -> &SetPoint<T, N> {
        &self.end
    }

    /// The segment duration `T` in ns.
    pub const fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Where knot velocities come from.
    pub const fn knot_velocity(&self) -> KnotVelocity {
        self.velocity
    }

    fn hermite(&self, u: T) -> SetPoint<T, N> {
        let one = T::one();
        let [c1, c2, c3] = &self.cubic;
        let (s, e) = (&self.start, &self.end);
        // Whole vectors first, the same operations in the same order on every
        // axis, so that the compiler can use vector instructions; the rare
        // overflow is repaired afterwards, axis by axis.
        let mut q = s.position + (c1 + (c2 + c3 * u) * u) * u;
        let mut v = (c1 + (c2 * T::of(2.0) + c3 * (T::of(3.0) * u)) * u) * self.rate;
        if !all_finite(q.iter().chain(v.iter())) {
            for i in 0..N {
                let (q0, q1) = (s.position[i], e.position[i]);
                if !q[i].finite() {
                    q[i] = (one - u) * q0 + u * q1;
                    if !q[i].finite() {
                        q[i] = q1;
                    }
                }
                if !v[i].finite() {
                    v[i] = T::zero();
                }
            }
        }
        SetPoint::new(q, v)
    }

    /// Replaces non-finite entries by the previous knot's.
    fn sanitise(&self, q: &SVector<T, N>) -> SVector<T, N> {
        let mut out = *q;
        for i in 0..N {
            if !out[i].finite() {
                out[i] = self.knots[0][i];
            }
        }
        out
    }
}
