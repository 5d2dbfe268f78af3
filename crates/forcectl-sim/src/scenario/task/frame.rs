//! The task frame: the axes a contact task is written in.

use nalgebra::{UnitQuaternion, Vector3, Vector6};

/// The axes of the task frame in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskFrame {
    /// `R`: a task-frame vector `v_t` is `R v_t` in the base frame.
    pub rotation: UnitQuaternion<f64>,
}

impl TaskFrame {
    /// The base frame itself.
    pub fn base() -> Self {
        Self { rotation: UnitQuaternion::identity() }
    }

    /// For a tool pressing down: task z along base −z (into a horizontal
    /// surface below the tool), task y along base +y, task x along base −x
    /// (a half turn about y). The normal force reads on channel 3 with the
    /// sign reversed (the surface pushes the tool up): FSEL `−3`.
    pub fn pressing_down() -> Self {
        Self { rotation: UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI) }
    }

    /// A base-frame 6-vector (translation part, rotation part) in task axes.
    pub fn to_task(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let inv = self.rotation.inverse();
        let a = inv * Vector3::new(v[0], v[1], v[2]);
        let b = inv * Vector3::new(v[3], v[4], v[5]);
        Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
    }

    /// A task-frame 6-vector in base axes.
    pub fn to_base(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let a = self.rotation * Vector3::new(v[0], v[1], v[2]);
        let b = self.rotation * Vector3::new(v[3], v[4], v[5]);
        Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
    }

    /// Task axis `i` (0–5) as a unit vector of the base frame (of the
    /// translation part for `i < 3`, of the rotation part otherwise).
    pub fn axis(&self, i: usize) -> Vector3<f64> {
        self.rotation * Vector3::ith(i % 3, 1.0)
    }
}
