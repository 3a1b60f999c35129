"""Run f90wrap as a code generator inside the meson build.

f90wrap writes into the current directory and has no output-directory
option, so this script changes into meson's output directory first.
Usage: run_f90wrap.py OUTDIR KIND_MAP SOURCE...

After generation, the calls of the routines in ``RELEASE_GIL`` are wrapped in
``Py_BEGIN_ALLOW_THREADS`` / ``Py_END_ALLOW_THREADS``: f90wrap 0.3 has no
option for it, and the time loop must let a Python thread write the outputs
of the previous interval meanwhile. These routines touch no Python object
(an error is raised afterwards from ierr; f90wrap_abort takes the GIL itself).

The Fortran wrappers raise ``RuntimeError(errmsg)`` when ``ierr /= 0`` and drop ``ierr``.
``tag_error_codes`` puts the code in front of the message, ``"ierr=<code>: <errmsg>"``
(``ERROR_PREFIX``), so that ``pysph_driver.solver.native`` picks the exception class by the code
(``pysph_driver.errors.FORTRAN_ERRORS``), never by the message text.
"""

import os
import re
import subprocess
import sys

RELEASE_GIL = ("advance",)
ERROR_PREFIX = "ierr="
"""The start of every error message of the wrapped kernel: ``ierr=<code>: <errmsg>``."""
WRAPPERS = ("f90wrap_sph_api.f90", "f90wrap_sph_api_data.f90")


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


def tag_error_codes(f90_file: str) -> None:
    """Make every ``call f90wrap_abort(errmsg)`` of a wrapper pass ``ierr=<code>: `` first.

    The codes of ``sph_kinds`` are single digits (``err_setup`` .. ``err_capacity``); a code
    outside 0..9 is tagged 9 so that it still reads as an error of unknown kind.
    """
    with open(f90_file) as f:
        text = f.read()
    call = "call f90wrap_abort(errmsg)"
    tagged = (
        f"call f90wrap_abort('{ERROR_PREFIX}' // achar(48 + min(max(ierr, 0), 9)) // ': ' // trim(errmsg))"
    )
    if call not in text:
        raise SystemExit(f"run_f90wrap.py: no '{call}' in {f90_file}")
    with open(f90_file, "w") as f:
        f.write(text.replace(call, tagged))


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
    for name in WRAPPERS:
        tag_error_codes(name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
