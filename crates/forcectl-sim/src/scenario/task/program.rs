//! The task program of a contact task: when it commands the approach and
//! the depart, and how the path along the free axes advances.

use forcectl::PhaseCommand;
use forcectl_model::pose_error;
use nalgebra::Vector6;

use super::config::TaskConfig;
use super::path::{Path, SpeedProfile};
use super::record::TaskEventKind;

fn ticks(seconds: f64, period: f64) -> u64 {
    (seconds / period).round() as u64
}

/// The program of Pérez-Ubeda et al. 2020 §5.3, one robot period at a time:
/// `Approach` on the first period; the path still until the force
/// reference has been held for [`TaskConfig::dwell_before`] in tracking,
/// then moving on its trapezoidal profile while the phase machine allows
/// it; `Depart` once the path has ended and [`TaskConfig::dwell_after`]
/// has passed.
#[derive(Clone, Copy, Debug)]
pub(super) struct Program {
    profile: SpeedProfile,
    period: f64,
    /// The path parameter `s`, m.
    s: f64,
    /// The path speed, m/s.
    speed: f64,
    tracking_ticks: u64,
    dwell_before_ticks: u64,
    dwell_after_ticks: u64,
    end_ticks: u64,
    started: bool,
    ended: bool,
    depart_sent: bool,
}

impl Program {
    /// The program of `cfg` at the loop period `period` (s), at the path's
    /// start.
    pub(super) fn new(cfg: &TaskConfig, period: f64) -> Self {
        Self {
            profile: SpeedProfile { speed: cfg.speed, acceleration: cfg.acceleration },
            period,
            s: 0.0,
            speed: 0.0,
            tracking_ticks: 0,
            dwell_before_ticks: ticks(cfg.dwell_before, period),
            dwell_after_ticks: ticks(cfg.dwell_after, period),
            end_ticks: 0,
            started: false,
            ended: false,
            depart_sent: false,
        }
    }

    /// The path parameter, m.
    pub(super) fn progress(&self) -> f64 {
        self.s
    }

    /// The program's command on period `tick` (from 0).
    pub(super) fn command(&mut self, tick: u64) -> Option<PhaseCommand> {
        if tick == 0 {
            Some(PhaseCommand::Approach)
        } else if self.ended && !self.depart_sent && self.end_ticks >= self.dwell_after_ticks {
            self.depart_sent = true;
            Some(PhaseCommand::Depart)
        } else {
            None
        }
    }

    /// The plan's twist at the current `s` and speed (base frame).
    pub(super) fn plan_twist<P: Path>(&self, path: &P) -> Vector6<f64> {
        let l = path.length();
        if self.speed == 0.0 || l == 0.0 {
            return Vector6::zeros();
        }
        let ds = (1e-4 * l).min(1e-4);
        let (a, b) = if self.s + ds <= l { (self.s, self.s + ds) } else { (self.s - ds, self.s) };
        pose_error(&path.pose(a), &path.pose(b)) * (self.speed / ds)
    }

    /// The path over one period: it moves on its profile only while the
    /// phase machine allows it (`may`) and the dwell in tracking (counted
    /// over the periods with `tracking`) has passed; otherwise its speed
    /// drops to zero. `event` is told when the path starts and ends.
    pub(super) fn advance<P: Path>(
        &mut self,
        path: &P,
        may: bool,
        tracking: bool,
        mut event: impl FnMut(TaskEventKind),
    ) {
        if tracking {
            self.tracking_ticks += 1;
        }
        if self.ended {
            self.end_ticks += 1;
            return;
        }
        if !(may && self.tracking_ticks > self.dwell_before_ticks) {
            self.speed = 0.0;
            return;
        }
        if !self.started {
            self.started = true;
            event(TaskEventKind::PathStart);
        }
        let (s, v, ended) = self.profile.step(self.s, self.speed, path.length(), self.period);
        (self.s, self.speed) = (s, v);
        if ended {
            self.ended = true;
            event(TaskEventKind::PathEnd);
        }
    }
}
