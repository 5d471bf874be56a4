#!/usr/bin/env python3
"""The docs/performance.md tables of the acados harnesses in benches/peers/, from their
summary.json (written by each harness's compare.py), with the stamp.

    python3 tools/peer_tables.py soft_chain [--json /tmp/soft-chain-bench/results/summary.json]
    python3 tools/peer_tables.py quadrotor  [--json /tmp/quadrotor-bench/results/summary.json]

The stamp's commit is the checkout's; run it on the commit the harness measured.
"""

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from stamp import stamp  # noqa: E402

DEFAULT = {
    "soft_chain": "/tmp/soft-chain-bench/results/summary.json",
    "quadrotor": "/tmp/quadrotor-bench/results/summary.json",
}
COMMAND = {
    "soft_chain": "benches/peers/soft_chain/run_all.sh && python3 tools/peer_tables.py soft_chain",
    "quadrotor": "benches/peers/quadrotor/run_all.sh && python3 tools/peer_tables.py quadrotor",
}


def soft_chain(d):
    print("| M | N | mode | ours, `Auto` ms | best acados ms | ratio | first objective, ours | "
          "acados | largest slack (updates), ours / acados |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in d["rows"]:
        print(f"| {r['M']} | {r['N']} | {r['mode'].upper()} | {r['ours']:.3f} ({r['auto']}) | "
              f"{r['acados']:.3f} (`{r['acados_cfg']}`) | {r['ratio']:.2f} | {r['J0_ours']:.10f} | "
              f"{r['J0_acados']:.10f} | {r['slack_ours']:.3f} ({r['slack_updates_ours']}/{r['steps']}) / "
              f"{r['slack_acados']:.3f} ({r['slack_updates_acados']}/{r['steps']}) |")
    g = d.get("growth")
    if g:
        print()
        print("RTI time per update against N from N = 40 on, the exponent of a least-squares fit "
              "(of the two ends): " + "; ".join(
                  f"M = {e['M']} {e['config']} N^{e['p']:.2f} ({e['p_two_point']:.2f})" for e in g
                  if e["config"] in ("ours auto", "ours riccati", "acados best")) + ".")


def quadrotor(d):
    print("| N | mode | ours, `Auto` mean ms (median) | best acados mean ms (median) | ratio of means | "
          "ratio of medians | first objective, ours | acados | first controls, largest difference | "
          "row active (updates), ours / acados |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in d["rows"]:
        print(f"| {r['N']} | {r['mode'].upper()} | {r['ours']:.3f} ({r['ours_median']:.3f}, {r['auto']}) | "
              f"{r['acados']:.3f} ({r['acados_median']:.3f}, `{r['acados_cfg']}`) | {r['ratio']:.2f} | "
              f"{r['ratio_median']:.2f} | {r['J0_ours']:.9f} | {r['J0_acados']:.9f} | {r['du0']:.1e} | "
              f"{r['active_ours']} / {r['active_acados']} of {r['steps']} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("harness", choices=sorted(DEFAULT))
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    d = json.loads(Path(a.json or DEFAULT[a.harness]).read_text())
    {"soft_chain": soft_chain, "quadrotor": quadrotor}[a.harness](d)
    print()
    print(f"Passes {', '.join(d['tags'])}; verdict (goal {d['limit']}): {'ok' if d['ok'] else 'not met'}.")
    print()
    print(stamp(COMMAND[a.harness]))


if __name__ == "__main__":
    main()
