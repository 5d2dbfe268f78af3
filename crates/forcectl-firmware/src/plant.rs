//! The plant compiled into the firmware: Nemec & Zlajpah's printed reduced `G(z)` and
//! a unilateral spring contact.
//!
//! This is the firmware's **test fixture**, not a library: one fixed joint
//! with constant coefficient arrays, so that the target runs the loop without
//! a simulator, a heap or configuration. The general transfer-function plant
//! for studies belongs to `forcectl-sim`.

use forcectl::Scalar;

/// Numerator of Nemec & Zlajpah's printed reduced `G(z)` (§2.1), the coefficients of
/// `z^-1 … z^-4` (the `z^0` term is zero: the plant is strictly proper).
pub const NUMERATOR: [f64; 4] = [0.0221, -0.0180, -0.0029, -0.00007];

/// Denominator of Nemec & Zlajpah's printed reduced `G(z)`, the coefficients of
/// `z^-1 … z^-4` after the leading 1.
pub const DENOMINATOR: [f64; 4] = [-1.4488, 0.4738, -0.0005, -0.00004];

/// The static gain `G(1) = Σ b_i / (1 + Σ a_i)` of the printed `G(z)`:
/// `0.00113 / 0.02446 = 113 / 2446 ≈ 0.046`. A constant command `q_d`
/// settles the joint at `G(1) q_d`.
pub const DC_GAIN: f64 = 113.0 / 2446.0;

/// One joint of Nemec & Zlajpah 1994 (§2.1, the RIKO 106's third joint) as its printed
/// reduced discrete transfer function at `T_s = 10 ms`, from the commanded
/// joint position `q_d` to the joint position `q` (rad):
///
/// ```text
///        0.0221 z^-1 − 0.0180 z^-2 − 0.0029 z^-3 − 0.00007 z^-4
/// G(z) = ────────────────────────────────────────────────────────────
///        1 − 1.4488 z^-1 + 0.4738 z^-2 − 0.0005 z^-3 − 0.00004 z^-4
///
/// q(k) = Σ_{i=1..4} b_i q_d(k−i) − Σ_{i=1..4} a_i q(k−i)
/// ```
///
/// As printed, `G(1) = 0.00113 / 0.02446 ≈ 0.046` ([`DC_GAIN`]) rather than 1 (the
/// reduction of Nemec & Zlajpah's footnote 4 keeps the dynamics, not the static gain);
/// the integrating force law makes the settled force independent of it. The
/// sample delay and the anti-alias filter of the force loop are inside
/// `G(z)`, so the force read at tick `k` belongs to `q(k)`.
///
/// ```
/// use forcectl_firmware::plant::ReducedJoint;
/// let mut joint = ReducedJoint::<f64>::new();
/// assert_eq!(joint.position(), 0.0);
/// joint.step(1.0); // q_d(0) = 1
/// assert!((joint.position() - 0.0221).abs() < 1e-15); // q(1) = b_1
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ReducedJoint<T> {
    b: [T; 4],
    a: [T; 4],
    /// `q_d(k−1) … q_d(k−4)`.
    commands: [T; 4],
    /// `q(k−1) … q(k−4)`.
    positions: [T; 4],
    /// `q(k)`.
    position: T,
}

impl<T: Scalar> ReducedJoint<T> {
    /// The joint at rest at `q = 0` with every past command zero.
    pub fn new() -> Self {
        Self {
            b: NUMERATOR.map(T::of),
            a: DENOMINATOR.map(T::of),
            commands: [T::zero(); 4],
            positions: [T::zero(); 4],
            position: T::zero(),
        }
    }

    /// The joint position `q(k)`, rad.
    pub fn position(&self) -> T {
        self.position
    }

    /// Applies the command `q_d(k)` (rad) for one period and advances to
    /// `q(k+1)`.
    pub fn step(&mut self, command: T) {
        self.commands = [command, self.commands[0], self.commands[1], self.commands[2]];
        self.positions = [self.position, self.positions[0], self.positions[1], self.positions[2]];
        let mut q = T::zero();
        for ((b, u), (a, y)) in self.b.iter().zip(&self.commands).zip(self.a.iter().zip(&self.positions)) {
            q = q + *b * *u - *a * *y;
        }
        self.position = q;
    }
}

impl<T: Scalar> Default for ReducedJoint<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// The unilateral spring contact of Nemec & Zlajpah 1994 eq. 4 with a stiffness that may
/// change while in contact:
///
/// ```text
/// F = K_se max(0, q − q_c)        (N; K_se in N/rad, q and q_c in rad)
/// ```
///
/// pushing only: off the surface (`q < q_c`) the force is zero and the joint
/// can lose contact and bounce.
///
/// ```
/// use forcectl_firmware::plant::Contact;
/// let contact = Contact { surface: 0.01_f64, stiffness: 350.0 };
/// assert_eq!(contact.force(0.0), 0.0);
/// assert!((contact.force(0.02) - 3.5).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact<T> {
    /// The contact position `q_c`, rad.
    pub surface: T,
    /// The sensor + environment stiffness `K_se`, N/rad.
    pub stiffness: T,
}

impl<T: Scalar> Contact<T> {
    /// The contact force at joint position `q` (rad), N, `>= 0`.
    pub fn force(&self, q: T) -> T {
        let penetration = q - self.surface;
        if penetration > T::zero() { self.stiffness * penetration } else { T::zero() }
    }
}
