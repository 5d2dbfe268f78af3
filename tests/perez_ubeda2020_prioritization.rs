//! Pérez-Ubeda et al. 2020 Table 7: the prioritization matrix of the outer loops, and what
//! Tables 6 and 8 count as "N° Picks".
//!
//! - **Weights.** The printed 46/19/11/11/4/4/6 % sum to 101 % and do not
//!   reproduce the printed totals (PV: 3.64 for 3.60). Ours,
//!   `TABLE7_WEIGHTS` = 45.5/19.15/10.7/10.7/4.05/4.05/5.85 %, reproduce
//!   every printed weighted cell and every printed total from the paper's
//!   own points (to two decimals, each total within 0.005); the P row's
//!   missing total is 4.25.
//! - **No monotone rule.** The paper's points cannot come from any rule that
//!   scores a better value at least as well as a worse one: PV's standard
//!   deviation 0.4504 N gets 4, P+FF's larger 0.4531 N gets 5; PI's 320
//!   picks below 4 N get 3, P's 324 get 4; PV's max 6.8789 N gets 4, P+FF's
//!   6.8982 N gets 5; P+FF's min 3.2982 N gets 3, P's lower 3.2728 N gets 4.
//!   Only the Mean and the picks above 6 N are ordered consistently.
//! - **Our rule** (`ScoringRule::DOCUMENTED`, thresholds relative to `F_d`,
//!   picks per minute with Table 6 taken as 200 s long) on the paper's
//!   Table 6 gives P 4 4 2 2 2 2 5, PV 3 4 2 2 2 2 5, PD 3 3 2 2 2 2 5, PI 4
//!   4 2 2 2 3 5, PIV 4 4 2 2 2 2 5, P+FF 5 4 2 2 2 2 3: it reproduces the
//!   paper's Mean points and ranks P+FF (3.81) > PI (3.51) > P = PIV (3.47)
//!   > PV (3.01) > PD (2.82), where the paper ranks PIV > P+FF > PI > P > PV
//!   > PD: both put PV and PD last.
//! - **Picks are samples** at 125 Hz: Table 8's 8460 picks below 4 N at
//!   3.4416 ± 0.5915 N need about 10 200 samples of a normal force (82 s at
//!   125 Hz, which cannot hold 8460 minima); Table 6's counts need 200–235 s
//!   for five of the six laws.

use forcectl_sim::metrics::{TABLE7_PRINTED_WEIGHTS, TABLE7_WEIGHTS, weighted_total};
use forcectl_sim::scenario::ur3::outer::{Law, paper_points};
use forcectl_sim::scenario::ur3::paper::{
    TABLE6, TABLE7_CELLS, TABLE7_POINTS, TABLE7_TOTALS, TABLE8, expected_samples,
};

fn round2(x: f64) -> f64 {
    (x * 100.0 + 1e-9).round() / 100.0
}

