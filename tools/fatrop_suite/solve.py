#!/usr/bin/env python3
"""Solve FATROP's 30-problem OCP suite with FATROP and IPOPT through CasADi 3.8.2.

  /tmp/casadi-venv/bin/python tools/fatrop_suite/solve.py                 # all 30, both solvers
  .../solve.py --problems pendulum,cart-pole-swing-up --solvers fatrop    # a subset (merged)
  .../solve.py --repeats 3 --no-jit --no-save                             # quick look

Writes reference.json (per problem and solver: status, iterations, objective, median solve time,
max constraint violation, next to FATROP's published exact-Hessian numbers) and, from the FATROP
solves, solutions/<name>.json (x_k and u_k per stage). See README.md.
"""
import argparse
import datetime
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import bootstrap  # noqa: E402

bootstrap.ensure()

# One thread: the caller pins the process to one core (taskset -c 0).
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from problems import PROBLEMS, by_name  # noqa: E402
from published import published  # noqa: E402

TOL = 1e-8
SOLVERS = ("fatrop", "ipopt")


# ------------------------------------------------------------------------------------------------
# The NLP, declared stage by stage as FATROP's structure detection needs it.
# ------------------------------------------------------------------------------------------------
def build_nlp(p):
    """The NLP of problem p with variables (x_0, u_0, x_1, u_1, ..., x_N) and constraints ordered
    by stage: [x_{k+1} - F(x_k, u_k) = 0, then stage k's own rows], k = 0..N, where stage 0's own
    rows are x_0 - initial = 0 and its extra inequalities, stage N's are its extra inequalities
    and the terminal equalities. Control bounds are simple bounds (lbx/ubx)."""
    N, nx, nu = p.N, p.NX, p.NU
    X = [ca.SX.sym(f"x{k}", nx) for k in range(N + 1)]
    U = [ca.SX.sym(f"u{k}", nu) for k in range(N)]
    w, lbx, ubx, x0 = [], [], [], []
    g, lbg, ubg, eq = [], [], [], []
    n_ineq = []          # extra inequality rows per stage
    J = 0

    def row(expr, lo, hi):
        g.append(expr)
        lbg.append(lo)
        ubg.append(hi)
        eq.append(lo == hi)

    for k in range(N + 1):
        xk = [X[k][i] for i in range(nx)]
        uk = [U[k][j] for j in range(nu)] if k < N else None
        w.append(X[k])
        lbx += [-math.inf] * nx
        ubx += [math.inf] * nx
        x0 += list(p.initial_state(k))
        if k < N:
            w.append(U[k])
            lbx += p.lower_control()
            ubx += p.upper_control()
            x0 += list(p.initial_control(k))
        J += p.cost(xk, uk, k)
        if k < N:
            for i, fi in enumerate(p.dynamics(xk, uk, k)):
                row(X[k + 1][i] - fi, 0.0, 0.0)
        if k == 0:
            for i, xi in enumerate(p.initial()):
                row(X[0][i] - xi, 0.0, 0.0)
        rows = p.inequalities(xk, uk, k)
        n_ineq.append(len(rows))
        for lo, e, hi in rows:
            row(e, lo, hi)
        if k == N:
            t = p.target()
            for i in range(p.terminal_equalities):
                row(X[N][i] - t[i], 0.0, 0.0)
    assert len(x0) == len(lbx) == (N + 1) * nx + N * nu
    return {"nlp": {"x": ca.vertcat(*w), "f": J, "g": ca.vertcat(*g)},
            "x0": x0, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg, "equality": eq,
            "n_ineq": n_ineq}


def split_solution(p, wopt):
    """(x, u): lists of per-stage lists from the stacked primal vector."""
    xs, us, o = [], [], 0
    for k in range(p.N + 1):
        xs.append([float(v) for v in wopt[o:o + p.NX]])
        o += p.NX
        if k < p.N:
            us.append([float(v) for v in wopt[o:o + p.NU]])
            o += p.NU
    return xs, us


