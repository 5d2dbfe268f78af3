//! The edge of a workpiece as a height profile along it, built into a
//! triangle mesh ([`Workpiece::Mesh`]): the irregular edge of Nemec &
//! Zlajpah 1994 §4's deburring task.

use nalgebra::{Isometry3, Point3};

use crate::env::geometry::Workpiece;

/// The edge's height profile: points `(s, h)` (m) along the edge, `s`
/// increasing (equal `s` twice makes a vertical step), the surface linear
/// between them, extruded across the edge. Heights are along the surface
/// normal of the flat edge.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeProfile {
    /// `(s, h)`, m.
    pub points: Vec<[f64; 2]>,
}

impl EdgeProfile {
    /// Flat from `s = from` to `s = to`.
    pub fn flat(from: f64, to: f64) -> Self {
        Self { points: vec![[from, 0.0], [to, 0.0]] }
    }

    /// Flat from `from` to `to` with a smooth bump of height `height`
    /// between `start` and `start + length`: `h = height/2 (1 − cos 2π u)`,
    /// `u = (s − start)/length`, sampled every millimetre (steepest slope
    /// `π height/length`).
    pub fn bump(from: f64, to: f64, start: f64, length: f64, height: f64) -> Self {
        let mut points = vec![[from, 0.0]];
        let n = (length / 1e-3).round().max(2.0) as usize;
        for k in 0..=n {
            let u = k as f64 / n as f64;
            points.push([start + u * length, 0.5 * height * (1.0 - (2.0 * std::f64::consts::PI * u).cos())]);
        }
        points.push([to, 0.0]);
        Self { points }
    }

    /// Flat from `from` to `to`, dropping by `depth` at `at` (a vertical step
    /// down: the surface falls away from under the tool).
    pub fn drop(from: f64, to: f64, at: f64, depth: f64) -> Self {
        Self { points: vec![[from, 0.0], [at, 0.0], [at, -depth], [to, -depth]] }
    }

    /// The height at `s` (the first segment that contains it; 0 outside).
    pub fn height(&self, s: f64) -> f64 {
        self.points
            .windows(2)
            .find(|w| s >= w[0][0] && s <= w[1][0] && w[1][0] > w[0][0])
            .map_or(0.0, |w| w[0][1] + (s - w[0][0]) / (w[1][0] - w[0][0]) * (w[1][1] - w[0][1]))
    }

    /// The top surface as a triangle strip of width `2 half_width` in the
    /// frame `frame` (x along the edge, z the outward normal of the flat
    /// edge, y across).
    pub fn workpiece(&self, frame: Isometry3<f64>, half_width: f64) -> Workpiece {
        let mut vertices = Vec::with_capacity(2 * self.points.len());
        for &[s, h] in &self.points {
            vertices.push(Point3::new(s, -half_width, h));
            vertices.push(Point3::new(s, half_width, h));
        }
        let mut triangles = Vec::new();
        for i in 0..self.points.len().saturating_sub(1) as u32 {
            let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            // Counter-clockwise seen from +z (outside).
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
        Workpiece::Mesh { pose: frame, vertices, triangles }
    }
}
