# The integrator every generated kernel carries.  Not a module to import: sim.core.writer
# appends this text to the model's own compiled functions (deriv, tops, stroke_accel, energies)
# and constants (N, NF, NM, ...), and the result is compiled and cached as one file.
# ruff: noqa: F821  (the names the generated part defines)
#
# Per step of length dt from state x at t_k (one run):
#   1. deriv at t_k (inputs: right-side values) gives k1, the forces and strokes;
#   2. at a control sample the law sets the voltages (held until the next sample);
#   3. at a record sample the signals are written;
#   4. the per-element summary is updated (peaks, contact, lift-off);
#   5. the step is split into intervals at the runway's breakpoints (a step that ends at
#      a discontinuity sees its left-side values, the next interval starts from the right),
#      and each interval into sub-steps where a Bouc-Wen z reverses fast;
#   6. each (sub)step: ETD-RK4 on every Bouc-Wen z, classical RK4 on the rest.
#
# Speed: the step loop is one function.  The functions it calls per step (deriv, the small
# helpers, the laws' control) are compiled without reference counting (integrator.LEAF): they
# allocate nothing, and with it an array argument costs two atomic updates per call.


@njit(cache=True, **LEAF)
def step_need(x, aux, sacc, PV, zsat, dt, lams):
    """Sub-steps a step of dt needs (>= 1) and, per MR element, the clipped d(zdot)/dz ETD integrates."""
    need = 1.0
    for j in range(NM):
        e = MR[j]
        if Z_EXPONENTIAL:
            dzdz, grow, stiff = step_rates_at(aux[3 * NF + NM + j], sacc[j], x[Z0 + j], x[U0 + j], dt, zsat[j],
                                              PV[OFF_BW + j * DAMPER_LENGTH:OFF_BW + (j + 1) * DAMPER_LENGTH])
            lams[j] = min(dzdz, 0.0)  # what ETD integrates exactly over the first (sub)step
            need = max(need, grow * dt / MAX_GROWTH_PER_STEP, stiff * dt / MAX_STIFFNESS_PER_STEP,
                       (stiff + lams[j]) * dt / MAX_UNCAPTURED_PER_STEP)
        else:
            lams[j] = 0.0
            lam = bouc_wen_dzdz(aux[NF + e], aux[2 * NF + e], x[Y0 + j], x[Z0 + j], x[U0 + j],
                                PV[OFF_BW + j * DAMPER_LENGTH:OFF_BW + (j + 1) * DAMPER_LENGTH])
            need = max(need, abs(lam) * dt / LEGACY_STIFFNESS_PER_STEP)
    return need


@njit(cache=True, **LEAF)
def restart_lams(x, aux, PV, lams):
    """The clipped d(zdot)/dz of every MR element at a sub-step's start."""
    for j in range(NM):
        bw = PV[OFF_BW + j * DAMPER_LENGTH:OFF_BW + (j + 1) * DAMPER_LENGTH]
        lams[j] = min(dzdz_at(aux[3 * NF + NM + j], x[Z0 + j], x[U0 + j], bw), 0.0) if Z_EXPONENTIAL else 0.0


@njit(cache=True, **LEAF)
def measure(x, aux, top, top_vel, PV, meas):
    """The laws' measurements of every MR element (rows of sim.controllers.dispatch.MEASUREMENTS)."""
    for j in range(NM):
        e = MR[j]
        meas[0, j] = top[e] - PV[OFF_TOP_REF + j]
        meas[1, j] = top_vel[e]
        meas[2, j] = aux[NF + e]
        meas[3, j] = aux[2 * NF + e]
        meas[4, j] = aux[3 * NF + j]
        meas[5, j] = aux[e]
        meas[6, j] = PV[OFF_ROWS + e * ROW_LENGTH + C_MAX] if IS_STRUT[e] else 0.0


@njit(cache=True, **LEAF)
def switches(aux, PV, sw):
    """The switch functions of the element laws at one state: where each changes sign, a law has a kink.

    Per MR element the Bouc-Wen relative velocity x' - y' (|x' - y'| in the z law), per tire its
    penetration of the ground and its push before the ground's clip (left in aux by deriv: see
    sim.force_elements.tire_law), per strut its compression at the top and at the bottom stop.
    """
    m = 0
    for j in range(NM):
        sw[m] = aux[3 * NF + NM + j]
        m += 1
    for e in range(NF):
        if IS_TIRE[e]:
            sw[m] = -aux[NF + e]
            sw[m + 1] = aux[AUX_PUSH + e]
            m += 2
        elif IS_STRUT[e]:
            sw[m] = -aux[NF + e]
            sw[m + 1] = -aux[NF + e] - PV[OFF_ROWS + e * ROW_LENGTH + C_MAX]
            m += 2


