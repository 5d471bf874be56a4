#!/usr/bin/env python3
"""Is our solution a local minimum? IPOPT, started from it, must stay there.

  /tmp/casadi-venv/bin/python tools/fatrop_suite/confirm.py                      # the 11 problems
  .../confirm.py --problems minimum-time-race-car,minimum-time-quadrotor          # a subset
  .../confirm.py --no-run                        # reuse the solutions of the last run (--dir)

For each problem: run the built example target/release/examples/<name with _> with
OCP_PROBLEMS_SOLUTION=<dir>/<name>.json (the final x_0..x_N, u_0..u_{N-1} of our solver, see
problems/src/lib.rs), build the same NLP as solve.py (`solve.build_nlp`), and start IPOPT there:
exact Hessian, tol 1e-10 (and constr_viol_tol, compl_inf_tol), bound_push = bound_frac = 1e-12
(slack_bound_push/frac too) so that the first iterate is our point, mu_init 1e-9 (monotone), bound
multipliers initialised mu-based (z = mu / slack: the starting point is on the central path of
that mu; we pass no multipliers, so the equality multipliers are IPOPT's least-squares ones).

Verdict "confirmed local minimum" when all of:
  * IPOPT reports success (Solve_Succeeded),
  * |f_ipopt - f_ours| <= OBJ_RTOL * |f_ours|                (OBJ_RTOL = 1e-7),
  * max_i |w_ipopt,i - w_ours,i| <= MOVE_TOL                 (MOVE_TOL = 1e-3, absolute, over
    every state and control; they are O(0.1-1)),
  * our point is feasible in the NLP: max violation <= 1e-8.
Otherwise "not confirmed" with the reason. IPOPT finds stationary points; that it does not leave
ours, from a start with a tiny barrier and inertia-corrected (descent) steps, is the evidence of
a local minimum asked for by the acceptance rule in problems/tests/suite.rs.

Why these thresholds: our solver (like FATROP) stops at tolerance 1e-8 with a barrier parameter
mu of about 1e-9, IPOPT here at mu ~ 1e-11. Every bound and inequality then contributes about
mu to the objective gap, so the two objectives differ by a few 1e-7 absolute (hundreds of
bounds): hence 1e-7 relative, not tighter. A bound that is active with a zero multiplier
(degenerate) sits sqrt(mu / curvature) inside it, e.g. 6e-4 for minimum-time-race-car's last
acceleration (curvature 0.01), and moves by that much as mu -> 0: hence 1e-3, not 1e-4.

Also reported, not part of the verdict: `held_move`, the largest change when IPOPT starts from
ours with the barrier held at HOLD_MU = 1e-9 (mu_init = mu_target = 1e-9, tol 1e-8), i.e. whether
our point is (nearly) on the central path of IPOPT's barrier problem at our own barrier level.

Prints a table (ours, IPOPT from ours, iterations, largest move, published, FATROP 1.1.8 from
reference.json, and where ours stands) and writes confirmed.json next to this script.
"""
import argparse
import datetime
import json
import math
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)

import bootstrap  # noqa: E402

bootstrap.ensure()

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

import solve  # noqa: E402
from problems import by_name  # noqa: E402
from published import published  # noqa: E402

DEFAULT = [
    "minimum-time-transfer", "minimum-time-unicycle", "minimum-time-powered-ascent",
    "minimum-time-moon-lander", "minimum-time-moon-lander-obstacle", "minimum-time-quadrotor",
    "minimum-time-quadrotor-obstacle", "minimum-time-tethered-payload",
    "minimum-time-bicycle-obstacle", "minimum-time-quadrotor-hourglass", "minimum-time-race-car",
]
OBJ_RTOL = 1e-7          # IPOPT's objective vs ours
MOVE_TOL = 1e-3          # largest absolute change of any variable
HOLD_MU = 1e-9           # the barrier level of the held diagnostic run
FEAS_TOL = 1e-8          # our point's violation in the CasADi NLP
EQUAL_RTOL = 1e-6        # "equal" to the published / FATROP objective (the tests' tolerance)
LINE = re.compile(r"problem=(\S+)\s+status=(\S+)\s+iterations=(\d+)\s+objective=(\S+)")

