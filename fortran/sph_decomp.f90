!> Slab decomposition along x (docs/mpi.md): the fluid and boundary particles
!> are owned by the rank whose slab [cuts(r), cuts(r+1)) holds them; a rank
!> computes the rates of its own particles only, from its own particles and
!> ghost copies of the other ranks' particles within the list radius.
!>
!> The state arrays stay replicated in slot order on every rank (every rank
!> holds all np slots; a particle that is neither owned nor a ghost here is
!> parked with iflag = 0, so that every loop of the kernel skips it), and the
!> slot order is the serial one: at a list rebuild the owners' positions are
!> gathered on every rank and the serial binning and reorder run on all of
!> them; the neighbour list is then built from the owned and ghost particles
!> on the same cell grid. Each particle's neighbours are visited in the serial
!> order and every global reduction is exact (maxima, minima, integer sums),
!> so the results are bit-identical to the serial run for any rank count.
!> Per evaluation: ghosts get their owners' fields (a point-to-point exchange,
!> nhalo doubles per ghost); one sum of (stale list, lost particles); one
!> all-gather of the step's candidates. Per rebuild: an all-gather of (id, x,
!> z, iflag) of every particle, and, at the start of a step, new cuts if the
!> slabs' particle counts are imbalanced by more than lb_threshold, and the
!> migration of the full state (nfull doubles) of the particles that changed slab.
!> Communication goes through sph_comm (MPI, or one rank without MPI).
module sph_decomp
  use sph_kinds, only: wp, err_ok, err_setup, err_instability
  use sph_types, only: sph_config, sph_state, kind_fluid
  use sph_divide, only: cell_grid, bin_particles, reorder_state, ensure_int, ensure_real
  use sph_neighbours, only: neighbour_list
  use sph_limits, only: check_stability
  use sph_riemann, only: riemann_none
  use sph_comm, only: comm_t, comm_attach, comm_allreduce_int, comm_allgather_real, comm_allgatherv_real, &
       comm_exchange_real, comm_bcast_string, op_sum, op_max, op_min
  use sph_decomp_slabs, only: decomp_t, nfull, full_array, pack_full, unpack_full, place_cuts, rebalance, &
       slab_of, offsets, alloc_int, alloc_int0, tick, tock, collective
  use, intrinsic :: iso_fortran_env, only: int64
  implicit none
  private

  integer, parameter :: nhalo = 13   !< doubles of a ghost's refresh
  !> The fields a ghost gets from its owner before every evaluation (codes of full_array):
  !> x, z, u, w, rho, p, mass, cs, te, the lagged SPS stress and iflag.
  integer, parameter :: halo_fields(nhalo) = [1, 2, 3, 4, 5, 6, 7, 8, 9, 28, 29, 30, 40]
  !> ... and, under KGC, the L matrices after kgc_matrices (decomp_refresh_kgc).
  integer, parameter :: kgc_fields(4) = [36, 37, 38, 39]
  integer, parameter, public :: decomp_nstat = 15

  public :: decomp_t
  public :: decomp_attach, decomp_refresh, decomp_rebuild, decomp_reduce_rates
  public :: decomp_refresh_kgc, decomp_check_stability, decomp_agree_stop, decomp_gather, decomp_stats

