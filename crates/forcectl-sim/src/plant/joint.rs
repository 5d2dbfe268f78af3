//! `JointPlant`: Nemec & Zlajpah's continuous single-joint model (Fig. 1, eq. 5–8).
//!
//! # The block diagram, reconstructed from eq. 6–8
//!
//! Fig. 1 of Nemec & Zlajpah 1994 is not legible in the text; the diagram below is the one
//! whose transfer functions are exactly eq. 6–8 (the derivation is in
//! [`JointParams::velocity_loop_ss`], and the tests check it numerically).
//! Motor side: angle `θ`, speed `ω = θ̇`; joint side: `q = n θ`.
//!
//! ```text
//! position loop (analog, or the axis CPU every 1.6 ms):
//!     v = K_p (q_d − q) + K_ff q̇_d                           velocity reference, V
//! velocity PI on the tachometer voltage:
//!     e_v = v − K_t ω,   ż = e_v,   u = K_v e_v + K_vi z      motor voltage, V
//! DC motor (no inductance), gear n:
//!     i = (u − K_b ω)/R
//!     H_eff ω̇ = K_i i − B_eff ω + n f                         f: joint force, + along q
//!     q̇ = n ω
//! ```
//!
//! Eliminating gives `q = G1(s) q_d + G2(s) f` with
//!
//! ```text
//! G1 = n K_i (K_p + K_ff s)(K_vi + K_v s) / W                          (eq. 6)
//! G2 = n² R s / W                                                       (eq. 7)
//! W  = H R s³ + (B R + K_i K_v K_t + K_i K_b) s² + K_i (K_vi K_t + K_p K_v n) s + K_i K_p K_vi n   (eq. 8)
//! ```
//!
//! `G1(0) = 1` and `G2(0) = 0`: at rest the joint sits exactly at its
//! command whatever the steady force (the velocity loop's integrator takes
//! the load).
//!
//! # Reading of the garbled parameter table
//!
//! The table prints two `K_v` and two `K_t`, and eq. 6–8 use `K_i`, which the
//! table does not list. Read as (and as the design brief fixes):
//! - `K_v = 15900` ("gain of the velocity comp."): the **velocity
//!   feed-forward** `K_ff`, the `K_v` of the factor `(K_p + K_v s)` of eq. 6
//!   (the position controller is "K_p gain with feed-forward velocity
//!   compensation", §2.1);
//! - `K_v = 1000 V s/rad` ("gain of the P velocity control"): the
//!   **velocity P gain** `K_v`, the `K_v` of `(K_vi + K_v s)` in eq. 6 and of
//!   both `K_v` in eq. 8 (a feed-forward cannot appear in the characteristic
//!   polynomial `W`);
//! - `K_t = 0.031831 V s/rad` ("tachometer gain", printed "V/rad" with a
//!   stray superscript): the **tachometer** `K_t` of eq. 8;
//! - `K_t = 0.23 N m/A` ("torque constant"): the `K_i` of eq. 6–8 (current
//!   to torque).
//!
//! The printed units of the gains are kept in the field docs; in the diagram
//! above `v`, `e_v` and `u` are voltages, so `K_p` acts in V/rad and `K_ff` in
//! V s/rad. With these numbers the position loop is consistent (its
//! bandwidth is `K_p n / K_t` ≈ 628 rad/s, the pole of `W` near −626 rad/s)
//! but the feed-forward is not: the ideal one, `K_t/n` ≈ 2.23 V s/rad, would
//! make `G1 ≈ 1`, while 15900 makes `G1 ≈ 1 + 11.2 s` (rad/rad, s in 1/s)
//! up to the position loop's 600 rad/s: `|G1(j·100)|` ≈ 1100, a joint that
//! runs far ahead of its command whenever the command moves. The model
//! takes the table as printed; the [design module](crate::design#the-printed-numbers-of-nemec--zlajpah-1994)
//! reports the consequences for the force loop.
//!
//! # Integration
//!
//! The model is linear in its states `x = (q, ω, z)` and inputs, and is
//! integrated by **exact zero-order-hold discretisation** at the fine step
//! (`Φ = e^{Ah}`, `Γ = ∫e^{Aτ}dτ B`, one matrix exponential at
//! construction), not by RK4: `W` has a stiff real pole at ≈ −17 545 rad/s
//! (motor inertia against the velocity loop), so at h = 100 µs RK4 would run
//! at `hλ ≈ −1.75`, close to its stability limit (−2.79) and inaccurate on
//! that mode, and would break down for h ≥ 160 µs. The exact map has no
//! step limit, and it is exact for inputs held over a step — which the
//! velocity reference of the sampled position loop is (the axis CPU's D/A
//! holds it), and which the position command of the analog loop is between
//! main-CPU updates. Only the joint force `f` is held over each fine step
//! at its value at the step's start (explicit coupling); its effect on `q`
//! passes through `G2`, which is ~1e-4 of `G1`, so the error is negligible.
//!
//! The analog loop's velocity feed-forward `K_ff q̇_d` is an impulse when
//! `q_d` jumps: it is applied exactly, as the jump `x ← x + E Δq_d` with
//! `E = b_v K_ff` (`b_v` = the velocity reference's input column), and the
//! states in between are integrated without it.

