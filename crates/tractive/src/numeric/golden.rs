//! Golden-section search for the optimum of a unimodal function on `[a, b]`: two interior points
//! `x₁ = b − (b − a)/φ`, `x₂ = a + (b − a)/φ` (φ the golden ratio); the end beyond the worse
//! point is dropped and the better point is reused, so each step costs one evaluation.
//!
//! Convergence: the bracket shrinks by `1/φ ≈ 0.618` a step — `n` steps leave
//! `0.618ⁿ·(b − a)` — and always holds the optimum of a unimodal function (for any other it
//! holds a local one). A fixed step count, chosen by the caller, so the answer does not depend on
//! a tolerance: 90 steps reach `10⁻¹⁹` of the interval, below the doubles.

use std::cmp::Ordering;

/// `1/φ = (√5 − 1)/2`, to the nearest double.
pub(crate) const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// The search state after the steps: the bracket `[a, b]` and the interior points with their
/// values `(x₁, f₁)`, `(x₂, f₂)`, `x₁ ≤ x₂` for `a ≤ b`.
struct Bracket {
    a: f64,
    b: f64,
    x1: f64,
    f1: f64,
    x2: f64,
    f2: f64,
}

/// `steps` golden-section steps; `right_better(f₁, f₂)` says whether `x₂` is the better point
/// (then `a` moves in to `x₁`), else `b` moves in to `x₂`.
#[inline]
fn search(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    steps: usize,
    right_better: impl Fn(f64, f64) -> bool,
) -> Bracket {
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..steps {
        if right_better(f1, f2) {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2);
        } else {
            b = x2;
            (x2, f2) = (x1, f1);
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1);
        }
    }
    Bracket { a, b, x1, f1, x2, f2 }
}

/// The maximum of a unimodal `f` on `[a, b]` after `steps` steps: the better of the two final
/// interior points (on a tie the left one; a tie during the search drops the right end).
#[inline]
pub(crate) fn golden_max(f: impl Fn(f64) -> f64, a: f64, b: f64, steps: usize) -> f64 {
    let s = search(f, a, b, steps, |f1, f2| f1 < f2);
    if s.f1 >= s.f2 { s.x1 } else { s.x2 }
}

/// The minimum of a unimodal `f` on `[a, b]` after `steps` steps: the midpoint of the final
/// bracket (a tie during the search, or a NaN, drops the left end).
#[inline]
pub(crate) fn golden_min(f: impl Fn(f64) -> f64, a: f64, b: f64, steps: usize) -> f64 {
    let s = search(f, a, b, steps, |f1, f2| f1.partial_cmp(&f2) != Some(Ordering::Less));
    (s.a + s.b) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_golden_ratio() {
        // 1/φ = (√5 − 1)/2 = 0.6180339887498948482…, and (1/φ)² + 1/φ = 1.
        assert!((INV_PHI - 0.618_033_988_749_895).abs() <= f64::EPSILON);
        assert!((INV_PHI - (5f64.sqrt() - 1.0) / 2.0).abs() <= f64::EPSILON);
        assert!((INV_PHI * INV_PHI + INV_PHI - 1.0).abs() <= f64::EPSILON);
    }

    #[test]
    fn finds_optima_of_closed_forms() {
        // −(x − 0.7)² on [0, 2]: the maximum at 0.7.
        let x = golden_max(|x| -(x - 0.7) * (x - 0.7), 0.0, 2.0, 90);
        assert!((x - 0.7).abs() < 1e-7, "{x}");
        // sin on [0, 3]: the maximum at π/2 (a flat top: ~√ε of x).
        let x = golden_max(f64::sin, 0.0, 3.0, 90);
        assert!((x - std::f64::consts::FRAC_PI_2).abs() < 1e-7, "{x}");
        // x·ln x on [0.05, 1]: the minimum at 1/e.
        let x = golden_min(|x| x * x.ln(), 0.05, 1.0, 100);
        assert!((x - (-1f64).exp()).abs() < 1e-7, "{x}");
        // A maximum at an end: the search closes onto it.
        let x = golden_max(|x| x, -1.0, 4.0, 90);
        assert!((x - 4.0).abs() < 1e-12, "{x}");
    }

    #[test]
    fn the_bracket_shrinks_by_the_golden_ratio() {
        // One step on [0, 1] for a maximum at 0.9: x₁ = 1 − 1/φ, x₂ = 1/φ; x₂ is better, so the
        // bracket becomes [1 − 1/φ, 1], width 1/φ, and its new x₂ = (1 − 1/φ) + 1/φ² .
        let s = search(|x| -(x - 0.9).abs(), 0.0, 1.0, 1, |f1, f2| f1 < f2);
        let r = 0.618_033_988_749_895;
        assert!((s.a - (1.0 - r)).abs() < 1e-15 && s.b == 1.0);
        assert!((s.x1 - r).abs() < 1e-15);
        assert!((s.x2 - (1.0 - r + r * r)).abs() < 1e-15);
        assert!((s.f2 + (s.x2 - 0.9f64).abs()).abs() < 1e-15 && s.f1 <= 0.0);
    }
}