#[test]
fn our_weights_reproduce_table7_from_its_points() {
    assert!((TABLE7_WEIGHTS.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!((TABLE7_PRINTED_WEIGHTS.iter().sum::<f64>() - 1.01).abs() < 1e-12);
    for (i, pts) in TABLE7_POINTS.iter().enumerate() {
        for (k, cell) in TABLE7_CELLS[i].iter().enumerate() {
            if let Some(c) = cell {
                assert_eq!(round2(f64::from(pts[k]) * TABLE7_WEIGHTS[k]), *c, "row {i} column {k}");
            }
        }
        let total = weighted_total(pts, &TABLE7_WEIGHTS);
        match TABLE7_TOTALS[i] {
            Some(t) => {
                assert!((total - t).abs() < 0.005, "row {i}: {total} vs {t}");
                assert_eq!(round2(total), t);
            }
            // P's total is not printed.
            None => assert!((total - 4.25).abs() < 1e-9),
        }
        // Our weights rounded to whole percent are the printed ones.
        for k in 0..7 {
            assert_eq!((TABLE7_WEIGHTS[k] * 100.0 + 1e-9).round(), TABLE7_PRINTED_WEIGHTS[k] * 100.0);
        }
    }
    // The printed weights miss PV's total by 0.04.
    let pv = weighted_total(&TABLE7_POINTS[1], &TABLE7_PRINTED_WEIGHTS);
    assert!((pv - 3.64).abs() < 1e-9);
}

#[test]
fn no_monotone_rule_gives_the_papers_points() {
    // (criterion index, value better when lower?) for Std, Picks < 4 N, Max, Min.
    let value = |row: usize, k: usize| -> f64 {
        let r = &TABLE6[row];
        match k {
            0 => (r.mean - 5.0).abs(),
            1 => r.std,
            2 => r.above as f64,
            3 => r.below as f64,
            4 => r.max,
            5 => -r.min,
            _ => unreachable!(),
        }
    };
    let inversions = |k: usize| {
        let mut v = Vec::new();
        for a in 0..6 {
            for b in 0..6 {
                // a strictly better than b but scored strictly lower.
                if value(a, k) < value(b, k) && TABLE7_POINTS[a][k] < TABLE7_POINTS[b][k] {
                    v.push((TABLE6[a].law, TABLE6[b].law));
                }
            }
        }
        v
    };
    assert!(inversions(0).is_empty() && inversions(2).is_empty());
    assert!(inversions(1).contains(&("PV", "P+FF")));
    assert!(inversions(3).contains(&("PI", "P")));
    assert!(inversions(4).contains(&("PV", "P+FF")));
    assert!(inversions(5).contains(&("P+FF", "P")));
}

#[test]
fn our_rule_on_the_papers_table6() {
    let pts = paper_points();
    let want: [[u8; 7]; 6] = [
        [4, 4, 2, 2, 2, 2, 5],
        [3, 4, 2, 2, 2, 2, 5],
        [3, 3, 2, 2, 2, 2, 5],
        [4, 4, 2, 2, 2, 3, 5],
        [4, 4, 2, 2, 2, 2, 5],
        [5, 4, 2, 2, 2, 2, 3],
    ];
    assert_eq!(pts, want);
    // The Mean column is the paper's.
    for i in 0..6 {
        assert_eq!(pts[i][0], TABLE7_POINTS[i][0], "{}", TABLE6[i].law);
    }
    let totals: Vec<f64> = pts.iter().map(|p| weighted_total(p, &TABLE7_WEIGHTS)).collect();
    let expected = [3.4685, 3.0135, 2.822, 3.509, 3.4685, 3.8065];
    for (t, e) in totals.iter().zip(expected) {
        assert!((t - e).abs() < 1e-9, "{t} vs {e}");
    }
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|a, b| totals[*b].total_cmp(&totals[*a]));
    let names: Vec<&str> = order.iter().map(|&i| Law::ALL[i].name()).collect();
    assert_eq!(names, ["P+FF", "PI", "P", "PIV", "PV", "PD"]);
}

#[test]
fn picks_are_samples_at_125_hz() {
    let w = &TABLE8[2];
    let n = expected_samples(w.below, w.mean, w.std, w.force_ref - 1.0, true);
    println!("Table 8 w/o: {n:.0} samples, {:.1} s at 125 Hz", n / 125.0);
    assert!((n - 10_225.0).abs() < 0.02 * 10_225.0);
    // At most one local minimum every other sample.
    assert!(n / 2.0 < w.below as f64);
    let secs: Vec<f64> = TABLE6
        .iter()
        .map(|r| {
            let lo = expected_samples(r.below, r.mean, r.std, 4.0, true);
            let hi = expected_samples(r.above, r.mean, r.std, 6.0, false);
            0.5 * (lo + hi) / 125.0
        })
        .collect();
    println!("Table 6 run lengths from the picks: {secs:.0?} s");
    for (i, s) in secs.iter().enumerate() {
        if TABLE6[i].law == "PD" {
            assert!((40.0..80.0).contains(s));
        } else {
            assert!((195.0..245.0).contains(s), "{}: {s}", TABLE6[i].law);
        }
    }
}
