use super::*;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng, rngs::StdRng};

const NX: usize = 3;
const NU: usize = 2;

fn spd<const M: usize>(rng: &mut StdRng) -> SMatrix<f64, M, M> {
    let a = SMatrix::<f64, M, M>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
    a * a.transpose() + SMatrix::identity() * 0.5
}

/// A random system of the recursion: the stage blocks and rows in `ric`, the dynamics `A`,
/// `B`, and the number of equality rows of each stage.
struct System {
    ric: Riccati<NX, NU>,
    A: Vec<SMatrix<f64, NX, NX>>,
    B: Vec<SMatrix<f64, NX, NU>>,
    ne: Vec<usize>,
}

/// The system of `seed` over `n` stages: random stage blocks, equality rows at stages 2 and 4
/// (at stage 2 on the state only), terminal rows on all of x_N, the components `free0` of x_0
/// free, and with some seeds a last stage whose second control reaches less or nearly so.
fn random_system(seed: u64, n: usize, free0: [bool; NX]) -> System {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut ne = vec![0; n + 1];
    ne[2] = 1;
    ne[4] = 2;
    ne[n] = NX;
    let mut ric = Riccati::<NX, NU>::new(n, &ne);
    ric.free0 = free0;
    ric.d0 = SVector::from_fn(|i, _| {
        if ric.free0[i] {
            0.0
        } else {
            rng.gen_range(-1.0..1.0)
        }
    });
    let mut A = vec![SMatrix::<f64, NX, NX>::zeros(); n];
    let mut B = vec![SMatrix::<f64, NX, NU>::zeros(); n];
    for k in 0..n {
        A[k] = SMatrix::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        B[k] = SMatrix::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        if seed % 4 == 1 && k == n - 1 {
            B[k].column_mut(1).fill(0.0); // the last control reaches less
        }
        if seed % 4 == 2 && k == n - 1 {
            // Nearly so: below the pivot tolerance, which the refinement makes up for.
            B[k].column_mut(1).scale_mut(1e-7);
        }
        let H = spd::<{ NX + NU }>(&mut rng);
        ric.R[k] = H.fixed_view::<NU, NU>(0, 0).into();
        ric.S[k] = H.fixed_view::<NU, NX>(0, NU).into();
        ric.Q[k] = H.fixed_view::<NX, NX>(NU, NU).into();
        ric.q[k] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        ric.r[k] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        ric.b[k] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
    }
    ric.Q[n] = spd::<NX>(&mut rng);
    ric.q[n] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
    for k in 0..=n {
        ric.eq[k].clear();
        for _ in 0..ne[k] {
            // At stage 2 a row on the state only: the stage before must meet it.
            let gu = if k == 2 || k == n {
                SVector::zeros()
            } else {
                SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0))
            };
            let gx = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            ric.eq[k].push(gu, gx, rng.gen_range(-1.0..1.0));
        }
    }
    System { ric, A, B, ne }
}

