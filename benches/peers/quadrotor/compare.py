#!/usr/bin/env python3
"""The table and the verdict of the quadrotor benchmark: acados (quadrotor.py) against the
project's ocp! solver (rust/), per (N, mode).

Reads results/acados_<tag>_n<N>.json and results/ocp_<tag>_n<N>_<backend>.json for each tag
(default: every tag found) and prints

  1. the main table: the mean and the median time per closed-loop update of ours
     (QpBackend::Auto, which backend it chose) and of the fastest converged acados
     configuration (each the median over the passes; "converged": no failed update, except at
     the iteration limit in an update where ours ends at it too or converges, since from the
     cold start acados ends the first full-SQP update there), the ratio of the means, the first objectives of both and their relative
     difference, the first update's controls' largest difference, and in how many updates the
     sphere's row is active on either side;
  2. every configuration's mean and median per pass (ours: Auto, Riccati, Dense; acados: the
     HPIPM configurations), with the iterations per update and the failed updates;
  3. the first objectives and controls of every configuration against ours (Auto), acados'
     get_cost(), and the closed loops' largest difference;
  4. the sphere's row: per configuration the closest distance of the predicted states to the
     sphere's centre over the updates, the updates in which the row is active (closest
     distance = r to 1e-5), those in which its multiplier is above 1e-4 (the row active in the
     QP: a real-time iteration's states meet the row's linearisation, which under-estimates the
     convex |p - o|^2, so their distance stays above r), the largest multiplier, and the
     plant's closest distance;
  5. the verdict: ours (Auto) / fastest converged acados <= LIMIT (0.5, the goal) for every
     (N, mode), on the mean time per update; the first objectives within 1e-8 relative and the
     first controls within 1e-5 of every converged acados configuration's; the row active in
     some update on both sides (full SQP: by the distance; RTI: by the multiplier); no failed
     update on either side. Exit status 0 only if all of it holds.

Usage: python3 compare.py [--tags run1,run2] [--limit 0.5] [--json results/summary.json]
"""
import argparse
import glob
import json
import os
import re
import statistics

HERE = os.path.dirname(os.path.abspath(__file__))
RES = os.path.join(HERE, "results")
ACADOS = {"sqp": ["sqp_hpipm", "sqp_hpipm_pc", "sqp_hpipm_pcb", "sqp_hpipm_ls", "sqp_hpipm_pc_ls",
                  "sqp_hpipm_fc"],
          "rti": ["rti_hpipm", "rti_hpipm_pc", "rti_hpipm_pcb", "rti_hpipm_fc"]}
BACKENDS = ["auto", "riccati", "dense"]
J0_TOL = 1e-8
U0_TOL = 1e-5
RO = 0.6
ACTIVE_TOL = 1e-5
MULTIPLIER_ON = 1e-4


def load(tag):
    """{(N, config): run} for one pass; config = an acados label or 'ocp_<backend>_<mode>'."""
    runs = {}
    for p in glob.glob(os.path.join(RES, f"acados_{tag}_n*.json")):
        with open(p) as f:
            for r in json.load(f)["runs"]:
                runs[(r["N"], r["label"])] = r
    for p in glob.glob(os.path.join(RES, f"ocp_{tag}_n*_*.json")):
        with open(p) as f:
            for r in json.load(f)["runs"]:
                runs[(r["N"], f"ocp_{r['backend']}_{r['mode']}")] = r
    return runs


def maxdiff(a, b):
    return max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb))


