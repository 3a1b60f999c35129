!> Cost of one OpenMP parallel loop (fork, a loop over 5 000 doubles, join), the
!> unit the kernel pays about ten times per time step. Run by run.sh under
!> several waiting policies; see docs/benchmarks.md, "Waiting threads".
program fork_join
  use omp_lib, only: omp_get_wtime
  implicit none
  integer, parameter :: n = 5000, reps = 20000
  real(kind(1.0d0)) :: a(n), t0, t1
  integer :: r, i
  a = 1.0d0
  t0 = omp_get_wtime()
  do r = 1, reps
     !$omp parallel do schedule(static)
     do i = 1, n
        a(i) = a(i) * 1.0000001d0
     end do
     !$omp end parallel do
  end do
  t1 = omp_get_wtime()
  print '(f8.2,a,es10.3)', (t1 - t0) / reps * 1.0d6, ' us per parallel loop; checksum ', sum(a)
end program fork_join
