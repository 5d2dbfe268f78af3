//! Pérez-Ubeda et al.'s printed results, as numbers: Table 6 (outer loops), Table 7
//! (prioritization matrix), Table 8 (polishing), and what they imply.
//!
//! # What "N° Picks" counts
//!
//! Samples of the force outside `F_d ± 1 N`, one sample per robot period
//! (125 Hz, Pérez-Ubeda et al. 2020 §5.1: the data "are received every sampling period").
//! Table 8's run without force control has 8460 picks below 4 N at a mean
//! of 3.4416 N and a standard deviation of 0.5915 N: a normal force with
//! those moments lies below 4 N in Φ(0.944) = 83 % of the samples
//! ([`expected_samples`]), so the run had about 10 200 samples, 82 s at
//! 125 Hz; and at 125 Hz, 82 s hold at most 5 100 local minima, so the
//! count cannot be one of peaks. The same estimate on Table 6 gives
//! 200–235 s for five of the six laws (PD: 60 s), the length of the
//! strokes of Fig. 6–8 (about 150 s and more).

use crate::metrics::ForceMetrics;

/// One row of Pérez-Ubeda et al. 2020 Table 6 (velocity inner loop, `F_d` = 5 N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table6Row {
    /// The law's name as printed.
    pub law: &'static str,
    /// `FF`, the constant feed-forward gain.
    pub ff: f64,
    /// `K_pf`.
    pub kpf: f64,
    /// `K_if`.
    pub kif: f64,
    /// `K_vf` (for PD the column holds the derivative gain).
    pub kvf: f64,
    /// Mean, N.
    pub mean: f64,
    /// Standard deviation, N.
    pub std: f64,
    /// Error, % (as printed).
    pub error_pct: f64,
    /// Max, N.
    pub max: f64,
    /// Min, N.
    pub min: f64,
    /// N° Picks < 4 N.
    pub below: usize,
    /// N° Picks > 6 N.
    pub above: usize,
}

/// Pérez-Ubeda et al. 2020 Table 6, in its order: P, PV, PD, PI, PIV, P+FF.
pub const TABLE6: [Table6Row; 6] = [
    Table6Row {
        law: "P",
        ff: 0.0,
        kpf: 0.001,
        kif: 0.0,
        kvf: 0.0,
        mean: 4.9932,
        std: 0.4445,
        error_pct: 0.13,
        max: 6.9728,
        min: 3.2728,
        below: 324,
        above: 392,
    },
    Table6Row {
        law: "PV",
        ff: 0.0,
        kpf: 0.001,
        kif: 0.0,
        kvf: 0.03,
        mean: 4.9897,
        std: 0.4504,
        error_pct: 0.21,
        max: 6.8789,
        min: 3.1789,
        below: 231,
        above: 420,
    },
    Table6Row {
        law: "PD",
        ff: 0.0,
        kpf: 0.001,
        kif: 0.0,
        kvf: 0.03,
        mean: 4.9855,
        std: 0.6097,
        error_pct: 0.29,
        max: 6.9084,
        min: 2.9084,
        below: 297,
        above: 456,
    },
    Table6Row {
        law: "PI",
        ff: 0.0,
        kpf: 0.001,
        kif: 0.0001,
        kvf: 0.0,
        mean: 4.9949,
        std: 0.4484,
        error_pct: 0.10,
        max: 6.8634,
        min: 3.5634,
        below: 320,
        above: 324,
    },
    Table6Row {
        law: "PIV",
        ff: 0.0,
        kpf: 0.001,
        kif: 0.0001,
        kvf: 0.03,
        mean: 4.9945,
        std: 0.4340,
        error_pct: 0.11,
        max: 7.1285,
        min: 3.4285,
        below: 204,
        above: 355,
    },
    Table6Row {
        law: "P+FF",
        ff: 1e-6,
        kpf: 0.001,
        kif: 0.0,
        kvf: 0.0,
        mean: 4.9990,
        std: 0.4531,
        error_pct: 0.02,
        max: 6.8982,
        min: 3.2982,
        below: 389,
        above: 341,
    },
];

/// The reference of Table 6, N.
pub const TABLE6_FORCE: f64 = 5.0;

/// The run length assumed for Table 6 when its picks are turned into picks
/// per minute (the table does not give it): 200 s, what a normal
/// distribution with each row's mean and standard deviation needs for the
/// counted picks, for five of the six rows (200–235 s; see the module docs).
pub const TABLE6_ASSUMED_DURATION_S: f64 = 200.0;

impl Table6Row {
    /// The row as [`ForceMetrics`] over `duration_s` at 125 Hz (the
    /// excursion counts are unknown and set to the pick counts).
    pub fn metrics(&self, duration_s: f64) -> ForceMetrics {
        ForceMetrics {
            force_ref: TABLE6_FORCE,
            band: 1.0,
            samples: (duration_s * 125.0).round() as usize,
            duration_s,
            mean: self.mean,
            std: self.std,
            error_pct: 100.0 * (self.mean - TABLE6_FORCE).abs() / TABLE6_FORCE,
            max: self.max,
            min: self.min,
            below: self.below,
            above: self.above,
            below_excursions: self.below,
            above_excursions: self.above,
        }
    }
}

