"""Run f90wrap as a code generator inside the meson build.

f90wrap writes into the current directory and has no output-directory
option, so this script changes into meson's output directory first.
Usage: run_f90wrap.py OUTDIR KIND_MAP SOURCE...
"""

import os
import subprocess
import sys


def main() -> int:
    outdir, kind_map, *sources = sys.argv[1:]
    kind_map = os.path.abspath(kind_map)
    sources = [os.path.abspath(s) for s in sources]
    os.chdir(outdir)
    cmd = [sys.executable, "-m", "f90wrap", "-m", "_sphwrap", "-k", kind_map, "--direct-c",
           "--f90-mod-name", "pysph_driver._sph", *sources]
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stdout + result.stderr)
    return result.returncode


if __name__ == "__main__":
    sys.exit(main())
