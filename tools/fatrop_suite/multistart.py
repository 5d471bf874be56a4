#!/usr/bin/env python3
"""How many local minima does a problem have? IPOPT from many first guesses.

  /tmp/casadi-venv/bin/python tools/fatrop_suite/multistart.py                        # 30 starts
  .../multistart.py --problem minimum-time-tethered-payload --starts 60 --seed 1

Builds the NLP of `solve.build_nlp` and solves it with IPOPT (exact Hessian, tol 1e-10) from
`--starts` first guesses, in three families by turns: the states held at x_0 (FATROP's guess),
the states on the straight line from x_0 to the target, and either with random controls. The
controls are a cosine of random frequency or uniform in their bounds; the step control of a
minimum-time problem (its last) is one random constant per start. Prints every start's status
and objective, then the distinct objectives (to 1e-8 relative) of the converged solves, lowest
first, next to the published value. A published optimum that none of the starts reaches, with
lower ones among them, is one local minimum of many: which one a solver finds from a given
guess depends on its path.
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import bootstrap  # noqa: E402

bootstrap.ensure()

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from problems import by_name  # noqa: E402
from published import published  # noqa: E402
from solve import build_nlp  # noqa: E402


def guess(p, family, rng):
    """A first guess of the family: 0 states held, 1 straight line, 2 straight line with
    uniform random controls (0 and 1 take cosines)."""
    lo, hi = p.lower_control(), p.upper_control()
    step = rng.uniform(lo[-1], hi[-1])
    freq = rng.uniform(1.0, 4.0)
    w = []
    for k in range(p.N + 1):
        t = k / p.N
        if family == 0:
            w += p.initial()
        else:
            w += [(1 - t) * a + t * b for a, b in zip(p.initial(), p.target())]
        if k < p.N:
            for j in range(p.NU):
                if j == p.NU - 1 and "minimum-time" in p.name:
                    w.append(step)
                elif family == 2:
                    w.append(rng.uniform(lo[j], hi[j]))
                else:
                    mid, half = (lo[j] + hi[j]) / 2, (hi[j] - lo[j]) / 2
                    w.append(mid + half * math.cos(math.pi * freq * t))
    return w


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problem", default="minimum-time-tethered-payload")
    ap.add_argument("--starts", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    p = by_name(a.problem)
    b = build_nlp(p)
    opts = {"print_time": False,
            "ipopt": {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": 3000}}
    solver = ca.nlpsol("s", "ipopt", b["nlp"], opts)
    rng = np.random.default_rng(a.seed)
    found = []
    for i in range(a.starts):
        r = solver(x0=guess(p, i % 3, rng), lbx=b["lbx"], ubx=b["ubx"], lbg=b["lbg"],
                   ubg=b["ubg"])
        status = solver.stats()["return_status"]
        f = float(r["f"])
        print(f"start {i:3d} (family {i % 3}): {status:22s} {f:.9f}", flush=True)
        if status == "Solve_Succeeded":
            found.append(f)
    distinct = []
    for f in sorted(found):
        if not distinct or abs(f - distinct[-1]) > 1e-8 * abs(f):
            distinct.append(f)
    pub = published(a.problem)["objective"]
    print(f"\n{len(found)}/{a.starts} converged; {len(distinct)} distinct local minima:")
    print("  " + ", ".join(f"{f:.6f}" for f in distinct))
    lower = sum(1 for f in distinct if f < pub * (1 - 1e-6))
    same = any(abs(f - pub) <= 1e-6 * abs(pub) for f in distinct)
    print(f"published {pub:.9f}: reached {'yes' if same else 'no'}; "
          f"{lower} distinct minima below it")


if __name__ == "__main__":
    main()
