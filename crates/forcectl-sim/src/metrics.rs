//! Step-response metrics, each defined precisely.
//!
//! Definitions, for samples `(t_k, y_k)` with increasing `t_k`, a step
//! applied at `t₀` from the initial value `y₀` to the target `r`, and the
//! step's size `Δ = r − y₀` (≠ 0); "normalised" means `ỹ = (y − y₀)/Δ`, so
//! that the response rises from 0 to 1 whatever the sign of the step. Only
//! samples with `t_k ≥ t₀` count.
//!
//! - **Rise time** (10–90 %): `t₉₀ − t₁₀`, where `t_p` is the first time `ỹ`
//!   reaches `p`, linearly interpolated between the two samples that
//!   bracket the crossing. `None` if `ỹ` never reaches 0.9.
//! - **Overshoot** (%): `100 · max(0, max_k ỹ_k − 1)`.
//! - **Settling time**: `t_s − t₀`, where `t_s` is the first sample time
//!   from which on every sample satisfies `|ỹ − 1| ≤ band` (2 % by
//!   default). `None` if the last sample is outside the band.
//! - **Steady-state error**: `r − ȳ`, `ȳ` the mean of `y` over the last
//!   10 % of the samples (at least one), in the units of `y`.
//! - **Contact losses**: transitions of the contact flag from in contact to
//!   out of contact; before the first contact there is nothing to lose, so
//!   the approach does not count.
//!
//! # Force tracking (Pérez-Ubeda et al. 2020 Tables 6 and 8)
//!
//! For the samples `f_1 … f_n` of a force held at the reference `F_d`
//! (one per robot period, 125 Hz on the UR3) over a window (the scenarios
//! use the lateral stroke: from the sample at which the path starts moving
//! to the one at which it stops; see [`force_metrics`]):
//!
//! - **mean** `f̄ = Σ f_k / n`; **standard deviation** with `n − 1`
//!   (Matlab's `std`, which Pérez-Ubeda et al. 2020 used), 0 for one sample;
//! - **error** `100 |f̄ − F_d| / F_d` %;
//! - **max**, **min**: the extreme samples;
//! - **picks** ("N° Picks <4 N / >6 N" at `F_d` = 5 N, "<9 N / >11 N" at
//!   10 N): the number of *samples* with `f_k < F_d − b` and with
//!   `f_k > F_d + b`, `b` = 1 N. Samples, not peaks: Table 8 counts 8460
//!   picks below 4 N without force control at a mean of 3.44 N and a standard
//!   deviation of 0.59 N; a normal force with those moments is below 4 N in
//!   83 % of the samples, so the run had about 10 200 samples (82 s at
//!   125 Hz), and at 125 Hz 82 s hold at most 5 100 local minima;
//! - **picks per minute**: picks over the window's duration `n T`
//!   (`T` the sample spacing), so that runs of different lengths compare;
//! - **excursions**: runs of consecutive samples beyond a band edge (an
//!   excursion of 20 samples is 20 picks and one excursion).
//!
//! # Impact (Pérez-Ubeda et al. 2020 §3, §6.2.1)
//!
//! From the first contact `t_c` to the end of the impact window `t_e` (the
//! scenarios: the start of the lateral motion), see [`impact_metrics`]:
//! **peak** `max f`, **overshoot** `100 max(0, peak − F_d)/F_d` %, **time
//! to reference** (first sample with `f ≥ F_d`, from `t_c`) and **settling
//! time** (from `t_c` to the first sample from which every sample of the
//! window lies within `F_d ± band`).
//!
//! # Prioritization matrix (Pérez-Ubeda et al. 2020 Table 7)
//!
//! [`Criterion`] lists the seven criteria, [`TABLE7_WEIGHTS`] the weights
//! that reproduce the printed matrix, [`weighted_total`] the total and
//! [`ScoringRule`] our documented 1–5 rule from a run's [`ForceMetrics`].
//!
//! # Deburring (Nemec & Zlajpah 1994 Fig. 9)
//!
//! [`fig9`]: the force band outside the edge's shape change, the peak inside
//! it, the recovery, the wrist torques and the chattering.

pub mod fig9;

pub use fig9::{Fig9Metrics, Fig9Spec, fig9_metrics};

/// The step that a response answers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSpec {
    /// Time of the step, s.
    pub t0: f64,
    /// Value before the step (`y₀`).
    pub initial: f64,
    /// Target value (`r`); must differ from `initial`.
    pub target: f64,
    /// Settling band as a fraction of `|Δ|` (0.02 for ±2 %).
    pub band: f64,
}

