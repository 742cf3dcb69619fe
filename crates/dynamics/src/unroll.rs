//! The loop over a chain's bodies, unrolled at compile time.
//!
//! Inside a sweep over bodies, the work for body `i` often runs over the bodies beyond it
//! (`i..N`, the mass matrix's columns) or before it (`0..=i`, the regressor's joint axes). In a rolled loop those inner trip counts vary, so the compiler leaves them as
//! loops with remainders; with `i` a constant in every copy, each inner loop has a known
//! length and is laid out straight and vectorised, and the work before `i` is never done.
//! This is what Pinocchio's template recursion over the joints buys, kept inside one macro.
//! Chains longer than [`UNROLLED_BODIES`] run the ordinary loop (same results, bit for bit).

/// The longest chain whose sweeps are unrolled (longer ones loop).
pub(crate) const UNROLLED_BODIES: usize = 12;
// The macros below list the copies `0 … 11` by hand: one per unrolled body.
const _: () = assert!(UNROLLED_BODIES == 12, "extend the copy lists of the macros");

/// `for_each_body_base_to_tip!(N, i => { ... })` runs the block for `i = 0, …, N − 1`, with `i`
/// a compile-time constant in each copy when `N ≤ UNROLLED_BODIES`.
macro_rules! for_each_body_base_to_tip {
    ($n:expr, $i:ident => $body:block) => {
        $crate::unroll::sweep!($n, $i, false, $body)
    };
}
pub(crate) use for_each_body_base_to_tip;

/// `for_each_body_tip_to_base!(N, i => { ... })` runs the block for `i = N − 1, …, 0`, with `i`
/// a compile-time constant in each copy when `N ≤ UNROLLED_BODIES`.
macro_rules! for_each_body_tip_to_base {
    ($n:expr, $i:ident => $body:block) => {
        $crate::unroll::sweep!($n, $i, true, $body)
    };
}
pub(crate) use for_each_body_tip_to_base;

/// Both sweeps: copy `k` is body `k` from the base, or from the tip when `$reverse`.
macro_rules! sweep {
    ($n:expr, $i:ident, $reverse:literal, $body:block) => {
        if $n <= $crate::unroll::UNROLLED_BODIES {
            $crate::unroll::sweep!(@copies $n, $i, $reverse, $body, 0 1 2 3 4 5 6 7 8 9 10 11);
        } else if $reverse {
            for $i in (0..$n).rev() $body
        } else {
            for $i in 0..$n $body
        }
    };
    (@copies $n:expr, $i:ident, $reverse:literal, $body:block, $($k:literal)*) => {
        $(
            if $k < $n {
                let $i: usize = if $reverse { $n - 1 - $k } else { $k };
                $body
            }
        )*
    };
}
pub(crate) use sweep;