IPOPT = {
    "hessian_approximation": "exact",
    "tol": 1e-10, "constr_viol_tol": 1e-10, "compl_inf_tol": 1e-10, "dual_inf_tol": 1e-10,
    "acceptable_iter": 0,                       # no "acceptable" exit: converge to tol or fail
    "bound_push": 1e-12, "bound_frac": 1e-12,
    "slack_bound_push": 1e-12, "slack_bound_frac": 1e-12,
    "mu_strategy": "monotone", "mu_init": 1e-9,
    "bound_mult_init_method": "mu-based",
    "max_iter": 3000, "print_level": 0, "sb": "yes",
}
HELD = dict(IPOPT, mu_init=HOLD_MU, mu_target=HOLD_MU, tol=1e-8, constr_viol_tol=1e-8,
            compl_inf_tol=1e-8, dual_inf_tol=1e-8)


def run_example(name, path, examples_dir, timeout):
    exe = os.path.join(examples_dir, name.replace("-", "_"))
    if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
        raise RuntimeError(f"{exe} not built (cargo build --release -p ocp-problems --examples)")
    if os.path.exists(path):
        os.remove(path)
    env = dict(os.environ, OCP_PROBLEMS_SOLUTION=path)
    proc = subprocess.run([exe], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=timeout)
    m = None
    for line in proc.stdout.splitlines():
        m = LINE.search(line) or m
    status = m.group(2) if m else f"no result line (exit {proc.returncode})"
    if not os.path.exists(path):
        raise RuntimeError(f"{name}: no solution written ({status}); {proc.stderr.strip()[-200:]}")
    return status, int(m.group(3)) if m else None


def load_solution(p, path):
    with open(path) as f:
        sol = json.load(f)
    assert sol["problem"] == p.name, (sol["problem"], p.name)
    x, u = sol["x"], sol["u"]
    assert len(x) == p.N + 1 and len(u) == p.N, (len(x), len(u))
    assert all(len(xk) == p.NX for xk in x) and all(len(uk) == p.NU for uk in u)
    w = []
    for k in range(p.N + 1):
        w += x[k]
        if k < p.N:
            w += u[k]
    return sol, np.array(w, dtype=float)


def relation(ours, value):
    """Where our objective stands relative to `value`: equal (to EQUAL_RTOL), lower, higher."""
    if value is None or not math.isfinite(value):
        return "n/a"
    if abs(ours - value) <= EQUAL_RTOL * abs(value):
        return "equal"
    return "lower" if ours < value else "higher"


