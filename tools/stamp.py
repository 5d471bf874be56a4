"""The stamp every measured table in docs/ carries: date, machine and commit."""

import datetime
import os
import platform
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def cpu_model():
    """The CPU model from /proc/cpuinfo, or the platform's processor name."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def commit():
    """`git rev-parse --short HEAD`, with `-dirty` if the work tree has changes that can change
    a measurement (documentation and these tools aside)."""
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO,
                          capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                            ":!docs", ":!*.md", ":!tools"], cwd=REPO,
                           capture_output=True, text=True).stdout.strip()
    return head + ("-dirty" if dirty else "")


def stamp(command):
    """One markdown line: when, where and at which commit, and the command that measured it."""
    date = datetime.date.today().isoformat()
    machine = f"{platform.machine()}, {cpu_model()}, {os.cpu_count()} cores"
    return f"*Measured {date} at commit {commit()} on {machine}; regenerate with `{command}`.*"
