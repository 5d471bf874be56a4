"""Run under a Python that has CasADi 3.8.2: create /tmp/casadi-venv if needed, then re-exec.

Call `ensure()` before importing casadi. If the running interpreter already imports casadi 3.8.2,
nothing happens. Otherwise the venv at $FATROP_SUITE_VENV (default /tmp/casadi-venv) is created
with `python3 -m venv` and `pip install casadi==3.8.2 numpy` when it does not exist, and the
script is re-executed with that venv's python (same arguments).
"""
import os
import subprocess
import sys

CASADI_VERSION = "3.8.2"
VENV = os.environ.get("FATROP_SUITE_VENV", "/tmp/casadi-venv")


def _has_casadi():
    try:
        import casadi
    except ImportError:
        return False
    return casadi.__version__ == CASADI_VERSION


def ensure():
    if _has_casadi():
        return
    py = os.path.join(VENV, "bin", "python")
    # The venv's python is a symlink to the base interpreter: compare prefixes, not executables.
    if os.path.realpath(sys.prefix) == os.path.realpath(VENV) or os.environ.get("FATROP_SUITE_REEXEC"):
        sys.exit(f"{py} does not import casadi {CASADI_VERSION}; "
                 f"run `{py} -m pip install casadi=={CASADI_VERSION} numpy`")
    if not os.path.exists(py):
        print(f"creating {VENV} with casadi=={CASADI_VERSION} and numpy ...", file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
        subprocess.check_call([py, "-m", "pip", "install", "--quiet",
                               f"casadi=={CASADI_VERSION}", "numpy"])
    os.environ["FATROP_SUITE_REEXEC"] = "1"
    os.execv(py, [py] + sys.argv)
