#!/usr/bin/env python3
"""Side-by-side comparison of our Rust solvers with FATROP and IPOPT on FATROP's 30-problem suite.

  python3 tools/fatrop_suite/compare.py                 # reference.json + the built Rust examples
  python3 tools/fatrop_suite/compare.py --rerun         # re-solve the peers first (CasADi venv)
  python3 tools/fatrop_suite/compare.py --cargo         # `cargo run --release --example ...`

The Rust side is one example binary per problem, named after the problem with '_' for '-'
(cart-pole-swing-up -> target/release/examples/cart_pole_swing_up), printing one line
  problem=<name> status=<Converged|...> iterations=<n> objective=<%.12e> time_ms=<ms> violation=<v>
Examples that are not built are skipped (and the verdict then fails: it needs all 30).

Verdict (exit code 0 only if every goal holds):
  * geometric mean over the 30 problems of time(ours) / time(FATROP) <= 0.5,
  * the largest of those ratios <= 1.0,
  * iterations(ours) <= 1.5 x iterations(FATROP) on every problem,
  * all 30 problems ran and converged.
Objective agreement (relative difference to FATROP's objective) is printed for every problem; it
is a goal only with --strict-objective (some minimum-time problems have many local minima).
FATROP's numbers are the CasADi 3.8.2 FATROP solves of reference.json, measured on this machine.
"""
import argparse
import json
import math
import os
import re
import shlex
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
LINE = re.compile(r"problem=(\S+)\s+status=(\S+)\s+iterations=(\d+)\s+objective=(\S+)\s+"
                  r"time_ms=(\S+)\s+violation=(\S+)")
GOAL_GEOMEAN, GOAL_MAX, GOAL_ITERS = 0.5, 1.0, 1.5


def example_name(problem):
    return problem.replace("-", "_")


def run_rust(problem, args):
    """Run our example for `problem`; returns (dict or None, note)."""
    name = example_name(problem)
    if args.cargo:
        cmd = ["cargo", "run", "--release", "--quiet", "--example", name]
    else:
        exe = os.path.join(args.examples_dir, name)
        if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
            return None, "not built"
        cmd = [exe]
    cmd = shlex.split(args.prefix) + cmd if args.prefix else cmd
    try:
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=args.timeout)
    except subprocess.TimeoutExpired:
        return None, f"timeout after {args.timeout}s"
    except OSError as e:
        return None, str(e)
    found = None
    for line in proc.stdout.splitlines():
        m = LINE.search(line)
        if m and m.group(1) == problem:
            found = m
    if not found:
        tail = (proc.stderr.strip().splitlines() or [""])[-1][:120]
        return None, f"no result line (exit {proc.returncode}) {tail}"
    return {"status": found.group(2), "iterations": int(found.group(3)),
            "objective": float(found.group(4)), "time_ms": float(found.group(5)),
            "max_violation": float(found.group(6))}, ""


def load_reference(args):
    if not args.rerun:
        with open(args.reference) as f:
            return json.load(f)
    out_path = args.reference if args.save else "/tmp/fatrop_suite_rerun.json"
    cmd = [sys.executable, os.path.join(HERE, "solve.py"), "--repeats", str(args.repeats),
           "--out", out_path]
    if not args.save:
        cmd += ["--solutions", "/tmp/fatrop_suite_rerun_solutions"]
    if args.problems:
        cmd += ["--problems", args.problems]
    # solve.py re-executes itself in the CasADi venv if needed; it prints one line per solve.
    print("re-solving the peers:", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True)
    with open(out_path) as f:
        return json.load(f)


