"""Runs the `soft` bench (benches/benches/soft.rs) and prints the markdown tables of
docs/performance.md, "Soft problems: `qp::prefers_riccati_soft`", with their stamp.

    python3 tools/soft_rule_table.py [--time SECONDS]

Per problem: its sizes, the rows `Auto` counts, the time of one real-time iteration and of the
first update's full solve with `Dense` and with `Riccati` forced (criterion's medians, one run,
both backends of a problem one after the other), and what `Auto` picks.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from riccati_table import build  # noqa: E402
from stamp import stamp  # noqa: E402

LINE = re.compile(r"^(\w+): N (\d+), NX (\d+), NU (\d+), (\d+) QP rows .*; Auto: (\w+);")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--time", type=float, default=2.0, help="criterion's measurement time, s")
    args = ap.parse_args()
    exe = build("soft")
    with tempfile.TemporaryDirectory() as home:
        env = dict(os.environ, CRITERION_HOME=home)
        res = subprocess.run([exe, "--bench", "--warm-up-time", "1", "--measurement-time",
                              str(args.time)], env=env, capture_output=True, text=True,
                             check=True)
        times = {}
        for est in Path(home).glob("*/*/new/estimates.json"):
            times[(est.parts[-4], est.parts[-3])] = \
                json.loads(est.read_text())["median"]["point_estimate"] * 1e-6
    print("| problem | N | NX | rows | rows per state and stage | RTI Dense ms | RTI Riccati ms "
          "| SQP Dense ms | SQP Riccati ms | Auto |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for line in res.stderr.splitlines():
        m = LINE.match(line)
        if not m:
            continue
        g, n, nx, rows, auto = m.group(1), int(m.group(2)), int(m.group(3)), int(m.group(5)), \
            m.group(6)
        t = [times.get((g, f)) for f in ("rti_dense", "rti_riccati", "solve_dense",
                                          "solve_riccati")]
        cells = " | ".join(f"{v:.3g}" if v is not None else "-" for v in t)
        print(f"| {g} | {n} | {nx} | {rows} | {rows / (n * nx):.2f} | {cells} | {auto} |")
    print("\n" + stamp("python3 tools/soft_rule_table.py " + " ".join(sys.argv[1:])))


if __name__ == "__main__":
    main()
