"""One compiled sample of any voltage law, for every load case (taxi, drop, touchdown).

Every generated kernel calls :func:`control` at the law's sample rate with the
measurements of each MR element (one column each; rows named in
sim.controllers.base.MEASUREMENTS).  It sets ``vcmd`` (V, clipped to [0,
v_limit]) and ``fc`` (the desired force of laws that have one, N) and updates
the law's discrete state ``cstate``, whose last ``LAW_WORK`` values are a work
buffer, so that a sample allocates nothing.
"""

from __future__ import annotations

from numba import njit

from ..core.integrator import LEAF
from . import constant, force_tracking, fuzzy, groundhook, hybrid, lqr, pid, skyhook

#: Length of the work buffer the kernels give the laws (at the end of their discrete state).
LAW_WORK = fuzzy.WORK_LENGTH


# Compiled like the kernels' other step functions (no reference counting: it allocates nothing, and with it
# each call made 16 atomic updates for its 8 array arguments); not cached, for n and ng reach it as constants.
@njit(**LEAF)
def control(kind, p, table, cstate, meas, x, xg, n, ng, v_limit, ts, vcmd, fc):
    """One sample of the law ``kind`` with parameters ``p`` (layouts: each law's module)."""
    nm = vcmd.shape[0]
    for i in range(nm):
        fc[i] = 0.0
    if kind == constant.KIND:
        constant.command(p, vcmd)
    elif kind == pid.KIND:
        pid.command(p, meas, cstate, ts, vcmd, fc)
    elif kind == fuzzy.KIND:
        fuzzy.command(p, table, meas, cstate, cstate.shape[0] - LAW_WORK, vcmd)
    elif kind == skyhook.ON_OFF:
        skyhook.command_on_off(p, meas, vcmd)
    elif kind == skyhook.CONTINUOUS:
        skyhook.command_continuous(p, meas, vcmd)
    elif kind == groundhook.KIND:
        groundhook.command(p, meas, vcmd)
    elif kind == hybrid.KIND:
        hybrid.command(p, meas, vcmd)
    elif kind == lqr.KIND:
        lqr.command(p, meas, x, xg, n, ng, vcmd, fc)
    elif kind == force_tracking.KIND:
        force_tracking.command(p, meas, vcmd)
    for i in range(nm):
        vcmd[i] = min(max(vcmd[i], 0.0), v_limit)
