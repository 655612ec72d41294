//! Latin hypercube sampling (McKay, Beckman & Conover 1979): `n` points in `[0, 1)^d` such that,
//! on every axis, each of the `n` equal strata `[k/n, (k+1)/n)` holds exactly one point.
//!
//! For axis `j`, a uniformly random permutation `π_j` of `0..n` (Fisher–Yates, `rand`'s
//! `shuffle`) gives point `i` the stratum `π_j(i)`, and a uniform jitter `u_ij ∈ [0, 1)` its place
//! inside it: `x_ij = (π_j(i) + u_ij) / n`. The axes' permutations are independent, so the
//! design has no correlation by construction beyond chance (no optimisation of the space
//! filling: a plain LHS, as `scipy.stats.qmc.LatinHypercube(optimization=None)`).
//!
//! The random numbers come from ChaCha8 seeded by `seed` (`rand_chacha`, a fixed algorithm that
//! does not change with the `rand` version): the same seed gives the same design on any
//! machine and any number of threads. Written here rather than taken from a crate: the crates
//! that have one are parts of large frameworks (ndarray/linfa, nalgebra, or a whole scientific
//! library) for what is ten lines on top of `rand` (ADR 0009).

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` points of a Latin hypercube in `[0, 1)^d`, row-major (`n × d`; point `i`'s coordinates
/// at `i·d .. (i+1)·d`), from `seed`.
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = vec![0.0; n * d];
    let mut strata: Vec<usize> = (0..n).collect();
    for j in 0..d {
        strata.shuffle(&mut rng);
        for (i, &k) in strata.iter().enumerate() {
            let u: f64 = rng.random();
            // (k + u)/n < 1 for u < 1; `min` keeps rounding from reaching the upper end.
            out[i * d + j] = ((k as f64 + u) / n as f64).min(1.0 - f64::EPSILON);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stratum_of_every_axis_holds_one_point() {
        let (n, d) = (97, 3);
        let x = latin_hypercube(n, d, 7);
        for j in 0..d {
            let mut count = vec![0; n];
            for i in 0..n {
                let v = x[i * d + j];
                assert!((0.0..1.0).contains(&v));
                count[(v * n as f64).floor() as usize] += 1;
            }
            assert!(count.iter().all(|&c| c == 1), "axis {j}: {count:?}");
        }
    }

    #[test]
    fn a_seed_fixes_the_design() {
        assert_eq!(latin_hypercube(20, 2, 42), latin_hypercube(20, 2, 42));
        assert_ne!(latin_hypercube(20, 2, 42), latin_hypercube(20, 2, 43));
    }
}
