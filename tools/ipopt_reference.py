"""Independent reference for the paper's centralized problem: CasADi + IPOPT.

Declares the same optimal control problem as `formation::problems::Centralized3` (docs/scenario.md:
multiple shooting, one RK4 step per interval, the straight-line first guess), solves the first
update with IPOPT (exact Hessian, and limited-memory), runs the 200-update closed loop on the exact
arc plant, and writes formation/tests/data/ipopt_reference.json, which formation/tests/reference.rs
checks the Rust solver against. Not needed to build or test: `pip install casadi` and
`python3 tools/ipopt_reference.py` regenerate the data.
"""
import json
import os

import casadi as ca
import numpy as np

K, NX, NU = 3, 3, 2
DT, N = 0.3, 30
X0 = np.array([[1, 1, 0], [1, 2, 0], [1, 3, 0]], float)
XR = np.array([[6.5, 4, 0], [6, 6, 0], [6, 2, 0]], float)
Q = np.diag([0.5, 2, 0.5])
R = np.diag([20, 60])
ELLIPSES = [(3.0, 1.5), (3.5, 6.5)]
A, B = 1.5, 0.5
PAIRS = [(0, 1), (0, 2), (1, 2)]
UPDATES = 200

xs, us = ca.SX.sym("x", 3), ca.SX.sym("u", 2)
f = ca.Function("f", [xs, us], [ca.vertcat(us[0] * ca.cos(xs[2]), us[0] * ca.sin(xs[2]), us[1])])
k1 = f(xs, us)
k2 = f(xs + DT / 2 * k1, us)
k3 = f(xs + DT / 2 * k2, us)
k4 = f(xs + DT * k3, us)
F = ca.Function("F", [xs, us], [xs + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


def problem():
    X = ca.SX.sym("X", K * NX, N + 1)
    U = ca.SX.sym("U", K * NU, N)
    p = ca.SX.sym("p", K * NX)
    J, g, lbg, ubg = 0, [X[:, 0] - p], [0] * 9, [0] * 9
    for k in range(N):
        for i in range(K):
            xi, ui = X[3 * i:3 * i + 3, k], U[2 * i:2 * i + 2, k]
            e = xi - XR[i]
            J += ca.mtimes([e.T, Q, e]) + ca.mtimes([ui.T, R, ui])
            g.append(X[3 * i:3 * i + 3, k + 1] - F(xi, ui))
            lbg += [0] * 3
            ubg += [0] * 3
    for i in range(K):
        e = X[3 * i:3 * i + 3, N] - XR[i]
        J += 0.5 * ca.mtimes([e.T, Q, e])
    for k in range(1, N + 1):
        for i, j in PAIRS:
            g.append(ca.sumsqr(X[3 * i:3 * i + 2, k] - X[3 * j:3 * j + 2, k]))
            lbg.append(0.25)
            ubg.append(ca.inf)
        for i in range(K):
            for xo, yo in ELLIPSES:
                g.append((X[3 * i, k] - xo) ** 2 / A**2 + (X[3 * i + 1, k] - yo) ** 2 / B**2)
                lbg.append(1.0)
                ubg.append(ca.inf)
    lbw, ubw = [], []
    for k in range(N + 1):
        for _ in range(K):
            lbw += [-ca.inf] * 3 if k == 0 else [0, 0, -ca.inf]
            ubw += [ca.inf] * 3 if k == 0 else [8, 8, ca.inf]
    for _ in range(N * K):
        lbw += [-0.25, -0.7]
        ubw += [0.6, 0.7]
    nlp = {"x": ca.vertcat(ca.vec(X), ca.vec(U)), "f": J, "g": ca.vertcat(*g), "p": p}
    return nlp, (lbw, ubw, lbg, ubg)


NLP, BOUNDS = problem()


def solver(tol, **extra):
    opts = {"ipopt.tol": tol, "ipopt.max_iter": 3000, "ipopt.print_level": 0, "print_time": False}
    opts.update({"ipopt." + k: v for k, v in extra.items()})
    return ca.nlpsol("S", "ipopt", NLP, opts)


def solve(S, x0, Xg, Ug):
    lbw, ubw, lbg, ubg = BOUNDS
    w0 = np.concatenate([Xg.ravel(), Ug.ravel()])
    r = S(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, p=x0.ravel())
    w = np.asarray(r["x"]).ravel()
    nx = K * NX * (N + 1)
    return float(r["f"]), w[:nx].reshape(N + 1, K * NX), w[nx:].reshape(N, K * NU), S.stats()


def line_guess(x0):
    Xg = np.array([x0.ravel() + k / N * (XR.ravel() - x0.ravel()) for k in range(N + 1)])
    return Xg, np.zeros((N, K * NU))


def plant(x, u):
    out = x.copy()
    for i in range(K):
        px, py, th = x[i]
        v, w = u[2 * i], u[2 * i + 1]
        if abs(w) > 1e-12:
            out[i] = [px + v / w * (np.sin(th + w * DT) - np.sin(th)),
                      py - v / w * (np.cos(th + w * DT) - np.cos(th)), th + w * DT]
        else:
            out[i] = [px + v * DT * np.cos(th), py + v * DT * np.sin(th), th]
    return out


def main():
    Xg, Ug = line_guess(X0)
    f0, Xs, Us, st = solve(solver(1e-10), X0, Xg, Ug)
    assert st["success"], st["return_status"]
    f_lm, _, _, st_lm = solve(solver(1e-10, hessian_approximation="limited-memory"), X0, Xg, Ug)
    S = solver(1e-8)
    x, applied = X0.copy(), []
    for _ in range(UPDATES):
        Xg[0] = x.ravel()
        _, Xc, Uc, st_c = solve(S, x, Xg, Ug)
        assert st_c["success"], st_c["return_status"]
        applied.append(Uc[0].copy())
        x = plant(x, Uc[0])
        Xg, Ug = np.vstack([Xc[1:], Xc[-1:]]), np.vstack([Uc[1:], Uc[-1:]])
    U = np.array(applied)
    robots = []
    for i in range(K):
        ui = U[:, 2 * i:2 * i + 2]
        robots.append({
            "final_error": (XR[i] - x[i]).tolist(),
            "energy_sq": float(np.sum(ui**2) * DT),
            "energy": float(np.sum(np.linalg.norm(ui, axis=1)) * DT),
        })
    out = {
        "solver": f"CasADi {ca.__version__} with IPOPT (MUMPS), tolerances 1e-10 (first update) "
                  "and 1e-8 (closed loop)",
        "first_update": {
            "objective": f0,
            "iterations": st["iter_count"],
            "objective_limited_memory": f_lm,
            "status_limited_memory": st_lm["return_status"],
            "states": Xs.tolist(),
            "controls": Us.tolist(),
        },
        "closed_loop": {"updates": UPDATES, "robots": robots},
    }
    path = os.path.join(os.path.dirname(__file__), "..", "formation", "tests", "data",
                        "ipopt_reference.json")
    with open(path, "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")
    print(f"first update: {f0:.10f} (limited memory {f_lm:.10f}); wrote {os.path.normpath(path)}")


if __name__ == "__main__":
    main()
