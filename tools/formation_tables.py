#!/usr/bin/env python3
"""The measured tables of the formation experiment (docs/results.md, docs/disturbances.md).

Each table runs the `formation` binary (release build) with the settings of its rows, reads the
`summary.json` of every run and prints the markdown table, stamped with the date, the machine
and the commit:

    python3 tools/formation_tables.py table1          # Table I and the summary, SQP and RTI
    python3 tools/formation_tables.py zenoh           # in process against zenoh, pose and plan
    python3 tools/formation_tables.py safe            # --safe, both controllers
    python3 tools/formation_tables.py disturbances    # noise, mismatch, hard and soft
    python3 tools/formation_tables.py scaling         # 3, 6 and 10 robots

`--from DIR` reads the runs from an earlier `--out DIR` instead of running them again (for
`table1`: `DIR/summary.json` of the full SQP run, `DIR-rti/summary.json` of the RTI run).
The timings vary between runs by up to a factor 2 on a shared machine; the rest is
deterministic.
"""

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

from stamp import REPO, stamp

# Table I of the paper (final errors x, y, theta and gamma, robots 1..3), centralized and
# distributed; the crate's `scenario::PAPER_CENTRALIZED` / `PAPER_DISTRIBUTED`.
PAPER = {
    "centralized": {"x": [0.031, 0.056, 0.013], "y": [-0.148, -0.138, -0.031],
                    "theta": [0.022, -0.01, 0.029], "gamma": [7.26, 7.236, 5.29], "ms": 62.5},
    "distributed": {"x": [-0.18, -0.165, -0.228], "y": [-0.103, -0.114, -0.106],
                    "theta": [0.403, 0.376, 0.463], "gamma": [8.557, 8.637, 7.247], "ms": 40},
}


def formation(args, out):
    """Runs the release binary with `args` into `out` and returns its summary."""
    cmd = ["cargo", "run", "--release", "-q", "-p", "formation", "--", *args,
           "--quiet", "--out", str(out)]
    print("running:", " ".join(cmd[6:]), file=sys.stderr, flush=True)
    subprocess.run(cmd, cwd=REPO, check=True)
    return json.loads((Path(out) / "summary.json").read_text())


def runs(settings, source):
    """The summary of every `(name, args)` in `settings`: run into a scratch folder, or read
    from `source/name` when given."""
    got = {}
    scratch = None if source else Path(tempfile.mkdtemp(prefix="formation-tables-"))
    for name, args in settings:
        if source:
            got[name] = json.loads((Path(source) / name / "summary.json").read_text())
        else:
            got[name] = formation(args, scratch / name)
    return got


def triple(s, digits=2):
    return " / ".join(f"{s[k]:.{digits}f}" for k in ("mean", "median", "max"))


def table1(a):
    if a.source:
        sqp = json.loads((Path(a.source) / "summary.json").read_text())
        rti = json.loads((Path(str(a.source) + "-rti") / "summary.json").read_text())
    else:
        scratch = Path(tempfile.mkdtemp(prefix="formation-tables-"))
        sqp = formation(["--controller", "both"], scratch / "sqp")
        rti = formation(["--controller", "both", "--mode", "rti"], scratch / "rti")
    rows = ["| | R1 | R2 | R3 |", "|---|---|---|---|"]
    for c in ("centralized", "distributed"):
        m, p = sqp[c], PAPER[c]
        for label, i, key in (("x_e [m]", 0, "x"), ("y_e [m]", 1, "y"), ("θ_e [rad]", 2, "theta")):
            cells = [f"{r['final_error'][i]:.3f} ({p[key][j]})" for j, r in enumerate(m["robots"])]
            rows.append(f"| {c} {label} | " + " | ".join(cells) + " |")
        cells = [f"{r['energy']:.3f} ({p['gamma'][j]})" for j, r in enumerate(m["robots"])]
        rows.append(f"| {c} Σ‖u‖dt (γ as printed) | " + " | ".join(cells) + " |")
        cells = [f"{r['energy_sq']:.3f}" for r in m["robots"]]
        rows.append(f"| {c} Σ‖u‖²dt | " + " | ".join(cells) + " |")
    c, d = sqp["centralized"], sqp["distributed"]
    rc, rd = rti["centralized"], rti["distributed"]
    rows += ["", "| | centralized | distributed (slowest robot; sum) |", "|---|---|---|",
             f"| time per update, full SQP: mean / median / max [ms] | {triple(c['time_ms'])} | "
             f"{triple(d['time_ms'])}; sum {d['time_ms_sum']['mean']:.2f} |",
             "| time per update, RTI (`--mode rti`), after the initial full solve: mean / median "
             f"/ max [ms] | {triple(rc['time_ms_after_first'])} | "
             f"{triple(rd['time_ms_after_first'])} |",
             f"| paper (ACADO, MATLAB, 2.9 GHz quad core): mean [ms] | "
             f"{PAPER['centralized']['ms']} | {PAPER['distributed']['ms']} |",
             f"| SQP iterations per update: mean / max | {c['sqp_iterations']['mean']:.1f} / "
             f"{c['sqp_iterations']['max']} | {d['sqp_iterations']['mean']:.1f} / "
             f"{d['sqp_iterations']['max']} |",
             f"| first objective | {c['first_objective']:.4f} | {d['first_objective']:.4f} (sum) |",
             "| smallest distance, nodes / between samples [m] (limit 0.5) | "
             f"{c['min_distance']:.4f} / {c['min_distance_between_samples']:.4f} | "
             f"{d['min_distance']:.4f} / {d['min_distance_between_samples']:.4f} |",
             "| smallest obstacle level, nodes / between samples (limit 1) | "
             f"{c['min_obstacle_level']:.4f} / {c['min_obstacle_level_between_samples']:.4f} | "
             f"{d['min_obstacle_level']:.4f} / {d['min_obstacle_level_between_samples']:.4f} |",
             f"| QP failures | {c['qp_failures']} | {d['qp_failures']} |"]
    return rows