/// Step-response metrics (see the [module docs](self) for the definitions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// 10–90 % rise time, s.
    pub rise_time: Option<f64>,
    /// Overshoot, % of the step.
    pub overshoot_pct: f64,
    /// Settling time into the band, s after the step.
    pub settling_time: Option<f64>,
    /// Steady-state error `r − ȳ`, units of `y`.
    pub steady_state_error: f64,
    /// Largest value of `y` after the step (most negative for a negative step).
    pub peak: f64,
}

/// Computes the [`StepMetrics`] of `y(t)`. `None` if `t` and `y` differ in
/// length, no sample lies at or after `t0`, or the step has zero size.
///
/// ```
/// use forcectl_sim::metrics::{step_metrics, StepSpec};
/// let t: Vec<f64> = (0..5001).map(|k| k as f64 * 1e-3).collect();
/// let y: Vec<f64> = t.iter().map(|&t| 1.0 - (-t / 0.5).exp()).collect();
/// let m = step_metrics(&t, &y, &StepSpec { t0: 0.0, initial: 0.0, target: 1.0, band: 0.02 }).unwrap();
/// assert!((m.rise_time.unwrap() - 0.5 * 9f64.ln()).abs() < 1e-6);
/// ```
pub fn step_metrics(t: &[f64], y: &[f64], spec: &StepSpec) -> Option<StepMetrics> {
    let delta = spec.target - spec.initial;
    if t.len() != y.len() || delta == 0.0 || !delta.is_finite() {
        return None;
    }
    let start = t.iter().position(|&tk| tk >= spec.t0)?;
    let (t, y) = (&t[start..], &y[start..]);
    let norm = |v: f64| (v - spec.initial) / delta;

    let crossing = |p: f64| -> Option<f64> {
        let k = y.iter().position(|&v| norm(v) >= p)?;
        if k == 0 {
            return Some(t[0]);
        }
        let (y0, y1) = (norm(y[k - 1]), norm(y[k]));
        Some(t[k - 1] + (p - y0) / (y1 - y0) * (t[k] - t[k - 1]))
    };
    let rise_time = match (crossing(0.1), crossing(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };

    let (peak_norm, peak) =
        y.iter().map(|&v| (norm(v), v)).fold((f64::NEG_INFINITY, f64::NAN), |m, p| if p.0 > m.0 { p } else { m });
    let overshoot_pct = 100.0 * (peak_norm - 1.0).max(0.0);

    let inside = |v: f64| (norm(v) - 1.0).abs() <= spec.band;
    let settling_time = match y.iter().rposition(|&v| !inside(v)) {
        None => Some(t[0] - spec.t0),
        Some(k) if k + 1 < y.len() => Some(t[k + 1] - spec.t0),
        Some(_) => None,
    };

    let tail = (y.len() / 10).max(1);
    let mean = y[y.len() - tail..].iter().sum::<f64>() / tail as f64;
    Some(StepMetrics { rise_time, overshoot_pct, settling_time, steady_state_error: spec.target - mean, peak })
}

/// Contact losses in a sequence of contact flags: in-contact → out-of-contact
/// transitions after the first contact.
///
/// ```
/// use forcectl_sim::metrics::contact_losses;
/// assert_eq!(contact_losses([false, true, true, false, true, false].into_iter()), 2);
/// ```
pub fn contact_losses(flags: impl IntoIterator<Item = bool>) -> usize {
    let mut prev = false;
    let mut losses = 0;
    for f in flags {
        if prev && !f {
            losses += 1;
        }
        prev = f;
    }
    losses
}

/// Force-tracking metrics of Pérez-Ubeda et al. 2020 Tables 6 and 8 (see the [module
/// docs](self) for the definitions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceMetrics {
    /// The reference `F_d`, N.
    pub force_ref: f64,
    /// The half-width `b` of the pick band, N (Pérez-Ubeda et al. 2020: 1 N).
    pub band: f64,
    /// Samples in the window.
    pub samples: usize,
    /// Duration of the window, `n T`, s.
    pub duration_s: f64,
    /// Mean force, N.
    pub mean: f64,
    /// Standard deviation (with `n − 1`), N.
    pub std: f64,
    /// `100 |mean − F_d| / F_d`, %.
    pub error_pct: f64,
    /// Largest sample, N.
    pub max: f64,
    /// Smallest sample, N.
    pub min: f64,
    /// Samples below `F_d − b`.
    pub below: usize,
    /// Samples above `F_d + b`.
    pub above: usize,
    /// Runs of consecutive samples below `F_d − b`.
    pub below_excursions: usize,
    /// Runs of consecutive samples above `F_d + b`.
    pub above_excursions: usize,
}