use nalgebra::{DMatrix, Matrix3, Matrix3x2, Vector3};

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};

use crate::design::StateSpace;

const CHECK: Check = Check::new("JointPlant");

/// Parameters of Nemec & Zlajpah's single-joint model (the parameter table of §2.1,
/// third joint of the RIKO 106). Field names are the symbols of eq. 6–8
/// after the reading in the [module docs](self).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointParams {
    /// `K_p`: position gain (printed 1400 1/s; V/rad in the diagram).
    pub k_p: f64,
    /// `K_ff`: velocity feed-forward (printed `K_v` = 15900, no unit; V s/rad
    /// in the diagram).
    pub k_ff: f64,
    /// `K_v`: velocity-loop P gain (printed 1000 V s/rad; V/V in the diagram).
    pub k_v: f64,
    /// `K_vi`: velocity-loop I gain (printed 5000 V/rad; 1/s in the diagram).
    pub k_vi: f64,
    /// `K_t`: tachometer gain, V s/rad (0.031831, on the motor speed).
    pub k_t: f64,
    /// `K_i`: motor torque constant, N m/A (printed `K_t` = 0.23).
    pub k_i: f64,
    /// `K_b`: back-EMF constant, V s/rad (0.101).
    pub k_b: f64,
    /// `R`: motor resistance, Ω (0.91).
    pub r: f64,
    /// `B_eff`: effective damping at the motor, N m s/rad (0.0003).
    pub b_eff: f64,
    /// `H_eff`: effective inertia at the motor, N m s²/rad (0.00046).
    pub h_eff: f64,
    /// `n`: gear ratio, joint angle per motor angle (1/70).
    pub n: f64,
}

impl JointParams {
    /// Nemec & Zlajpah's parameter table, read as in the [module docs](self).
    pub const fn riko106() -> Self {
        Self {
            k_p: 1400.0,
            k_ff: 15900.0,
            k_v: 1000.0,
            k_vi: 5000.0,
            k_t: 0.031831,
            k_i: 0.23,
            k_b: 0.101,
            r: 0.91,
            b_eff: 0.0003,
            h_eff: 0.00046,
            n: 1.0 / 70.0,
        }
    }

    /// The feed-forward that makes the analog position loop track exactly,
    /// `K_t / n` (V s/rad): the velocity reference of a joint moving at
    /// `q̇_d` is then the tachometer voltage of the motor doing so.
    pub fn ideal_feedforward(&self) -> f64 {
        self.k_t / self.n
    }

