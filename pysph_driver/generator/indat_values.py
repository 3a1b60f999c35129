"""The 47 INDAT values of a generated case (docs/spec/formats.md §INDAT)."""

from __future__ import annotations

from typing import Protocol

from ..casefile.model import Case
from ..legacy.indat import Indat
from ..options import BoundaryCondition, Riemann
from .lattice import GAMMA, RHO0, tait_b

EPS_XSPH = 0.5
"""XSPH epsilon, fixed in SPHysics."""


class Extent(Protocol):
    """What :func:`build_indat` reads of a geometry (a box or beach, or an external geometry's extent)."""

    @property
    def vlx(self) -> float: ...
    @property
    def vlz(self) -> float: ...
    @property
    def dx(self) -> float: ...
    @property
    def dz(self) -> float: ...
    @property
    def periodic(self) -> tuple[int, int, int]: ...


def build_indat(case: Case, g: Extent, np_: int, nb: int, nbf: int) -> Indat:
    """INDAT of ``case`` with ``np`` particles, ``nb`` boundary and ``nbf`` fixed boundary particles."""
    n, r = case.numerics, case.run
    return Indat(
        i_kernel=n.i_kernel,
        i_algorithm=n.i_algorithm,
        i_densityFilter=0 if r.iRiemannSolver > Riemann.NONE else n.i_densityFilter,
        i_viscos=n.i_viscos,
        iBC=n.iBC,
        i_periodicOBs_x=g.periodic[0],
        i_periodicOBs_y=g.periodic[1],
        i_periodicOBs_z=g.periodic[2],
        lattice=n.lattice,
        i_EoS=n.i_EoS,
        h_SWL=n.h_SWL,
        B=tait_b(n.coef, n.h_SWL),
        gamma=GAMMA,
        coef=n.coef,
        eps=EPS_XSPH,
        rho0=RHO0,
        viscos_val=n.viscos_val,
        visc_wall=n.visc_wall if n.iBC == BoundaryCondition.REPULSIVE else 0.0,
        vlx=g.vlx,
        vly=0.0,
        vlz=g.vlz,
        dx=g.dx,
        dy=0.0,
        dz=g.dz,
        h=case.h,
        np=np_,
        nb=nb,
        nbf=nbf,
        ivar_dt=r.ivar_dt,
        dt=r.dt,
        tmax=r.tmax,
        out=r.out,
        trec_ini=r.trec_ini,
        dtrec_det=r.dtrec_det,
        t_sta_det=r.t_sta_det,
        t_end_det=r.t_end_det,
        i_restartRun=n.i_restartRun,
        CFL_number=r.CFL_number,
        TE0=n.TE0,
        i_kernelcorrection=n.i_kernelcorrection,
        iRiemannSolver=r.iRiemannSolver,
        iTVD=r.iTVD,
        beta_lim=r.beta_lim,
        i_vort=n.i_vort,
        ndt_VerletPerform=n.ndt_VerletPerform,
        ndt_FilterPerform=n.ndt_FilterPerform,
        ndt_DBCPerform=max(n.ndt_DBCPerform, 1) if n.iBC != BoundaryCondition.REPULSIVE else 0,
    )
