//! The numbers Nemec & Zlajpah 1994's Fig. 9 (deburring an irregular edge
//! at 70 N) is judged by: the force band outside the shape change, the peak
//! inside it, the recovery, the wrist torques and the chattering.

/// How a deburring run held its force and torques (see [`fig9_metrics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig9Metrics {
    /// Largest `|F − F_d|` on the normal outside the shape change, N.
    pub band_outside: f64,
    /// Largest `|F − F_d|` during the shape change, N.
    pub peak_inside: f64,
    /// Time after the end of the shape change until `|F − F_d|` stays within
    /// the band for good, s (`None`: never).
    pub recovery: Option<f64>,
    /// Largest `|T|` of the two wrist torques outside the shape change, N m.
    pub torque_outside: f64,
    /// Largest `|T|` of the two wrist torques during the shape change, N m.
    pub torque_inside: f64,
    /// Standard deviation of the normal force on the flat stretch before the
    /// shape change, N (the chattering).
    pub chatter_std: f64,
    /// Mean normal force on that stretch, N.
    pub flat_mean: f64,
}

/// How [`fig9_metrics`] judges a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig9Spec {
    /// The force reference, N.
    pub f_d: f64,
    /// The shape change, s from the start of tracking.
    pub change: (f64, f64),
    /// Samples within this of the shape change count as inside it, s: the
    /// ball meets the change before its centre does, and the loops answer it
    /// after.
    pub margin: f64,
    /// The band the force recovers into, N.
    pub band: f64,
    /// Samples before this time (s from the start of tracking) are the
    /// tracking phase's own start and are not judged.
    pub settle: f64,
}

/// Fig. 9's numbers from a trace of the tracking phase: times `t` (s from
/// the start of tracking), the normal force `f` and the two wrist torques
/// `t1`, `t2` (as the controller measured them), judged by `spec`. Outside
/// the shape change means from `settle` on, before `change.0 − margin` or
/// from `change.1 + margin`; the flat stretch is from `settle` to
/// `change.0 − margin`.
pub fn fig9_metrics(t: &[f64], f: &[f64], t1: &[f64], t2: &[f64], spec: &Fig9Spec) -> Fig9Metrics {
    let Fig9Spec { f_d, change, margin, band, settle } = *spec;
    let (from, to) = (change.0 - margin, change.1 + margin);
    let mut out = Fig9Metrics {
        band_outside: 0.0,
        peak_inside: 0.0,
        recovery: None,
        torque_outside: 0.0,
        torque_inside: 0.0,
        chatter_std: 0.0,
        flat_mean: 0.0,
    };
    // Recovery: from the end of the change, the first time from which on
    // every sample is within the band.
    let after: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= change.1).collect();
    let last_out = after.iter().rev().find(|&&k| (f[k] - f_d).abs() > band);
    out.recovery = match (last_out, after.first()) {
        (None, Some(_)) => Some(0.0),
        (Some(&k), _) if k + 1 < t.len() => Some(t[k + 1] - change.1),
        _ => None,
    };
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    for k in 0..t.len() {
        let (x, e) = (t[k], (f[k] - f_d).abs());
        let torque = t1[k].abs().max(t2[k].abs());
        if x < settle {
            continue;
        }
        if x >= from && x < to {
            out.peak_inside = out.peak_inside.max(e);
            out.torque_inside = out.torque_inside.max(torque);
        } else {
            out.band_outside = out.band_outside.max(e);
            out.torque_outside = out.torque_outside.max(torque);
        }
        if x < from {
            sum += f[k];
            sum2 += f[k] * f[k];
            n += 1.0;
        }
    }
    if n > 0.0 {
        out.flat_mean = sum / n;
        out.chatter_std = (sum2 / n - out.flat_mean * out.flat_mean).max(0.0).sqrt();
    }
    out
}