    /// Checks every parameter: all finite, `k_ff` and `b_eff` ≥ 0, the rest > 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = CHECK;
        c.positive("k_p", self.k_p)?;
        c.non_negative("k_ff", self.k_ff)?;
        c.positive("k_v", self.k_v)?;
        c.positive("k_vi", self.k_vi)?;
        c.positive("k_t", self.k_t)?;
        c.positive("k_i", self.k_i)?;
        c.non_negative("k_b", self.k_b)?;
        c.positive("r", self.r)?;
        c.non_negative("b_eff", self.b_eff)?;
        c.positive("h_eff", self.h_eff)?;
        c.positive("n", self.n)?;
        Ok(())
    }

    /// Motor, gear and analog velocity PI loop: states `(q, ω, z)`, inputs
    /// `(v, f)` (velocity reference in V, joint force in N along `+q`),
    /// output `q`:
    ///
    /// ```text
    /// q̇ = n ω
    /// ω̇ = [ (K_i/R) (K_v (v − K_t ω) + K_vi z − K_b ω) − B_eff ω + n f ] / H_eff
    /// ż = v − K_t ω
    /// ```
    ///
    /// Derivation of eq. 8: with `v = K_p(q_d − q) + K_ff s q_d`, multiply the
    /// ω-equation by `R s` and substitute `z = (v − K_t s θ)/s`:
    /// `θ [H R s³ + (B R + K_i K_v K_t + K_i K_b) s² + K_i K_vi K_t s]
    /// = K_i (K_v s + K_vi) v + n R s f`; the `K_p q = K_p n θ` part of `v`
    /// adds `K_i K_p n (K_v s + K_vi) θ` to the left side, which completes
    /// `W`, and `q = n θ` gives `G1` and `G2`.
    pub fn velocity_loop_ss(&self) -> StateSpace {
        let (a, b) = self.velocity_loop_matrices();
        StateSpace {
            a: DMatrix::from_column_slice(3, 3, a.as_slice()),
            b: DMatrix::from_column_slice(3, 2, b.as_slice()),
            c: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
            d: DMatrix::zeros(1, 2),
        }
    }

    /// The joint with the **analog** position loop `v = K_p(q_d − q) + K_ff
    /// q̇_d` closed: inputs `(q_d, f)`, output `q`; `q/q_d = G1(s)` (eq. 6),
    /// `q/f = G2(s)` (eq. 7).
    ///
    /// The feed-forward differentiates the input; this realisation absorbs it
    /// in the states `x_s = x − E q_d`, `E = b_v K_ff` (`b_v` = the `v` column
    /// of [`velocity_loop_ss`](Self::velocity_loop_ss)): with
    /// `A_c = A_v − b_v K_p e_qᵀ`,
    /// `ẋ_s = A_c x_s + (A_c E + b_v K_p) q_d + b_f f`, `q = x_s[0]` (E has no
    /// `q` entry, so `D = 0`). This is the linearised model for the design
    /// tools.
    pub fn position_loop_ss(&self) -> StateSpace {
        let (ac, bc) = self.position_loop_matrices();
        StateSpace {
            a: DMatrix::from_column_slice(3, 3, ac.as_slice()),
            b: DMatrix::from_column_slice(3, 2, bc.as_slice()),
            c: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
            d: DMatrix::zeros(1, 2),
        }
    }

    fn velocity_loop_matrices(&self) -> (Matrix3<f64>, Matrix3x2<f64>) {
        let p = self;
        let g = p.k_i / (p.r * p.h_eff);
        #[rustfmt::skip]
        let a = Matrix3::new(
            0.0, p.n, 0.0,
            0.0, -g * (p.k_v * p.k_t + p.k_b) - p.b_eff / p.h_eff, g * p.k_vi,
            0.0, -p.k_t, 0.0,
        );
        #[rustfmt::skip]
        let b = Matrix3x2::new(
            0.0, 0.0,
            g * p.k_v, p.n / p.h_eff,
            1.0, 0.0,
        );
        (a, b)
    }

    /// The jump of `(q, ω, z)` per unit jump of `q_d` under the analog
    /// loop's feed-forward: `E = b_v K_ff`.
    fn feedforward_jump(&self) -> Vector3<f64> {
        let (_, b) = self.velocity_loop_matrices();
        b.column(0) * self.k_ff
    }

    fn closed_position_loop(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let (a, b) = self.velocity_loop_matrices();
        let bv = b.column(0).into_owned();
        let mut ac = a;
        // v = K_p (q_d − q): subtract b_v K_p from the q column.
        for i in 0..3 {
            ac[(i, 0)] -= bv[i] * self.k_p;
        }
        (ac, bv * self.k_p)
    }

    fn position_loop_matrices(&self) -> (Matrix3<f64>, Matrix3x2<f64>) {
        let (_, b) = self.velocity_loop_matrices();
        let (ac, bq) = self.closed_position_loop();
        let e = self.feedforward_jump();
        let mut bc = Matrix3x2::zeros();
        bc.set_column(0, &(ac * e + bq));
        bc.set_column(1, &b.column(1));
        (ac, bc)
    }
}

/// Where the joint's position loop runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PositionLoop {
    /// Analog, continuous (Nemec & Zlajpah's design assumption, §2.1): `q_d` from
    /// [`JointPlant::command`] is held and the loop acts continuously.
    Analog,
    /// Digital, on the axis CPU: each [`JointPlant::command`] call is one
    /// axis tick, which samples `q`, computes `v = K_p (q_ref − q) + K_ff
    /// q̇_ref` and holds `v` (zero-order hold) until the next call. The
    /// caller calls it every axis period (1.6 ms, from the scheduler).
    Sampled,
}

/// Configuration of a [`JointPlant`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPlantConfig {
    /// Model parameters.
    pub params: JointParams,
    /// Fine integration step in nanoseconds (> 0; e.g. 100 µs).
    pub step_ns: u64,
    /// Analog or axis-CPU position loop.
    pub position_loop: PositionLoop,
}

