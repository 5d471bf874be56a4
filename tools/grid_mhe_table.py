#!/usr/bin/env python3
"""The nonuniform grid study and the moving horizon estimation figures of docs/performance.md
("Nonuniform grids" and "Moving horizon estimation"), printed as markdown with their stamp.

Runs `cargo bench -p ocp-benches --bench grid` (criterion: one closed loop of 100 updates per
sample; the closed-loop costs printed before) and the formation's `estimation` example, both
pinned to one core when `taskset` is there.
"""

import re
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from stamp import REPO, stamp  # noqa: E402


def run(args):
    pin = ["taskset", "-c", "0"] if shutil.which("taskset") else []
    out = subprocess.run(pin + args, cwd=REPO, capture_output=True, text=True, check=True)
    return out.stdout


def grid():
    out = run(["cargo", "bench", "-q", "-p", "ocp-benches", "--bench", "grid"])
    rows = {}
    for m in re.finditer(r"^(.*\)): closed-loop cost ([\d.]+), largest distance to the reference "
                         r"at the end ([\d.]+) m, (\d+) updates not converged, median update (.*)$",
                         out, re.M):
        rows[m.group(1)] = [m.group(2), m.group(3), m.group(4), m.group(5)]
    for m in re.finditer(r"^grid/closed_loop/(.*\))\s*\n\s*time:\s*\[\S+ \S+ (\S+) (\S+)", out, re.M):
        rows[m.group(1)].append(f"{m.group(2)} {m.group(3)}")
    lines = ["| grid | closed-loop cost | farthest from its reference at 30 s | updates not "
             "converged | median update | one closed loop (100 updates, criterion median) |",
             "|---|---|---|---|---|---|"]
    for name, r in rows.items():
        lines.append(f"| {name} | {r[0]} | {r[1]} m | {r[2]} | {r[3]} | {r[4] if len(r) > 4 else '-'} |")
    return "\n".join(lines)


def estimation():
    run(["cargo", "build", "-q", "--release", "-p", "formation", "--example", "estimation"])
    out = run([str(REPO / "target/release/examples/estimation")])
    return "\n".join("    " + line for line in out.splitlines() if not line.startswith("wrote"))


def main():
    print("## Nonuniform grids\n")
    print(grid())
    print("\n" + stamp("python3 tools/grid_mhe_table.py"))
    print("\n## Moving horizon estimation\n")
    print(estimation())
    print("\n" + stamp("python3 tools/grid_mhe_table.py"))


if __name__ == "__main__":
    main()