impl ForceMetrics {
    /// Picks below the band per minute of the window (NaN for a window of
    /// zero duration).
    pub fn below_per_minute(&self) -> f64 {
        per_minute(self.below, self.duration_s)
    }

    /// Picks above the band per minute of the window.
    pub fn above_per_minute(&self) -> f64 {
        per_minute(self.above, self.duration_s)
    }
}

fn per_minute(count: usize, duration_s: f64) -> f64 {
    if duration_s > 0.0 { count as f64 * 60.0 / duration_s } else { f64::NAN }
}

/// Runs of consecutive `true`.
fn runs(flags: impl IntoIterator<Item = bool>) -> usize {
    let mut prev = false;
    let mut n = 0;
    for f in flags {
        if f && !prev {
            n += 1;
        }
        prev = f;
    }
    n
}

/// The [`ForceMetrics`] of the samples `f` taken at the times `t` (s,
/// increasing, evenly spaced) against the reference `force_ref` (N, > 0)
/// with the pick band `±band` (N). `None` without samples, with `t` and `f`
/// of different lengths, or with a reference that is not positive.
///
/// ```
/// use forcectl_sim::metrics::force_metrics;
/// // 5 N with two samples at 3.5 N and one at 6.5 N, 8 ms apart.
/// let f = [5.0, 3.5, 3.5, 5.0, 6.5, 5.0, 5.0, 5.0];
/// let t: Vec<f64> = (0..f.len()).map(|k| k as f64 * 0.008).collect();
/// let m = force_metrics(&t, &f, 5.0, 1.0).unwrap();
/// assert_eq!((m.below, m.above, m.below_excursions), (2, 1, 1));
/// assert!((m.mean - 4.8125).abs() < 1e-12 && (m.error_pct - 3.75).abs() < 1e-9);
/// assert!((m.duration_s - 0.064).abs() < 1e-12);
/// ```
pub fn force_metrics(t: &[f64], f: &[f64], force_ref: f64, band: f64) -> Option<ForceMetrics> {
    let n = f.len();
    if n == 0 || t.len() != n || force_ref.is_nan() || force_ref <= 0.0 {
        return None;
    }
    let mean = f.iter().sum::<f64>() / n as f64;
    let std = if n > 1 { (f.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() } else { 0.0 };
    let (lo, hi) = (force_ref - band, force_ref + band);
    let duration_s = if n > 1 { (t[n - 1] - t[0]) * n as f64 / (n - 1) as f64 } else { 0.0 };
    Some(ForceMetrics {
        force_ref,
        band,
        samples: n,
        duration_s,
        mean,
        std,
        error_pct: 100.0 * (mean - force_ref).abs() / force_ref,
        max: f.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        min: f.iter().copied().fold(f64::INFINITY, f64::min),
        below: f.iter().filter(|&&v| v < lo).count(),
        above: f.iter().filter(|&&v| v > hi).count(),
        below_excursions: runs(f.iter().map(|&v| v < lo)),
        above_excursions: runs(f.iter().map(|&v| v > hi)),
    })
}

/// Impact metrics (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactMetrics {
    /// Largest force in the window, N.
    pub peak: f64,
    /// `100 max(0, peak − F_d)/F_d`, %.
    pub overshoot_pct: f64,
    /// From the first contact to the first sample at or above `F_d`, s.
    pub time_to_reference: Option<f64>,
    /// From the first contact to the first sample from which the rest of
    /// the window stays within `F_d ± band`, s; `None` if the last sample
    /// is outside.
    pub settling_time: Option<f64>,
}

