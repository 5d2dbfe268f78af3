//! Unilateral spring contact, Nemec & Zlajpah 1994 eq. 4 made one-sided.

use forcectl::ConfigError;
use forcectl::validate::Check;

const CHECK: Check = Check::new("Contact");

/// Configuration of a [`Contact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactConfig {
    /// `K_se`: sensor and environment stiffness in series, N/rad (> 0;
    /// Nemec & Zlajpah 1994: 350 N/rad).
    pub stiffness: f64,
    /// `q_c`: contact position in joint coordinates, rad.
    pub position: f64,
}

/// The environment of Nemec & Zlajpah 1994 eq. 4, `F = K_se (q − q_c)`, made unilateral:
///
/// ```text
/// F = K_se · max(0, q − q_c)          (N; q, q_c in rad)
/// ```
///
/// The spring only pushes: when the joint backs off past `q_c` the force is
/// zero and the joint is out of contact, so it can lose contact and bounce.
/// In contact means `q > q_c` (strictly: at `q = q_c` the force is zero).
/// The force acts on the joint against `+q`: the joint force of
/// [`JointPlant::step`](crate::plant::JointPlant::step) is `−F`.
///
/// [`update`](Self::update) also counts contact losses: transitions from in
/// contact to out of contact, after the first contact.
///
/// ```
/// use forcectl_sim::env::{Contact, ContactConfig};
/// let mut c = Contact::new(ContactConfig { stiffness: 350.0, position: 0.01 }).unwrap();
/// assert_eq!(c.update(0.012), 350.0 * 0.002);
/// assert_eq!(c.update(0.009), 0.0);
/// assert_eq!(c.losses(), 1);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    cfg: ContactConfig,
    in_contact: bool,
    losses: usize,
}

impl Contact {
    /// Validates the configuration; starts out of contact with no losses.
    pub fn new(cfg: ContactConfig) -> Result<Self, ConfigError> {
        CHECK.positive("stiffness", cfg.stiffness)?;
        CHECK.finite("position", cfg.position)?;
        Ok(Self { cfg, in_contact: false, losses: 0 })
    }

    /// The configuration.
    pub fn config(&self) -> &ContactConfig {
        &self.cfg
    }

    /// Changes the stiffness (e.g. a stiffer workpiece); must be > 0 and finite.
    pub fn set_stiffness(&mut self, stiffness: f64) -> Result<(), ConfigError> {
        self.cfg.stiffness = CHECK.positive("stiffness", stiffness)?;
        Ok(())
    }

    /// The contact force at joint position `q`, without changing any state.
    pub fn force(&self, q: f64) -> f64 {
        self.cfg.stiffness * (q - self.cfg.position).max(0.0)
    }

    /// The contact force at `q`; records the contact state and counts a loss
    /// when contact ends.
    pub fn update(&mut self, q: f64) -> f64 {
        let now = q > self.cfg.position;
        if self.in_contact && !now {
            self.losses += 1;
        }
        self.in_contact = now;
        self.force(q)
    }

    /// Whether the last [`update`](Self::update) was in contact.
    pub fn in_contact(&self) -> bool {
        self.in_contact
    }

    /// Contact losses counted so far.
    pub fn losses(&self) -> usize {
        self.losses
    }
}
