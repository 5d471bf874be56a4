"""Runs the `ipm` bench (benches/benches/ipm.rs) of one or more builds alternately and prints the
markdown table of docs/performance.md, "The Riccati interior point per RTI", with its stamp.

    python3 tools/riccati_table.py [--rounds R] [LABEL=BENCH_EXECUTABLE ...]

Each LABEL=PATH is a bench executable (`cargo bench -p ocp-benches --bench ipm --no-run` prints
its path; copy it aside to keep a build of an older commit); without any, the current tree's is
built and used as `now`. The builds run one after the other, R rounds (default 3), so that the
load of a shared machine falls on all of them alike; per build and benchmark the table gives the
median over the rounds of criterion's medians.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from stamp import REPO, stamp  # noqa: E402

PROBLEM = re.compile(
    r"^(ipm_\w+_n(\d+)): N (\d+), NX (\d+), NU (\d+), (\d+) rows per stage; interior-point "
    r"iterations: first RTI (\d+), repeated RTI (\d+); ([\d.]+) Mflop per factorisation")
RULE = re.compile(r"^(ipm_\w+_n\d+): the rule's block (\d+)")


def build(bench="ipm"):
    """Builds the current tree's bench `bench` and returns its executable."""
    out = subprocess.run(
        ["cargo", "bench", "-p", "ocp-benches", "--bench", bench, "--no-run",
         "--message-format=json"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == bench \
                and msg.get("executable"):
            return msg["executable"]
    raise SystemExit(f"no {bench} bench executable")


def run(exe, home, args):
    """One run of `exe`; returns {group: info} and {(group, function): median ms}."""
    env = dict(os.environ, CRITERION_HOME=str(home))
    res = subprocess.run([exe, "--bench", "--warm-up-time", "1", "--measurement-time",
                          str(args.time)], env=env, capture_output=True, text=True, check=True)
    info = {}
    for line in res.stderr.splitlines():
        m = PROBLEM.match(line)
        if m:
            info[m.group(1)] = dict(n=int(m.group(3)), nx=int(m.group(4)), nu=int(m.group(5)),
                                    rows=int(m.group(6)), first=int(m.group(7)),
                                    repeated=int(m.group(8)), mflop=float(m.group(9)))
        m = RULE.match(line)
        if m:
            info[m.group(1)]["rule"] = int(m.group(2))
    times = {}
    for est in Path(home).glob("*/*/new/estimates.json"):
        group, function = est.parts[-4], est.parts[-3]
        times[(group, function)] = json.loads(est.read_text())["median"]["point_estimate"] * 1e-6
    return info, times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("builds", nargs="*", help="LABEL=BENCH_EXECUTABLE")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--time", type=float, default=2.0, help="criterion's measurement time, s")
    args = ap.parse_args()
    builds = [b.split("=", 1) for b in args.builds] or [["now", build()]]
    info, times = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for label, exe in builds:
                i, t = run(exe, Path(tmp) / f"{label}-{r}", args)
                info.setdefault(label, i)
                for key, ms in t.items():
                    times.setdefault((label,) + key, []).append(ms)
    med = {k: statistics.median(v) for k, v in times.items()}
    labels = [b[0] for b in builds]
    head = "| problem | N | NX | NU | rows | Mflop / factorisation |"
    rule = "|---|---|---|---|---|---|"
    for label in labels:
        head += f" iterations {label} | RTI {label} ms | feedback {label} ms | per iteration {label} us |"
        rule += "---|---|---|---|"
    if len(labels) > 1:
        head += f" feedback {labels[-1]} / {labels[0]} |"
        rule += "---|"
    print(head)
    print(rule)
    for group in sorted(info[labels[0]], key=lambda g: (g.rsplit("_n", 1)[0], int(g.rsplit("_n", 1)[1]))):
        g0 = info[labels[0]][group]
        name = group.rsplit("_n", 1)[0].removeprefix("ipm_").replace("_", " ")
        row = f"| {name} | {g0['n']} | {g0['nx']} | {g0['nu']} | {g0['rows']} | {g0['mflop']:.3f} |"
        for label in labels:
            g = info[label][group]
            rti, fb = med[(label, group, "rti")], med[(label, group, "feedback")]
            row += f" {g['repeated']} | {rti:.3g} | {fb:.3g} | {1e3 * fb / g['repeated']:.0f} |"
        if len(labels) > 1:
            ratio = med[(labels[-1], group, "feedback")] / med[(labels[0], group, "feedback")]
            row += f" {ratio:.2f} |"
        print(row)
    dense = [(g, med[(labels[-1], g, "rti_dense")]) for g in sorted(info[labels[-1]])
             if (labels[-1], g, "rti_dense") in med]
    for g, ms in dense:
        print(f"\n`{g}`: RTI with the dense backend {ms:.3g} ms ({labels[-1]}).", end="")
    print("\n\n" + stamp("python3 tools/riccati_table.py " + " ".join(sys.argv[1:])))


if __name__ == "__main__":
    main()
