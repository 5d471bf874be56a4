#!/usr/bin/env python3
"""acados side of the quadrotor NMPC benchmark: the quadrotor past a sphere of the project's
benches/src/quadrotor.rs, against the Rust `ocp!` project (rust/).

Model (the text of benches/src/quadrotor.rs): x = [px, py, pz, vx, vy, vz, phi, theta, psi,
wx, wy, wz] (position, velocity, ZYX Euler angles, body rates), u = [f1, f2, f3, f4] (rotor
thrusts, 0 <= f_i <= 2.5 N); the thrust (f1 + f2 + f3 + f4) / MASS along the body's z axis
rotated into the world, less gravity; the rotors' torques on a diagonal inertia (gyroscopic
terms kept); the Euler angles' rates from the body rates.  MASS = 0.5, G = 9.81, ARM = 0.17,
KT = 0.016, IXX = IYY = 0.0023, IZZ = 0.004.

Discrete problem (the same in both solvers; checked by compare.py through the first
objectives and controls):
  dynamics   one classical RK4 step of dt = 0.1 (acados ERK, 4 stages, 1 step)
  e(x)     = 10 (px - 4)^2 + 10 py^2 + 10 pz^2 + |v|^2 + phi^2 + theta^2 + psi^2 + 0.1 |w|^2
  l(x, u)  = e(x) + 0.1 sum_i (f_i - FH)^2          FH = MASS G / 4 = 1.22625 (hover)
  m(x)     = 10 e(x)
  J        = sum_{k<N} l(x_k, u_k) + m(x_N)
  sphere   (px - 1.5)^2 + (py - 0.05)^2 + pz^2 >= 0.6^2, hard, at the stages k = 1..N (a state
           row of ocp!: the terminal stage included, stage 0 excluded: x_0 is the measured state)
  0 <= f_i <= 2.5
acados multiplies the LINEAR_LS cost of stages 0..N-1 by dt: W = 2/dt diag(q, 0.1 I), the
terminal W_e = 2 * 10 diag(q) (not scaled), so that acados' get_cost() equals J.  The sphere is
con_h_expr with lh = 0.36, uh = UH = 1e3 (this acados has no one-sided h rows; see README.md),
on the path and, as con_h_expr_e, on the terminal stage.  This acados (0.2.2) has no
con_h_expr_0: its path h rows hold at stage 0 too, so stage 0's row is relaxed at run time
(lh = -UH there), which leaves x_0's row out, as ours does.

Closed loop: from rest at the origin, the cold guess x0 held over the horizon and the hover
thrusts; the plant is the same RK4 step of the first control; after each update the guess
(states, controls, multipliers) moves one stage on.

Usage:
  .venv/bin/python quadrotor.py --setup      # build/setup.json (x0, the RK4 check point)
  .venv/bin/python quadrotor.py --build-only [--n 20,50,100]
  .venv/bin/python quadrotor.py --tag run1 --n 50 [--configs ...] [--steps 50]
The script re-executes itself with LD_LIBRARY_PATH pointing at the wheel's libraries.
"""
import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))

import acados  # comma-deps-acados: acados/install/{lib,include,bin/t_renderer}

# libacados.so has no RPATH: its deps (hpipm, blasfeo, qpOASES_e) must be findable.
if acados.LIB_DIR not in os.environ.get("LD_LIBRARY_PATH", "").split(":"):
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = acados.LIB_DIR + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    env["ACADOS_SOURCE_DIR"] = acados.DIR
    env["TERA_PATH"] = acados.TERA_PATH
    env["ACADOS_PYTHON_INTERFACE_PATH"] = acados.TEMPLATE_DIR
    os.execve(sys.executable, [sys.executable] + sys.argv, env)
os.environ.setdefault("ACADOS_SOURCE_DIR", acados.DIR)
os.environ.setdefault("TERA_PATH", acados.TERA_PATH)
os.environ.setdefault("ACADOS_PYTHON_INTERFACE_PATH", acados.TEMPLATE_DIR)

import numpy as np
import casadi as ca
from acados.acados_template import AcadosModel, AcadosOcp, AcadosOcpSolver, AcadosSim, AcadosSimSolver

