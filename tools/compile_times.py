#!/usr/bin/env python3
"""Compile times of user crates that declare one `ocp!` problem (docs/performance.md, "Compile times").

Writes one small binary crate per model into a scratch workspace (default: a new temporary
directory; `--work DIR` to choose it), each depending on this repository's `ocp-runtime` by path
and calling the generated functions and the solver once, with cargo's default profiles (the
workspace's own profile settings do not apply to a user crate). The dependencies are built once,
untimed; then each model's crate is compiled alone and timed with `/usr/bin/time -v`: CPU time
(user + sys, which stays meaningful on a shared machine), wall time and peak resident memory.

    python3 tools/compile_times.py --mode dev --mode release unicycle quadrotor gen500 gen1000
    python3 tools/compile_times.py --mode check --mode dev --timeout 1500 loop10000 loop30000

Models: `unicycle` (the README's example), `quadrotor` (12 states, 4 controls, `rk4(steps = 4)`,
60 `sin * cos` terms in the dynamics, a 700-term cost), `genN` (8 states, 2 controls, rk4, N
nonlinear terms `c * sin(x + d) * u` in the dynamics) and `loopN` (a cost of N terms written as
one `for` loop). Modes: `check` (`cargo check`), `dev` (`cargo build`), `release`
(`cargo build --release`). A build over `--timeout` seconds of wall time, or over `--max-gb` GB
of memory (the machine's other work must not be pushed out), is stopped and reported as such. Pass `--keep` to keep the scratch directory (and its target/); it is deleted otherwise.
"""

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from stamp import stamp

REPO = Path(__file__).resolve().parent.parent


def unicycle():
    """The README's example: 3 states, 2 controls, 3 params, rk4."""
    body = """
        states   [px, py, theta];
        controls [v, omega];
        params   [xr, yr, thr];
        horizon  30;
        dt       0.3;
        integrator rk4;
        dynamics {
            dot(px)    = v * cos(theta);
            dot(py)    = v * sin(theta);
            dot(theta) = omega;
        }
        minimize {
            stage    += 0.5 * sq(px - xr) + 2.0 * sq(py - yr) + 0.5 * sq(theta - thr)
                      + 20.0 * sq(v) + 60.0 * sq(omega);
            terminal += 0.25 * sq(px - xr) + 1.0 * sq(py - yr) + 0.25 * sq(theta - thr);
        }
        subject_to {
            v in -0.25..=0.6;
            omega in -0.7..=0.7;
            sq(px - 3.0) / sq(1.5) + sq(py - 1.5) / sq(0.5) >= 1.0;
        }"""
    return body, 3, 2, 3