/// The dense KKT system of `s` in (x_0..x_N, u_0..u_{N-1}) and the multipliers of the
/// dynamics, the equality rows and the fixed components of x_0: the matrix, the right-hand
/// side, and the first variables of the dynamics' and of the equality rows' multipliers.
fn dense_kkt(s: &System) -> (DMatrix<f64>, DVector<f64>, usize, usize) {
    let (ric, A, B, ne) = (&s.ric, &s.A, &s.B, &s.ne);
    let n = A.len();
    let nv = (n + 1) * NX + n * NU;
    let xi = |k: usize| k * NX;
    let ui = |k: usize| (n + 1) * NX + k * NU;
    let neq: usize = ne.iter().sum();
    let nfix = ric.free0.iter().filter(|&&f| !f).count();
    let nc = n * NX + neq + nfix;
    let mut K = DMatrix::<f64>::zeros(nv + nc, nv + nc);
    let mut rhs = DVector::<f64>::zeros(nv + nc);
    for k in 0..=n {
        for i in 0..NX {
            for j in 0..NX {
                K[(xi(k) + i, xi(k) + j)] = ric.Q[k][(i, j)];
            }
            rhs[xi(k) + i] = -ric.q[k][i];
        }
        if k < n {
            for i in 0..NU {
                for j in 0..NU {
                    K[(ui(k) + i, ui(k) + j)] = ric.R[k][(i, j)];
                }
                for j in 0..NX {
                    K[(ui(k) + i, xi(k) + j)] = ric.S[k][(i, j)];
                    K[(xi(k) + j, ui(k) + i)] = ric.S[k][(i, j)];
                }
                rhs[ui(k) + i] = -ric.r[k][i];
            }
        }
    }
    let mut c = nv;
    let put = |K: &mut DMatrix<f64>, row: &[(usize, f64)], c: usize| {
        for &(v, a) in row {
            K[(c, v)] = a;
            K[(v, c)] = a;
        }
    };
    let lam0 = c;
    for k in 0..n {
        for i in 0..NX {
            // A dx + B du - dx' = -b, multiplier lam_{k+1} of (... - dx').
            let mut row: Vec<(usize, f64)> = (0..NX).map(|j| (xi(k) + j, A[k][(i, j)])).collect();
            row.extend((0..NU).map(|j| (ui(k) + j, B[k][(i, j)])));
            row.push((xi(k + 1) + i, -1.0));
            put(&mut K, &row, c);
            rhs[c] = -ric.b[k][i];
            c += 1;
        }
    }
    let y0 = c;
    for k in 0..=n {
        for e in 0..ne[k] {
            let mut row: Vec<(usize, f64)> =
                (0..NX).map(|j| (xi(k) + j, ric.eq[k].gx[e][j])).collect();
            if k < n {
                row.extend((0..NU).map(|j| (ui(k) + j, ric.eq[k].gu[e][j])));
            }
            put(&mut K, &row, c);
            rhs[c] = -ric.eq[k].e[e];
            c += 1;
        }
    }
    for i in (0..NX).filter(|&i| !ric.free0[i]) {
        put(&mut K, &[(xi(0) + i, 1.0)], c);
        rhs[c] = ric.d0[i];
        c += 1;
    }
    (K, rhs, lam0, y0)
}

/// Asserts that the recursion's solution of `s` is the dense solution `z` of [`dense_kkt`],
/// whose multipliers of the dynamics and of the equality rows start at `lam0` and `y0`.
fn assert_matches(s: &System, z: &DVector<f64>, lam0: usize, y0: usize, seed: u64) {
    let (out, ne) = (&s.ric.out, &s.ne);
    let n = s.A.len();
    let xi = |k: usize| k * NX;
    let ui = |k: usize| (n + 1) * NX + k * NU;
    let tol = 1e-8 * z.amax().max(1.0);
    for k in 0..=n {
        for i in 0..NX {
            assert!(
                (out.dx[k][i] - z[xi(k) + i]).abs() < tol,
                "seed {seed}: dx[{k}][{i}]"
            );
        }
        if k < n {
            for i in 0..NU {
                assert!(
                    (out.du[k][i] - z[ui(k) + i]).abs() < tol,
                    "seed {seed}: du[{k}][{i}]"
                );
            }
            for i in 0..NX {
                let want = z[lam0 + k * NX + i];
                assert!(
                    (out.lam[k + 1][i] - want).abs() < tol,
                    "seed {seed}: lam[{}][{i}]",
                    k + 1
                );
            }
        }
    }
    let mut e = y0;
    for k in 0..=n {
        for i in 0..ne[k] {
            assert!(
                (out.y[k][i] - z[e]).abs() < tol,
                "seed {seed}: y[{k}][{i}]: {} vs {}",
                out.y[k][i],
                z[e]
            );
            e += 1;
        }
    }
}

/// The recursion against a dense solve of the same KKT system: random stage blocks,
/// equality rows at some stages (some that the stage's controls cannot meet, so that they
/// are handed back), terminal rows on all of x_N, and x_0 partly free.
#[test]
fn the_recursion_solves_the_kkt_system_with_stage_equalities() {
    for seed in 0..40 {
        let mut s = random_system(seed, 6, [seed % 2 == 0, seed % 3 == 0, false]);
        s.ric.factor(&s.A, &s.B).expect("a well-posed system");
        assert!(s.ric.solve(&s.A, &s.B));
        let (K, rhs, lam0, y0) = dense_kkt(&s);
        let z = K.lu().solve(&rhs).expect("a regular KKT matrix");
        assert_matches(&s, &z, lam0, y0, seed);
    }
}