/// The [`ImpactMetrics`] of the samples `(t, f)` from the first contact at
/// `contact_s` to `end_s` (both s), reference `force_ref` (N, > 0),
/// settling band `±band` (N). `None` if no sample lies in `[contact_s,
/// end_s]`, the lengths differ or the reference is not positive.
///
/// ```
/// use forcectl_sim::metrics::impact_metrics;
/// let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
/// let f = [1.2, 4.0, 6.0, 5.3, 4.9, 5.1];
/// let m = impact_metrics(&t, &f, 5.0, 0.0, 0.5, 0.5).unwrap();
/// assert_eq!(m.peak, 6.0);
/// assert!((m.overshoot_pct - 20.0).abs() < 1e-12);
/// assert_eq!(m.time_to_reference, Some(0.2));
/// assert_eq!(m.settling_time, Some(0.3));
/// ```
pub fn impact_metrics(
    t: &[f64],
    f: &[f64],
    force_ref: f64,
    contact_s: f64,
    end_s: f64,
    band: f64,
) -> Option<ImpactMetrics> {
    if t.len() != f.len() || force_ref.is_nan() || force_ref <= 0.0 {
        return None;
    }
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= contact_s && t[i] <= end_s).collect();
    let first = *idx.first()?;
    let peak = idx.iter().map(|&i| f[i]).fold(f64::NEG_INFINITY, f64::max);
    let time_to_reference = idx.iter().find(|&&i| f[i] >= force_ref).map(|&i| t[i] - t[first]);
    let outside = |i: usize| (f[i] - force_ref).abs() > band;
    let settling_time = match idx.iter().rposition(|&i| outside(i)) {
        None => Some(0.0),
        Some(k) if k + 1 < idx.len() => Some(t[idx[k + 1]] - t[first]),
        Some(_) => None,
    };
    Some(ImpactMetrics {
        peak,
        overshoot_pct: 100.0 * (peak - force_ref).max(0.0) / force_ref,
        time_to_reference,
        settling_time,
    })
}

/// The seven criteria of Pérez-Ubeda et al.'s prioritization matrix (Table 7), in the
/// table's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Criterion {
    /// A mean close to the reference force.
    Mean,
    /// A small standard deviation.
    Std,
    /// Few picks above `F_d + 1 N` ("N° Picks >6 N").
    PicksAbove,
    /// Few picks below `F_d − 1 N` ("N° Picks <4 N").
    PicksBelow,
    /// A low maximum ("Max Pick").
    Max,
    /// A high minimum ("Min Pick").
    Min,
    /// Gains that can be adjusted without knowing the inner loop
    /// ("Adjusting Gain").
    AdjustingGain,
}

impl Criterion {
    /// All seven, in the table's order.
    pub const ALL: [Criterion; 7] = [
        Criterion::Mean,
        Criterion::Std,
        Criterion::PicksAbove,
        Criterion::PicksBelow,
        Criterion::Max,
        Criterion::Min,
        Criterion::AdjustingGain,
    ];

    /// The column heading of Table 7.
    pub const fn name(self) -> &'static str {
        match self {
            Criterion::Mean => "Mean",
            Criterion::Std => "Std. Deviation",
            Criterion::PicksAbove => "N° Picks above",
            Criterion::PicksBelow => "N° Picks below",
            Criterion::Max => "Max Pick",
            Criterion::Min => "Min Pick",
            Criterion::AdjustingGain => "Adjusting Gain",
        }
    }
}

/// The weights of Table 7 as printed: 46, 19, 11, 11, 4, 4, 6 % (they sum
/// to 101 %: they are rounded).
pub const TABLE7_PRINTED_WEIGHTS: [f64; 7] = [0.46, 0.19, 0.11, 0.11, 0.04, 0.04, 0.06];

/// Weights that reproduce Table 7 from its own points: 45.5, 19.15, 10.7,
/// 10.7, 4.05, 4.05, 5.85 % (sum 100 %; rounded to whole percent they are
/// the printed 46, 19, 11, 11, 4, 4, 6). With them, every printed
/// weighted cell (`Pt × w`, two decimals) and every printed total is
/// reproduced by rounding to two decimals, and each total within 0.004.
/// They are one point of a small set that does so (each weight is pinned to
/// a narrow interval by its column: e.g. `Adjusting Gain` needs
/// `0.0583 ≤ w < 0.059` for 5 → 0.29 and 3 → 0.18).
pub const TABLE7_WEIGHTS: [f64; 7] = [0.455, 0.1915, 0.107, 0.107, 0.0405, 0.0405, 0.0585];

/// `Σ points_i w_i`: the total of one row of the prioritization matrix.
///
/// ```
/// use forcectl_sim::metrics::{TABLE7_WEIGHTS, weighted_total};
/// // Table 7's PIV row: 4, 5, 4, 5, 4, 5, 5 -> 4.40.
/// let t = weighted_total(&[4, 5, 4, 5, 4, 5, 5], &TABLE7_WEIGHTS);
/// assert!((t - 4.40).abs() < 0.005);
/// ```
pub fn weighted_total(points: &[u8; 7], weights: &[f64; 7]) -> f64 {
    points.iter().zip(weights).map(|(&p, w)| f64::from(p) * w).sum()
}

