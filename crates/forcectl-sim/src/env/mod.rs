//! The environment: the unilateral contact spring of a single joint (Nemec & Zlajpah 1994
//! eq. 4), the analog anti-alias filter in front of the force sampler, and
//! the 3-D contact of the tool with a workpiece ([`geometry`]), a rigid tool
//! between the flange and the environment ([`tool`]) and the profile of an
//! edge to deburr ([`edge`]).

mod antialias;
mod contact;
pub mod edge;
pub mod geometry;
pub mod tool;

pub use antialias::AntiAlias;
pub use contact::{Contact, ContactConfig};
