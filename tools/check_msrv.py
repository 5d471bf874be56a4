#!/usr/bin/env python3
"""Checks the workspace's `rust-version` (its MSRV) against what can be known without that
toolchain: no locked dependency built for this host declares a newer `rust-version`, and none
is above the pinned toolchain of rust-toolchain.toml.

    python3 tools/check_msrv.py

Clippy's `incompatible_msrv` lint (on in the workspace's lints, run by `.ci/run` with
`-D warnings`) refuses standard-library items stabilised after the MSRV; language features are
not covered by either check (see CONTRIBUTING.md, "Toolchain").
"""

import json
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def version(v):
    """`1.89` and `1.89.0` alike."""
    parts = [int(x) for x in v.split(".")]
    return tuple(parts + [0] * (3 - len(parts)))


def main():
    msrv = re.search(r'^rust-version = "(.*)"', (REPO / "Cargo.toml").read_text(), re.M).group(1)
    pinned = re.search(r'^channel = "(.*)"', (REPO / "rust-toolchain.toml").read_text(),
                       re.M).group(1)
    host = re.search(r"^host: (.*)$", subprocess.run(["rustc", "-vV"], capture_output=True,
                                                      text=True, check=True).stdout,
                     re.M).group(1)
    meta = json.loads(subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--locked", "--filter-platform", host],
        cwd=REPO, capture_output=True, text=True, check=True).stdout)
    used = {n["id"] for n in meta["resolve"]["nodes"]}
    members = set(meta["workspace_members"])
    newer = sorted((p["rust_version"], p["name"], p["version"]) for p in meta["packages"]
                   if p["id"] in used and p["id"] not in members and p.get("rust_version")
                   and version(p["rust_version"]) > version(msrv))
    highest = max((version(p["rust_version"]), p["name"]) for p in meta["packages"]
                  if p["id"] in used and p["id"] not in members and p.get("rust_version"))
    ok = True
    if version(msrv) > version(pinned):
        print(f"rust-version {msrv} is newer than the pinned toolchain {pinned}", file=sys.stderr)
        ok = False
    for rv, name, ver in newer:
        print(f"{name} {ver} needs Rust {rv}, above rust-version {msrv}", file=sys.stderr)
        ok = False
    if not ok:
        sys.exit(1)
    print(f"rust-version {msrv}: no dependency needs more (the highest: {highest[1]}, "
          f"{'.'.join(map(str, highest[0]))}); pinned toolchain {pinned}")


if __name__ == "__main__":
    main()