def zenoh(a):
    base = ["--controller", "distributed"]
    z = base + ["--transport", "zenoh"]
    settings = [
        ("in process", "in-process", base),
        ("zenoh, lockstep, `--share pose`", "lockstep-pose", z),
        ("zenoh, real time, `--share pose`", "realtime-pose", z + ["--timing", "realtime"]),
        ("zenoh, lockstep, `--share plan`", "lockstep-plan", z + ["--share", "plan"]),
        ("zenoh, real time, `--share plan`", "realtime-plan",
         z + ["--share", "plan", "--timing", "realtime"]),
        ("zenoh, lockstep, `--share plan --safe`", "lockstep-plan-safe",
         z + ["--share", "plan", "--safe"]),
    ]
    got = runs([(n, args) for _, n, args in settings], a.source)
    rows = ["| | time per update, slowest robot: mean / median / max [ms] | latency: mean / max "
            "[ms] | min distance [m] |", "|---|---|---|---|"]
    for label, name, _ in settings:
        s = got[name]
        m, msg = s["distributed"], s.get("messages")
        lat = f"{msg['latency_mean_ms']:.1f} / {msg['latency_max_ms']:.0f}" if msg else "–"
        rows.append(f"| {label} | {triple(m['time_ms'])} | {lat} | "
                    f"{m['min_distance']:.4f} / {m['min_distance_between_samples']:.4f} |")
    return rows


def safe(a):
    settings = [("centralized", ["--controller", "centralized", "--safe"]),
                ("distributed", ["--controller", "distributed", "--share", "plan", "--safe"])]
    got = runs(settings, a.source)
    c, d = got["centralized"]["centralized"], got["distributed"]["distributed"]

    def errors(m):
        return (f"{max(abs(r['final_error'][0]) for r in m['robots']):.3f} / "
                f"{max(abs(r['final_error'][1]) for r in m['robots']):.3f}")

    return ["| paper's scenario, 200 updates | centralized `--safe` | distributed `--share plan "
            "--safe` |", "|---|---|---|",
            "| smallest distance, nodes / between samples [m] (limit 0.5) | "
            f"{c['min_distance']:.4f} / {c['min_distance_between_samples']:.4f} | "
            f"{d['min_distance']:.4f} / {d['min_distance_between_samples']:.4f} |",
            "| smallest obstacle level, nodes / between samples (limit 1) | "
            f"{c['min_obstacle_level']:.4f} / {c['min_obstacle_level_between_samples']:.4f} | "
            f"{d['min_obstacle_level']:.4f} / {d['min_obstacle_level_between_samples']:.4f} |",
            "| QP failures, unconverged, infeasible updates | "
            f"{c['qp_failures']}, {c['unconverged']}, {c['infeasible_updates']} | "
            f"{d['qp_failures']}, {d['unconverged']}, {d['infeasible_updates']} |",
            f"| final errors x / y [m], largest | {errors(c)} | {errors(d)} |",
            f"| time per update: mean / median / max [ms] | {triple(c['time_ms'])} | "
            f"{triple(d['time_ms'])} (slowest robot) |"]


