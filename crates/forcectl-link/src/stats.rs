//! Receive-to-send latency of every cycle, in a fixed histogram.

use std::time::Duration;

/// Width of a histogram bucket.
pub const BUCKET: Duration = Duration::from_micros(5);
/// Buckets (the last one holds everything from 20 ms on).
pub const BUCKETS: usize = 4000;

/// Latency per cycle and deadline misses.
#[derive(Clone, Debug)]
pub struct Latency {
    buckets: Box<[u32; BUCKETS]>,
    /// Cycles measured.
    pub cycles: u64,
    /// Cycles whose answer left after the deadline.
    pub misses: u64,
    /// The largest latency.
    pub max: Duration,
    /// The latest cycle's latency.
    pub last: Duration,
}

impl Default for Latency {
    fn default() -> Self {
        Self { buckets: Box::new([0; BUCKETS]), cycles: 0, misses: 0, max: Duration::ZERO, last: Duration::ZERO }
    }
}

impl Latency {
    /// Records one cycle's latency against `deadline`; whether it missed.
    pub fn record(&mut self, latency: Duration, deadline: Duration) -> bool {
        let k = (latency.as_nanos() / BUCKET.as_nanos()).min(BUCKETS as u128 - 1) as usize;
        self.buckets[k] = self.buckets[k].saturating_add(1);
        self.cycles += 1;
        self.max = self.max.max(latency);
        self.last = latency;
        let missed = latency > deadline;
        self.misses += u64::from(missed);
        missed
    }

    /// The `q`-quantile (0..=1) to the bucket's upper edge; zero before the
    /// first cycle.
    pub fn quantile(&self, q: f64) -> Duration {
        if self.cycles == 0 {
            return Duration::ZERO;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.cycles as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for (k, &n) in self.buckets.iter().enumerate() {
            seen += u64::from(n);
            if seen >= rank {
                return BUCKET * (k as u32 + 1);
            }
        }
        self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_known_spread() {
        let mut l = Latency::default();
        let deadline = Duration::from_micros(500);
        for us in 1..=1000u64 {
            l.record(Duration::from_micros(us), deadline);
        }
        assert_eq!(l.cycles, 1000);
        assert_eq!(l.misses, 500);
        assert_eq!(l.max, Duration::from_micros(1000));
        // 500 µs falls in bucket 100 ([500, 505) µs), reported at its upper edge.
        assert_eq!(l.quantile(0.5), Duration::from_micros(505));
        assert_eq!(l.quantile(0.99), Duration::from_micros(995));
    }
}
