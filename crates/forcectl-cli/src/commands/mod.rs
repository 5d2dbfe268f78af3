//! The subcommands.

pub(crate) mod design;
pub(crate) mod drive;
pub(crate) mod emulate;
pub(crate) mod excitation;
pub(crate) mod identify;
mod link_cell;
pub(crate) mod reproduce;
pub(crate) mod run;

/// `x` with `digits` significant digits: fixed notation between 0.01 and
/// 10⁴, scientific otherwise.
pub(crate) fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if (-2..4).contains(&mag) {
        let decimals = (digits as i32 - 1 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.prec$e}", prec = digits.saturating_sub(1))
    }
}