def fmt_it_t(r):
    if not r:
        return f"{'-':>5s} {'-':>9s}"
    flag = "" if r.get("status") == "Converged" else "!"
    return f"{r['iterations']:>4d}{flag or ' '} {r['time_ms']:9.3f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--reference", default=os.path.join(HERE, "reference.json"))
    ap.add_argument("--rerun", action="store_true", help="re-solve FATROP and IPOPT (solve.py)")
    ap.add_argument("--save", action="store_true", help="with --rerun: overwrite reference.json")
    ap.add_argument("--repeats", type=int, default=7, help="with --rerun: timed solves (7)")
    ap.add_argument("--cargo", action="store_true",
                    help="run `cargo run --release --example <name>` instead of the built binaries")
    ap.add_argument("--examples-dir", default=os.path.join(ROOT, "target", "release", "examples"))
    ap.add_argument("--prefix", default="", help="command prefix for the Rust runs, e.g. 'taskset -c 0'")
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--problems", help="comma-separated subset (the verdict then needs only these)")
    ap.add_argument("--obj-tol", type=float, default=1e-6, help="relative objective agreement (1e-6)")
    ap.add_argument("--strict-objective", action="store_true",
                    help="make objective agreement with FATROP a goal")
    ap.add_argument("--json", help="also write the comparison to this file")
    a = ap.parse_args()

    ref = load_reference(a)
    problems = list(ref["problems"])
    if a.problems:
        want = [n.strip().replace("_", "-") for n in a.problems.split(",")]
        problems = [n for n in problems if n in want]

    head = (f"{'problem':34s} | {'ours it':>5s} {'ms':>9s} | {'FATROP':>5s} {'ms':>9s} | "
            f"{'IPOPT':>5s} {'ms':>9s} | {'t/FATROP':>8s} {'it/FATROP':>9s} | {'obj rel.diff':>12s}")
    print(head)
    print("-" * len(head))
    ratios, it_ok, notes, rows = [], True, [], {}
    missing, failed, obj_bad = [], [], []
    for name in problems:
        e = ref["problems"][name]
        fat, ipo = e.get("fatrop"), e.get("ipopt")
        ours, note = run_rust(name, a)
        tr = itr = rel = None
        if ours and fat:
            tr = ours["time_ms"] / fat["time_ms"]
            itr = ours["iterations"] / max(1, fat["iterations"])
            rel = abs(ours["objective"] - fat["objective"]) / max(1.0, abs(fat["objective"]))
            ratios.append(tr)
            if ours["iterations"] > GOAL_ITERS * fat["iterations"]:
                it_ok = False
            if ours["status"] != "Converged":
                failed.append(name)
            if rel > a.obj_tol:
                obj_bad.append(name)
        else:
            missing.append(name)
            notes.append(f"{name}: ours skipped ({note})")
        rows[name] = {"ours": ours, "note": note, "time_ratio": tr, "iteration_ratio": itr,
                      "objective_rel_diff": rel}
        print(f"{name:34s} | {fmt_it_t(ours)} | {fmt_it_t(fat)} | {fmt_it_t(ipo)} | "
              f"{(f'{tr:8.3f}' if tr is not None else '-'):>8} "
              f"{(f'{itr:9.2f}' if itr is not None else '-'):>9} | "
              f"{(f'{rel:12.2e}' if rel is not None else '-'):>12}"
              f"{' *' if rel is not None and rel > a.obj_tol else ''}")
    for n in notes:
        print(n)

    n = len(problems)
    geo = math.exp(sum(math.log(r) for r in ratios) / len(ratios)) if ratios else float("nan")
    mx = max(ratios) if ratios else float("nan")
    goals = {
        f"all {n} ran and converged": not missing and not failed,
        f"geomean time ratio <= {GOAL_GEOMEAN}": bool(ratios) and geo <= GOAL_GEOMEAN,
        f"max time ratio <= {GOAL_MAX}": bool(ratios) and mx <= GOAL_MAX,
        f"iterations <= {GOAL_ITERS} x FATROP everywhere": bool(ratios) and it_ok,
    }
    if a.strict_objective:
        goals[f"objective within {a.obj_tol:g} of FATROP everywhere"] = bool(ratios) and not obj_bad
    print()
    print(f"ran {len(ratios)}/{n}; missing: {len(missing)}; not converged: {failed or 'none'}; "
          f"objective differs > {a.obj_tol:g} (*): {obj_bad or 'none'}")
    print(f"VERDICT: geomean(ours/FATROP time) = {geo:.3f} (goal <= {GOAL_GEOMEAN}), "
          f"max = {mx:.3f} (goal <= {GOAL_MAX}), iterations within {GOAL_ITERS}x: "
          f"{'yes' if it_ok and ratios else 'no'} -> "
          f"{'PASS' if all(goals.values()) else 'FAIL'}")
    for g, ok in goals.items():
        print(f"  [{'x' if ok else ' '}] {g}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"rows": rows, "geomean_time_ratio": geo, "max_time_ratio": mx,
                       "goals": goals}, f, indent=1)
    return 0 if all(goals.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
