//! Pérez-Ubeda et al.'s elastic-joint arm (`forcectl_sim::plant::ElasticArm`, eq. 1–2)
//! with six joints, built from a URDF and a parameter file (by default the
//! UR3 of `models/`), optionally pressing its ball tool on a plane.

use forcectl_model::{Arm, ModelFile, arm_from_str};
use forcectl_sim::env::geometry::{Environment, Material, SurfaceContact, SurfaceContactConfig, Workpiece};
use forcectl_sim::plant::{ElasticArm, ElasticArmConfig};
use forcectl_sim::robot::{models, ur3};
use nalgebra::{Point3, SVector, Vector3, Vector6};
use numpy::{PyArray1, PyArray2};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::conv;
use crate::errors::{self, IntoPy};
use crate::pickle;
use crate::sim::ns;

const B: &str = "ElasticArm";

/// A six-vector argument (joint values).
fn joints(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, 6>> {
    let v = conv::floats(obj, name)?;
    if v.len() != 6 {
        return Err(errors::argument(py, B, &format!("{name}.size"), v.len() as f64, "must be 6 (one per joint)"));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(errors::argument(py, B, &format!("{name}[{i}]"), v[i], "must be finite"));
    }
    Ok(SVector::from_column_slice(&v))
}

/// A wrench argument `[f; m]` (N, N m).
fn wrench(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Vector6<f64>> {
    joints(py, obj, "wrench")
}

fn material(name: &str) -> PyResult<Material> {
    match name {
        "polymer" => Ok(Material::POLYMER),
        "aluminium" => Ok(Material::ALUMINIUM),
        other => {
            Err(PyValueError::new_err(format!("ElasticArm: `material` = {other:?} must be 'polymer' or 'aluminium'")))
        }
    }
}

/// The six-joint elastic arm of Pérez-Ubeda et al. 2020 eq. 1–2, stepped at its fine step.
#[pyclass(module = "forcectl._forcectl", name = "ElasticArm")]
pub(crate) struct PyElasticArm {
    arm: ElasticArm<6>,
    /// A horizontal plane under the ball tool, if any.
    surface: Option<SurfaceContact>,
    /// The environment's wrench on the tool at the last evaluation.
    wrench: Vector6<f64>,
    /// The model as constructed (the files are read again on unpickling):
    /// the URDF and parameter files, base and tip links, and the working
    /// pose the link inertias were taken at.
    model: ModelArgs,
}

/// The constructor's model arguments, which the arm's configuration does
/// not hold.
struct ModelArgs {
    urdf: Option<std::path::PathBuf>,
    params: Option<std::path::PathBuf>,
    base: String,
    tip: String,
    q: SVector<f64, 6>,
}

impl PyElasticArm {
    /// The contact wrench at the present state (zero without a surface).
    fn sense(&mut self) {
        self.wrench = match &mut self.surface {
            Some(s) => {
                let q = self.arm.link_position();
                let frames = self.arm.chain().frames(&q);
                let twist = self.arm.chain().jacobian_of(&frames) * self.arm.link_velocity();
                s.wrench(&frames.tcp, &twist)
            }
            None => Vector6::zeros(),
        };
    }
}

#[pymethods]
impl PyElasticArm {
    #[new]
    #[pyo3(signature = (urdf = None, params = None, *, base = "base_link", tip = "tool0", q = None, step = 5e-5, surface_z = None, material = "polymer", tool_radius = 0.005))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        urdf: Option<std::path::PathBuf>,
        params: Option<std::path::PathBuf>,
        base: &str,
        tip: &str,
        q: Option<&Bound<'_, PyAny>>,
        step: f64,
        surface_z: Option<f64>,
        material: &str,
        tool_radius: f64,
    ) -> PyResult<Self> {
        // The UR3 of `models/` is built into the module; other models, or a
        // UR3 with other parameters, come from files.
        let args = (urdf.clone(), params.clone());
        let model: Arm<6> = match (urdf, params) {
            (None, None) => arm_from_str::<6>(models::UR3_URDF, models::UR3_PARAMS, base, tip),
            (urdf, params) => {
                let read = |p: Option<&std::path::Path>| p.map(ModelFile::read).transpose();
                read(urdf.as_deref()).and_then(|u| {
                    let p = read(params.as_deref())?;
                    let urdf = u.as_ref().map_or(models::UR3_URDF, ModelFile::text);
                    let params = p.as_ref().map_or(models::UR3_PARAMS, ModelFile::text);
                    arm_from_str::<6>(urdf, params, base, tip)
                })
            }
        }
        .py_err(py)?;
        let q0 = match q {
            Some(q) => joints(py, q, "q")?,
            None => SVector::from(ur3::STROKE_SEED),
        };
        let step_ns = ns(py, B, "step", step)?;
        let mut arm = ElasticArm::new(ElasticArmConfig::from_arm(&model, &q0, step_ns)).py_err(py)?;
        arm.rest_at(&q0);
        let surface = match surface_z {
            None => None,
            Some(z) => {
                if !z.is_finite() {
                    return Err(errors::argument(py, B, "surface_z", z, "must be finite (m)"));
                }
                let cfg = SurfaceContactConfig {
                    workpiece: Workpiece::Plane { point: Point3::new(0.0, 0.0, z), normal: Vector3::z_axis() },
                    material: self::material(material)?,
                    tool_radius,
                    pad: None,
                    slip_speed: 1e-3,
                };
                Some(SurfaceContact::new(cfg).py_err(py)?)
            }
        };
        let model = ModelArgs { urdf: args.0, params: args.1, base: base.to_owned(), tip: tip.to_owned(), q: q0 };
        let mut s = Self { arm, surface, wrench: Vector6::zeros(), model };
        s.sense();
        Ok(s)
    }

    fn rest_at(&mut self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = joints(py, q, "q")?;
        self.arm.rest_at(&q);
        self.sense();
        Ok(())
    }

    #[pyo3(signature = (q, theta, qdot = None, thetadot = None))]
    fn set_state(
        &mut self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        theta: &Bound<'_, PyAny>,
        qdot: Option<&Bound<'_, PyAny>>,
        thetadot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let z = SVector::<f64, 6>::zeros();
        let (q, theta) = (joints(py, q, "q")?, joints(py, theta, "theta")?);
        let qdot = qdot.map(|v| joints(py, v, "qdot")).transpose()?.unwrap_or(z);
        let thetadot = thetadot.map(|v| joints(py, v, "thetadot")).transpose()?.unwrap_or(z);
        self.arm.set_state(&q, &theta, &qdot, &thetadot);
        self.sense();
        Ok(())
    }

    #[pyo3(signature = (tau = None, *, tau_ext = None, wrench = None, steps = 1))]
    fn step(
        &mut self,
        py: Python<'_>,
        tau: Option<&Bound<'_, PyAny>>,
        tau_ext: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
        steps: usize,
    ) -> PyResult<()> {
        let z = SVector::<f64, 6>::zeros();
        let tau = tau.map(|v| joints(py, v, "tau")).transpose()?.unwrap_or(z);
        let tau_ext = tau_ext.map(|v| joints(py, v, "tau_ext")).transpose()?.unwrap_or(z);
        let applied = wrench.map(|w| self::wrench(py, w)).transpose()?.unwrap_or_else(Vector6::zeros);
        let this = &mut *self;
        py.detach(|| {
            for _ in 0..steps {
                // The wrench on the tool (contact plus applied) held over the
                // fine step, mapped by Jᵀ at the step's start.
                let w = this.wrench + applied;
                let ext = tau_ext + this.arm.jacobian().transpose() * w;
                this.arm.step(&tau, &ext);
                this.sense();
            }
        });
        Ok(())
    }

    #[getter]
    fn link_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.link_position())
    }

    #[getter]
    fn motor_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.motor_position())
    }

    #[getter]
    fn link_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.link_velocity())
    }

    #[getter]
    fn motor_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.motor_velocity())
    }

    #[getter]
    fn spring_torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.spring_torque())
    }

    #[getter]
    fn contact_wrench<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.wrench)
    }

    #[getter]
    fn tcp_pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = self.arm.tcp_pose().to_homogeneous();
        conv::matrix(py, m.transpose().as_slice().to_vec(), [4, 4])
    }

    #[getter]
    fn tcp_twist<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.tcp_twist())
    }

    #[getter]
    fn jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let j = self.arm.jacobian();
        conv::matrix(py, j.transpose().as_slice().to_vec(), [6, 6])
    }

    #[getter]
    fn energy(&self) -> f64 {
        self.arm.energy()
    }

    #[getter]
    fn time(&self) -> f64 {
        self.arm.time_ns() as f64 * 1e-9
    }

    #[getter]
    fn step_size(&self) -> f64 {
        self.arm.config().step_ns as f64 * 1e-9
    }

    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.config().stiffness)
    }

    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.config().damping)
    }

    #[getter]
    fn link_inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.config().link_inertia)
    }

    #[getter]
    fn motor_inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.config().motor_inertia)
    }

    #[getter]
    fn link_friction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.config().link_friction)
    }

    #[getter]
    fn motor_friction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        conv::array1(py, &self.arm.config().motor_friction)
    }

    fn __repr__(&self) -> String {
        let q: Vec<f64> = self.arm.link_position().iter().copied().collect();
        format!("ElasticArm(time={}, link_position={q:?})", self.arm.time_ns() as f64 * 1e-9)
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the model it was made from (the URDF and parameter files by
    /// path, read again where it is unpickled; the built-in UR3 without),
    /// the working pose, the arm's step and its surface (plane height,
    /// material, tool radius), and the arm's state `(q, θ, q̇, θ̇)`, which
    /// `__setstate__` restores with `set_state`. Only an arm whose clock
    /// reads 0 pickles (made or `rest_at`, and `set_state` since, but not
    /// stepped): the copy then steps as the original, bit for bit. The
    /// clock of a stepped arm has no setter, so it refuses rather than come
    /// back at time 0.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        if this.arm.time_ns() != 0 {
            return Err(pickle::moved(B, Some("rest_at()")));
        }
        let m = &this.model;
        let kwargs = PyDict::new(py);
        kwargs.set_item("urdf", m.urdf.as_deref())?;
        kwargs.set_item("params", m.params.as_deref())?;
        kwargs.set_item("base", &m.base)?;
        kwargs.set_item("tip", &m.tip)?;
        kwargs.set_item("q", m.q.as_slice())?;
        kwargs.set_item("step", this.arm.config().step_ns as f64 * 1e-9)?;
        if let Some(surface) = &this.surface {
            let c = surface.config();
            let Workpiece::Plane { point, .. } = &c.workpiece else {
                return Err(PyValueError::new_err("ElasticArm: only a plane surface pickles"));
            };
            let material = if c.material == Material::ALUMINIUM { "aluminium" } else { "polymer" };
            kwargs.set_item("surface_z", point.z)?;
            kwargs.set_item("material", material)?;
            kwargs.set_item("tool_radius", c.tool_radius)?;
        }
        let a = &this.arm;
        let state: [Vec<f64>; 4] = [a.link_position(), a.motor_position(), a.link_velocity(), a.motor_velocity()]
            .map(|v| v.as_slice().to_vec());
        pickle::by_keywords(slf.as_any(), &kwargs, state.into_bound_py_any(py)?)
    }

    /// Restores the state pickled by `__reduce__` with `set_state`.
    fn __setstate__(&mut self, py: Python<'_>, state: [Bound<'_, PyAny>; 4]) -> PyResult<()> {
        let [q, theta, qdot, thetadot] = &state;
        self.set_state(py, q, theta, Some(qdot), Some(thetadot))
    }
}
