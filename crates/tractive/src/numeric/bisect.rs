//! Bisection on a monotone predicate: between a point `good` where `ok` holds and a point `bad`
//! where it does not, the midpoint replaces whichever end it agrees with. `good` may lie on
//! either side of `bad`, so one routine gives both the largest `x` with `ok(x)` (`good < bad`)
//! and the smallest (`good > bad`).
//!
//! Convergence: the bracket `[good, bad]` halves every step, so after `n` steps it is
//! `2⁻ⁿ·|bad − good|` wide (until it reaches the spacing of doubles, where the midpoint rounds
//! onto an end and the bracket stops shrinking); `good` always satisfies `ok` — the routines
//! never return a point that was not tested true, or the caller's own `good`, which it asserted.
//! `ok` need not be monotone for that; monotonicity makes the answer the boundary.

/// `steps` bisection steps between `good` (`ok` holds, by the caller's assertion) and `bad`
/// (it does not); returns the final `(good, bad)`. `ok` may keep state (an evaluation cache, a
/// probe it writes), hence `FnMut`.
#[inline]
pub(crate) fn bisect(
    mut ok: impl FnMut(f64) -> bool,
    mut good: f64,
    mut bad: f64,
    steps: usize,
) -> (f64, f64) {
    for _ in 0..steps {
        let mid = 0.5 * (good + bad);
        if ok(mid) { good = mid } else { bad = mid }
    }
    (good, bad)
}

/// Bisection as [`bisect`], until `|bad − good| ≤ width` (`width > 0`, and no finer than the
/// doubles around the bracket, or the loop would not end); returns the final `(good, bad)`.
#[inline]
pub(crate) fn bisect_to_width(
    mut ok: impl FnMut(f64) -> bool,
    mut good: f64,
    mut bad: f64,
    width: f64,
) -> (f64, f64) {
    while (bad - good).abs() > width {
        let mid = 0.5 * (good + bad);
        if ok(mid) { good = mid } else { bad = mid }
    }
    (good, bad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn largest_and_smallest_true_points() {
        // x ≤ 0.3 on [0, 1]: after 60 steps the bracket is 2⁻⁶⁰ wide around 0.3.
        let (g, b) = bisect(|x| x <= 0.3, 0.0, 1.0, 60);
        assert!(g <= 0.3 && b > 0.3 && b - g <= 2f64.powi(-60) * 1.0 + f64::EPSILON);
        assert!((g - 0.3).abs() < 1e-15);
        // The smallest x with x² ≥ 2 on [0, 2] (good above bad): √2.
        let (g, b) = bisect(|x| x * x >= 2.0, 2.0, 0.0, 64);
        assert!(g * g >= 2.0 && b * b < 2.0);
        assert!((g - std::f64::consts::SQRT_2).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn steps_are_exact_halvings() {
        // One step from [0, 1] tests 0.5; two test 0.5 then 0.25 (x < 0.4) — by hand.
        let mut seen = Vec::new();
        let (g, b) = bisect(
            |x| {
                seen.push(x);
                x < 0.4
            },
            0.0,
            1.0,
            2,
        );
        assert_eq!(seen, [0.5, 0.25]);
        assert_eq!((g, b), (0.25, 0.5));
        // Zero steps: the caller's bracket unchanged.
        assert_eq!(bisect(|_| true, 1.0, 2.0, 0), (1.0, 2.0));
    }

    #[test]
    fn width_stops_at_the_resolution() {
        // [0, 1] to 1/8: three halvings (0.5, 0.25, 0.375 for x < 0.3 → good 0.25, bad 0.375).
        let mut n = 0;
        let (g, b) = bisect_to_width(
            |x| {
                n += 1;
                x < 0.3
            },
            0.0,
            1.0,
            0.125,
        );
        assert_eq!(n, 3);
        assert_eq!((g, b), (0.25, 0.375));
        // Already narrow enough: no evaluation.
        assert_eq!(bisect_to_width(|_| panic!(), 0.0, 0.1, 0.125), (0.0, 0.1));
    }
}
