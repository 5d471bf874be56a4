#!/usr/bin/env python3
"""A caching stand-in for `gcc` in CasADi's shell JIT compiler (solve.py passes it as `compiler`).

CasADi calls `<compiler> <flags> -c <source.c> -o <object.o>` with a random file name each time,
which defeats ccache. This wrapper keys the object file on the source text, the flags and the
compiler version, and copies a cached object when there is one; otherwise it runs the real compiler
(`$FATROP_SUITE_CC`, default gcc) and stores the result in `$FATROP_SUITE_JIT_CACHE`
(default /tmp/fatrop_suite_jit_cache). Stdlib only.
"""
import hashlib
import os
import shutil
import subprocess
import sys


def main(argv):
    cc = os.environ.get("FATROP_SUITE_CC", "gcc")
    cache = os.environ.get("FATROP_SUITE_JIT_CACHE", "/tmp/fatrop_suite_jit_cache")
    if "-c" not in argv or "-o" not in argv:
        return subprocess.call([cc] + argv)
    i_src, i_out = argv.index("-c") + 1, argv.index("-o") + 1
    src, out = argv[i_src], argv[i_out]
    flags = [a for i, a in enumerate(argv) if i not in (i_src, i_out)]
    h = hashlib.sha256()
    h.update(subprocess.run([cc, "--version"], capture_output=True).stdout)
    h.update(" ".join(flags).encode())
    with open(src, "rb") as f:
        h.update(f.read())
    key = os.path.join(cache, h.hexdigest() + ".o")
    if os.path.exists(key):
        shutil.copyfile(key, out)
        return 0
    rc = subprocess.call([cc] + argv)
    if rc == 0:
        os.makedirs(cache, exist_ok=True)
        tmp = f"{key}.{os.getpid()}.tmp"
        shutil.copyfile(out, tmp)
        os.replace(tmp, key)
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