def failed(r):
    """The updates that failed: acados status != 0, ours not Converged / RealTimeIteration."""
    return [k for k, s in enumerate(r["status"]) if s not in (0, "Converged", "RealTimeIteration")]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tags", default=None)
    ap.add_argument("--limit", type=float, default=0.5)
    ap.add_argument("--json", default=os.path.join(RES, "summary.json"))
    a = ap.parse_args()
    if a.tags:
        tags = a.tags.split(",")
    else:
        tags = sorted({re.match(r"acados_(.*)_n\d+\.json", os.path.basename(p)).group(1)
                       for p in glob.glob(os.path.join(RES, "acados_*_n*.json"))})
    passes = {t: load(t) for t in tags}
    passes = {t: r for t, r in passes.items() if r}
    if not passes:
        print(f"no results for tags {tags} in {RES}")
        return 2
    tags = list(passes)
    sizes = sorted({N for r in passes.values() for (N, _) in r})

    def med(N, cfg, key="mean"):
        v = [p[(N, cfg)]["time_stats_ms"][key] for p in passes.values() if (N, cfg) in p]
        return statistics.median(v) if v else float("nan")

    def one(N, cfg):
        """The record of the first pass that has it (objectives and trajectories do not depend
        on the pass)."""
        for p in passes.values():
            if (N, cfg) in p:
                return p[(N, cfg)]
        return None

    def converged(N, cfg, mode):
        """No failed update, except at the iteration limit where ours (Auto) also ended at
        it or converged (in the same pass): there acados' time is that of all its iterations,
        no more than it would need to converge."""
        ours = f"ocp_auto_{mode}"

        def excused(p, k):
            o = p.get((N, ours))
            return (p[(N, cfg)]["status"][k] in (2, "IterationLimit") and o is not None
                    and k < len(o["status"])
                    and o["status"][k] in ("IterationLimit", "Converged"))

        return all(excused(p, k) for p in passes.values() if (N, cfg) in p
                   for k in failed(p[(N, cfg)]))

    def active(r, mode):
        return r["active_updates"] if mode == "sqp" else r["multiplier_updates"]

    print(f"quadrotor: passes {', '.join(tags)}; times per closed-loop update [ms], each the median"
          f" over the passes; acados time_tot, ours Instant; the ratio is of the means")
    rows, bad = [], []
    h = (f"{'N':>3} {'mode':<4}| {'ours mean':>9} {'median':>7} {'backend':<7}| {'acados mean':>11}"
         f" {'median':>7} {'best cfg':<15}| {'ratio':>5} | {'J0 ours':>16} {'J0 acados':>16}"
         f" {'rel':>7} | {'du0':>7} | {'active':>11}")
    print("\n=== ours (QpBackend::Auto) against the fastest converged acados configuration ===")
    print(h)
    print("-" * len(h))
    for N in sizes:
        for mode in ("sqp", "rti"):
            o = one(N, f"ocp_auto_{mode}")
            acs = [c for c in ACADOS[mode] if one(N, c) is not None]
            if o is None or not acs:
                continue
            good = [c for c in acs if converged(N, c, mode)]
            best = min(good or acs, key=lambda c: med(N, c))
            mark = "" if good else " (!)"
            b = one(N, best)
            to, ta = med(N, f"ocp_auto_{mode}"), med(N, best)
            jo, ja = o["first"]["objective"], b["first"]["objective"]
            du = maxdiff(o["first"]["controls"], b["first"]["controls"])
            row = {"N": N, "mode": mode, "ours": to, "ours_median": med(N, f"ocp_auto_{mode}", "median"),
                   "auto": o["auto_resolves_to"], "acados": ta, "acados_median": med(N, best, "median"),
                   "acados_cfg": best, "acados_converged": bool(good), "ratio": to / ta,
                   "ratio_median": med(N, f"ocp_auto_{mode}", "median") / med(N, best, "median"),
                   "ours_per_pass": [p[(N, f"ocp_auto_{mode}")]["time_stats_ms"]["mean"]
                                     for p in passes.values() if (N, f"ocp_auto_{mode}") in p],
                   "acados_per_pass": [p[(N, best)]["time_stats_ms"]["mean"]
                                       for p in passes.values() if (N, best) in p],
                   "J0_ours": jo, "J0_acados": ja, "J0_rel": abs(jo - ja) / abs(ja), "du0": du,
                   "active_ours": active(o, mode), "active_acados": active(b, mode),
                   "steps": o["steps"]}
            rows.append(row)
            print(f"{N:>3} {mode:<4}| {to:9.3f} {row['ours_median']:7.3f} {o['auto_resolves_to']:<7}|"
                  f" {ta:11.3f} {row['acados_median']:7.3f} {best + mark:<15}| {to / ta:5.3f} |"
                  f" {jo:16.9f} {ja:16.9f} {row['J0_rel']:7.1e} | {du:7.1e} |"
                  f" {row['active_ours']:>2}/{row['active_acados']:>2} of {o['steps']}")
            # agreement with every converged acados configuration
            for c in acs:
                r = one(N, c)
                if not converged(N, c, mode):
                    continue
                rel = abs(jo - r["first"]["objective"]) / abs(r["first"]["objective"])
                d = maxdiff(o["first"]["controls"], r["first"]["controls"])
                if rel > J0_TOL or d > U0_TOL:
                    bad.append(f"N={N} {mode}: first objective {jo:.12g} against {c}'s "
                               f"{r['first']['objective']:.12g} ({rel:.1e} relative), first controls "
                               f"{d:.1e} apart")
            if active(o, mode) == 0:
                bad.append(f"N={N} {mode}: the sphere's row is never active on our side")
            if not any(active(one(N, c), mode) for c in acs):
                bad.append(f"N={N} {mode}: the sphere's row is never active on acados' side")
            for cfg in [f"ocp_{be}_{mode}" for be in BACKENDS] + acs:
                seen = {}   # the same failures in several passes: one line
                for t, p in passes.items():
                    if (N, cfg) in p and failed(p[(N, cfg)]):
                        r = p[(N, cfg)]
                        which = failed(r)
                        codes = sorted({str(r["status"][k]) for k in which})
                        what = (f"{len(which)} failed updates (status {', '.join(codes)} at updates "
                                f"{which[:8]}{' ...' if len(which) > 8 else ''})")
                        seen.setdefault(what, []).append(t)
                for what, ts in seen.items():
                    bad.append(f"N={N} {cfg}: {what} in {', '.join(ts)}")

    print("\n=== every configuration: mean / median [ms] per pass, iterations per update (max),"
          " failed updates ===")
    print("ours: Auto (the default), Riccati and Dense forced; acados: PARTIAL_CONDENSING_HPIPM,"
          " cond_N = N / BALANCE (hpipm), N/4 / SPEED (hpipm_pc), N/4 / BALANCE (hpipm_pcb),"
          " FULL_CONDENSING_HPIPM / BALANCE"
          " (hpipm_fc), full steps or (_ls) MERIT_BACKTRACKING")
    for N in sizes:
        for mode in ("sqp", "rti"):
            for cfg, name in ([(f"ocp_{be}_{mode}", f"ours {be}") for be in BACKENDS]
                              + [(c, c) for c in ACADOS[mode]]):
                v = [p[(N, cfg)] for p in passes.values() if (N, cfg) in p]
                if not v:
                    continue
                ts = "  ".join(f"{r['time_stats_ms']['mean']:8.3f} / {r['time_stats_ms']['median']:7.3f}"
                               for r in v)
                it = v[0]["iterations"]
                fails = len(failed(v[0]))
                print(f"{N:>3} {mode:<4} {name:<16}| {ts} | {sum(it) / len(it):6.2f} it ({max(it):>3})"
                      f" | {fails:>2} failed")

    print("\n=== first update against ours (Auto): objective (relative), controls (max |du|);"
          " closed loops' largest |dx| ===")
    for N in sizes:
        for mode in ("sqp", "rti"):
            o = one(N, f"ocp_auto_{mode}")
            if o is None:
                continue
            jo = o["first"]["objective"]
            print(f"{N:>3} {mode:<4} ours J0 {jo:.10f} (solver's own {o['first']['solver_objective']:.10f},"
                  f" kkt {o['first']['kkt']:.1e})")
            for cfg, name in ([(f"ocp_{be}_{mode}", f"ours {be}") for be in BACKENDS[1:]]
                              + [(c, c) for c in ACADOS[mode]]):
                r = one(N, cfg)
                if r is None:
                    continue
                jr = r["first"]["objective"]
                steps = min(len(o["closed_loop_states"]), len(r["closed_loop_states"]))
                dx = maxdiff(o["closed_loop_states"][:steps], r["closed_loop_states"][:steps])
                du = maxdiff(o["first"]["controls"], r["first"]["controls"])
                extra = (f" get_cost {r['first']['acados_get_cost']:.10f}, status {r['status'][0]}"
                         f" after {r['iterations'][0]} it" if r["side"] == "acados" else "")
                print(f"         {name:<16} J0 {jr:.10f} rel {abs(jr - jo) / abs(jo):7.1e}  du0 {du:7.1e}"
                      f"  loop dx {dx:7.1e}{extra}")

    print(f"\n=== the sphere's row (r = {RO}): closest predicted distance over the updates (updates"
          f" with |d - r| < {ACTIVE_TOL:g}; with a multiplier > {MULTIPLIER_ON:g}; the largest"
          f" multiplier); the plant's closest distance ===")
    for N in sizes:
        for mode in ("sqp", "rti"):
            parts = []
            for cfg, name in ([(f"ocp_{be}_{mode}", be) for be in BACKENDS]
                              + [(c, c[4:]) for c in ACADOS[mode]]):
                r = one(N, cfg)
                if r is not None:
                    parts.append(f"{name:<10} {min(r['closest']):.7f} ({r['active_updates']:>2}/"
                                 f"{r['multiplier_updates']:>2} of {r['steps']}, {max(r['row_multiplier']):8.3f})"
                                 f" plant {r['plant_closest']:.7f}")
            print(f"{N:>3} {mode:<4}| " + f"\n{'':9}| ".join(parts))

    worst = max(rows, key=lambda r: r["ratio"]) if rows else None
    over = [r for r in rows if r["ratio"] > a.limit]
    print(f"\n=== verdict: ours (Auto) / fastest converged acados <= {a.limit} per (N, mode),"
          f" on the mean time per update ===")
    for r in over:
        print(f"  over: N={r['N']:3d} {r['mode']}: {r['ratio']:.3f} (medians: {r['ratio_median']:.3f})")
    for b in bad:
        print(f"  {b}")
    ok = bool(rows) and not over and not bad
    print(("ok" if ok else "FAIL") + f": {len(rows) - len(over)} of {len(rows)} rows at or under "
          f"{a.limit}; worst ratio {worst['ratio']:.2f} at N={worst['N']} {worst['mode']}; "
          f"{len(bad)} agreement, activity or failure problems")
    with open(a.json, "w") as f:
        json.dump({"tags": tags, "limit": a.limit, "rows": rows, "problems": bad, "ok": ok}, f, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
