"""Run f90wrap as a code generator inside the meson build.

f90wrap writes into the current directory and has no output-directory
option, so this script changes into meson's output directory first.
Usage: run_f90wrap.py OUTDIR KIND_MAP SOURCE...

After generation, the calls of the routines in ``RELEASE_GIL`` are wrapped in
``Py_BEGIN_ALLOW_THREADS`` / ``Py_END_ALLOW_THREADS``: f90wrap 0.3 has no
option for it, and the time loop must let a Python thread write the outputs
of the previous interval meanwhile. These routines touch no Python object
(an error is raised afterwards from ierr; f90wrap_abort takes the GIL itself).
"""

import os
import re
import subprocess
import sys

RELEASE_GIL = ("advance",)


def release_gil(c_file: str) -> None:
    """Wrap the Fortran call of every routine in RELEASE_GIL; fail if one is not found."""
    with open(c_file) as f:
        text = f.read()
    for name in RELEASE_GIL:
        pattern = re.compile(r"^(\s*)(F90WRAP_F_SYMBOL\(f90wrap_sph_api__" + name + r"\)\(.*\);)$", re.MULTILINE)
        text, n = pattern.subn(r"\1Py_BEGIN_ALLOW_THREADS\n\1\2\n\1Py_END_ALLOW_THREADS", text)
        if n != 1:
            raise SystemExit(f"run_f90wrap.py: the call of sph_api::{name} was not found once in {c_file}")
    with open(c_file, "w") as f:
        f.write(text)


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
    release_gil("__sphwrap.c")
    return 0


if __name__ == "__main__":
    sys.exit(main())