# ------------------------------------------------------------------------------------------------
# Solver options
# ------------------------------------------------------------------------------------------------
def jit_options(cache_dir, name):
    """JIT through gcc -O3 with a fixed source name (CasADi's default name has a random suffix
    that ends up in the symbols, which would defeat the object cache of jit_cc.py)."""
    cc = os.path.join(HERE, "jit_cc.py")
    os.environ["FATROP_SUITE_JIT_CACHE"] = cache_dir
    return {"jit": True, "compiler": "shell", "jit_name": name, "jit_temp_suffix": False,
            "jit_options": {"compiler": cc, "linker": "gcc", "flags": ["-O3"], "verbose": False}}


def solver_options(kind, p, built, jit, cache_dir, verbose):
    common = {"print_time": False, "record_time": True}
    if jit:
        common.update(jit_options(cache_dir, f"jit_{kind}_{p.name.replace('-', '_')}"))
    if kind == "fatrop":
        return dict(common, **{
            "structure_detection": "auto",
            "equality": built["equality"],
            "expand": True,
            "fatrop": {"tolerance": TOL, "constr_viol_tol": TOL, "compl_inf_tol": TOL,
                       "tol_acceptable": TOL, "max_iter": p.max_iter,
                       "print_level": 5 if verbose else 0},
        })
    if kind == "ipopt":
        return dict(common, **{
            "ipopt": {"tol": TOL, "constr_viol_tol": TOL, "compl_inf_tol": TOL,
                      "acceptable_tol": TOL, "acceptable_constr_viol_tol": TOL,
                      "acceptable_compl_inf_tol": TOL, "max_iter": p.max_iter,
                      "hessian_approximation": "exact",
                      "print_level": 5 if verbose else 0, "sb": "yes"},
        })
    raise ValueError(kind)


# ------------------------------------------------------------------------------------------------
# One problem, one solver
# ------------------------------------------------------------------------------------------------
def max_violation(built, g_fun, wopt):
    w = np.asarray(wopt).ravel()
    g = np.asarray(g_fun(w)).ravel()
    lbg, ubg = np.array(built["lbg"]), np.array(built["ubg"])
    lbx, ubx = np.array(built["lbx"]), np.array(built["ubx"])
    v = 0.0
    if g.size:
        v = max(v, float(np.max(np.maximum(lbg - g, g - ubg))))
    return max(v, float(np.max(np.maximum(lbx - w, w - ubx))))


def solve_one(p, kind, repeats=7, jit=True, cache_dir=None, verbose=False):
    """Build, warm up once, then time `repeats` solves (median). Returns (result, (x, u))."""
    built = build_nlp(p)
    t0 = time.perf_counter()
    solver = ca.nlpsol(f"{kind}_{p.name.replace('-', '_')}", kind, built["nlp"],
                       solver_options(kind, p, built, jit, cache_dir, verbose))
    build_s = time.perf_counter() - t0
    args = {k: ca.DM(built[k]) for k in ("x0", "lbx", "ubx", "lbg", "ubg")}
    f_fun = ca.Function("f", [built["nlp"]["x"]], [built["nlp"]["f"]])
    g_fun = ca.Function("g", [built["nlp"]["x"]], [built["nlp"]["g"]])

    times, iters, res, stats = [], set(), None, None
    for r in range(repeats + 1):
        t = time.perf_counter()
        res = solver(**args)
        dt = time.perf_counter() - t
        stats = solver.stats()
        iters.add(int(stats["iter_count"]))
        if r > 0:                                  # r = 0 is the warm-up
            times.append(1e3 * dt)
        if not stats["success"]:
            break                                  # like FATROP's benchmark: report the failure
    wopt = np.asarray(res["x"]).ravel()
    result = {
        "status": "Converged" if stats["success"] else str(stats["return_status"]),
        "return_status": str(stats["return_status"]),
        "success": bool(stats["success"]),
        "iterations": int(stats["iter_count"]),
        "objective": float(f_fun(wopt)),
        "time_ms": statistics.median(times) if times else float("nan"),
        "time_ms_min": min(times) if times else float("nan"),
        "time_ms_samples": [round(t, 4) for t in times],
        "solver_ms": 1e3 * _solver_seconds(kind, stats),
        "eval_ms": 1e3 * sum(v for key, v in stats.items() if key.startswith("t_wall_nlp_")),
        "max_violation": max_violation(built, g_fun, wopt),
        "build_s": round(build_s, 2),
    }
    if len(iters) > 1:
        result["iterations_varied"] = sorted(iters)
    if kind == "fatrop":
        result["structure"] = {"N": int(stats["N"]), "nx": list(map(int, stats["nx"])),
                               "nu": list(map(int, stats["nu"])), "ng": list(map(int, stats["ng"]))}
    return result, split_solution(p, wopt), built