def confirm(p, sol_path, run, examples_dir, timeout):
    status, iterations = (run_example(p.name, sol_path, examples_dir, timeout) if run
                          else (None, None))
    sol, w0 = load_solution(p, sol_path)
    built = solve.build_nlp(p)
    nlp = built["nlp"]
    f_fun = ca.Function("f", [nlp["x"]], [nlp["f"]])
    g_fun = ca.Function("g", [nlp["x"]], [nlp["g"]])
    f_ours = float(f_fun(w0))
    viol_ours = solve.max_violation(built, g_fun, w0)

    bounds = {k: ca.DM(built[k]) for k in ("lbx", "ubx", "lbg", "ubg")}

    def ipopt(opts):
        solver = ca.nlpsol(f"confirm_{p.name.replace('-', '_')}", "ipopt", nlp,
                           {"print_time": False, "ipopt": opts})
        res = solver(x0=ca.DM(w0), **bounds)
        return solver.stats(), np.asarray(res["x"]).ravel()

    st, w1 = ipopt(IPOPT)
    f_ipopt = float(f_fun(w1))
    move = np.abs(w1 - w0)
    i_move = int(np.argmax(move))
    stage, off = divmod(i_move, p.NX + p.NU)
    where = f"x_{stage}[{off}]" if off < p.NX else f"u_{stage}[{off - p.NX}]"
    st_held, w_held = ipopt(HELD)
    held_move = float(np.max(np.abs(w_held - w0)))

    reasons = []
    if not st["success"]:
        reasons.append(f"IPOPT {st['return_status']}")
    if abs(f_ipopt - f_ours) > OBJ_RTOL * abs(f_ours):
        reasons.append(f"objective moved {abs(f_ipopt - f_ours) / abs(f_ours):.1e} rel")
    if move[i_move] > MOVE_TOL:
        reasons.append(f"moved {move[i_move]:.1e} at {where}")
    if viol_ours > FEAS_TOL:
        reasons.append(f"our point violates {viol_ours:.1e}")
    if abs(sol["objective"] - f_ours) > 1e-9 * max(1.0, abs(f_ours)):
        reasons.append(f"reported objective {sol['objective']!r} is not the NLP's {f_ours!r}")

    ref = {}
    try:
        with open(os.path.join(HERE, "reference.json")) as f:
            ref = json.load(f)["problems"].get(p.name, {})
    except OSError:
        pass
    pub = published(p.name)["objective"]
    fatrop = ref.get("fatrop", {}).get("objective")
    return {
        "rust_status": status, "rust_iterations": iterations,
        "objective_ours": sol["objective"],
        "objective_ours_casadi": f_ours,
        "max_violation_ours": viol_ours,
        "ipopt_status": st["return_status"], "ipopt_success": bool(st["success"]),
        "ipopt_iterations": int(st["iter_count"]),
        "objective_ipopt": f_ipopt,
        "objective_rel_change": abs(f_ipopt - f_ours) / abs(f_ours),
        "max_move": float(move[i_move]), "max_move_at": where,
        "held_mu": HOLD_MU, "held_status": st_held["return_status"],
        "held_iterations": int(st_held["iter_count"]), "held_move": held_move,
        "verdict": "confirmed local minimum" if not reasons else "not confirmed",
        "reasons": reasons,
        "published": pub, "vs_published": relation(f_ours, pub),
        "fatrop_1_1_8": fatrop, "vs_fatrop_1_1_8": relation(f_ours, fatrop),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--problems", help="comma-separated FATROP names (default: the 11 "
                                       "minimum-time problems)")
    ap.add_argument("--examples-dir", default=os.path.join(ROOT, "target", "release", "examples"))
    ap.add_argument("--dir", default="/tmp/fatrop_suite_confirm",
                    help="where the examples write their solutions (default /tmp/fatrop_suite_confirm)")
    ap.add_argument("--no-run", action="store_true", help="use the solutions already in --dir")
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--out", default=os.path.join(HERE, "confirmed.json"))
    ap.add_argument("--no-save", action="store_true")
    a = ap.parse_args()
    names = [n.strip() for n in a.problems.split(",")] if a.problems else DEFAULT
    os.makedirs(a.dir, exist_ok=True)

    results = {}
    hdr = (f"{'problem':34s} {'ours':>16s} {'IPOPT from ours':>16s} {'it':>4s} {'max move':>8s} "
           f"{'held':>7s} "
           f"{'published':>12s} {'':6s} {'FATROP 1.1.8':>16s} {'':6s} verdict")
    print(hdr)
    print("-" * len(hdr))
    for name in names:
        p = by_name(name)
        r = confirm(p, os.path.join(a.dir, p.name + ".json"), not a.no_run, a.examples_dir,
                    a.timeout)
        results[p.name] = r
        fat = r["fatrop_1_1_8"]
        print(f"{p.name:34s} {r['objective_ours']:16.12f} {r['objective_ipopt']:16.12f} "
              f"{r['ipopt_iterations']:4d} {r['max_move']:8.1e} {r['held_move']:7.1e} "
              f"{r['published']:12.9f} "
              f"{r['vs_published']:6s} {fat if fat is not None else float('nan'):16.12f} "
              f"{r['vs_fatrop_1_1_8']:6s} {r['verdict']}"
              + (f" ({'; '.join(r['reasons'])})" if r["reasons"] else ""), flush=True)
    print(f"\nconfirmed: IPOPT success, |f_ipopt - f_ours| <= {OBJ_RTOL:g} |f_ours|, every "
          f"variable within {MOVE_TOL:g}, our violation <= {FEAS_TOL:g}; 'equal' = within "
          f"{EQUAL_RTOL:g} relative; 'held' = largest change with IPOPT's barrier held at "
          f"{HOLD_MU:g} (not part of the verdict)")
    if a.no_save:
        return
    out = {"meta": {"date": datetime.datetime.now().isoformat(timespec="seconds"),
                    "casadi": ca.__version__, "ipopt_options": IPOPT,
                    "ipopt_options_held": HELD,
                    "thresholds": {"objective_rtol": OBJ_RTOL, "max_move_abs": MOVE_TOL,
                                   "our_violation": FEAS_TOL, "equal_rtol": EQUAL_RTOL},
                    "what": "IPOPT started from our solution (x, u of the Rust example, "
                            "OCP_PROBLEMS_SOLUTION); see confirm.py"},
           "problems": results}
    if a.problems and os.path.exists(a.out):
        with open(a.out) as f:
            old = json.load(f)
        old["problems"].update(results)
        old["meta"] = out["meta"]
        out = old
    with open(a.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
