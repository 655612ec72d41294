//! The crate's numerical kernels, one tested implementation each: every model and solver that
//! needs a root, a bracket search, a one-dimensional optimum, an interpolation or a Runge–Kutta
//! stage calls these rather than writing its own loop.
//!
//! | module | method | guarantee |
//! |---|---|---|
//! | [`root`] | false position with the Illinois weighting, bisection fallback; a geometric sign-change scan | converges to rounding inside any sign-changing bracket (at worst as bisection, ≤ 200 evaluations) |
//! | [`bisect`] | bisection on a monotone predicate, fixed step count or to a width | the returned end always satisfies the predicate; the bracket halves every step |
//! | [`golden`] | golden-section search, fixed step count | the bracket shrinks by `1/φ` every step; exact optimum for a unimodal function |
//! | [`interp`] | linear interpolation, segment search | exact at the breakpoints, monotone between them |
//! | [`rk4`] | the classical fourth-order Runge–Kutta stage and update formulas | local error `O(h⁵)`, global `O(h⁴)` |
//!
//! All are allocation-free, take plain closures and a fixed iteration budget chosen by the caller
//! (so a caller's result does not depend on a tolerance hidden here), and are `#[inline]` so that
//! a hot loop pays nothing for the call. Two lookups keep a form of their own for speed, each
//! documented in place: [`crate::table::Table1`] stores each segment's slope (one multiply per
//! lookup instead of a divide) and finds its segment through a bucket index, and
//! [`crate::cycle::Cursor`] walks forwards from the segment it was last in (its values come from
//! [`interp::lerp`]).

pub(crate) mod bisect;
pub(crate) mod golden;
pub(crate) mod interp;
pub(crate) mod rk4;
pub(crate) mod root;
