//! A rigid tool between the flange and the environment: what the wrist
//! sensor of Nemec & Zlajpah 1994 §4 sees through a tool 350 mm long.

use nalgebra::{Isometry3, Vector3, Vector6};

use crate::env::geometry::Environment;

/// A rigid tool on the flange: the environment `E` sees the tool's end
/// (`flange · tool`) and its twist, and the wrench it returns at the tool's
/// end is referred to the flange (moment `m + r × f`, `r` from flange to
/// tool end), where the arm's chain, its Jacobian and the wrist sensor are.
/// Build the [`Workcell`](crate::robot::Workcell) on a chain whose TCP is the flange.
#[derive(Debug)]
pub struct ToolOnFlange<E> {
    env: E,
    tool: Isometry3<f64>,
    /// The wrench of the last call at the tool's end, base frame.
    at_tool: Vector6<f64>,
    /// The tool's end pose of the last call.
    tool_pose: Isometry3<f64>,
}

impl<E> ToolOnFlange<E> {
    /// `env` touched by a tool `tool` (the tool end in the flange frame).
    pub fn new(env: E, tool: Isometry3<f64>) -> Self {
        Self { env, tool, at_tool: Vector6::zeros(), tool_pose: tool }
    }

    /// The tool transform.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// The environment.
    pub fn inner(&self) -> &E {
        &self.env
    }

    /// The environment, to change it.
    pub fn inner_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The wrench on the tool at its end (base frame) at the last evaluation.
    pub fn wrench_at_tool(&self) -> &Vector6<f64> {
        &self.at_tool
    }

    /// The tool end's pose at the last evaluation.
    pub fn tool_pose(&self) -> &Isometry3<f64> {
        &self.tool_pose
    }
}

impl<E: Environment> Environment for ToolOnFlange<E> {
    fn wrench(&mut self, flange: &Isometry3<f64>, twist: &Vector6<f64>) -> Vector6<f64> {
        let tcp = flange * self.tool;
        let r = tcp.translation.vector - flange.translation.vector;
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        let v = Vector3::new(twist[0], twist[1], twist[2]) + w.cross(&r);
        let at_tool = self.env.wrench(&tcp, &Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z));
        self.at_tool = at_tool;
        self.tool_pose = tcp;
        let f = Vector3::new(at_tool[0], at_tool[1], at_tool[2]);
        let m = Vector3::new(at_tool[3], at_tool[4], at_tool[5]) + r.cross(&f);
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }
}