def quadrotor():
    """12 states, 4 controls, rk4(steps = 4), 60 sin * cos terms, a 700-term cost."""
    xs = ["px", "py", "pz", "vx", "vy", "vz", "phi", "th", "psi", "wp", "wq", "wr"]
    angles = ["phi", "th", "psi"]
    # The rotation matrix's third column drives the velocities; small aerodynamic couplings
    # make up 60 `sin * cos` products over the three velocity equations.
    extra = {"vx": [], "vy": [], "vz": []}
    k = 0
    while sum(len(v) for v in extra.values()) < 54:
        a, b = angles[k % 3], angles[(k + 1 + k // 3) % 3]
        v = ["vx", "vy", "vz"][k % 3]
        extra[v].append(f"{0.001 * (1 + k % 7):.3f} * sin({a} + {0.01 * k:.2f}) * cos({b}) * {v}")
        k += 1
    dyn = f"""
            dot(px) = vx;
            dot(py) = vy;
            dot(pz) = vz;
            dot(vx) = f * (cos(phi) * sin(th) * cos(psi) + sin(phi) * sin(psi)) - {' - '.join(extra['vx'])};
            dot(vy) = f * (cos(phi) * sin(th) * sin(psi) - sin(phi) * cos(psi)) - {' - '.join(extra['vy'])};
            dot(vz) = f * cos(phi) * cos(th) - 9.81 - {' - '.join(extra['vz'])};
            dot(phi) = wp + sin(phi) * tan(th) * wq + cos(phi) * tan(th) * wr;
            dot(th) = cos(phi) * wq - sin(phi) * wr;
            dot(psi) = sin(phi) / cos(th) * wq + cos(phi) / cos(th) * wr;
            dot(wp) = tx - 0.5 * wq * wr;
            dot(wq) = ty + 0.5 * wp * wr;
            dot(wr) = tz;"""
    us = ["f", "tx", "ty", "tz"]
    terms = []
    for j in range(700):
        v = (xs + us)[j % 16]
        terms.append(f"{0.001 * (1 + j % 11):.3f} * sq({v} - {0.001 * j:.3f})")
    body = f"""
        states [{', '.join(xs)}];
        controls [{', '.join(us)}];
        horizon 20;
        dt 0.05;
        integrator rk4(steps = 4);
        dynamics {{{dyn}
        }}
        minimize {{
            stage += {' + '.join(terms)};
            terminal += {' + '.join(f'sq({x})' for x in xs)};
        }}
        subject_to {{
            f in 0.0..=20.0;
            tx in -1.0..=1.0;
            ty in -1.0..=1.0;
            tz in -1.0..=1.0;
        }}"""
    return body, 12, 4, 0


def generated(n):
    """8 states, 2 controls, rk4, n distinct terms `c * sin(x_i + d) * u_j` in the dynamics."""
    nx = 8
    eqs = {i: [] for i in range(nx)}
    for j in range(n):
        eqs[j % nx].append(f"{0.005 + 1e-6 * j:.6f} * sin(x{(j // nx + 3) % nx} + {0.001 * j:.3f}) * u{j % 2}")
    dyn = "\n".join(
        f"            dot(x{i}) = {f'x{i + 1}' if i + 1 < nx else '-x0'} + {' + '.join(eqs[i])};"
        for i in range(nx)
    )
    xs = ", ".join(f"x{i}" for i in range(nx))
    body = f"""
        states [{xs}];
        controls [u0, u1];
        horizon 20;
        dt 0.05;
        integrator rk4;
        dynamics {{
{dyn}
        }}
        minimize {{
            stage += {' + '.join(f'sq(x{i})' for i in range(nx))} + 0.1 * sq(u0) + 0.1 * sq(u1);
            terminal += {' + '.join(f'sq(x{i})' for i in range(nx))};
        }}
        subject_to {{
            u0 in -1.0..=1.0;
            u1 in -1.0..=1.0;
        }}"""
    return body, nx, 2, 0


def long_loop(n):
    """A stage cost of n terms written as one `for` loop over a constant."""
    body = f"""
        const K = {n};
        states [a, b];
        controls [u];
        horizon 5;
        dt 0.1;
        dynamics {{
            dot(a) = b;
            dot(b) = u;
        }}
        minimize {{
            for i in 0..K {{
                stage += 0.001 * sq(a - i * 0.001) * b;
            }}
            stage += sq(u);
        }}"""
    return body, 2, 1, 0


def model(name):
    if name == "unicycle":
        return unicycle()
    if name == "quadrotor":
        return quadrotor()
    m = re.fullmatch(r"(gen|loop)(\d+)", name)
    if m:
        return (generated if m[1] == "gen" else long_loop)(int(m[2]))
    sys.exit(f"unknown model {name}")


def write_crate(work, name, model_name=None):
    body, nx, nu, np = model(model_name or name)
    src = f"""//! Declares one problem and calls its generated functions and solver once.
use ocp_runtime::ocp;

ocp! {{
    pub problem M {{{body}
    }}
}}

fn main() {{
    let (x, u, p) = ([0.1; {nx}], [0.0; {nu}], [0.0; {np}]);
    println!("{{:?}}", M::ode(&x, &u, &p));
    println!("{{:?}}", M::discrete_dynamics(&x, &u, &p));
    println!("{{:?}}", M::discrete_dynamics_jacobian(&x, &u, &p));
    let mut s = M::solver();
    s.set_params(&p).unwrap();
    s.set_initial_state(&x).unwrap();
    println!("{{:?}}", s.solve().map(|r| r.status));
    s.rti_prepare();
    println!("{{:?}}", s.rti_feedback(&x).map(|r| r.status));
}}
"""
    crate = work / name
    (crate / "src").mkdir(parents=True, exist_ok=True)
    (crate / "Cargo.toml").write_text(
        f'[package]\nname = "{name}"\nversion = "0.0.0"\nedition = "2024"\npublish = false\n\n'
        f'[dependencies]\nocp-runtime = {{ path = "{REPO / "ocp-runtime"}" }}\n'
    )
    (crate / "src" / "main.rs").write_text(src)


def cargo_args(mode, name):
    sub = "check" if mode == "check" else "build"
    return ["cargo", sub, "--offline", "-q", "-p", name] + (["--release"] if mode == "release" else [])


def group_usage(pgid):
    """The resident memory (GB) and CPU time (s, with that of their waited-for children) of the
    processes of group `pgid`."""
    rss = cpu = 0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            f = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(f[2]) == pgid:  # f[k] is field k + 3 of proc(5)'s stat
            rss += int(f[21]) * os.sysconf("SC_PAGE_SIZE")
            cpu += sum(int(x) for x in f[11:15]) / os.sysconf("SC_CLK_TCK")
    return rss / 1024**3, cpu


def timed(cmd, cwd, timeout, max_gb):
    """Runs cmd under /usr/bin/time -v; returns (cpu s, wall s, peak GB, status). Stops it after
    `timeout` seconds of wall time, or once its processes hold more than `max_gb` GB."""
    out = cwd / "time.txt"
    proc = subprocess.Popen(
        ["/usr/bin/time", "-v", "-o", str(out)] + cmd, cwd=cwd, start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )
    status, start, peak = None, time.monotonic(), 0.0
    while status is None:
        try:
            proc.wait(timeout=1.0)
            status = "ok" if proc.returncode == 0 else f"failed ({proc.returncode})"
        except subprocess.TimeoutExpired:
            rss, cpu = group_usage(proc.pid)
            peak = max(peak, rss)
            if rss > max_gb:
                status = f"stopped at {rss:.1f} GB"
            elif time.monotonic() - start > timeout:
                status = f"stopped after {timeout:.0f} s"
            if status is not None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                return cpu, time.monotonic() - start, peak, status
    err = proc.stderr.read()
    text = out.read_text() if out.exists() else ""

    def field(key):
        m = re.search(rf"{key}: ([\d.]+)", text)
        return float(m[1]) if m else 0.0

    cpu = field(r"User time \(seconds\)") + field(r"System time \(seconds\)")
    peak = field(r"Maximum resident set size \(kbytes\)") / 1024**2
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", text)
    wall = sum(float(x) * 60**i for i, x in enumerate(reversed(wall[1].split(":")))) if wall else 0.0
    if "signal" in text and status == "ok":
        status = "killed by a signal"
    if status.startswith("failed"):
        sys.stderr.write(err[-4000:])
    return cpu, wall, peak, status


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("models", nargs="+")
    ap.add_argument("--mode", action="append", choices=["check", "dev", "release"])
    ap.add_argument("--work", type=Path, help="scratch directory (created; default: a temporary one)")
    ap.add_argument("--timeout", type=float, default=3600.0, help="wall seconds per build")
    ap.add_argument("--max-gb", type=float, default=12.0, help="memory at which a build is stopped")
    ap.add_argument("--keep", action="store_true", help="keep the scratch directory")
    a = ap.parse_args()
    modes = a.mode or ["dev"]
    work = a.work or Path(tempfile.mkdtemp(prefix="ocp-compile-times-"))
    work.mkdir(parents=True, exist_ok=True)
    names = ["warmup"] + a.models
    members = ", ".join(f'"{n}"' for n in names)
    (work / "Cargo.toml").write_text(f'[workspace]\nresolver = "3"\nmembers = [{members}]\n')
    shutil.copy(REPO / "Cargo.lock", work / "Cargo.lock")
    # A copy of the unicycle, built first so that the dependencies are not timed.
    write_crate(work, "warmup", "unicycle")
    for n in a.models:
        write_crate(work, n)
    print(f"scratch: {work}", file=sys.stderr)
    print("| model | mode | CPU s | wall s | peak GB | status |\n|---|---|---|---|---|---|", flush=True)
    try:
        for mode in modes:
            r = subprocess.run(cargo_args(mode, "warmup"), cwd=work)
            if r.returncode != 0:
                sys.exit("the warm-up build failed")
            for n in a.models:
                profile = "release" if mode == "release" else "debug"
                for d in (work / "target" / profile / "incremental").glob(f"{n}-*"):
                    shutil.rmtree(d)
                (work / n / "src" / "main.rs").touch()
                cpu, wall, peak, status = timed(cargo_args(mode, n), work, a.timeout, a.max_gb)
                print(f"| {n} | {mode} | {cpu:.1f} | {wall:.1f} | {peak:.2f} | {status} |", flush=True)
        print("\n" + stamp("python3 tools/compile_times.py " + " ".join(sys.argv[1:])))
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
