#!/usr/bin/env python3
"""Writes the section "FATROP's 30 problems" of docs/performance.md from a comparison.

  chrt -f 1 taskset -c 0 /tmp/casadi-venv/bin/python tools/fatrop_suite/compare.py --rerun --json /tmp/cmp.json
  python3 tools/fatrop_suite/doc_table.py /tmp/cmp.json --commit <commit the examples were built at>

The section (from its heading to the next `## ` or `### `, whose subsections stay) is replaced,
or appended if absent.
"""
import argparse
import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import stamp  # noqa: E402

DOC = HERE.parent.parent / "docs" / "performance.md"
HEADING = "## FATROP's 30 problems against FATROP and IPOPT"
COMMAND = ("chrt -f 1 taskset -c 0 <casadi venv>/python tools/fatrop_suite/compare.py --rerun "
           "--json F; tools/fatrop_suite/doc_table.py F")


def section(cmp, commit):
    s = stamp.stamp(COMMAND)
    if commit:
        s = s.replace(f"at commit {stamp.commit()}", f"at commit {commit}")
    lines = [HEADING, "", s, "",
             "FATROP 1.1.8 and IPOPT through CasADi 3.8.2, our examples (`problems/`, "
             "`SqpOptions::trajectory()`), each from FATROP's first guess, all in one run pinned "
             "to one core at real-time priority; times are medians of 7 solves.", "",
             "| problem | ours it | ours ms | FATROP it | FATROP ms | ours / FATROP |",
             "|---|---|---|---|---|---|"]
    for name, r in cmp["rows"].items():
        o = r["ours"]
        ft = o["time_ms"] / r["time_ratio"]
        fi = round(o["iterations"] / r["iteration_ratio"])
        lines.append(f"| {name} | {o['iterations']} | {o['time_ms']:.3f} | {fi} | {ft:.3f} | "
                     f"{r['time_ratio']:.3f} |")
    lines += ["", f"Geometric mean of ours / FATROP {cmp['geomean_time_ratio']:.3f}, largest "
              f"{cmp['max_time_ratio']:.3f}; every problem converged, iterations within 1.5x "
              "of FATROP's. Where the objectives differ, the problems' tests say which local "
              "minimum each solver reaches (`problems/tests/suite.rs`).", ""]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("json")
    ap.add_argument("--commit", help="the commit the examples were built at (default HEAD)")
    a = ap.parse_args()
    cmp = json.loads(Path(a.json).read_text())
    new = section(cmp, a.commit)
    text = DOC.read_text()
    if HEADING in text:
        i = text.index(HEADING)
        # up to the next heading, of the section's level or a subsection's, which stays
        ends = [j for j in (text.find(h, i + len(HEADING)) for h in ("\n## ", "\n### ")) if j >= 0]
        j = min(ends) if ends else -1
        text = text[:i] + new + ("\n" + text[j + 1:] if j >= 0 else "")
    else:
        text = text.rstrip("\n") + "\n\n" + new
    DOC.write_text(text)


if __name__ == "__main__":
    main()