contains

  !> Start the decomposition of a ready, replicated run over the communicator
  !> with Fortran handle `fcomm` (< 0: one rank, no MPI): static cuts at the
  !> quantiles of the particles' x, ownership by slab. Refuses the options
  !> whose state or pair sums are not decomposed yet (one message).
  subroutine decomp_attach(dc, cfg, st, fcomm, ierr, errmsg)
    type(decomp_t), intent(inout) :: dc
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(in) :: st
    integer, intent(in) :: fcomm
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: s, p

    ierr = err_setup
    if (st%x_period > 0.0_wp) then
       errmsg = 'MPI decomposition: X-periodic domains are not decomposed yet; run serially'
    else if (st%fb%n > 0) then
       errmsg = 'MPI decomposition: floating bodies are not decomposed yet; run serially'
    else if (cfg%i_riemann /= riemann_none) then
       errmsg = 'MPI decomposition: Riemann-solver SPH is not decomposed yet; run serially'
    else if (cfg%i_budget == 1) then
       errmsg = 'MPI decomposition: the energy budget is not decomposed yet; run serially'
    else if (cfg%i_shifting /= 0) then
       errmsg = 'MPI decomposition: particle shifting is not decomposed yet; run serially'
    else if (cfg%i_sps /= 0) then
       errmsg = 'MPI decomposition: the dynamic SPS model is not decomposed yet; run serially'
    else if (cfg%i_density_diffusion /= 0 .or. cfg%i_pressure_gradient /= 0) then
       errmsg = 'MPI decomposition: the modern scheme (density diffusion, corrected pressure gradient) ' // &
            'is not decomposed yet; run serially'
    else
       ierr = err_ok
    end if
    if (ierr /= err_ok) return
    call comm_attach(dc%c, fcomm, ierr, errmsg)
    if (ierr /= err_ok) return
    p = dc%c%size
    if (allocated(dc%cuts)) deallocate (dc%cuts)
    allocate (dc%cuts(0:p))
    call place_cuts(dc, st)
    call alloc_int(dc%owner, st%np)
    if (allocated(dc%ghost)) deallocate (dc%ghost)
    allocate (dc%ghost(st%np), source=.false.)
    do s = 1, st%np
       dc%owner(st%id(s)) = slab_of(dc, st%x(s))
    end do
    call alloc_int0(dc%scount, p); call alloc_int0(dc%sdisp, p)
    call alloc_int0(dc%rcount, p); call alloc_int0(dc%rdisp, p)
    call alloc_int0(dc%cnt, p); call alloc_int0(dc%cnt2, p)
    call alloc_int0(dc%dsp, p); call alloc_int0(dc%dsp2, p)
    dc%nlost0 = st%nlost - count(st%iflag(1:st%np) == 0 .and. st%kind(1:st%np) == kind_fluid)
    dc%lists = .false.
    dc%active = .true.
  end subroutine decomp_attach

  !> Before the pair sums of an evaluation (and of the filter and vorticity):
  !> refresh the ghosts, park the particles that are neither owned nor ghosts,
  !> and agree on the lost count and on whether the list is stale.
  subroutine decomp_refresh(dc, st, nl, stale)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout), target :: st
    type(neighbour_list), intent(in) :: nl
    logical, intent(out) :: stale
    integer :: s, idp, a(2)
    real(wp) :: d2max, ddx, ddz
    integer(int64) :: t0

    dc%evaluations = dc%evaluations + 1.0_wp
    if (dc%lists) call halo_exchange(dc, st, halo_fields)
    call park_remote(dc, st)
    a = 0
    if (.not. nl%valid .or. nl%n /= st%np) then
       a(1) = 1
    else
       d2max = 0.0_wp
       do s = 1, st%np
          idp = st%id(s)
          if (dc%owner(idp) /= dc%c%rank .and. .not. dc%ghost(idp)) cycle
          ddx = st%x(s) - nl%xref(s)   ! not periodic (refused)
          ddz = st%z(s) - nl%zref(s)
          d2max = max(d2max, ddx * ddx + ddz * ddz)
       end do
       if (.not. (d2max <= nl%half_skin2)) a(1) = 1
    end if
    do s = 1, st%np
       if (st%iflag(s) == 0 .and. st%kind(s) == kind_fluid .and. dc%owner(st%id(s)) == dc%c%rank) a(2) = a(2) + 1
    end do
    call tick(t0)
    call comm_allreduce_int(dc%c, a, op_sum)
    call tock(dc, t0)
    call collective(dc, 4.0_wp * size(a))
    stale = (a(1) > 0)
    st%nlost = dc%nlost0 + a(2)
  end subroutine decomp_refresh

  !> A list rebuild, on every rank: every particle's (x, z, iflag) from its
  !> owner, the serial binning (and, with `reorder`, the serial reorder and
  !> the migration of the particles that changed slab), the halo lists, the
  !> ghosts' fields, and the owned and ghost particles binned on the same grid
  !> (the ghosts get no list of their own).
  subroutine decomp_rebuild(dc, st, cg, rc, pad, reorder, perm, tmp, itmp, ierr, errmsg)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout), target :: st
    type(cell_grid), intent(inout) :: cg
    real(wp), intent(in) :: rc, pad
    logical, intent(in) :: reorder
    integer, allocatable, intent(inout) :: perm(:), itmp(:)
    real(wp), allocatable, intent(inout) :: tmp(:)
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg

    dc%rebuilds = dc%rebuilds + 1.0_wp
    call gather_positions(dc, st)
    call bin_particles(cg, st%x, st%z, st%iflag, rc, pad, st%xmin_container, st%x_period, ierr, errmsg)
    if (ierr /= err_ok) return
    if (reorder) then
       call reorder_state(st, cg, perm, tmp, itmp)
       call rebalance(dc, st)
       call migrate(dc, st)
    end if
    call halo_lists(dc, st, rc)
    call halo_exchange(dc, st, halo_fields)
    call park_remote(dc, st)
    call bin_local(dc, cg, st)
  end subroutine decomp_rebuild

  !> Under KGC: the ghosts get their owners' L matrices (after kgc_matrices,
  !> before the pair sums that correct the kernel gradient with them).
  subroutine decomp_refresh_kgc(dc, st)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout) :: st
    call halo_exchange(dc, st, kgc_fields)
  end subroutine decomp_refresh_kgc

  !> After the pair sums: the step's reductions over all ranks, exactly as the
  !> serial ac_rates makes them: vmax and csmax are maxima; the largest force
  !> (|a|^2 of each rank's best, from `best_f`) with ties to the smallest
  !> index, and its rates copied into its slot here, so that
  !> variable_time_step computes the serial dt1 on every rank.
  subroutine decomp_reduce_rates(dc, st, best_f, vmax, csmax, imax)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout) :: st
    real(wp), intent(in) :: best_f(:)
    real(wp), intent(inout) :: vmax, csmax
    integer, intent(inout) :: imax
    real(wp) :: mine(6)
    real(wp), allocatable :: cand(:)
    real(wp) :: fbest, idbest
    integer :: r, k, s
    integer(int64) :: t0

    mine = [maxval(best_f), real(huge(1), wp), 0.0_wp, 0.0_wp, vmax, csmax]
    if (imax < huge(1)) then
       s = st%slot(imax)
       mine(2:4) = [real(imax, wp), st%dudt(s), st%dwdt(s)]
    end if
    allocate (cand(6 * dc%c%size))
    call tick(t0)
    call comm_allgather_real(dc%c, mine, cand)
    call tock(dc, t0)
    call collective(dc, 8.0_wp * size(cand))
    fbest = -huge(1.0_wp)
    idbest = real(huge(1), wp)
    k = 0
    do r = 0, dc%c%size - 1
       vmax = max(vmax, cand(6 * r + 5))
       csmax = max(csmax, cand(6 * r + 6))
       if (cand(6 * r + 2) >= real(huge(1), wp)) cycle
       if (cand(6 * r + 1) > fbest .or. (cand(6 * r + 1) == fbest .and. cand(6 * r + 2) < idbest)) then
          fbest = cand(6 * r + 1)
          idbest = cand(6 * r + 2)
          k = r
       end if
    end do
    if (idbest >= real(huge(1), wp)) then
       imax = huge(1)
       return
    end if
    imax = nint(idbest)
    s = st%slot(imax)
    st%dudt(s) = cand(6 * k + 3)
    st%dwdt(s) = cand(6 * k + 4)
  end subroutine decomp_reduce_rates

  !> check_stability over the owned particles, agreed by all ranks: a bad
  !> particle anywhere (the smallest index, its owner's message) comes first,
  !> as in the serial check; the time-step and lost-particle checks are global.
  subroutine decomp_check_stability(dc, cfg, st, ierr, errmsg)
    type(decomp_t), intent(inout) :: dc
    type(sph_config), intent(in) :: cfg
    type(sph_state), intent(inout) :: st
    integer, intent(out) :: ierr
    character(len=*), intent(inout) :: errmsg
    integer :: a(1)
    integer(int64) :: t0

    call mask_ghosts(dc, st, .true.)
    call check_stability(cfg, st, ierr, errmsg)
    call mask_ghosts(dc, st, .false.)
    a(1) = huge(1)
    if (ierr /= err_ok .and. st%err_particle > 0) a(1) = st%err_particle
    call tick(t0)
    call comm_allreduce_int(dc%c, a, op_min)
    call collective(dc, 4.0_wp)
    if (a(1) < huge(1)) then
       call comm_bcast_string(dc%c, errmsg, dc%owner(a(1)))
       call collective(dc, real(len(errmsg), wp))
       ierr = err_instability
       st%err_time = st%time
       st%err_step = st%itime
       st%err_particle = a(1)
    end if
    call tock(dc, t0)
  end subroutine decomp_check_stability

  !> The stop request of any rank stops every rank before the same step.
  integer function decomp_agree_stop(dc, flag) result(agreed)
    type(decomp_t), intent(inout) :: dc
    integer, intent(in) :: flag
    integer :: a(1)
    integer(int64) :: t0
    a(1) = flag
    call tick(t0)
    call comm_allreduce_int(dc%c, a, op_max)
    call tock(dc, t0)
    call collective(dc, 4.0_wp)
    agreed = a(1)
  end function decomp_agree_stop

  !> Collective: rank 0 receives the full state of every particle from its
  !> owner, so that its state is the whole run (output, checkpoints); the
  !> other ranks' slots are parked again at the next evaluation.
  subroutine decomp_gather(dc, st)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout), target :: st
    integer :: s, r, me, n
    integer(int64) :: t0
    me = dc%c%rank
    dc%cnt = 0; dc%cnt2 = 0; dc%dsp = 0; dc%dsp2 = 0
    do s = 1, st%np
       r = dc%owner(st%id(s))
       if (me /= 0 .and. r == me) dc%cnt(0) = dc%cnt(0) + nfull
       if (me == 0 .and. r /= 0) dc%cnt2(r) = dc%cnt2(r) + nfull
    end do
    call offsets(dc%cnt2, dc%dsp2)
    call ensure_real(dc%sbuf, max(dc%cnt(0), 1))
    call ensure_real(dc%rbuf, max(sum(dc%cnt2), 1))
    n = 0
    if (me /= 0) then
       do s = 1, st%np
          if (dc%owner(st%id(s)) /= me) cycle
          call pack_full(st, s, dc%sbuf(n + 1:n + nfull))
          n = n + nfull
       end do
    end if
    call tick(t0)
    call comm_exchange_real(dc%c, dc%sbuf, dc%cnt, dc%dsp, dc%rbuf, dc%cnt2, dc%dsp2, n)
    call tock(dc, t0)
    if (me /= 0) return
    dc%cnt = dc%dsp2
    do s = 1, st%np
       r = dc%owner(st%id(s))
       if (r == 0) cycle
       call unpack_full(st, s, dc%rbuf(dc%cnt(r) + 1:dc%cnt(r) + nfull))
       dc%cnt(r) = dc%cnt(r) + nfull
    end do
  end subroutine decomp_gather

  !> Statistics of this rank: size, rank, owned, ghosts, halo bytes and
  !> messages sent, particles migrated in, list rebuilds, evaluations, wall
  !> seconds in communication, the cut to the left and to the right [m], the
  !> rebalances so far, and the collectives and the bytes of their results here.
  subroutine decomp_stats(dc, st, values)
    type(decomp_t), intent(in) :: dc
    type(sph_state), intent(in) :: st
    real(wp), intent(out) :: values(decomp_nstat)
    integer :: s, owned
    values = 0.0_wp
    if (.not. dc%active) return
    owned = 0
    do s = 1, st%np
       if (dc%owner(st%id(s)) == dc%c%rank .and. st%iflag(s) /= 0) owned = owned + 1
    end do
    values = [real(dc%c%size, wp), real(dc%c%rank, wp), real(owned, wp), real(count(dc%ghost), wp), &
         dc%halo_bytes, dc%halo_msgs, dc%migrated, dc%rebuilds, dc%evaluations, dc%comm_s, &
         dc%cuts(dc%c%rank), dc%cuts(dc%c%rank + 1), dc%rebalances, dc%coll_calls, dc%coll_bytes]
  end subroutine decomp_stats

  ! -- internals ---------------------------------------------------------------

  !> Every particle's (id, x, z, iflag) from its owner, on every rank.
  subroutine gather_positions(dc, st)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout) :: st
    integer :: s, n, k, idp, me
    integer(int64) :: t0
    me = dc%c%rank
    dc%cnt = 0
    do s = 1, st%np
       k = dc%owner(st%id(s))
       dc%cnt(k) = dc%cnt(k) + 4
    end do
    call ensure_real(dc%sbuf, max(dc%cnt(me), 1))
    call ensure_real(dc%gbuf, max(sum(dc%cnt), 1))
    n = 0
    do s = 1, st%np
       if (dc%owner(st%id(s)) /= me) cycle
       dc%sbuf(n + 1:n + 4) = [real(st%id(s), wp), st%x(s), st%z(s), real(st%iflag(s), wp)]
       n = n + 4
    end do
    call tick(t0)
    call comm_allgatherv_real(dc%c, dc%sbuf, dc%cnt, dc%gbuf)
    call tock(dc, t0)
    call collective(dc, 8.0_wp * sum(dc%cnt))
    do k = 1, sum(dc%cnt), 4
       idp = nint(dc%gbuf(k))
       s = st%slot(idp)
       st%x(s) = dc%gbuf(k + 1)
       st%z(s) = dc%gbuf(k + 2)
       st%iflag(s) = nint(dc%gbuf(k + 3))
    end do
    dc%ghost = .false.
  end subroutine gather_positions

  !> At the start of a step: the active particles that left their slab move
  !> to the new owner with their whole state (everyone knows every position,
  !> so both sides know the counts; records in slot order).
  subroutine migrate(dc, st)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout), target :: st
    integer :: s, r, o, me, n, idp
    integer(int64) :: t0
    me = dc%c%rank
    dc%cnt = 0; dc%cnt2 = 0
    do s = 1, st%np
       if (st%iflag(s) == 0) cycle
       o = dc%owner(st%id(s))
       r = slab_of(dc, st%x(s))
       if (r == o) cycle
       if (o == me) dc%cnt(r) = dc%cnt(r) + nfull
       if (r == me) dc%cnt2(o) = dc%cnt2(o) + nfull
    end do
    call offsets(dc%cnt, dc%dsp)
    call offsets(dc%cnt2, dc%dsp2)
    call ensure_real(dc%sbuf, max(sum(dc%cnt), 1))
    call ensure_real(dc%rbuf, max(sum(dc%cnt2), 1))
    dc%cnt = dc%dsp
    do s = 1, st%np
       if (st%iflag(s) == 0) cycle
       o = dc%owner(st%id(s))
       r = slab_of(dc, st%x(s))
       if (r == o .or. o /= me) cycle
       call pack_full(st, s, dc%sbuf(dc%cnt(r) + 1:dc%cnt(r) + nfull))
       dc%cnt(r) = dc%cnt(r) + nfull
    end do
    dc%cnt = dc%cnt - dc%dsp
    call tick(t0)
    call comm_exchange_real(dc%c, dc%sbuf, dc%cnt, dc%dsp, dc%rbuf, dc%cnt2, dc%dsp2, n)
    call tock(dc, t0)
    dc%halo_msgs = dc%halo_msgs + n
    dc%halo_bytes = dc%halo_bytes + 8.0_wp * sum(dc%cnt)
    dc%cnt = dc%dsp2
    do s = 1, st%np
       if (st%iflag(s) == 0) cycle
       idp = st%id(s)
       o = dc%owner(idp)
       r = slab_of(dc, st%x(s))
       if (r == o) cycle
       if (r == me) then
          call unpack_full(st, s, dc%rbuf(dc%cnt(o) + 1:dc%cnt(o) + nfull))
          dc%cnt(o) = dc%cnt(o) + nfull
          dc%migrated = dc%migrated + 1.0_wp
       end if
       dc%owner(idp) = r
    end do
  end subroutine migrate

  !> The halo lists from the current (gathered) positions: a particle is a
  !> ghost on rank r when it is active, owned elsewhere and within the list
  !> radius `rc` of the x range of r's active particles, so that every list
  !> neighbour of r's particles is there.
  subroutine halo_lists(dc, st, rc)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(in) :: st
    real(wp), intent(in) :: rc
    real(wp) :: xlo(0:dc%c%size - 1), xhi(0:dc%c%size - 1)
    integer :: s, r, o, me, pass, ns, nr
    me = dc%c%rank
    xlo = huge(1.0_wp)
    xhi = -huge(1.0_wp)
    do s = 1, st%np
       if (st%iflag(s) == 0) cycle
       o = dc%owner(st%id(s))
       xlo(o) = min(xlo(o), st%x(s))
       xhi(o) = max(xhi(o), st%x(s))
    end do
    xlo = xlo - rc
    xhi = xhi + rc
    do pass = 1, 2
       dc%scount = 0; dc%rcount = 0
       do s = 1, st%np
          if (st%iflag(s) == 0) cycle
          o = dc%owner(st%id(s))
          if (o == me) then
             do r = 0, dc%c%size - 1
                if (r == me .or. st%x(s) < xlo(r) .or. st%x(s) > xhi(r)) cycle
                if (pass == 2) dc%sslot(dc%sdisp(r) + dc%scount(r) + 1) = s
                dc%scount(r) = dc%scount(r) + 1
             end do
          else if (st%x(s) >= xlo(me) .and. st%x(s) <= xhi(me)) then
             if (pass == 2) then
                dc%rslot(dc%rdisp(o) + dc%rcount(o) + 1) = s
                dc%ghost(st%id(s)) = .true.
             end if
             dc%rcount(o) = dc%rcount(o) + 1
          end if
       end do
       if (pass == 1) then
          call offsets(dc%scount, dc%sdisp)
          call offsets(dc%rcount, dc%rdisp)
          ns = sum(dc%scount); nr = sum(dc%rcount)
          call alloc_int(dc%sslot, ns)
          call alloc_int(dc%rslot, nr)
       end if
    end do
    dc%lists = .true.
  end subroutine halo_lists

  !> The ghosts get their owners' values of `fields` (codes of full_array).
  subroutine halo_exchange(dc, st, fields)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout), target :: st
    integer, intent(in) :: fields(:)
    integer :: k, m, n, ns, nr, nf
    real(wp), pointer :: a(:)
    integer(int64) :: t0
    nf = size(fields)
    ns = sum(dc%scount)
    nr = sum(dc%rcount)
    call ensure_real(dc%sbuf, max(nf * ns, 1))
    call ensure_real(dc%rbuf, max(nf * nr, 1))
    do m = 1, nf
       if (fields(m) == nfull) then
          do k = 1, ns
             dc%sbuf(nf * (k - 1) + m) = real(st%iflag(dc%sslot(k)), wp)
          end do
       else
          a => full_array(st, fields(m))
          do k = 1, ns
             dc%sbuf(nf * (k - 1) + m) = a(dc%sslot(k))
          end do
       end if
    end do
    call tick(t0)
    call comm_exchange_real(dc%c, dc%sbuf, nf * dc%scount, nf * dc%sdisp, dc%rbuf, nf * dc%rcount, &
         nf * dc%rdisp, n)
    call tock(dc, t0)
    dc%halo_msgs = dc%halo_msgs + n
    dc%halo_bytes = dc%halo_bytes + 8.0_wp * nf * ns
    do m = 1, nf
       if (fields(m) == nfull) then
          do k = 1, nr
             st%iflag(dc%rslot(k)) = nint(dc%rbuf(nf * (k - 1) + m))
          end do
       else
          a => full_array(st, fields(m))
          do k = 1, nr
             a(dc%rslot(k)) = dc%rbuf(nf * (k - 1) + m)
          end do
       end if
    end do
  end subroutine halo_exchange

  !> iflag = 0 for the particles that are neither owned nor ghosts here.
  subroutine park_remote(dc, st)
    type(decomp_t), intent(in) :: dc
    type(sph_state), intent(inout) :: st
    integer :: s, idp
    do s = 1, st%np
       idp = st%id(s)
       if (dc%owner(idp) /= dc%c%rank .and. .not. dc%ghost(idp)) st%iflag(s) = 0
    end do
  end subroutine park_remote

  !> Park the ghosts (`on`: iflag = 0, the values kept in gflag) or restore them.
  subroutine mask_ghosts(dc, st, on)
    type(decomp_t), intent(inout) :: dc
    type(sph_state), intent(inout) :: st
    logical, intent(in) :: on
    integer :: k, n
    n = sum(dc%rcount)
    if (on) then
       call ensure_int(dc%gflag, max(n, 1))
       do k = 1, n
          dc%gflag(k) = st%iflag(dc%rslot(k))
          st%iflag(dc%rslot(k)) = 0
       end do
    else
       do k = 1, n
          st%iflag(dc%rslot(k)) = dc%gflag(k)
       end do
    end if
  end subroutine mask_ghosts

  !> Bin the particles with iflag /= 0 (owned and ghosts) on the grid of the
  !> last bin_particles (sph_divide: same cells, counting sort, slot order
  !> within a cell); the ghosts then leave their cell of the slot map, so that
  !> the list has no entries of their own.
  subroutine bin_local(dc, cg, st)
    type(decomp_t), intent(in) :: dc
    type(cell_grid), intent(inout) :: cg
    type(sph_state), intent(in) :: st
    integer :: i, c, kx, kz, n, s
    cg%pcell(1:st%np) = 0
    if (cg%ncell == 0) return
    cg%cell_start(1:cg%ncell + 1) = 0
    n = 0
    do i = 1, st%np
       if (st%iflag(i) == 0) cycle
       kx = min(max(int((st%x(i) - cg%xmin) / cg%side_x) + 1, 1), cg%ncx)
       kz = int((st%z(i) - cg%zmin) / cg%side) + 1
       c = kz + (kx - 1) * cg%ncz
       cg%pcell(i) = c
       cg%cell_start(c + 1) = cg%cell_start(c + 1) + 1
       n = n + 1
    end do
    cg%n = n
    cg%cell_start(1) = 1
    do c = 1, cg%ncell
       cg%cell_start(c + 1) = cg%cell_start(c + 1) + cg%cell_start(c)
    end do
    do i = 1, st%np
       c = cg%pcell(i)
       if (c > 0) then
          s = cg%cell_start(c)
          cg%order(s) = i
          cg%cell_start(c) = s + 1
       end if
    end do
    do c = cg%ncell, 1, -1
       cg%cell_start(c + 1) = cg%cell_start(c)
    end do
    cg%cell_start(1) = 1
    do i = 1, sum(dc%rcount)
       cg%pcell(dc%rslot(i)) = 0
    end do
  end subroutine bin_local

end module sph_decomp
