"""Runs the `ipm` bench (benches/benches/ipm.rs) with blocks of partial condensing and prints the
markdown table of docs/performance.md, "Partial condensing", with its stamp.

    python3 tools/partial_table.py [--rounds R] [--blocks 2,3,4,6,8]

Per problem: the time of one real-time iteration (preparation and feedback) with the QP as it is
(`qp_block = 1`), with the default rule's blocks (`qp::riccati_block`) and with each block size of
`--blocks`, and at N = 20 with the dense backend; criterion's medians, the median over R rounds
(default 3), all in one run.
"""

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from riccati_table import build, run  # noqa: E402
from stamp import stamp  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--blocks", default="2,3,4,6,8")
    ap.add_argument("--time", type=float, default=2.0, help="criterion's measurement time, s")
    args = ap.parse_args()
    blocks = [int(b) for b in args.blocks.split(",")]
    os.environ["IPM_BLOCKS"] = args.blocks
    exe = build()
    info, times = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            i, t = run(exe, Path(tmp) / f"r{r}", args)
            info = info or i
            for key, ms in t.items():
                times.setdefault(key, []).append(ms)
    med = {k: statistics.median(v) for k, v in times.items()}
    rule = {g: i["rule"] for g, i in info.items()}
    head = "| problem | N | NX | NU | uncondensed ms | rule's block | rule ms |"
    sep = "|---|---|---|---|---|---|---|"
    for b in blocks:
        head += f" blocks of {b} ms |"
        sep += "---|"
    head += " dense ms | rule / uncondensed |"
    sep += "---|---|"
    print(head)
    print(sep)
    for g in sorted(info, key=lambda g: (g.rsplit("_n", 1)[0], int(g.rsplit("_n", 1)[1]))):
        i = info[g]
        name = g.rsplit("_n", 1)[0].removeprefix("ipm_").replace("_", " ")
        base, ruled = med[(g, "rti")], med[(g, "rti_rule")]
        row = f"| {name} | {i['n']} | {i['nx']} | {i['nu']} | {base:.3g} | {rule[g]} | {ruled:.3g} |"
        for b in blocks:
            row += f" {med[(g, f'rti_block{b}')]:.3g} |"
        dense = med.get((g, "rti_dense"))
        row += f" {dense:.3g} |" if dense else " - |"
        row += f" {ruled / base:.2f} |"
        print(row)
    print("\n" + stamp("python3 tools/partial_table.py " + " ".join(sys.argv[1:])))


if __name__ == "__main__":
    main()