def _solver_seconds(kind, stats):
    """The solver's own total time of the last solve (FATROP's timer; CasADi's for IPOPT)."""
    if kind == "fatrop":
        return float(stats.get("fatrop", {}).get("time_total", float("nan")))
    return float(stats.get("t_wall_total", float("nan")))


def problem_row(p, built):
    return {"nx": p.NX, "nu": p.NU, "stages": p.STAGES, "horizon": p.N,
            "terminal_equalities": p.terminal_equalities,
            "extra_inequalities_per_stage": sorted(set(built["n_ineq"])) if built else None,
            "extra_inequality_rows": sum(built["n_ineq"]) if built else None,
            "max_iter": p.max_iter, "description": type(p).__doc__,
            "published_fatrop_exact": published(p.name)}


def check_structure(p, structure):
    """FATROP's detected stage structure must be the intended one."""
    N = p.N
    want_nx = [p.NX] * (N + 1)
    want_nu = [p.NU] * N + [0]
    ok = structure["N"] == N and structure["nx"] == want_nx and structure["nu"] == want_nu
    return ok


# ------------------------------------------------------------------------------------------------
# Driver
# ------------------------------------------------------------------------------------------------
def environment():
    def gcc_version():
        try:
            return subprocess.run(["gcc", "--version"], capture_output=True,
                                  text=True).stdout.splitlines()[0]
        except (OSError, IndexError):
            return None
    try:
        affinity = sorted(os.sched_getaffinity(0))
    except AttributeError:
        affinity = None
    return {"casadi": ca.__version__, "numpy": np.__version__, "python": platform.python_version(),
            "gcc": gcc_version(), "machine": platform.machine(), "processor": _cpu_name(),
            "cpu_affinity": affinity, "nproc": os.cpu_count(), "nice": os.nice(0),
            "sched_policy": _sched_policy(),
            "loadavg_at_start": [round(v, 2) for v in os.getloadavg()],
            "date": datetime.datetime.now().isoformat(timespec="seconds")}


def _sched_policy():
    names = {getattr(os, n): n for n in ("SCHED_OTHER", "SCHED_FIFO", "SCHED_RR", "SCHED_BATCH",
                                         "SCHED_IDLE") if hasattr(os, n)}
    try:
        pol = os.sched_getscheduler(0)
        return f"{names.get(pol, pol)} priority {os.sched_getparam(0).sched_priority}"
    except (AttributeError, OSError):
        return None