/// Pérez-Ubeda et al. 2020 Table 7's points, per law in Table 6's order, criteria in
/// [`Criterion::ALL`](crate::metrics::Criterion::ALL)'s order (Mean, Std,
/// Picks > 6 N, Picks < 4 N, Max, Min, Adjusting Gain).
pub const TABLE7_POINTS: [[u8; 7]; 6] = [
    [4, 5, 4, 4, 4, 4, 5],
    [3, 4, 3, 5, 4, 4, 5],
    [3, 4, 3, 4, 4, 3, 5],
    [4, 5, 5, 3, 5, 5, 5],
    [4, 5, 4, 5, 4, 5, 5],
    [5, 5, 4, 2, 5, 3, 3],
];

/// Table 7's weighted cells (`Pt × w`, two decimals) as printed; the P row's
/// last cell is not printed.
pub const TABLE7_CELLS: [[Option<f64>; 7]; 6] = [
    [Some(1.82), Some(0.96), Some(0.43), Some(0.43), Some(0.16), Some(0.16), None],
    [Some(1.37), Some(0.77), Some(0.32), Some(0.54), Some(0.16), Some(0.16), Some(0.29)],
    [Some(1.37), Some(0.77), Some(0.32), Some(0.43), Some(0.16), Some(0.12), Some(0.29)],
    [Some(1.82), Some(0.96), Some(0.54), Some(0.32), Some(0.20), Some(0.20), Some(0.29)],
    [Some(1.82), Some(0.96), Some(0.43), Some(0.54), Some(0.16), Some(0.20), Some(0.29)],
    [Some(2.28), Some(0.96), Some(0.43), Some(0.21), Some(0.20), Some(0.12), Some(0.18)],
];

/// Table 7's totals as printed (the P row's total is not printed).
pub const TABLE7_TOTALS: [Option<f64>; 6] = [None, Some(3.60), Some(3.46), Some(4.33), Some(4.40), Some(4.37)];

/// One row of Pérez-Ubeda et al. 2020 Table 8 (polishing with the pad; PIV on the velocity
/// loop, or no force control).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table8Row {
    /// The reference force as printed: 5, 10, or "w/o" (5 N without force
    /// control).
    pub reference: &'static str,
    /// The reference, N.
    pub force_ref: f64,
    /// Mean, N.
    pub mean: f64,
    /// Standard deviation, N.
    pub std: f64,
    /// Error, % (as printed).
    pub error_pct: f64,
    /// Max, N.
    pub max: f64,
    /// Min, N.
    pub min: f64,
    /// Picks below `F_d − 1 N`.
    pub below: usize,
    /// Picks above `F_d + 1 N`.
    pub above: usize,
}

/// Pérez-Ubeda et al. 2020 Table 8. The "w/o" row's printed error, 31.26 %, is not
/// `|3.4416 − 5|/5` = 31.17 %.
pub const TABLE8: [Table8Row; 3] = [
    Table8Row {
        reference: "5",
        force_ref: 5.0,
        mean: 4.9525,
        std: 0.2591,
        error_pct: 0.95,
        max: 5.6617,
        min: 3.9617,
        below: 1,
        above: 0,
    },
    Table8Row {
        reference: "10",
        force_ref: 10.0,
        mean: 9.9666,
        std: 0.2975,
        error_pct: 0.33,
        max: 11.056,
        min: 8.4562,
        below: 33,
        above: 4,
    },
    Table8Row {
        reference: "w/o",
        force_ref: 5.0,
        mean: 3.4416,
        std: 0.5915,
        error_pct: 31.26,
        max: 4.9181,
        min: 1.6181,
        below: 8460,
        above: 0,
    },
];

/// The standard normal distribution function Φ(x) (Abramowitz & Stegun
/// 26.2.17, absolute error below 7.5e-8).
///
/// ```
/// use forcectl_sim::scenario::ur3::paper::normal_cdf;
/// assert!((normal_cdf(0.0) - 0.5).abs() < 1e-7);
/// assert!((normal_cdf(1.96) - 0.975).abs() < 1e-4);
/// assert!((normal_cdf(-1.0) - 0.158_655).abs() < 1e-6);
/// ```
pub fn normal_cdf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.231_641_9 * x.abs());
    let poly =
        t * (0.319_381_530 + t * (-0.356_563_782 + t * (1.781_477_937 + t * (-1.821_255_978 + t * 1.330_274_429))));
    let tail = (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt() * poly;
    if x >= 0.0 { 1.0 - tail } else { tail }
}

/// The number of samples a run needs for `picks` of them to lie beyond
/// `edge` (below it if `below`) when the force is normal with `mean` and
/// `std`: `picks / P(beyond)`.
pub fn expected_samples(picks: usize, mean: f64, std: f64, edge: f64, below: bool) -> f64 {
    let z = (edge - mean) / std;
    let p = if below { normal_cdf(z) } else { 1.0 - normal_cdf(z) };
    picks as f64 / p
}
