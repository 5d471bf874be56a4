use super::*;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng, rngs::StdRng};

const NX: usize = 3;
const NU: usize = 2;

fn spd<const M: usize>(rng: &mut StdRng) -> SMatrix<f64, M, M> {
    let a = SMatrix::<f64, M, M>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
    a * a.transpose() + SMatrix::identity() * 0.5
}

/// The recursion against a dense solve of the same KKT system: random stage blocks,
/// equality rows at some stages (some that the stage's controls cannot meet, so that they
/// are handed back), terminal rows on all of x_N, and x_0 partly free.
#[test]
fn the_recursion_solves_the_kkt_system_with_stage_equalities() {
    for seed in 0..40 {
        let mut rng = StdRng::seed_from_u64(seed);
        let n = 6;
        let mut ne = vec![0; n + 1];
        ne[2] = 1;
        ne[4] = 2;
        ne[n] = NX;
        let mut ric = Riccati::<NX, NU>::new(n, &ne);
        ric.free0 = [seed % 2 == 0, seed % 3 == 0, false];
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
        ric.factor(&A, &B).expect("a well-posed system");
        assert!(ric.solve(&A, &B));

        // The dense KKT system in (x_0..x_N, u_0..u_{N-1}) and the multipliers of the
        // dynamics, the equality rows and the fixed components of x_0.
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
                let mut row: Vec<(usize, f64)> =
                    (0..NX).map(|j| (xi(k) + j, A[k][(i, j)])).collect();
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
        let z = K.lu().solve(&rhs).expect("a regular KKT matrix");
        let out = &ric.out;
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
}
