//! The axis count `N` of the core's blocks is a const generic; a block built
//! from Python picks it at run time. Each wrapped block holds one of six
//! monomorphised values, `N = 1 ..= 6`, and every method dispatches on it.

/// An enum `$name` holding `$block<f64, N>` for `N = 1 ..= 6`.
macro_rules! by_axes {
    ($name:ident, $block:ident) => {
        #[derive(Clone, Debug)]
        #[allow(clippy::large_enum_variant, reason = "one value per Python object; boxing would only add an indirection")]
        pub(crate) enum $name {
            A1($block<f64, 1>),
            A2($block<f64, 2>),
            A3($block<f64, 3>),
            A4($block<f64, 4>),
            A5($block<f64, 5>),
            A6($block<f64, 6>),
        }

        impl $name {
            /// The block, if it has `N` axes.
            #[allow(dead_code)]
            pub(crate) fn get<const N: usize>(&self) -> Option<&$block<f64, N>> {
                on_axes!($name, self, b => (b as &dyn std::any::Any).downcast_ref::<$block<f64, N>>())
            }

            /// The axis count `N`.
            #[allow(dead_code)]
            pub(crate) fn axes(&self) -> usize {
                match self {
                    $name::A1(_) => 1,
                    $name::A2(_) => 2,
                    $name::A3(_) => 3,
                    $name::A4(_) => 4,
                    $name::A5(_) => 5,
                    $name::A6(_) => 6,
                }
            }
        }
    };
}

/// Evaluates `$body` with `$v` bound to the block inside `$value` (an enum
/// made by [`by_axes`]); `$body` is compiled once per `N`.
macro_rules! on_axes {
    ($enum:ident, $value:expr, $v:ident => $body:expr) => {
        match $value {
            $enum::A1($v) => $body,
            $enum::A2($v) => $body,
            $enum::A3($v) => $body,
            $enum::A4($v) => $body,
            $enum::A5($v) => $body,
            $enum::A6($v) => $body,
        }
    };
}

/// Builds the variant of `$enum` for the axis count `$n` (1 ..= 6, checked
/// by the caller) with the generic constructor `$f::<N>(args…)`, which
/// returns a `PyResult`.
macro_rules! new_axes {
    ($enum:ident, $n:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match $n {
            1 => $enum::A1($f::<1>($($arg),*)?),
            2 => $enum::A2($f::<2>($($arg),*)?),
            3 => $enum::A3($f::<3>($($arg),*)?),
            4 => $enum::A4($f::<4>($($arg),*)?),
            5 => $enum::A5($f::<5>($($arg),*)?),
            _ => $enum::A6($f::<6>($($arg),*)?),
        }
    };
}

pub(crate) use {by_axes, new_axes, on_axes};
