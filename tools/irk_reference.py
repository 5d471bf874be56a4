"""Independent reference for the implicit integrators' optima: CasADi + IPOPT.

Declares the same discrete problems as `tests/suite/implicit.rs` (`StiffRadau`: Radau IIA with
3 stages, one step per interval; `VdpGaussOcp`: Gauss-Legendre with 2 stages, two steps per
interval) as NLPs in which every stage slope `K_i` of every step is a variable and the
collocation equations `K_i = f(x + h sum_j a_ij K_j, u)` are equality constraints, solves them
with IPOPT (exact Hessian, tight tolerances) and prints the optimal objectives and first
controls, which the tests hold as constants. The Butcher tableaus are computed here from their
closed forms, independently of the runtime's. Not needed to build or test:
`pip install casadi` and `python3 tools/irk_reference.py`.
"""
import casadi as ca
import numpy as np


def radau3():
    r6 = np.sqrt(6.0)
    a = np.array([[(88 - 7 * r6) / 360, (296 - 169 * r6) / 1800, (-2 + 3 * r6) / 225],
                  [(296 + 169 * r6) / 1800, (88 + 7 * r6) / 360, (-2 - 3 * r6) / 225],
                  [(16 - r6) / 36, (16 + r6) / 36, 1 / 9]])
    return a, a[2].copy()


def gauss2():
    r3 = np.sqrt(3.0)
    a = np.array([[1 / 4, 1 / 4 - r3 / 6], [1 / 4 + r3 / 6, 1 / 4]])
    return a, np.array([0.5, 0.5])


def solve(f, nx, nu, n, dt, steps, tableau, x0, stage, terminal, ulo, uhi, rows=()):
    """min sum stage(x_k, u_k) + terminal(x_N) over the collocation NLP; `rows` are
    `(g(x), lo, hi)` state rows holding at k = 1..N."""
    a, b = tableau
    s = len(b)
    h = dt / steps
    X = ca.SX.sym("X", nx, n + 1)
    U = ca.SX.sym("U", nu, n)
    K = ca.SX.sym("K", nx * s, n * steps)
    J = 0
    g, lbg, ubg = [X[:, 0] - x0], [0] * nx, [0] * nx
    for k in range(n):
        x = X[:, k]
        u = U[:, k]
        J += stage(x, u)
        for m in range(steps):
            Km = K[:, k * steps + m]
            ks = [Km[i * nx:(i + 1) * nx] for i in range(s)]
            for i in range(s):
                xi = x + h * sum(a[i, j] * ks[j] for j in range(s))
                g.append(ks[i] - f(xi, u))
                lbg += [0] * nx
                ubg += [0] * nx
            x = x + h * sum(b[i] * ks[i] for i in range(s))
        g.append(X[:, k + 1] - x)
        lbg += [0] * nx
        ubg += [0] * nx
    J += terminal(X[:, n])
    for k in range(1, n + 1):
        for row, lo, hi in rows:
            g.append(row(X[:, k]))
            lbg.append(lo)
            ubg.append(hi)
    w = ca.vertcat(ca.vec(X), ca.vec(U), ca.vec(K))
    lbw = [-ca.inf] * (nx * (n + 1)) + [ulo] * (nu * n) + [-ca.inf] * K.numel()
    ubw = [ca.inf] * (nx * (n + 1)) + [uhi] * (nu * n) + [ca.inf] * K.numel()
    w0 = np.concatenate([np.tile(x0, n + 1), np.zeros(nu * n), np.zeros(K.numel())])
    nlp = {"x": w, "f": J, "g": ca.vertcat(*g)}
    # No bound relaxation (IPOPT relaxes bounds by 1e-8 by default): the exact problem.
    opts = {"ipopt.tol": 1e-12, "ipopt.bound_relax_factor": 0.0, "ipopt.print_level": 0,
            "print_time": 0}
    sol = ca.nlpsol("s", "ipopt", nlp, opts)(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
    assert sol["f"].is_regular()
    wopt = np.array(sol["x"]).ravel()
    u0 = wopt[nx * (n + 1)]
    return float(sol["f"]), u0, wopt


def stiff():
    def f(x, u):
        return ca.vertcat(-1000.0 * (x[0] - ca.cos(x[1])), u[0])

    return solve(f, 2, 1, 20, 1.0, 1, radau3(), np.array([0.0, 0.2]),
                 lambda x, u: (x[0] - 0.5) ** 2 + 0.1 * u[0] ** 2,
                 lambda x: 10.0 * (x[0] - 0.5) ** 2, -1.0, 1.0,
                 rows=[(lambda x: x[1], 0.0, 3.0)])


def vdp():
    def f(x, u):
        return ca.vertcat(x[1], (1 - x[0] ** 2) * x[1] - x[0] + u[0])

    return solve(f, 2, 1, 20, 0.25, 2, gauss2(), np.array([1.5, 0.0]),
                 lambda x, u: x[0] ** 2 + x[1] ** 2 + 0.1 * u[0] ** 2,
                 lambda x: 10.0 * (x[0] ** 2 + x[1] ** 2), -1.0, 1.0,
                 rows=[(lambda x: x[1], -0.6, ca.inf)])


if __name__ == "__main__":
    for name, run in [("StiffRadau", stiff), ("VdpGaussOcp", vdp)]:
        obj, u0, _ = run()
        print(f"{name}: objective {obj:.15g}, u_0 {u0:.12g}")
