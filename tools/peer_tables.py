#!/usr/bin/env python3
"""The docs/performance.md tables of the acados harnesses in benches/peers/, from their
summary.json (written by each harness's compare.py), with the stamp.

    python3 tools/peer_tables.py soft_chain [--json /tmp/soft-chain-bench/results/summary.json]
    python3 tools/peer_tables.py quadrotor  [--json /tmp/quadrotor-bench/results/summary.json]
    python3 tools/peer_tables.py chain      [--json /tmp/chain-bench/results/summary.json]

The chain is the shared hard-chain harness (../shared/peers/chain/), whose verdict script is
../shared/tools/chain_ratio.py; its table here uses the same configurations and the same median.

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
    "chain": "/tmp/chain-bench/results/summary.json",
}
COMMAND = {
    "soft_chain": "benches/peers/soft_chain/run_all.sh && python3 tools/peer_tables.py soft_chain",
    "quadrotor": "benches/peers/quadrotor/run_all.sh && python3 tools/peer_tables.py quadrotor",
    "chain": "../shared/peers/chain/run_all.sh && python3 tools/peer_tables.py chain",
}
# The acados configurations the chain's verdict compares with (chain_ratio.py).
CHAIN_CONFIGS = ("sqp_hpipm", "sqp_qpoases", "sqp_hpipm_pc", "rti_hpipm", "rti_qpoases", "rti_hpipm_pc")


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


def chain(d):
    """Per (M, N, mode) and pass: our mean time per update and acados' fastest configuration's;
    the ratio column is the median over the passes, as chain_ratio.py's verdict takes it."""
    tags = sorted(d)
    cells = {}
    for tag in tags:
        for r in d[tag]["rows"]:
            if r["acados"] not in CHAIN_CONFIGS:
                continue
            key = (r["M"], r["N"], r["ocp"])
            best = cells.setdefault(key, {}).get(tag)
            if best is None or r["a_mean"] < best["a_mean"]:
                cells[key][tag] = r
    head = " / ".join(tags)
    print(f"| M | N | mode | ours ms ({head}) | best acados ms ({head}) | ratio ({head}) | median ratio |")
    print("|---|---|---|---|---|---|---|")
    worst = 0.0
    for (m, n, mode), runs in sorted(cells.items()):
        rs = [runs[t] for t in tags if t in runs]
        ratios = sorted(r["o_mean"] / r["a_mean"] for r in rs)
        k = len(ratios)
        med = ratios[k // 2] if k % 2 else 0.5 * (ratios[k // 2 - 1] + ratios[k // 2])
        worst = max(worst, med)
        ours = " / ".join(f"{r['o_mean']:.3f}" for r in rs)
        acados = " / ".join(f"{r['a_mean']:.3f} (`{r['acados']}`)" for r in rs)
        each = " / ".join(f"{r['o_mean'] / r['a_mean']:.2f}" for r in rs)
        print(f"| {m} | {n} | {mode.upper()} | {ours} | {acados} | {each} | {med:.2f} |")
    d["tags"], d["limit"], d["ok"] = tags, 0.5, worst <= 0.5


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("harness", choices=sorted(DEFAULT))
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    d = json.loads(Path(a.json or DEFAULT[a.harness]).read_text())
    {"soft_chain": soft_chain, "quadrotor": quadrotor, "chain": chain}[a.harness](d)
    print()
    print(f"Passes {', '.join(d['tags'])}; verdict (goal {d['limit']}): {'ok' if d['ok'] else 'not met'}.")
    print()
    print(stamp(COMMAND[a.harness]))


if __name__ == "__main__":
    main()