@njit(cache=True, **LEAF)
def record_sample(x, k1, aux, top, top_vel, vcmd, fc, ga, gra, PV, sig, sumsq, peak, out, row, record):
    """The signals at one record sample into ``sig``, their sums of squares and peaks, and row ``row`` of
    ``out`` if ``record`` (the columns: sim.records)."""
    m = 0
    for i in range(2 * N):
        sig[m] = x[i]
        m += 1
    for i in range(N):
        sig[m] = k1[N + i]
        m += 1
    for e in range(NF):
        sig[m + e] = aux[NF + e]
        sig[m + NF + e] = aux[2 * NF + e]
        sig[m + 2 * NF + e] = aux[e]
        sig[m + 3 * NF + e] = top[e]
        sig[m + 4 * NF + e] = top_vel[e]
    m += 5 * NF
    for j in range(NM):
        sig[m + j] = vcmd[j]
        sig[m + NM + j] = x[U0 + j]
        sig[m + 2 * NM + j] = fc[j]
    m += 3 * NM
    for i in range(NG):
        sig[m + i] = ga[i]
        sig[m + NG + i] = gra[i]
    m += 2 * NG
    if ENERGY:
        kinetic, stored = energies(x, ga, PV, aux)
        sig[m] = kinetic
        sig[m + 1] = stored
        sig[m + 2] = x[D0]
        sig[m + 3] = x[D0 + 1]
    for i in range(NSIG):
        sumsq[i] += sig[i] * sig[i]
        if abs(sig[i]) > peak[i]:
            peak[i] = abs(sig[i])
    if record:
        for i in range(NSIG):
            out[row, i] = sig[i]


@njit(cache=True, **LEAF)
def summarise(k, dt, n_steps, x, aux, summary, pen_prev, t_off):
    """Step k into the per-element summary: stroke and force extremes, each tire's contact and lift-offs."""
    t = k * dt
    for e in range(NF):
        s = aux[NF + e]
        f = aux[e]
        if s < summary[e, 0]:
            summary[e, 0] = s
            if ENERGY:
                summary[e, 4] = x[W0 + e]
        summary[e, 1] = max(summary[e, 1], s)
        summary[e, 2] = min(summary[e, 2], f)
        summary[e, 3] = max(summary[e, 3], f)
    for e in TIRES:
        pen = -aux[NF + e]  # a tire's compression is its penetration of the ground
        if k > 0 and (pen > 0.0) != (pen_prev[e] > 0.0):
            crossing = t - dt + dt * pen_prev[e] / (pen_prev[e] - pen)
            if pen > 0.0:  # touches
                if summary[e, 5] < 0.0:
                    summary[e, 5] = crossing
                else:
                    summary[e, 6] += crossing - t_off[e]
            else:  # leaves
                t_off[e] = crossing
                summary[e, 7] += 1.0
        elif k == 0 and pen > 0.0:
            summary[e, 5] = 0.0
        pen_prev[e] = pen
        if k == n_steps and pen <= 0.0 and summary[e, 5] >= 0.0:
            summary[e, 6] += t - t_off[e]


@njit(cache=True, **LEAF)
def law_sample(kind, p, table, cstate, meas, x, xg, v_limit, ts, vcmd, fc):
    """One sample of the voltage law (sim.controllers.dispatch.control) with this model's N and NG.

    A function of this file, so a cache entry of its own: sim.core.ahead compiles it in a helper
    process while this one compiles the model's functions.
    """
    control(kind, p, table, cstate, meas, x, xg, N, NG, v_limit, ts, vcmd, fc)