/// Our documented 1–5 scoring rule for the criteria of Table 7. Every
/// threshold is relative to the reference `F_d`; a criterion scores 5 when
/// its value is at or below the first threshold, 4 at or below the second,
/// and so on, 1 above the fourth:
///
/// | criterion | value | 5 | 4 | 3 | 2 |
/// |---|---|---|---|---|---|
/// | mean | `100 \|f̄ − F_d\|/F_d` (%) | ≤ 0.05 | ≤ 0.15 | ≤ 0.5 | ≤ 2 |
/// | std | `100 σ/F_d` (%) | ≤ 5 | ≤ 10 | ≤ 15 | ≤ 25 |
/// | picks above / below | picks per minute of tracking | ≤ 1 | ≤ 10 | ≤ 60 | ≤ 300 |
/// | max | `100 (max − F_d)/F_d` (%) | ≤ 10 | ≤ 20 | ≤ 30 | ≤ 50 |
/// | min | `100 (F_d − min)/F_d` (%) | ≤ 10 | ≤ 20 | ≤ 30 | ≤ 50 |
/// | adjusting gain | what the gains need to be known | nothing of the inner loop: 5; its stiffness or damping (a feed-forward, eq. 53, 63): 3; the environment too (eq. 45): 1 |
///
/// The mean bands reproduce the paper's own Mean points for all six laws
/// of Table 6; at 125 Hz, 1, 10, 60 and 300 picks per minute are 0.013,
/// 0.13, 0.8 and 4 % of the samples. Pérez-Ubeda et al. 2020 does not state its rule, and no
/// monotone rule reproduces its points (see `REPRODUCTION.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScoringRule {
    /// Mean error thresholds, % of `F_d`.
    pub mean_pct: [f64; 4],
    /// Standard deviation thresholds, % of `F_d`.
    pub std_pct: [f64; 4],
    /// Picks per minute thresholds (each side).
    pub picks_per_minute: [f64; 4],
    /// Max overshoot and min undershoot thresholds, % of `F_d`.
    pub extreme_pct: [f64; 4],
}

/// What a law's gains need to be known to be adjusted (Table 7's last
/// criterion, "it is preferable to use algorithms where the adjustment of
/// the gains of the force control is not dependent on the knowledge of the
/// features of the inner loop").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GainKnowledge {
    /// Nothing of the inner loop (P, PV, PD, PI, PIV).
    None,
    /// The inner loop's active stiffness or damping (a zero-error
    /// feed-forward, Pérez-Ubeda et al. 2020 eq. 53–54, 63–64).
    InnerLoop,
    /// The inner loop and the environment's stiffness and position (the
    /// absolute position loop's feed-forward, eq. 45–46).
    Environment,
}

impl ScoringRule {
    /// The rule of the type's documentation.
    pub const DOCUMENTED: ScoringRule = ScoringRule {
        mean_pct: [0.05, 0.15, 0.5, 2.0],
        std_pct: [5.0, 10.0, 15.0, 25.0],
        picks_per_minute: [1.0, 10.0, 60.0, 300.0],
        extreme_pct: [10.0, 20.0, 30.0, 50.0],
    };

    /// 5 at or below `bands[0]`, …, 2 at or below `bands[3]`, else 1 (also
    /// for NaN).
    pub fn band_score(value: f64, bands: &[f64; 4]) -> u8 {
        match bands.iter().position(|&b| value <= b) {
            Some(k) => 5 - k as u8,
            None => 1,
        }
    }

    /// The points of the seven criteria, in [`Criterion::ALL`]'s order, from
    /// the tracking metrics and what the gains need.
    pub fn score(&self, m: &ForceMetrics, knowledge: GainKnowledge) -> [u8; 7] {
        let pct = |x: f64| 100.0 * x / m.force_ref;
        let adjusting = match knowledge {
            GainKnowledge::None => 5,
            GainKnowledge::InnerLoop => 3,
            GainKnowledge::Environment => 1,
        };
        [
            Self::band_score(m.error_pct, &self.mean_pct),
            Self::band_score(pct(m.std), &self.std_pct),
            Self::band_score(m.above_per_minute(), &self.picks_per_minute),
            Self::band_score(m.below_per_minute(), &self.picks_per_minute),
            Self::band_score(pct(m.max - m.force_ref), &self.extreme_pct),
            Self::band_score(pct(m.force_ref - m.min), &self.extreme_pct),
            adjusting,
        ]
    }
}
