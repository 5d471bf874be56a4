//! Partial condensing against the Riccati interior point on the uncondensed QP: the same
//! primal-dual solution for every block size, with state bounds inside the blocks, soft rows,
//! free and eliminated initial states and stage-varying sizes.

use super::super::soft_tests::{Soften, soft_kkt, soften};
use super::super::tests::{ALL, Gen, fold_initial_state, kkt, max_diff, random_qp, riccati};
use super::*;

/// Solves `qp` with blocks of `block` stages and checks the solution against the uncondensed
/// one; returns the condensed horizon.
fn agree(seed: u64, qp: &OcpQp, block: usize) -> usize {
    let (want, _) = riccati(qp).unwrap_or_else(|e| panic!("seed {seed}: uncondensed: {e}"));
    let mut s = PartialCondensingSolver::new(qp, block, RiccatiSettings::default()).unwrap();
    let mut got = OcpQpSolution::new(&qp.dims);
    s.solve(qp, &mut got)
        .unwrap_or_else(|e| panic!("seed {seed}, block {block}: {e}"));
    let residual = if qp.has_soft_rows() {
        soft_kkt(qp, &got)
    } else {
        kkt(qp, &got)
    };
    assert!(
        residual < 1e-8,
        "seed {seed}, block {block}: KKT residual {residual:e}"
    );
    for (what, a, b, tol) in [
        ("x", &got.x, &want.x, 1e-8),
        ("u", &got.u, &want.u, 1e-8),
        ("s", &got.s, &want.s, 1e-8),
        ("pi", &got.pi, &want.pi, 1e-6),
        ("lam_x", &got.lam_x, &want.lam_x, 1e-6),
        ("lam_u", &got.lam_u, &want.lam_u, 1e-6),
        ("lam_g", &got.lam_g, &want.lam_g, 1e-6),
    ] {
        let d = max_diff(a, b);
        assert!(
            d < tol,
            "seed {seed}, block {block}: {what} differs by {d:e}"
        );
    }
    let (f, g) = (qp.objective(&got), qp.objective(&want));
    assert!(
        (f - g).abs() <= 1e-9 * (1.0 + g.abs()),
        "seed {seed}: objective {f} vs {g}"
    );
    s.condensed_dims().horizon()
}

#[test]
fn blocks_give_the_uncondensed_solution() {
    let mut condensed = 0;
    for seed in 0..40 {
        let qp = random_qp(seed, ALL);
        for block in 1..=4 {
            let n = agree(seed, &qp, block);
            assert_eq!(n, qp.dims.horizon().div_ceil(block));
            condensed += usize::from(block > 1 && n < qp.dims.horizon());
        }
    }
    assert!(condensed > 40, "only {condensed} QPs were condensed");
}

#[test]
fn semidefinite_weights_free_initial_state_and_varying_sizes() {
    for seed in 300..330 {
        for g in [
            Gen { psd_q: true, ..ALL },
            Gen {
                x0_fixed: false,
                varying_nx: true,
                ..ALL
            },
        ] {
            let qp = random_qp(seed, g);
            for block in [2, 3, 7] {
                agree(seed, &qp, block);
            }
        }
    }
}

#[test]
fn eliminated_initial_state() {
    for seed in 400..430 {
        let qp = fold_initial_state(&random_qp(seed, ALL));
        assert_eq!(qp.dims.nx[0], 0);
        for block in [2, 3] {
            agree(seed, &qp, block);
        }
    }
}

#[test]
fn soft_rows_stay_soft() {
    let mut used = 0;
    for seed in 500..540 {
        let mut qp = random_qp(seed, ALL);
        let o = Soften {
            p: 0.6,
            shift: 0.3,
            linear: false,
        };
        if soften(&mut qp, seed, o) == 0 {
            continue;
        }
        for block in [2, 3] {
            agree(seed, &qp, block);
        }
        let (sol, _) = riccati(&qp).unwrap();
        used += usize::from(sol.s.iter().any(|s| s.amax() > 1e-6));
    }
    assert!(used > 5, "slacks used in only {used} QPs");
}

#[test]
fn a_bound_outside_the_pattern_is_an_error() {
    let free = Gen {
        state_bounds: false,
        ..ALL
    };
    let qp = (0..)
        .map(|seed| random_qp(seed, free))
        .find(|qp| qp.dims.horizon() >= 2)
        .unwrap();
    let mut s = PartialCondensingSolver::new(&qp, 2, RiccatiSettings::default()).unwrap();
    let mut bounded = qp.clone();
    bounded.ubx[1][0] = 1e3;
    let mut sol = OcpQpSolution::new(&qp.dims);
    let e = s.solve(&bounded, &mut sol).unwrap_err();
    assert!(e.to_string().contains("stage 1 bounds a state"), "{e}");
    // and the pattern's own QP solves
    s.solve(&qp, &mut sol).unwrap();
}