def ahead_signatures():
    """Every function run() calls, with the argument types it calls it with (see sim.core.ahead).

    The types run() passes: 1-D and 2-D float64 work arrays and slices it allocates (C order),
    int64 flags, float64 scalars.  A type listed wrong only costs a second compile of that
    function inside run()'s (tests/ahead_test.py checks that none is compiled twice).
    """
    from numba import types as nt

    f1, f2, i1, f, i = nt.float64[::1], nt.float64[:, ::1], nt.int64[::1], nt.float64, nt.int64
    signatures = {
        "deriv": (f1, f1, f1, f1, f1, f1, f1, i1),
        "tops": (f1, f1, f1, f1),
        "stroke_accel": (f1, f1, f1),
        "step_need": (f1, f1, f1, f1, f1, f, f1),
        "restart_lams": (f1, f1, f1, f1),
        "measure": (f1, f1, f1, f1, f1, f2),
        "switches": (f1, f1, f1),
        "record_sample": (f1, f1, f1, f1, f1, f1, f1, f1, f1, f1, f1, f1, f1, f2, i, nt.boolean),
        "summarise": (i, f, i, f1, f1, f2, f1, f1),
        "law_sample": (i, f1, f2, f1, f2, f1, f1, f, f, f1, f1),
        "z_saturation": (f1,),
        "etd_coefficients": (f, f, f2, i),
        "hermite": (f1, f1, f1, f1, f1, f1, f, f, f1, f1),
    }
    if ENERGY:
        signatures["energies"] = (f1, f1, f1, f1)
    return signatures


@njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")
def run(P, W, T, L, x0, record, out, sumsq, peak, summary):
    """Integrate one run from ``x0``; fill ``out`` (if record), ``sumsq``, ``peak`` and ``summary``.

    ``P``: plant values, ``W``: prescribed inputs, ``T``: steps, ``L``: law (sim.core.kernel).
    Returns ``(STATUS_OK, -1)``, ``(step, state index)`` of the first non-finite state, or
    ``(step, CAUSE_*)``.
    """
    PV = P.values
    law_p = L.p
    law_table = L.table
    grid = W.grid
    rate = W.rate
    dt = T.dt
    n_steps = T.n_steps
    rec_every = T.rec_every
    ctrl_every = T.ctrl_every
    x = x0.copy()
    x_prev = x0.copy()
    k1 = np.zeros(NX)
    k2 = np.zeros(NX)
    k3 = np.zeros(NX)
    k4 = np.zeros(NX)
    tmp = np.zeros(NX)
    aux = np.zeros(NAUX)
    top = np.zeros(NF)
    top_vel = np.zeros(NF)
    vcmd = np.zeros(NM)
    fc = np.zeros(NM)
    meas = np.zeros((7, NM))
    lams = np.zeros(NM)
    etd = np.zeros((NM, 5))
    za = np.zeros(NM)
    sacc = np.zeros(NM)
    zsat = np.zeros(NM)
    sw = np.zeros(NSW)
    sw_prev = np.zeros(NSW)
    va = np.empty(NCH)
    ra = np.empty(NCH)
    vb = np.empty(NCH)
    rb = np.empty(NCH)
    vc = np.empty(NCH)
    rc = np.empty(NCH)
    ga = np.empty(NCH)
    gra = np.empty(NCH)
    gb = np.empty(NCH)
    grb = np.empty(NCH)
    gc = np.empty(NCH)
    grc = np.empty(NCH)
    cstate = np.zeros(3 * NM + 1 + LAW_WORK)  # the laws' discrete states, then their work buffer
    for j in range(NM):
        cstate[3 * j + 2] = np.nan  # "no previous error yet" for the PID derivative
        zsat[j] = z_saturation(PV[OFF_BW + j * DAMPER_LENGTH:OFF_BW + (j + 1) * DAMPER_LENGTH])
    sig = np.empty(NSIG)
    ts = ctrl_every * dt
    # summary: stroke min/max, force min/max, work at the deepest stroke, first contact, airborne, lift-offs
    for e in range(NF):
        summary[e, 0] = np.inf
        summary[e, 1] = -np.inf
        summary[e, 2] = np.inf
        summary[e, 3] = -np.inf
        summary[e, 4] = 0.0
        summary[e, 5] = -1.0
        summary[e, 6] = 0.0
        summary[e, 7] = 0.0
    pen_prev = np.zeros(NF)
    t_off = np.zeros(NF)  # when each tire last left the ground
    bp = 0
    n_bp = W.bp_step.shape[0]
    k = np.int64(0)  # not the literal 0: summarise() is compiled for an int64 step only
    redo = False      # integrating step k again, cut where a law switched within it
    redone = False    # the step just finished was such a redo: do not look for its switch again
    cut = 0.0         # where, as a fraction of the step
    cut_tire = -1     # the tire whose touchdown the cut is at (-1: none): its push jumps there
    contact = np.zeros(NF, np.int64)  # per element, CONTACT_AUTO except on either side of such a cut
    while True:
        j2 = 2 * k
        for c in range(NCH):
            ga[c] = grid[j2, c]
            gra[c] = rate[j2, c]
        # One evaluation at the start of the step serves the controller, the record and RK4's k1.
        deriv(x, ga, gra, vcmd, PV, k1, aux, contact)
        if not redo:
            switches(aux, PV, sw)
            if k > 0 and not redone:
                # An element law switched within the last step (a sign change of its switch function):
                # integrate that step again, cut at the crossing (linear in the switch function), so that
                # each piece sees a smooth right-hand side and the step keeps its order.
                cut = 2.0
                cut_tire = -1
                for i in range(NSW):
                    if (sw[i] > 0.0) != (sw_prev[i] > 0.0):
                        crossing = sw_prev[i] / (sw_prev[i] - sw[i])
                        if SWITCH_CUT_MIN < crossing < cut and crossing < 1.0 - SWITCH_CUT_MIN:
                            cut = crossing
                            cut_tire = SWITCH_TIRE[i] if sw[i] > 0.0 else -1  # a touchdown, not a lift-off
                if cut < 1.0:
                    k -= 1
                    redo = True
                    for i in range(NX):
                        x[i] = x_prev[i]
                    if bp > 0 and W.bp_step[bp - 1] == k:
                        bp -= 1
                    continue
            redone = False
            total = 0.0  # one sum of the state and its rates is finite only if every term is
            for i in range(NX):
                total += x[i] + k1[i]
            if not np.isfinite(total):
                for i in range(NX):
                    if not (np.isfinite(x[i]) and np.isfinite(k1[i])):
                        return k, i
            control_due = k % ctrl_every == 0
            record_due = k % rec_every == 0
            if control_due or record_due:
                tops(x, PV, top, top_vel)
            if control_due:
                measure(x, aux, top, top_vel, PV, meas)
                law_sample(L.kind, law_p, law_table, cstate, meas, x, ga, L.v_limit, ts, vcmd, fc)
                for j in range(NM):  # only the voltage filter's rate depends on the new command
                    k1[U0 + j] = -PV[OFF_BW + j * DAMPER_LENGTH + ETA] * (x[U0 + j] - vcmd[j])
            if record_due:
                record_sample(x, k1, aux, top, top_vel, vcmd, fc, ga, gra, PV, sig, sumsq, peak, out,
                              k // rec_every, record)
            summarise(k, dt, n_steps, x, aux, summary, pen_prev, t_off)
            if k == n_steps:
                break
            for i in range(NX):
                x_prev[i] = x[i]
            for i in range(NSW):
                sw_prev[i] = sw[i]
        # Split the step when a z could reverse fast within it (d(zdot)/dz > 0 is growth, which no
        # exponential can absorb): keep growth times h <= 1.
        stroke_accel(k1, PV, sacc)
        need = step_need(x, aux, sacc, PV, zsat, dt, lams)
        # A step the kernel cannot take at its accuracy stops the run: never a frozen state.
        if not np.isfinite(need):
            return k, CAUSE_NONFINITE_RATE
        if need > MAX_SUBSTEPS:
            return k, CAUSE_SUBSTEP_CAP
        special = bp < n_bp and W.bp_step[bp] == k
        first_iv = W.bp_first[bp] if special else 0
        n_iv = W.bp_count[bp] if special else 1
        first_piece = True
        for iv in range(first_iv, first_iv + n_iv):
            # the interval's inputs at its start (right side), middle and end (left side)
            if special:
                lo = W.iv_span[iv, 0]
                hi = W.iv_span[iv, 1]
                for c in range(NCH):
                    va[c] = W.iv_val[iv, 0, c]
                    ra[c] = W.iv_rate[iv, 0, c]
                    vb[c] = W.iv_val[iv, 1, c]
                    rb[c] = W.iv_rate[iv, 1, c]
                    vc[c] = W.iv_val[iv, 2, c]
                    rc[c] = W.iv_rate[iv, 2, c]
            else:
                lo = 0.0
                hi = 1.0
                for c in range(NCH):
                    va[c] = grid[j2, c]
                    ra[c] = rate[j2, c]
                    vb[c] = grid[j2 + 1, c]
                    rb[c] = rate[j2 + 1, c]
                    vc[c] = grid[j2 + 2, c]
                    rc[c] = rate[j2 + 2, c]
            length = (hi - lo) * dt
            # a switch's crossing inside this interval cuts it in two pieces
            n_pieces = 2 if (redo and lo < cut < hi) else 1
            for piece in range(n_pieces):
                a = 0.0 if piece == 0 else (cut - lo) / (hi - lo)
                b = 1.0 if piece == n_pieces - 1 else (cut - lo) / (hi - lo)
                subs = max(1, int(np.ceil(need * (hi - lo) * (b - a))))
                h = length * (b - a) / subs
                for sub in range(subs):
                    if subs == 1 and n_pieces == 1:
                        for c in range(NCH):
                            ga[c] = va[c]
                            gra[c] = ra[c]
                            gb[c] = vb[c]
                            grb[c] = rb[c]
                            gc[c] = vc[c]
                            grc[c] = rc[c]
                    else:
                        span = (b - a) / subs
                        hermite(va, ra, vb, rb, vc, rc, a + span * sub, length, ga, gra)
                        hermite(va, ra, vb, rb, vc, rc, a + span * (sub + 0.5), length, gb, grb)
                        hermite(va, ra, vb, rb, vc, rc, a + span * (sub + 1.0), length, gc, grc)
                    # One step of length h: ETD-RK4 (Cox & Matthews 2002) on each z equation, classical
                    # RK4 on the rest (ETD-RK4 with lam = 0 is RK4): zdot = lam z + N with lam =
                    # d(zdot)/dz frozen at the (sub)step start, clipped at 0, integrated exactly.  At the
                    # step's first (sub)step k1 and lams are those of its start.
                    # At a tire's touchdown the piece before the cut ends off the ground and the one after
                    # starts on it (its push jumps): the stage at the cut is told which side it is on.
                    touchdown_end = cut_tire >= 0 and n_pieces == 2 and piece == 0 and sub == subs - 1
                    if not first_piece:
                        if cut_tire >= 0 and n_pieces == 2 and piece == 1 and sub == 0:
                            contact[cut_tire] = CONTACT_ON
                        deriv(x, ga, gra, vcmd, PV, k1, aux, contact)
                        if cut_tire >= 0:
                            contact[cut_tire] = CONTACT_AUTO
                        restart_lams(x, aux, PV, lams)
                    first_piece = False
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        etd_coefficients(lams[j], h, etd, j)
                        k1[Z0 + j] -= lams[j] * x[Z0 + j]
                    for i in range(NX):
                        tmp[i] = x[i] + 0.5 * h * k1[i]
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        tmp[Z0 + j] = etd[j, 0] * x[Z0 + j] + etd[j, 1] * k1[Z0 + j]
                        za[j] = tmp[Z0 + j]
                    deriv(tmp, gb, grb, vcmd, PV, k2, aux, contact)
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        k2[Z0 + j] -= lams[j] * tmp[Z0 + j]
                    for i in range(NX):
                        tmp[i] = x[i] + 0.5 * h * k2[i]
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        tmp[Z0 + j] = etd[j, 0] * x[Z0 + j] + etd[j, 1] * k2[Z0 + j]
                    deriv(tmp, gb, grb, vcmd, PV, k3, aux, contact)
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        k3[Z0 + j] -= lams[j] * tmp[Z0 + j]
                    for i in range(NX):
                        tmp[i] = x[i] + h * k3[i]
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        tmp[Z0 + j] = etd[j, 0] * za[j] + etd[j, 1] * (2.0 * k3[Z0 + j] - k1[Z0 + j])
                    if touchdown_end:
                        contact[cut_tire] = CONTACT_OFF
                    deriv(tmp, gc, grc, vcmd, PV, k4, aux, contact)
                    if touchdown_end:
                        contact[cut_tire] = CONTACT_AUTO
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        k4[Z0 + j] -= lams[j] * tmp[Z0 + j]
                    for j in range(NM if Z_EXPONENTIAL else 0):
                        zi = Z0 + j
                        z_new = (etd[j, 0] * etd[j, 0] * x[zi] + etd[j, 2] * k1[zi]
                                 + 2.0 * etd[j, 3] * (k2[zi] + k3[zi]) + etd[j, 4] * k4[zi])
                        k1[zi] = 0.0
                        k2[zi] = 0.0
                        k3[zi] = 0.0
                        k4[zi] = 0.0
                        x[zi] = z_new
                    for i in range(NX):
                        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])

        if special:
            bp += 1
        k += 1
        redone = redo
        redo = False
    return STATUS_OK, -1
