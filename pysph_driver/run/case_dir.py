"""Write a generated case as a legacy SPHysics case directory (docs/spec/formats.md §inputs).

``generate_case_directory(case_file, out_dir)`` = parse + validate + generate +
:func:`write_case_directory`: INDAT, IPART, NORMALS.init (iBC = 1), wavemaker,
gate, obstacle, matlabin, Floating_Bodies.txt, Tsunami_Landslide.txt, RESTART
(``i_restartRun = 2``) and a copy of a type-3 paddle motion file. Every file is
written atomically by the legacy writers.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from ..casefile import parse_case_file
from ..generator import Generated, generate_all
from ..legacy import (
    write_floating_bodies,
    write_gate,
    write_indat,
    write_matlabin,
    write_normals,
    write_obstacle,
    write_particle_file,
    write_tsunami_landslide,
    write_wavemaker,
)
from ..legacy._common import atomic_write_text
from ..legacy.text_outputs import Restart, write_restart
from ..options import StartMode
from .rundir import Manifest, prepare_output_dir

__all__ = ["generate_case_directory", "write_case_directory"]

PathLike = str | os.PathLike[str]


def write_case_directory(generated: Generated, out_dir: PathLike) -> list[Path]:
    """Write the solver inputs of ``generated`` into ``out_dir`` (created if needed).

    Returns
    -------
    list of Path
        The files written, in the order above.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    g = generated
    files = [
        write_indat(g.indat, out / "INDAT"),
        write_particle_file(out / "IPART", g.particles),
    ]
    if g.normals is not None:
        files.append(write_normals(out / "NORMALS.init", g.normals))
    files += [
        write_wavemaker(out / "wavemaker", g.wavemaker),
        write_gate(out / "gate", g.gate),
        write_obstacle(out / "obstacle", g.obstacle),
        write_matlabin(out / "matlabin", g.matlabin),
        write_floating_bodies(out / "Floating_Bodies.txt", g.floating_bodies),
        write_tsunami_landslide(out / "Tsunami_Landslide.txt", g.tsunami),
    ]
    # docs/spec/formats.md §objects: a zero RESTART for a new run with checkpointing
    if g.indat.i_restartRun == StartMode.NEW_CHECKPOINTING:
        files.append(write_restart(out / "RESTART", Restart(0, 0.0, 0, g.indat.dt)))
    if g.paddle_file is not None:
        target = out / g.wavemaker.paddle_fileName
        if Path(g.paddle_file).resolve() != target.resolve():
            tmp = target.with_name(f".{target.name}.tmp")
            shutil.copyfile(g.paddle_file, tmp)
            os.replace(tmp, target)
        files.append(target)
    if g.wedge_positions:
        target = out / "Benchmark_4_initialPositions.dat"
        atomic_write_text(target, g.wedge_positions)
        files.append(target)
    if g.wedge_file is not None:
        target = out / g.wedge_file.name
        if Path(g.wedge_file).resolve() != target.resolve():
            tmp = target.with_name(f".{target.name}.tmp")
            shutil.copyfile(g.wedge_file, tmp)
            os.replace(tmp, target)
        files.append(target)
    return files


def generate_case_directory(
    case_file: PathLike,
    out_dir: PathLike,
    overwrite: bool = False,
    max_particles: int | None = None,
    sphysics_compat: bool = False,
) -> Generated:
    """Parse, validate and generate ``case_file``, and write the case directory ``out_dir``.

    ``max_particles`` is the size limit of `pysph_driver.run.runner.run_case`.
    ``overwrite`` follows `pysph_driver.run.rundir.prepare_output_dir`: only files
    sphdrive wrote are removed, and a directory that holds anything else, the
    current directory or the case file is refused. The files written are
    listed in the directory's manifest. ``sphysics_compat`` builds the original's
    defective solitary wave (`pysph_driver.generator.generate_all`).

    Raises
    ------
    RunDirectoryError
        ``out_dir`` is refused (see above) or cannot be written.
    CaseFileError
        For an invalid case or a missing type-3 paddle file (looked for beside the case file).
    """
    from .runner import check_case_size

    case = parse_case_file(case_file)
    check_case_size(case, max_particles)
    generated = generate_all(case, sphysics_compat=sphysics_compat)
    protect = [Path(case_file)] + ([Path(generated.paddle_file)] if generated.paddle_file else [])
    out = prepare_output_dir(Path(out_dir), overwrite, protect=protect)
    Manifest(out).add(write_case_directory(generated, out))
    return generated