/// Nemec & Zlajpah's single joint, integrated at a fine step (see the
/// [module docs](self) for the model, the reading of the parameters and the
/// integrator).
///
/// ```
/// use forcectl_sim::plant::{JointParams, JointPlant, JointPlantConfig, PositionLoop};
/// let cfg = JointPlantConfig { params: JointParams::riko106(), step_ns: 100_000, position_loop: PositionLoop::Analog };
/// let mut j = JointPlant::new(cfg).unwrap();
/// j.command(1e-3, 0.0);
/// for _ in 0..20_000 { j.step(0.0); } // 2 s
/// assert!((j.position() - 1e-3).abs() < 1e-9); // G1(0) = 1
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct JointPlant {
    cfg: JointPlantConfig,
    phi: Matrix3<f64>,
    gamma: Matrix3x2<f64>,
    e: Vector3<f64>,
    x: Vector3<f64>,
    /// Analog: the held `q_d`; sampled: the held `v`.
    held: f64,
}

impl JointPlant {
    /// Validates the configuration and starts at rest at `q = 0`.
    pub fn new(cfg: JointPlantConfig) -> Result<Self, ConfigError> {
        cfg.params.validate()?;
        CHECK.positive("step_ns", cfg.step_ns as f64)?;
        let ss = match cfg.position_loop {
            PositionLoop::Analog => {
                // Physical states, loop closed without the feed-forward
                // (applied as jumps): ẋ = A_c x + [b_v K_p, b_f] (q_d, f).
                let (ac, bq) = cfg.params.closed_position_loop();
                let (_, b) = cfg.params.velocity_loop_matrices();
                let mut bc = Matrix3x2::zeros();
                bc.set_column(0, &bq);
                bc.set_column(1, &b.column(1));
                StateSpace {
                    a: DMatrix::from_column_slice(3, 3, ac.as_slice()),
                    b: DMatrix::from_column_slice(3, 2, bc.as_slice()),
                    c: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
                    d: DMatrix::zeros(1, 2),
                }
            }
            PositionLoop::Sampled => cfg.params.velocity_loop_ss(),
        };
        let d = ss.zoh(cfg.step_ns);
        let phi = Matrix3::from_column_slice(d.phi.as_slice());
        let gamma = Matrix3x2::from_column_slice(d.gamma.as_slice());
        if !phi.iter().chain(gamma.iter()).all(|v| v.is_finite()) {
            return Err(CHECK.error("step_ns", cfg.step_ns as f64, Rule::Finite));
        }
        let e = cfg.params.feedforward_jump();
        Ok(Self { cfg, phi, gamma, e, x: Vector3::zeros(), held: 0.0 })
    }

    /// The configuration.
    pub fn config(&self) -> &JointPlantConfig {
        &self.cfg
    }

    /// Sets the position command.
    ///
    /// - [`PositionLoop::Analog`]: `q_ref` becomes the held `q_d`; its jump
    ///   applies the feed-forward impulse `K_ff Δq_d δ(t)` exactly (see the
    ///   module docs); `qdot_ref` is not used (the analog feed-forward acts
    ///   on the derivative of `q_d` itself).
    /// - [`PositionLoop::Sampled`]: one axis-CPU tick: `v = K_p (q_ref − q) +
    ///   K_ff qdot_ref` with the present `q`, held until the next call.
    pub fn command(&mut self, q_ref: f64, qdot_ref: f64) {
        match self.cfg.position_loop {
            PositionLoop::Analog => {
                self.x += self.e * (q_ref - self.held);
                self.held = q_ref;
            }
            PositionLoop::Sampled => {
                let p = &self.cfg.params;
                self.held = p.k_p * (q_ref - self.x[0]) + p.k_ff * qdot_ref;
            }
        }
    }

    /// Advances one fine step with the joint force `f_ext` (N along `+q`; a
    /// contact pushing back is negative) held over the step.
    pub fn step(&mut self, f_ext: f64) {
        self.x = self.phi * self.x + self.gamma * nalgebra::Vector2::new(self.held, f_ext);
    }

    /// Joint position `q`, rad.
    pub fn position(&self) -> f64 {
        self.x[0]
    }

    /// Joint velocity `q̇ = n ω`, rad/s.
    pub fn velocity(&self) -> f64 {
        self.cfg.params.n * self.x[1]
    }

    /// The physical state `(q, ω, z)`: joint position (rad), motor speed
    /// (rad/s), velocity-PI integrator (V s).
    pub fn state(&self) -> [f64; 3] {
        [self.x[0], self.x[1], self.x[2]]
    }

    /// Puts the joint at rest at `q` with a steady joint force `f_ext` and
    /// the command equal to `q`: `ω = 0`, and the integrator holds the load,
    /// `z = −n R f_ext / (K_i K_vi)`.
    pub fn reset(&mut self, q: f64, f_ext: f64) {
        let p = &self.cfg.params;
        self.x = Vector3::new(q, 0.0, -p.n * p.r * f_ext / (p.k_i * p.k_vi));
        self.held = match self.cfg.position_loop {
            PositionLoop::Analog => q,
            PositionLoop::Sampled => 0.0,
        };
    }
}
