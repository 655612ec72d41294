//! Bracketed roots of a scalar function: [`find_root`] (false position with the Illinois
//! weighting, falling back to bisection), [`find_root_checked`] (the same with the bracket and
//! every value checked, for callers that must hear about a bad model rather than get a number),
//! and [`first_sign_change`] (a geometric scan that finds a bracket to start from).
//!
//! False position takes the secant through the bracket's ends and keeps the sub-bracket whose
//! ends still differ in sign. Plain false position stalls when one end stays put (convex
//! functions); the Illinois weighting halves the retained end's value when the same end is
//! kept twice, which makes the order of convergence ≈ 1.442 — about ten evaluations to double
//! precision where bisection takes fifty. Whenever the bracket fails to halve over two steps,
//! or the secant falls outside it, the step is a bisection instead.
//!
//! Guarantee: for a continuous `f` with `f(lo)`, `f(hi)` of opposite sign (or one zero) the
//! bracket always holds a sign change, and at least every second step halves it, so the loop
//! ends — in at most 200 evaluations, in practice 10–20 — with the bracket down to adjacent
//! doubles (the next trial point would not lie strictly inside). No tolerance is needed and none
//! is taken: the answer is the root to rounding.
//!
//! One method serves the crate. The battery's iterative power solve had a Brent's method of its
//! own; on the cell equations it and this agree to the test's 10⁻¹² (`tests/battery.rs`), and
//! Brent's inverse quadratic step buys nothing on functions this smooth, so it was dropped.

use std::cell::Cell;

/// The root of `f` in the bracket `[lo, hi]` (`f(lo)`, `f(hi)` of opposite sign or zero; `hi`
/// may lie below `lo`), to within rounding; returns the bracket end on the side of `hi`'s sign
/// (or an exact zero). See the module doc for the method.
#[inline]
pub(crate) fn find_root(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (fa, fb) = (f(lo), f(hi));
    illinois(f, lo, hi, fa, fb)
}