# ---------------------------------------------------------------- the benchmark's numbers
MASS = 0.5
G = 9.81
ARM = 0.17
KT = 0.016
IXX = 0.0023
IYY = 0.0023
IZZ = 0.004
FMAX = 2.5
FH = 1.22625                    # the model's hover thrust per rotor, MASS G / 4
HOVER = 0.5 * 9.81 / 4.0        # the cold start's control guess (= FH)
OBST = np.array([1.5, 0.05, 0.0])
RO = 0.6
GOAL = np.array([4.0, 0.0, 0.0])
DT = 0.1
NX, NU = 12, 4
Q = np.array([10.0, 10.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
R = 0.1
QN = 10.0
UH = float(os.environ.get("QUADROTOR_UH", "1e3"))  # the sphere row's upper side, never reached
STEPS = 50
NLP_TOL = 1e-6
NLP_MAX_ITER = 100
ACTIVE_TOL = 1e-5               # the row counts as active if the closest distance is RO to this
MULTIPLIER_ON = 1e-4            # ... in an update's QP if its largest multiplier is above this
SIGN = float(os.environ.get("QUADROTOR_PI_SIGN", "-1"))  # see shift_guess
SHIFT_DUALS = os.environ.get("QUADROTOR_SHIFT_DUALS", "1") == "1"

BUILD = os.path.join(HERE, "build")
RESULTS = os.path.join(HERE, "results")

# label -> (nlp solver, qp solver, cond_N of N (None: full condensing), hpipm mode,
# globalization). `_pc`: tuned as acados' users tune it, partial condensing into blocks of 4
# stages (cond_N = N/4), HPIPM's SPEED mode; `_pcb` the same blocks in mode BALANCE (SPEED's
# QPs fail on some updates here, HPIPM status 3 or 4); the others cond_N = N (no condensing),
# BALANCE.
# `_ls`: MERIT_BACKTRACKING line search instead of full steps. `_fc`: FULL_CONDENSING_HPIPM,
# mode BALANCE (in SPEED mode its dense QP ends every real-time iteration's QP with a NaN
# solution, HPIPM status 3), at the short horizon only (FC_NS).
CONFIGS = {
    "sqp_hpipm": ("SQP", "PARTIAL_CONDENSING_HPIPM", lambda n: n, "BALANCE", "FIXED_STEP"),
    "sqp_hpipm_pc": ("SQP", "PARTIAL_CONDENSING_HPIPM", lambda n: max(1, n // 4), "SPEED", "FIXED_STEP"),
    "sqp_hpipm_ls": ("SQP", "PARTIAL_CONDENSING_HPIPM", lambda n: n, "BALANCE", "MERIT_BACKTRACKING"),
    "sqp_hpipm_pc_ls": ("SQP", "PARTIAL_CONDENSING_HPIPM", lambda n: max(1, n // 4), "SPEED", "MERIT_BACKTRACKING"),
    "sqp_hpipm_pcb": ("SQP", "PARTIAL_CONDENSING_HPIPM", lambda n: max(1, n // 4), "BALANCE", "FIXED_STEP"),
    "sqp_hpipm_fc": ("SQP", "FULL_CONDENSING_HPIPM", lambda n: None, "BALANCE", "FIXED_STEP"),
    "rti_hpipm": ("SQP_RTI", "PARTIAL_CONDENSING_HPIPM", lambda n: n, "BALANCE", "FIXED_STEP"),
    "rti_hpipm_pc": ("SQP_RTI", "PARTIAL_CONDENSING_HPIPM", lambda n: max(1, n // 4), "SPEED", "FIXED_STEP"),
    "rti_hpipm_pcb": ("SQP_RTI", "PARTIAL_CONDENSING_HPIPM", lambda n: max(1, n // 4), "BALANCE", "FIXED_STEP"),
    "rti_hpipm_fc": ("SQP_RTI", "FULL_CONDENSING_HPIPM", lambda n: None, "BALANCE", "FIXED_STEP"),
}
FC_NS = [int(v) for v in os.environ.get("QUADROTOR_FC_NS", "20").split(",") if v]


def configs_for(N, wanted):
    return [c for c in wanted if not c.endswith("_fc") or N in FC_NS]


def ode():
    """Symbolic x, u, xdot of the quadrotor (benches/src/quadrotor.rs)."""
    x = ca.SX.sym("x", NX)
    u = ca.SX.sym("u", NU)
    px, py, pz, vx, vy, vz, phi, theta, psi, wx, wy, wz = [x[i] for i in range(NX)]
    f1, f2, f3, f4 = [u[i] for i in range(NU)]
    thrust = (f1 + f2 + f3 + f4) / MASS
    xdot = ca.vertcat(
        vx, vy, vz,
        (ca.cos(phi) * ca.sin(theta) * ca.cos(psi) + ca.sin(phi) * ca.sin(psi)) * thrust,
        (ca.cos(phi) * ca.sin(theta) * ca.sin(psi) - ca.sin(phi) * ca.cos(psi)) * thrust,
        ca.cos(phi) * ca.cos(theta) * thrust - G,
        wx + (ca.sin(phi) * wy + ca.cos(phi) * wz) * ca.tan(theta),
        ca.cos(phi) * wy - ca.sin(phi) * wz,
        (ca.sin(phi) * wy + ca.cos(phi) * wz) / ca.cos(theta),
        (ARM * (f2 - f4) + (IYY - IZZ) * wy * wz) / IXX,
        (ARM * (f3 - f1) + (IZZ - IXX) * wx * wz) / IYY,
        (KT * (f1 - f2 + f3 - f4) + (IXX - IYY) * wx * wy) / IZZ,
    )
    return x, u, xdot


def sphere(x):
    """The sphere's row, |p - o|^2 (>= RO^2)."""
    return (x[0] - OBST[0]) ** 2 + (x[1] - OBST[1]) ** 2 + (x[2] - OBST[2]) ** 2


def rk4():
    """One classical RK4 step of DT: the discrete dynamics of both solvers and the plant."""
    x, u, xdot = ode()
    f = ca.Function("f", [x, u], [xdot])
    k1 = f(x, u)
    k2 = f(x + DT / 2 * k1, u)
    k3 = f(x + DT / 2 * k2, u)
    k4 = f(x + DT * k3, u)
    return ca.Function("F", [x, u], [x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


def stage_e(x):
    d = np.asarray(x) - np.concatenate([GOAL, np.zeros(NX - 3)])
    return float(d @ (Q * d))


def objective(X, U):
    """J = sum_{k<N} l + m straight from the definition (no dt factor)."""
    J = 0.0
    for k in range(len(U)):
        du = np.asarray(U[k]) - FH
        J += stage_e(X[k]) + R * float(du @ du)
    return J + QN * stage_e(X[-1])


def closest(X):
    """The closest distance of the states X[1..] (the stages where the row holds) to the
    sphere's centre."""
    return float(min(np.linalg.norm(np.asarray(x)[:3] - OBST) for x in X[1:]))


def model(name):
    x, u, xdot = ode()
    m = AcadosModel()
    m.name = name
    m.x = x
    m.u = u
    m.xdot = ca.SX.sym("xdot", NX)
    m.f_expl_expr = xdot
    m.f_impl_expr = m.xdot - xdot
    return m


# ---------------------------------------------------------------- setup and the RK4 check
def setup():
    """x0, a check point and the RK4 step from it by CasADi and by acados' ERK integrator
    (4 stages, 1 step of DT, the OCP's integrator settings)."""
    path = os.path.join(BUILD, "setup.json")
    if os.path.exists(path):
        with open(path) as f:
            return json.load(f)
    F = rk4()
    x_chk = np.array([0.3, -0.2, 0.1, 0.5, -0.4, 0.25, 0.15, -0.1, 0.3, 0.7, -0.6, 0.4])
    u_chk = np.array([1.1, 1.4, 0.9, 1.3])
    nxt = np.array(F(x_chk, u_chk)).reshape(-1)
    sim = AcadosSim()
    sim.model = model("quadrotor_sim")
    sim.solver_options.T = DT
    sim.solver_options.integrator_type = "ERK"
    sim.solver_options.num_stages = 4
    sim.solver_options.num_steps = 1
    d = os.path.join(BUILD, "sim")
    os.makedirs(d, exist_ok=True)
    sim.code_export_directory = os.path.join(d, "c_generated_code")
    ss = AcadosSimSolver(sim, json_file=os.path.join(d, "quadrotor_sim.json"), verbose=False)
    nxt_acados = np.array(ss.simulate(x=x_chk, u=u_chk)).reshape(-1)
    del ss
    diff = float(np.max(np.abs(nxt_acados - nxt)))
    s = {"nx": NX, "nu": NU, "dt": DT, "x0": [0.0] * NX, "hover": HOVER,
         "obstacle": OBST.tolist(), "radius": RO,
         "check": {"x": x_chk.tolist(), "u": u_chk.tolist(), "next": nxt.tolist(),
                   "next_acados": nxt_acados.tolist(), "casadi_vs_acados_max_diff": diff}}
    os.makedirs(BUILD, exist_ok=True)
    with open(path, "w") as f:
        json.dump(s, f, indent=1)
    return s


# ---------------------------------------------------------------- acados OCP
def build(N, label, x0):
    nlp, qp, cond, hpipm_mode, glob_ = CONFIGS[label]
    name = f"quadrotor_n{N}_{label}"
    ocp = AcadosOcp()
    ocp.model = model(name)
    ocp.model.con_h_expr = sphere(ocp.model.x)
    ocp.model.con_h_expr_e = sphere(ocp.model.x)
    ocp.dims.N = N
    ny = NX + NU
    c = ocp.cost
    c.cost_type = "LINEAR_LS"
    c.cost_type_e = "LINEAR_LS"
    c.Vx = np.zeros((ny, NX)); c.Vx[:NX, :] = np.eye(NX)
    c.Vu = np.zeros((ny, NU)); c.Vu[NX:, :] = np.eye(NU)
    # 0.5 * dt * ||y - yref||_W^2 = l  <=>  W = 2/dt diag(q, R I)
    c.W = 2.0 / DT * np.diag(np.concatenate([Q, R * np.ones(NU)]))
    c.yref = np.concatenate([GOAL, np.zeros(NX - 3), FH * np.ones(NU)])
    c.Vx_e = np.eye(NX)
    c.W_e = 2.0 * QN * np.diag(Q)           # terminal: not scaled by dt
    c.yref_e = np.concatenate([GOAL, np.zeros(NX - 3)])
    k = ocp.constraints
    k.lbu = np.zeros(NU)
    k.ubu = FMAX * np.ones(NU)
    k.idxbu = np.arange(NU)
    k.x0 = x0
    k.lh = np.array([RO ** 2])
    k.uh = np.array([UH])
    k.lh_e = np.array([RO ** 2])
    k.uh_e = np.array([UH])
    so = ocp.solver_options
    so.tf = N * DT
    so.integrator_type = "ERK"
    so.sim_method_num_stages = 4
    so.sim_method_num_steps = 1
    so.hessian_approx = "GAUSS_NEWTON"
    so.nlp_solver_type = nlp
    so.qp_solver = qp
    so.nlp_solver_tol_stat = NLP_TOL
    so.nlp_solver_tol_eq = NLP_TOL
    so.nlp_solver_tol_ineq = NLP_TOL
    so.nlp_solver_tol_comp = NLP_TOL
    so.nlp_solver_max_iter = NLP_MAX_ITER
    so.globalization = glob_
    so.print_level = 0
    so.qp_solver_iter_max = 100
    so.hpipm_mode = hpipm_mode
    if cond(N) is not None:
        so.qp_solver_cond_N = cond(N)
    d = os.path.join(BUILD, name)
    os.makedirs(d, exist_ok=True)
    ocp.code_export_directory = os.path.join(d, "c_generated_code")
    json_file = os.path.join(d, f"{name}.json")
    lib = os.path.join(d, "c_generated_code", f"libacados_ocp_solver_{name}.so")
    fresh = not os.path.exists(lib)
    t0 = time.perf_counter()
    s = AcadosOcpSolver(ocp, json_file=json_file, build=fresh, generate=fresh, verbose=False)
    # Stage 0's h row (this acados puts the path h rows on stages 0..N-1): relaxed, since x_0
    # is the measured state and ours has no state row at stage 0.
    s.constraints_set(0, "lh", np.array([-UH]))
    return s, (time.perf_counter() - t0) if fresh else None


def shift_guess(s, N, x_now, rti, duals=True, sign=SIGN):
    """Moves the guess one stage on, the last stage repeated, like the project's shift().
    The guess of x_0: for full SQP the measured state x_now (ours: shift(), then
    set_initial_state(x_now), which replaces x_0 of the guess); for RTI the shifted prediction
    (the old x_1), which the QP's x0 bounds then move to the measured state in its step, as our
    rti_prepare() linearises at the shifted guess and rti_feedback(x_now) steps from it.
    With duals, also the multipliers: pi_k <- pi_{k+1}, the bound and h multipliers and the
    inequality slacks lam_k, t_k <- lam_{k+1}, t_{k+1} (stages 1..N-2; stages N-1 and N keep
    theirs), at stage 0 the control bounds' from stage 1, the x0 bounds' from the old pi_0 (the
    costate of the new x_0), the relaxed h row's kept (its slacks recomputed at the new x_0), so
    that a shifted optimum that is still optimal passes the convergence test without an
    iteration, as the project's does."""
    xs = [s.get(k, "x") for k in range(N + 1)]
    us = [s.get(k, "u") for k in range(N)]
    x_first = xs[1] if rti else x_now
    for k in range(N):
        s.set(k, "x", xs[k + 1] if k > 0 else x_first)
        s.set(k, "u", us[k + 1] if k < N - 1 else us[N - 1])
    s.set(N, "x", xs[N])
    if not duals:
        return
    pis = [s.get(k, "pi") for k in range(N)]
    lams = [s.get(k, "lam") for k in range(N)]
    ts = [s.get(k, "t") for k in range(N)]
    for k in range(N - 1):
        s.set(k, "pi", pis[k + 1])
    for k in range(1, N - 1):
        s.set(k, "lam", lams[k + 1])
        s.set(k, "t", ts[k + 1])
    # stage 0: [lb_u (NU), lb_x (NX), lh (1), ub_u (NU), ub_x (NX), uh (1)];
    # stages 1..N-1: [lb_u (NU), lh (1), ub_u (NU), uh (1)]
    l0, l1, t1 = lams[0], lams[1], ts[1]
    assert len(l0) == 2 * (NU + NX + 1) and len(l1) == 2 * (NU + 1), (len(l0), len(l1))
    v = sign * pis[0]                 # net multiplier ub_x - lb_x of the new x0 bounds
    h_lo, h_up = NU + NX, 2 * (NU + NX) + 1
    s.set(0, "lam", np.concatenate([l1[:NU], np.maximum(-v, 0.0), l0[h_lo:h_lo + 1],
                                    l1[NU + 1:2 * NU + 1], np.maximum(v, 0.0), l0[h_up:h_up + 1]]))
    h0 = float(sphere(x_first))       # the relaxed row's slacks h - lh, uh - h at the new x_0
    s.set(0, "t", np.concatenate([t1[:NU], np.zeros(NX), [h0 + UH],
                                  t1[NU + 1:2 * NU + 1], np.zeros(NX), [UH - h0]]))


def stats_of(a):
    a = np.asarray(a, dtype=float)
    return {"mean": float(a.mean()), "median": float(np.median(a)), "max": float(a.max()),
            "min": float(a.min()), "mean_excl_first": float(a[1:].mean()) if len(a) > 1 else float(a[0]),
            "max_excl_first": float(a[1:].max()) if len(a) > 1 else float(a[0])}


def run(N, label, st, steps):
    nlp, qp, cond, hpipm_mode, glob_ = CONFIGS[label]
    x0 = np.array(st["x0"])
    s, t_build = build(N, label, x0)
    F = rk4()
    x = x0.copy()
    for k in range(N + 1):
        s.set(k, "x", x)                 # cold start: x0 held over the horizon, hover thrusts
    for k in range(N):
        s.set(k, "u", HOVER * np.ones(NU))
    X, U, tt, tq, tl, it, qpit, status, obj, dist, mult = [x.copy()], [], [], [], [], [], [], [], [], [], []
    first = None
    for t in range(steps):
        if t > 0:
            shift_guess(s, N, x, nlp == "SQP_RTI", SHIFT_DUALS)
        s.set(0, "lbx", x)
        s.set(0, "ubx", x)
        stat = s.solve()
        tt.append(float(s.get_stats("time_tot")[0]) * 1e3)
        tq.append(float(s.get_stats("time_qp")[0]) * 1e3)
        tl.append(float(s.get_stats("time_lin")[0]) * 1e3)
        it.append(int(s.get_stats("sqp_iter")[0]) if nlp == "SQP" else 1)
        try:
            qpit.append(int(np.sum(s.get_stats("qp_iter"))))
        except Exception:
            qpit.append(-1)
        status.append(int(stat))
        Xs = np.array([s.get(k, "x") for k in range(N + 1)])
        Us = np.array([s.get(k, "u") for k in range(N)])
        dist.append(closest(Xs))
        # the row's largest multiplier over the stages 1..N: lam_k = [lb_u, lh, ub_u, uh] on
        # stages 1..N-1, [lh, uh] on the terminal stage
        mult.append(float(max([s.get(k, "lam")[NU] for k in range(1, N)] + [s.get(N, "lam")[0]])))
        J = objective(Xs, Us)
        obj.append(J)
        if t == 0:
            res = s.get_residuals(recompute=True) if nlp == "SQP_RTI" else s.get_stats("residuals")
            first = {"objective": J, "acados_get_cost": float(s.get_cost()),
                     "residuals": [float(r) for r in np.atleast_1d(res)],
                     "closest": dist[0], "row_multiplier": mult[0], "u0": Us[0].tolist(),
                     "states": Xs.tolist(), "controls": Us.tolist()}
        u0 = Us[0]
        U.append(u0.copy())
        x = np.array(F(x, u0)).reshape(-1)
        X.append(x.copy())
    X = np.array(X)
    res = {"side": "acados", "N": N, "label": label,
           "mode": "sqp" if nlp == "SQP" else "rti", "nlp_solver": nlp, "qp_solver": qp,
           "cond_N": cond(N), "hpipm_mode": hpipm_mode, "globalization": glob_, "uh": UH,
           "build_s": t_build, "steps": steps,
           "time_ms": tt, "time_stats_ms": stats_of(tt), "time_qp_ms": stats_of(tq),
           "time_lin_ms": stats_of(tl), "iterations": it, "qp_iterations": qpit,
           "status": status, "objective": obj, "first": first, "closest": dist,
           "active_updates": sum(1 for d in dist if abs(d - RO) < ACTIVE_TOL),
           "row_multiplier": mult, "multiplier_updates": sum(1 for m in mult if m > MULTIPLIER_ON),
           "plant_closest": float(min(np.linalg.norm(x[:3] - OBST) for x in X)),
           "closed_loop_states": X.tolist(), "closed_loop_controls": np.array(U).tolist(),
           "final_distance_to_goal": float(np.linalg.norm(X[-1][:3] - GOAL))}
    del s
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--setup", action="store_true", help="only write build/setup.json")
    ap.add_argument("--build-only", action="store_true", help="generate and compile the solvers")
    ap.add_argument("--n", default="20,50,100")
    ap.add_argument("--configs", default=",".join(CONFIGS))
    ap.add_argument("--tag", default="run1")
    ap.add_argument("--steps", type=int, default=STEPS, help="closed-loop updates")
    a = ap.parse_args()
    Ns = [int(v) for v in a.n.split(",")]
    st = setup()
    print(f"RK4 step at the check point: CasADi vs acados ERK (4 stages, 1 step): max |diff| "
          f"{st['check']['casadi_vs_acados_max_diff']:.1e}", flush=True)
    if a.setup:
        return
    wanted = a.configs.split(",")
    if a.build_only:
        for N in Ns:
            for c in configs_for(N, wanted):
                _, tb = build(N, c, np.array(st["x0"]))
                print(f"built N={N} {c}: {tb if tb is None else round(tb, 1)} s", flush=True)
        return
    os.makedirs(RESULTS, exist_ok=True)
    for N in Ns:
        out_path = os.path.join(RESULTS, f"acados_{a.tag}_n{N}.json")
        out = {"acados": "comma-deps-acados (pip), acados_template ctypes interface",
               "loadavg_at_start": list(os.getloadavg()), "runs": []}
        if os.path.exists(out_path):
            with open(out_path) as f:
                out["runs"] = json.load(f).get("runs", [])
        for c in configs_for(N, wanted):
            r = run(N, c, st, a.steps)
            ts = r["time_stats_ms"]
            print(f"acados N={N:3d} {c:15s} mean {ts['mean']:.3f} median {ts['median']:.3f} "
                  f"max {ts['max']:.3f} ms  iters {np.mean(r['iterations']):.2f} "
                  f"(max {max(r['iterations'])}) status {sorted(set(r['status']))}  "
                  f"J0 {r['first']['objective']:.10f} (get_cost {r['first']['acados_get_cost']:.10f})"
                  f"  closest {min(r['closest']):.7f}, active in {r['active_updates']}/{a.steps}, multiplier in "
                  f"{r['multiplier_updates']}",
                  flush=True)
            out["runs"] = [x for x in out["runs"] if x["label"] != c] + [r]
            with open(out_path, "w") as f:
                json.dump(out, f)


if __name__ == "__main__":
    main()
