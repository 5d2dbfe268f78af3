//! The simulated cells programs run in, as the interpreter sees them.
//!
//! - **deburr** (robot `riko106`): Nemec & Zlajpah 1994 §4's deburring cell
//!   ([`forcectl_sim::scenario::deburr`]): the RIKO-like arm under the split
//!   timing (10 ms main CPU, 1.6 ms axis CPU, 20 ms loop delay), the tool of
//!   Fig. 8's `TCP 1` with a three-channel wrist sensor, the irregular edge
//!   of Fig. 9. Location 1 is the start of the edge; input 0 is the switch at
//!   its end, 140 mm further on.
//! - **polish** (robot `ur3`): Pérez-Ubeda et al. 2020 §5.3 and §6.3's polishing cell
//!   ([`forcectl_sim::scenario::ur3::polishing`]): the UR3 with its elastic
//!   joints at its 8 ms period, driven through its velocity interface
//!   (`speedl` into the Jacobian-transpose position loop, Pérez-Ubeda et al. 2020 eq. 25), the
//!   HEX-EB165 six-axis sensor at the TCP, the ball with the flexible
//!   polishing pad on an aluminium plate that lies lower than taught and
//!   falls along the stroke. Location 1 is the TCP on the taught plate at the
//!   stroke's start; the cell has no digital inputs.

mod deburr;
mod polish;
mod runner;

pub use deburr::*;
pub use polish::*;
pub use runner::{CELL_RUN_PREFIX, CellRun, CellRunError, RecordedCell, run_cell};