/// [`find_root`] for a model that may misbehave: `None` when `f(lo)` and `f(hi)` have the same
/// strict sign, or when any value of `f` met on the way is not finite.
pub(crate) fn find_root_checked(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<f64> {
    let (fa, fb) = (f(lo), f(hi));
    if !(fa.is_finite() && fb.is_finite()) || (fa > 0.0 && fb > 0.0) || (fa < 0.0 && fb < 0.0) {
        return None;
    }
    let finite = Cell::new(true);
    let watched = |x: f64| {
        let v = f(x);
        if !v.is_finite() {
            finite.set(false);
        }
        v
    };
    let r = illinois(watched, lo, hi, fa, fb);
    finite.get().then_some(r)
}

/// The iteration of [`find_root`], from the values at the ends.
#[inline]
fn illinois(f: impl Fn(f64) -> f64, lo: f64, hi: f64, mut fa: f64, mut fb: f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    if fb == 0.0 {
        return b;
    }
    if fa == 0.0 {
        return a;
    }
    let b_negative = fb < 0.0;
    let mut last_side = 0i8;
    let mut width_before = (b - a).abs() * 2.0;
    for k in 0..200 {
        let width = (b - a).abs();
        let halving_failed = k % 2 == 0 && width > 0.5 * width_before;
        if k % 2 == 0 {
            width_before = width;
        }
        let secant = (a * fb - b * fa) / (fb - fa);
        let (lo_end, hi_end) = (a.min(b), a.max(b));
        let c = if halving_failed || !(secant > lo_end && secant < hi_end) { 0.5 * (a + b) } else { secant };
        if c <= lo_end || c >= hi_end {
            break;
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if (fc < 0.0) == b_negative {
            (b, fb) = (c, fc);
            if last_side == 1 {
                fa *= 0.5;
            }
            last_side = 1;
        } else {
            (a, fa) = (c, fc);
            if last_side == -1 {
                fb *= 0.5;
            }
            last_side = -1;
        }
    }
    b
}

/// Scans `f` from `from` towards `to` on `n` geometric steps and returns the first bracket
/// `(a, b)` (`a` nearer `from`) over which `f` changes sign or touches zero. `from`, `to` > 0.
pub(crate) fn first_sign_change(f: &impl Fn(f64) -> f64, from: f64, to: f64, n: usize) -> Option<(f64, f64)> {
    let ratio = (to / from).powf(1.0 / n as f64);
    let (mut a, mut fa) = (from, f(from));
    if fa == 0.0 {
        return Some((a, a));
    }
    for k in 1..=n {
        let b = if k == n { to } else { a * ratio };
        let fb = f(b);
        if fb == 0.0 || (fb < 0.0) != (fa < 0.0) {
            return Some((a, b));
        }
        (a, fa) = (b, fb);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converges_in_few_evaluations() {
        // 000's MUEV flux polynomial, inverted over its range: bisection takes ~50 evaluations to
        // double precision; false position with the Illinois weighting a third of that.
        let n = Cell::new(0);
        let c = [0.03817300844, -0.003109346549, 8.427656399e-05];
        let k = |i: f64| ((c[2] * i + c[1]) * i + c[0]) * i;
        for target in [0.01, 0.05, 0.1, 0.11, 0.115] {
            n.set(0);
            let counted = |i: f64| {
                n.set(n.get() + 1);
                k(i) - target
            };
            let r = find_root(counted, 0.0, 17.4);
            assert!((k(r) - target).abs() <= 4.0 * f64::EPSILON * target, "K({r}) = {} vs {target}", k(r));
            assert!(k(r) >= target, "the root is on the side of hi's sign");
            assert!(n.get() <= 20, "{} evaluations for {target}", n.get());
        }
        // Reversed brackets and a linear function: 2x − 1 = 0 at x = 1/2.
        let r = find_root(|x| 2.0 * x - 1.0, 10.0, -10.0);
        assert!((r - 0.5).abs() < 1e-15 && 2.0 * r - 1.0 <= 0.0);
    }

    #[test]
    fn roots_of_awkward_functions() {
        // x² = 2: √2.
        let r = find_root(|x| x * x - 2.0, 0.0, 2.0);
        assert!((r - std::f64::consts::SQRT_2).abs() <= 2.0 * f64::EPSILON);
        // cos x = x: the Dottie number 0.739085133215160641655…
        let r = find_root(|x: f64| x.cos() - x, 0.0, 1.0);
        assert!((r - 0.739_085_133_215_160_6).abs() < 1e-15);
        // A triple root at 1 (flat: the secant crawls, bisection carries it).
        let r = find_root(|x: f64| (x - 1.0).powi(3), -3.0, 4.0);
        assert!((r - 1.0).abs() < 1e-12, "{r}");
        // A jump at 0.3: the bracket closes on it.
        let r = find_root(|x: f64| if x < 0.3 { -1.0 } else { 1.0 }, 0.0, 1.0);
        assert!((r - 0.3).abs() < 1e-15 && r >= 0.3);
        // An exact zero at an end.
        assert_eq!(find_root(|x| x, 0.0, 1.0), 0.0);
        assert_eq!(find_root(|x| x - 1.0, 0.0, 1.0), 1.0);
    }

    #[test]
    fn checked_refuses_bad_brackets_and_values() {
        assert_eq!(find_root_checked(|x| x, 0.0, 1.0), Some(0.0));
        let r = find_root_checked(|x| x * x - 2.0, 0.0, 2.0).unwrap();
        assert!((r - std::f64::consts::SQRT_2).abs() <= 2.0 * f64::EPSILON);
        assert!(find_root_checked(|x| x * x + 1.0, -1.0, 1.0).is_none());
        assert!(find_root_checked(|_| f64::NAN, -1.0, 1.0).is_none());
        // Finite at the ends, NaN inside.
        assert!(find_root_checked(|x: f64| if x.abs() < 0.9 { f64::NAN } else { x }, -1.0, 1.0).is_none());
    }

    #[test]
    fn sign_change_scan() {
        // x − 3 from 1 to 16 in 4 geometric steps (1, 2, 4, 8, 16): the change is in (2, 4).
        assert_eq!(first_sign_change(&|x| x - 3.0, 1.0, 16.0, 4), Some((2.0, 4.0)));
        // Downwards, a zero on a grid point: 16, 8, 4 → (8, 4) with f(4) = 0.
        assert_eq!(first_sign_change(&|x| x - 4.0, 16.0, 1.0, 4), Some((8.0, 4.0)));
        // A zero at the start, and no change at all.
        assert_eq!(first_sign_change(&|x| x - 1.0, 1.0, 16.0, 4), Some((1.0, 1.0)));
        assert_eq!(first_sign_change(&|x| x, 1.0, 16.0, 4), None);
    }
}