def _cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def run(names=None, solvers=SOLVERS, repeats=7, jit=True, cache_dir="/tmp/fatrop_suite_jit_cache",
        verbose=False, solutions_dir=None, log=print):
    """Solve the named problems (default all 30) with the given solvers; returns the reference dict
    ({"meta": ..., "problems": {name: {..., "fatrop": {...}, "ipopt": {...}}}})."""
    probs = [by_name(n) for n in names] if names else PROBLEMS
    scratch = tempfile.mkdtemp(prefix="fatrop_suite_")     # CasADi's JIT writes sources to cwd
    cwd = os.getcwd()
    out = {"meta": {"environment": environment(), "repeats": repeats, "jit": jit,
                    "jit_flags": ["-O3"] if jit else None, "tolerance": TOL,
                    "time": "median over `repeats` solves after one warm-up, wall clock around "
                            "the CasADi solver call (in-process, includes CasADi's nlpsol overhead)",
                    "options": {k: _plain(solver_options(k, probs[0], {"equality": []}, False, "", False))
                                for k in solvers}},
           "problems": {}}
    if solutions_dir:
        os.makedirs(solutions_dir, exist_ok=True)
    try:
        os.chdir(scratch)
        for p in probs:
            entry, built = {}, None
            for kind in solvers:
                result, (xs, us), built = solve_one(p, kind, repeats, jit, cache_dir, verbose)
                if kind == "fatrop":
                    result["structure_ok"] = check_structure(p, result["structure"])
                    if solutions_dir:
                        with open(os.path.join(solutions_dir, p.name + ".json"), "w") as f:
                            json.dump({"problem": p.name, "solver": "fatrop (CasADi 3.8.2)",
                                       "status": result["status"],
                                       "iterations": result["iterations"],
                                       "objective": result["objective"],
                                       "max_violation": result["max_violation"],
                                       "x": xs, "u": us}, f)
                            f.write("\n")
                entry[kind] = result
                pub = published(p.name)
                rel = abs(result["objective"] - pub["objective"]) / max(1.0, abs(pub["objective"]))
                log(f"{p.name:34s} {kind:6s} {result['status']:10s} it={result['iterations']:4d} "
                    f"(pub {pub['iterations']:3d}) obj={result['objective']:.10f} "
                    f"(pub {pub['objective']:.9f}, d={rel:.1e}) t={result['time_ms']:.3f} ms "
                    f"viol={result['max_violation']:.1e} build={result['build_s']}s")
            out["problems"][p.name] = dict(problem_row(p, built), **entry)
    finally:
        os.chdir(cwd)
        shutil.rmtree(scratch, ignore_errors=True)
    out["meta"]["environment"]["loadavg_at_end"] = [round(v, 2) for v in os.getloadavg()]
    return out


def _plain(opts):
    """Solver options without the per-problem bits (for the record)."""
    o = {k: v for k, v in opts.items() if k not in ("equality",)}
    for sub in ("fatrop", "ipopt"):
        if sub in o:
            o[sub] = {k: v for k, v in o[sub].items() if k != "max_iter"}
            o[sub]["max_iter"] = "1000 (3000 for minimum-time-bicycle-obstacle)"
    return o


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--problems", help="comma-separated FATROP names (default: all 30)")
    ap.add_argument("--solvers", default=",".join(SOLVERS), help="fatrop,ipopt (default both)")
    ap.add_argument("--repeats", type=int, default=7, help="timed solves after one warm-up (7)")
    ap.add_argument("--no-jit", action="store_true", help="CasADi's virtual machine, no gcc")
    ap.add_argument("--jit-cache", default=os.environ.get("FATROP_SUITE_JIT_CACHE",
                                                          "/tmp/fatrop_suite_jit_cache"),
                    help="directory of cached JIT objects (default /tmp/fatrop_suite_jit_cache)")
    ap.add_argument("--out", default=os.path.join(HERE, "reference.json"),
                    help="results file (default: reference.json next to this script); a run on a "
                         "subset updates the entries it solved and keeps the others")
    ap.add_argument("--solutions", default=os.path.join(HERE, "solutions"),
                    help="directory for the FATROP trajectories (default: solutions/)")
    ap.add_argument("--no-save", action="store_true", help="print only; write nothing")
    ap.add_argument("--verbose", action="store_true", help="solver iteration logs")
    a = ap.parse_args()
    names = [n.strip() for n in a.problems.split(",")] if a.problems else None
    solvers = [s.strip() for s in a.solvers.split(",")]
    for s in solvers:
        if s not in SOLVERS:
            ap.error(f"unknown solver {s}")
    out = run(names, solvers, a.repeats, not a.no_jit, os.path.abspath(a.jit_cache), a.verbose,
              None if a.no_save else os.path.abspath(a.solutions))
    if a.no_save:
        return
    path = os.path.abspath(a.out)
    if (names or len(solvers) < len(SOLVERS)) and os.path.exists(path):
        with open(path) as f:
            old = json.load(f)
        for name, entry in out["problems"].items():
            old["problems"].setdefault(name, {}).update(entry)
        old["problems"] = {p.name: old["problems"][p.name] for p in PROBLEMS
                           if p.name in old["problems"]}
        old.setdefault("meta_partial_runs", []).append(
            {"problems": list(out["problems"]), "solvers": solvers, "meta": out["meta"]})
        out = old
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