def disturbances(a):
    settings = []
    for soft in (False, True):
        for noise, mismatch in ((0, 1), (0.02, 1), (0, 0.9), (0.02, 0.9)):
            name = f"{'soft' if soft else 'hard'}-s{noise}-f{mismatch}"
            args = ["--controller", "both", "--noise", str(noise), "--mismatch", str(mismatch),
                    "--seed", str(a.seed)] + (["--soft"] if soft else [])
            settings.append((name, args, noise, mismatch, soft))
    got = runs([(s[0], s[1]) for s in settings], a.source)
    rows = ["| σ [m, rad] | F | constraints | controller | failures / infeasible | min distance "
            "[m] | min obstacle level | measured: distance / level | surprise [m] | unexplained "
            "[m] | final errors [m] / [rad] |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, _, noise, mismatch, soft in settings:
        for c in ("centralized", "distributed"):
            m = got[name][c]
            dis = m.get("disturbed")
            measured = (f"{dis['measured_min_distance']:.4f} / "
                        f"{dis['measured_min_obstacle_level']:.4f}" if dis else "–")
            surprise = f"{dis['max_surprise']:.3f}" if dis else "–"
            unexplained = f"{dis['unexplained']:.2g}" if dis else "–"
            pos = max(math.hypot(r["final_error"][0], r["final_error"][1]) for r in m["robots"])
            head = max(abs(r["final_error"][2]) for r in m["robots"])
            rows.append(
                f"| {noise} | {mismatch} | {'soft' if soft else 'hard'} | {c} | "
                f"{m['solver_failures']} / {m['infeasible_updates']} | "
                f"{m['min_distance']:.4f} / {m['min_distance_between_samples']:.4f} | "
                f"{m['min_obstacle_level']:.4f} / {m['min_obstacle_level_between_samples']:.4f} | "
                f"{measured} | {surprise} | {unexplained} | {pos:.3f} / {head:.3f} |")
    return rows


def slope(points):
    """Least-squares slope of log(time) against log(K)."""
    xs = [math.log(k) for k, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def scaling(a):
    if a.source:
        root = Path(a.source)
    else:
        root = Path(tempfile.mkdtemp(prefix="formation-tables-")) / "scaling"
        formation(["--controller", "both", "--scaling"], root)
    cols = {"c-sqp": [], "d-sqp": [], "s-sqp": [], "c-rti": [], "d-rti": [], "s-rti": []}
    rows = ["| K | centralized SQP | distributed SQP (slowest / sum) | centralized RTI | "
            "distributed RTI (slowest / sum) |", "|---|---|---|---|---|"]
    for k in (3, 6, 10):
        cells = []
        for mode in ("sqp", "rti"):
            s = json.loads((root / f"k{k}-{mode}" / "summary.json").read_text())
            c, d = s["centralized"]["time_ms"]["mean"], s["distributed"]["time_ms"]["mean"]
            t = s["distributed"]["time_ms_sum"]["mean"]
            cols[f"c-{mode}"].append((k, c))
            cols[f"d-{mode}"].append((k, d))
            cols[f"s-{mode}"].append((k, t))
            cells += [f"{c:.3g}", f"{d:.2g} / {t:.2g}"]
        rows.append(f"| {k} | " + " | ".join(cells) + " |")
    p = {n: slope(v) for n, v in cols.items()}
    rows.append(f"| growth exponent p (time ~ K^p) | {p['c-sqp']:.2f} | {p['d-sqp']:.2f} / "
                f"{p['s-sqp']:.2f} | {p['c-rti']:.2f} | {p['d-rti']:.2f} / {p['s-rti']:.2f} |")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("table", choices=["table1", "zenoh", "safe", "disturbances", "scaling"])
    ap.add_argument("--from", dest="source", type=Path,
                    help="read the runs from this folder instead of running them")
    ap.add_argument("--seed", type=int, default=0, help="seed of the disturbances")
    a = ap.parse_args()
    rows = globals()[a.table](a)
    print("\n".join(rows))
    command = f"python3 tools/formation_tables.py {a.table}"
    if a.table == "disturbances" and a.seed:
        command += f" --seed {a.seed}"
    print("\n" + stamp(command))


if __name__ == "__main__":
    main()
