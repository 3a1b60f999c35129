project('sphdrive', 'c', 'fortran',
  version: '0.1.0',   # the package version, the only place it is written (pyproject: dynamic)
  license: 'GPL-3.0-or-later',
  meson_version: '>=1.4',
  default_options: ['buildtype=release', 'warning_level=1', 'b_lto=true'])

py = import('python').find_installation(pure: false)
np_dep = dependency('numpy')
omp_dep = dependency('openmp', language: 'fortran', required: get_option('openmp'))
# MPI slabs along x (-Dmpi=true; .ci/run_mpi): the communication layer sph_comm over
# mpi_f08, else its one-rank twin; the decomposition (sph_decomp) is in both builds.
use_mpi = get_option('mpi')
mpi_dep = []
if use_mpi
  mpi_dep = dependency('mpi', language: 'fortran')
endif
comm_impl = use_mpi ? 'sph_comm_mpi' : 'sph_comm_serial'
comm_src = files('fortran' / comm_impl + '.f90') + [configure_file(input: 'fortran/sph_comm.f90.in',
  output: 'sph_comm.f90', configuration: {'COMM_MODULE': comm_impl})]
if get_option('native')
  add_project_arguments('-march=native', language: ['c', 'fortran'])
endif
# Let the compiler inline across the kernel's modules (the kernel, the minimum image, ...):
# inside the extension nothing needs symbol interposition, and only PyInit is exported.
# The inline budget lets LTO inline the kernel functions into the pair loops.
inline_args = ['-fno-semantic-interposition', '--param=max-inline-insns-auto=400']
# -fno-trapping-math: the pair loops compute masked terms (divisions included)
# unconditionally, so that they vectorise; no floating-point trap is enabled.
add_project_arguments('-fno-range-check', '-fvisibility=hidden', '-fno-trapping-math', inline_args,
  language: 'fortran')
# The checked build (-Dchecked=true, its own build directory; .ci/run_checked): bounds and
# pointer checks, and floating-point traps. -ffpe-trap alone has no effect in an extension
# module (gfortran sets the traps in a Fortran main program), so sph_build tells sph_api to
# switch them on around each kernel call; -ftrapping-math undoes -fno-trapping-math above.
checked = get_option('checked')
if checked
  add_project_arguments('-g', '-fcheck=all', '-ffpe-trap=invalid,zero,overflow', '-ftrapping-math',
    '-fno-lto', language: 'fortran')
endif
# The fused pair loops of sph_ac_fused: one module per kernel and x-periodicity from one
# template (sph_ac_fused_<kernel>[_periodic]; the tensile correction is on for the Gaussian
# and cubic kernels).
fused_src = []
foreach kt : [['wendland', '.false.'], ['quadratic', '.false.'], ['cubic', '.true.'], ['gaussian', '.true.']]
  foreach per : [['', '.false.', 'not periodic'], ['_periodic', '.true.', 'x-periodic']]
    fused_src += configure_file(input: 'fortran/sph_ac_fused_pairs.f90.in',
      output: 'sph_ac_fused_' + kt[0] + per[0] + '.f90',
      configuration: {'KERNEL': kt[0], 'NAME': kt[0] + per[0], 'TENSILE': kt[1], 'PERIODIC': per[1],
        'PERIODIC_WORDS': per[2]})
  endforeach
endforeach
build_src = configure_file(input: 'fortran/sph_build.f90.in', output: 'sph_build.f90',
  configuration: {'FPE_TRAPS': checked ? '.true.' : '.false.'})
add_project_link_arguments(inline_args, language: 'fortran')

# The kernel, in dependency order (meson's scanner orders the .mod files).
kernel_src = [build_src] + fused_src + files(
  'fortran/sph_kinds.f90',
  'fortran/sph_types.f90',
  'fortran/sph_kernel.f90',
  'fortran/sph_eos.f90',
  'fortran/sph_riemann.f90',
  'fortran/sph_divide.f90',
  'fortran/sph_neighbours.f90',
  'fortran/sph_boundary.f90',
  'fortran/sph_ac_modern.f90',
  'fortran/sph_pair_types.f90',
  'fortran/sph_ac_riemann.f90',
  'fortran/sph_ac_floating.f90',
  'fortran/sph_ac_fused.f90',
  'fortran/sph_ac.f90',
  'fortran/sph_timestep.f90',
  'fortran/sph_limits.f90',
  'fortran/sph_energy.f90',
  'fortran/sph_viscosity.f90',
  'fortran/sph_gradients.f90',
  'fortran/sph_sps_dynamic.f90',
  'fortran/sph_moving.f90',
  'fortran/sph_floating.f90',
  'fortran/sph_density_filter.f90',
  'fortran/sph_budget.f90',
  'fortran/sph_shift.f90',
) + comm_src + files(
  'fortran/sph_decomp_slabs.f90',
  'fortran/sph_decomp.f90',
  'fortran/sph_evaluate.f90',
  'fortran/sph_step_riemann.f90',
  'fortran/sph_step.f90',
  'fortran/sph_ini.f90',
  'fortran/sph_fields.f90',
  'fortran/sph_solver.f90',
  'fortran/sph_checkpoint.f90',
  'fortran/sph_handles.f90',
  'fortran/sph_api.f90',
  'fortran/sph_api_data.f90',
)

# f90wrap wraps the two flat API modules only (and the kinds they name): no
# derived type crosses the language boundary. One f90wrap_<file>.f90 per input.
wrap_src = files('fortran/sph_kinds.f90', 'fortran/sph_api.f90', 'fortran/sph_api_data.f90')
kind_map = files('fortran/kind_map')
wrap = custom_target('f90wrap',
  input: wrap_src,
  output: ['f90wrap_sph_kinds.f90', 'f90wrap_sph_api.f90', 'f90wrap_sph_api_data.f90', '_sphwrap.py',
           '__sphwrap.c'],
  command: [py, files('fortran/run_f90wrap.py'), '@OUTDIR@', kind_map, '@INPUT@'],
  depend_files: kind_map,
  install: true,
  install_dir: [false, false, false, py.get_install_dir() / 'pysph_driver', false])

py.extension_module('_sph',
  [kernel_src, wrap[0], wrap[1], wrap[2], wrap[4]],
  dependencies: [np_dep, omp_dep, mpi_dep],
  subdir: 'pysph_driver',
  install: true)

install_subdir('pysph_driver', install_dir: py.get_install_dir(),
  exclude_directories: ['__pycache__'])
