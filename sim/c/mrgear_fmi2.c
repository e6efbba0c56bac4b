/*
 * mrgear FMI 2.0 runtime: Model Exchange (and Co-Simulation with a fixed-step RK4)
 * for any model mrgear generates.  `mrgear fmu` writes `model.h` (dimensions, value
 * references, start values, the structural matrices as C functions of the parameters,
 * the force element rows, the event indicator layout) and compiles this file with it.
 * The element laws mirror sim/force_elements.py and sim/mr_damper.py:
 *
 *   M qdd + C qd + K q = B_F F + B_g xg + B_gd xg' + Q0,  s = S q + S_g xg
 *
 * Every real variable lives in r[] at its value reference; outputs and derivatives are
 * recomputed lazily when an input, a state or the time changed.
 *
 * Events.  Every non-smooth switch of the right-hand side has an event indicator
 * (tire contact and push, end stops, the orifice's sign of flow, the Bouc-Wen signs of
 * x' - y' and z).  Between events the switches are frozen in `mode[]` (each law takes
 * the smooth continuation of the branch it is on), so that the integrator sees a
 * smooth right-hand side and restarts at each switch, located by its indicator.  The
 * modes follow the indicators until initialisation ends and are set from them at every event;
 * fmi2CompletedIntegratorStep asks for an event when an indicator has left its mode
 * without a crossing the solver could see (one that starts at exactly zero).
 *
 * Directional derivatives are exact (forward mode): every law is written once, on
 * dual numbers (value, tangent); an ordinary evaluation has zero tangents.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"

/* Element kinds, row layout (R_*, ROW), Bouc-Wen parameter order (BW_*), the event
   indicators (N_EVENT, EV_OFFSET) and the value references (VR_*) are defined in model.h. */

#define NSTATES (2 * N_COORD + 3 * N_MR)
#define ONE(n) ((n) > 0 ? (n) : 1)
#define MSG 512
#define HOLD_MIN_SPAN 1e-6  /* s: the shortest span between two settings of an input the hold takes a slope over */

enum { S_INSTANTIATED, S_INITIALIZATION, S_EVENT, S_CONTINUOUS, S_STEP, S_TERMINATED, S_ERROR };
static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "event mode", "continuous-time mode",
                                    "step complete", "terminated", "error"};

typedef struct {
    double r[N_REAL];
    double dr[N_REAL];          /* tangents of r[] in a directional derivative; zero otherwise */
    double ev[ONE(N_EVENT)];    /* event indicators at r[] and time */
    int mode[ONE(N_EVENT)];     /* 1: the branch where the indicator is positive */
    double time;
    /* the input hold (ground()): when each ground_<input> and ground_vel_<input> was last set, the value of
       the latter, and the ground acceleration from its last two settings */
    double t_ground[ONE(N_INPUT)], t_vel[ONE(N_INPUT)], last_vel[ONE(N_INPUT)], ground_acc[ONE(N_INPUT)];
    int fresh;   /* outputs, derivatives and indicators match r[], mode[] and time */
    int built;   /* matrices and rows match the parameters */
    int state;
    int free_modes;             /* Co-Simulation: each switch follows its indicator at every evaluation */
    double Minv[ONE(N_COORD * N_COORD)], K[ONE(N_COORD * N_COORD)], C[ONE(N_COORD * N_COORD)];
    double BF[ONE(N_COORD * N_FORCE)], BG[ONE(N_COORD * N_INPUT)], BGD[ONE(N_COORD * N_INPUT)];
    double S[ONE(N_FORCE * N_COORD)], SG[ONE(N_FORCE * N_INPUT)], A[ONE(N_FORCE * N_COORD)], Q0[ONE(N_COORD)];
    double rows[ONE(N_FORCE)][ROW];
    fmi2CallbackFunctions cb;
    char *name;
    fmi2Type type;
    int logging;
} Model;

static void logmsg(Model *m, fmi2Status status, const char *category, const char *fmt, ...);

#include <stdarg.h>
static void logmsg(Model *m, fmi2Status status, const char *category, const char *fmt, ...) {
    char text[MSG];
    va_list args;
    if (!m->cb.logger) return;
    if (status == fmi2OK && !m->logging) return;
    va_start(args, fmt);
    vsnprintf(text, sizeof(text), fmt, args);
    va_end(args);
    m->cb.logger(m->cb.componentEnvironment, m->name ? m->name : "", status, category, "%s", text);
}

static fmi2Status fail(Model *m, const char *fmt, const char *what) {
    logmsg(m, fmi2Error, "logStatusError", fmt, what);
    return fmi2Error;
}

/* The call is allowed in one of the states of the bit mask `allowed`; logs and fails otherwise. */
static int allowed_in(Model *m, const char *call, int allowed) {
    if (allowed & (1 << m->state)) return 1;
    logmsg(m, fmi2Error, "logStatusError", "%s is not allowed in %s", call, STATE_NAMES[m->state]);
    return 0;
}
#define IN(s) (1 << (s))
#define ANY_BUT_ERROR (IN(S_INSTANTIATED) | IN(S_INITIALIZATION) | IN(S_EVENT) | IN(S_CONTINUOUS) | IN(S_STEP) | IN(S_TERMINATED))
#define RUNNING (IN(S_INITIALIZATION) | IN(S_EVENT) | IN(S_CONTINUOUS) | IN(S_STEP) | IN(S_TERMINATED) | IN(S_ERROR))

/* ---------------------------------------------------------------- dual numbers */
typedef struct { double v, d; } D;
static D dual(double v, double d) { D x; x.v = v; x.d = d; return x; }
static D cst(double v) { return dual(v, 0.0); }
static D add(D a, D b) { return dual(a.v + b.v, a.d + b.d); }
static D sub(D a, D b) { return dual(a.v - b.v, a.d - b.d); }
static D mul(D a, D b) { return dual(a.v * b.v, a.d * b.v + a.v * b.d); }
static D scl(double k, D a) { return dual(k * a.v, k * a.d); }
static D dvd(D a, D b) { return dual(a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)); }
/* |a|^n for a real exponent n >= 1 (smooth at 0 for n > 1; n = 2 is a * a exactly) */
static D abspow(D a, double n) {
    if (n == 2.0) return mul(a, a);
    double aa = fabs(a.v);
    double sign = a.v > 0.0 ? 1.0 : (a.v < 0.0 ? -1.0 : 0.0);
    return dual(pow(aa, n), aa > 0.0 ? n * pow(aa, n - 1.0) * sign * a.d : 0.0);
}
/* a^n for a > 0 */
static D powr(D a, double n) { double p = pow(a.v, n); return dual(p, a.v != 0.0 ? n * p / a.v * a.d : 0.0); }
/* a / k for a constant k (the same rounding as the core's division) */
static D divc(D a, double k) { return dual(a.v / k, a.d / k); }
static D tanh_d(D a) { double t = tanh(a.v); return dual(t, (1.0 - t * t) * a.d); }
static D expm1_d(D a) { return dual(expm1(a.v), exp(a.v) * a.d); }

/* ---------------------------------------------------------------- matrices */
/* Gauss-Jordan inverse of the (positive definite) mass matrix; returns 0 if singular. */
static int invert(const double *a, double *inv, int n) {
    double w[ONE(N_COORD * N_COORD * 2)];
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < 2 * n; j++) w[i * 2 * n + j] = j < n ? a[i * n + j] : (j - n == i ? 1.0 : 0.0);
    for (k = 0; k < n; k++) {
        int p = k;
        for (i = k + 1; i < n; i++)
            if (fabs(w[i * 2 * n + k]) > fabs(w[p * 2 * n + k])) p = i;
        if (w[p * 2 * n + k] == 0.0) return 0;
        for (j = 0; j < 2 * n; j++) { double t = w[k * 2 * n + j]; w[k * 2 * n + j] = w[p * 2 * n + j]; w[p * 2 * n + j] = t; }
        double d = w[k * 2 * n + k];
        for (j = 0; j < 2 * n; j++) w[k * 2 * n + j] /= d;
        for (i = 0; i < n; i++) {
            if (i == k) continue;
            double f = w[i * 2 * n + k];
            for (j = 0; j < 2 * n; j++) w[i * 2 * n + j] -= f * w[k * 2 * n + j];
        }
    }
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) inv[i * n + j] = w[i * 2 * n + n + j];
    return 1;
}

static int build(Model *m) {
    double M[ONE(N_COORD * N_COORD)];
    model_matrices(m->r, M, m->C, m->K, m->BF, m->BG, m->BGD, m->S, m->SG, m->A, m->Q0);
    model_rows(m->r, m->rows);
    if (!invert(M, m->Minv, N_COORD)) {
        logmsg(m, fmi2Error, "logStatusError", "%s", "the mass matrix is singular: check the mass and inertia parameters");
        return 0;
    }
    m->built = 1;
    return 1;
}

/* ---------------------------------------------------------------- element laws */
/* Switch k: its indicator g is stored; in Model Exchange the branch is the frozen mode, in Co-Simulation it
   follows g (an indicator at exactly 0 keeps the branch it was on). */
static double sw(int free_modes, int *mode, double *ev, double g) {
    *ev = g;
    if (free_modes && g != 0.0) *mode = g > 0.0;
    return *mode ? 1.0 : -1.0;
}
/* Modified Bouc-Wen, eqs (1)-(6) (sim/mr_damper.bouc_wen), with the signs of x' - y' and z frozen in
   the modes ev[0], ev[1]: |x' - y'| = s_rel (x' - y'), |z|^(n-1) z = s_z |z|^n.  Fills the indicators. */
static void bouc_wen(int free_modes, D x, D xd, D y, D z, D u, const double *p, int *mode, double *ev,
                     D *yd, D *zd, D *force) {
    D alpha = add(cst(p[BW_ALPHA_A]), scl(p[BW_ALPHA_B], u));
    D c0 = add(cst(p[BW_C0A]), scl(p[BW_C0B], u));
    D c1 = add(cst(p[BW_C1A]), scl(p[BW_C1B], u));
    D ydot = dvd(add(add(mul(alpha, z), mul(c0, xd)), scl(p[BW_K0], sub(x, y))), add(c0, c1));
    D rel = sub(xd, ydot);
    D zn = abspow(z, p[BW_N]);
    double s_rel = sw(free_modes, &mode[0], &ev[0], rel.v), s_z = sw(free_modes, &mode[1], &ev[1], z.v);
    *yd = ydot;
    *zd = add(sub(scl(-p[BW_GAMMA] * s_rel * s_z, mul(rel, zn)), scl(p[BW_BETA], mul(rel, zn))), scl(p[BW_A], rel));
    *force = add(mul(c1, ydot), scl(p[BW_K1], sub(x, cst(p[BW_X0]))));
}

/* Gas spring and end stops of a strut at compression c: P_gas - p_atm A + P_stop; indicators c, c - c_max. */
static D gas_and_stops(int free_modes, const double *row, D c, int *mode, double *ev) {
    double area = row[R_AREA], preload = row[R_P0] * area, n = row[R_NPOLY], v0 = row[R_V0];
    D gas, stop = cst(0.0);
    if (row[R_LINEAR] != 0.0) gas = add(cst(preload), scl(n * preload * area / v0, c));
    else gas = scl(preload, powr(dvd(cst(v0), sub(cst(v0), scl(area, c))), n));
    if (row[R_PATM] != 0.0) gas = sub(gas, cst(row[R_PATM] * area));   /* the atmosphere outside the piston */
    sw(free_modes, &mode[0], &ev[0], c.v);                 /* positive: off the extension stop */
    sw(free_modes, &mode[1], &ev[1], c.v - row[R_CMAX]);   /* positive: on the compression stop */
    if (mode[1]) stop = scl(row[R_KSTOP], sub(c, cst(row[R_CMAX])));
    else if (!mode[0]) stop = scl(row[R_KSTOP], c);
    return add(gas, stop);
}

/* Seal and bearing friction F_fric tanh(c' / v_f) (sim/force_elements.strut_friction): smooth, no switch. */
static D friction(const double *row, D cd) {
    return row[R_FFRIC] != 0.0 ? scl(row[R_FFRIC], tanh_d(divc(cd, row[R_VFRIC]))) : cst(0.0);
}

/* A table's line through points k and k + 1 at x (sim/force_elements.table_line). */
static D table_line(const double *row, int k, D x) {
    double x0 = row[R_TABX + k], y0 = row[R_TABY + k];
    double slope = (row[R_TABY + k + 1] - y0) / (row[R_TABX + k + 1] - x0);
    return add(cst(y0), scl(slope, sub(x, cst(x0))));
}
/* The segment whose interval holds x, the first or last beyond the ends (sim/force_elements.table_segment). */
static int table_segment(const double *row, double x) {
    int n = (int)row[R_TABN], k = 0;
    while (k < n - 2 && x > row[R_TABX + k + 1]) k++;
    return k;
}
/* Indicators x - x_k of the table points first .. last - 1 (from ev[0]); the number on their positive side
   (frozen between events: the segment goes on along its line past a point until the event). */
static int table_points(int free_modes, const double *row, D x, int first, int last, int *mode, double *ev) {
    int k, above = 0;
    for (k = first; k < last; k++) {
        sw(free_modes, &mode[k - first], &ev[k - first], x.v - row[R_TABX + k]);
        above += mode[k - first];
    }
    return above;
}

/* A tire's loading curve P_el at deflection d: linear, its table on `segment`, or Smiley-Horne eq. 24
   (sim/force_elements.tire_law, table_curve, smiley_horne). */
static D tire_curve(const double *row, D d, int segment) {
    int law = (int)row[R_TLAW];
    if (law == TIRE_TABLE) return table_line(row, segment, d);
    if (law == TIRE_SMILEY_HORNE) {
        double a = row[R_SH_A], cz = row[R_SH_CZ];
        D x = divc(d, row[R_SH_W]);
        D rise = scl(-1.0, expm1_d(divc(scl(-0.6, x), cz)));   /* 1 - exp(-0.6 x / C_z) */
        return scl(a, sub(x, scl(cz, rise)));
    }
    return scl(row[R_TK], d);
}

/* A tire: P = P_el(d) (1 - psi tanh^2(d' / v_h) while unloading) + c_t d' while in contact and pushing.
   Indicators: contact d, push (on the branches d and d' are on, so that they do not depend on the modes),
   with a loss factor the rate d' (ev_unload), with a table each interior point (from ev_table). */
static D tire(int free_modes, const double *row, D c, D cd, int ev_unload, int ev_table, int *mode, double *ev) {
    int segment = 0, unloading = 0;
    double psi = row[R_TLOSS];
    if ((int)row[R_TLAW] == TIRE_TABLE && ev_table >= 0)
        segment = table_points(free_modes, row, c, 1, (int)row[R_TABN] - 1, mode + ev_table, ev + ev_table);
    if (ev_unload >= 0) unloading = sw(free_modes, &mode[ev_unload], &ev[ev_unload], cd.v) < 0.0;
    D elastic = tire_curve(row, c, segment), loaded = elastic;
    double actual = (int)row[R_TLAW] == TIRE_TABLE ? tire_curve(row, c, table_segment(row, c.v)).v : elastic.v;
    if (psi != 0.0 && unloading) {
        D w = tanh_d(divc(cd, row[R_TVH]));
        loaded = mul(elastic, sub(cst(1.0), scl(psi, mul(w, w))));
    }
    if (psi != 0.0 && cd.v < 0.0) {
        double w = tanh(cd.v / row[R_TVH]);
        actual *= 1.0 - psi * w * w;
    }
    D push = add(loaded, scl(row[R_TC], cd));
    sw(free_modes, &mode[0], &ev[0], c.v);                           /* positive: in contact */
    sw(free_modes, &mode[1], &ev[1], actual + row[R_TC] * cd.v);     /* positive: pushing */
    return mode[0] && mode[1] ? push : cst(0.0);
}

/* An oleo's orifices C c' |c'| (sim/force_elements.orifice): recoil through its own orifice (flow mode
   negative), else through the compression orifice, less the metering pin's area (linear in its table,
   held at the end values outside it; the indicators of its points from ev_table). */
static D orifices(int free_modes, const double *row, D c, D cd, int ev_table, int *mode, double *ev) {
    double flow = sw(free_modes, &mode[2], &ev[2], cd.v);   /* positive: compressing */
    int n = (int)row[R_TABN];
    D coefficient = cst(row[R_CH]);
    if (n != 0) {
        int above = table_points(free_modes, row, c, 0, n, mode + ev_table, ev + ev_table);
        D pin = above == 0 ? cst(row[R_TABY]) : (above == n ? cst(row[R_TABY + n - 1]) : table_line(row, above - 1, c));
        D net = sub(cst(row[R_AORIFICE]), pin);
        coefficient = dvd(cst(row[R_CPIN]), mul(net, net));
    }
    if (flow < 0.0 && row[R_RECOIL] != 0.0) coefficient = cst(row[R_CREC]);
    return mul(coefficient, scl(flow, mul(cd, cd)));
}

/* One force element (sim/force_elements.element_force): F (+F on bottom, -F on top), y', z'. */
static void element(int free_modes, int i, const double *row, D s, D sd, D y, D z, D u, int *mode, double *ev,
                    D *F, D *yd, D *zd) {
    int kind = (int)row[R_KIND];
    D c = scl(-1.0, s), cd = scl(-1.0, sd), f;
    *yd = cst(0.0);
    *zd = cst(0.0);
    if (kind == KIND_TIRE) {
        *F = scl(-1.0, tire(free_modes, row, c, cd, EV_UNLOAD[i], EV_TABLE[i], mode, ev));
        return;
    }
    if (kind == KIND_MR_DAMPER) {
        bouc_wen(free_modes, s, sd, y, z, u, row + R_VALVE, mode, ev, yd, zd, &f);
        *F = scl(row[R_SCALE], f);
        return;
    }
    D push = gas_and_stops(free_modes, row, c, mode, ev);
    if (kind == KIND_OLEO) {
        *F = scl(-1.0, add(add(push, orifices(free_modes, row, c, cd, EV_TABLE[i], mode, ev)), friction(row, cd)));
        return;
    }
    bouc_wen(free_modes, s, sd, y, z, u, row + R_VALVE, mode + 2, ev + 2, yd, zd, &f);
    *F = scl(-1.0, add(sub(push, f), friction(row, cd)));
}

/* The input hold.  A master that holds its inputs between the times it sets them (FMPy, libcosim) would
   hand the runway over as a staircase; between two settings the FMU extrapolates instead: the ground
   velocity with the slope of its last two settings, the ground with that velocity (a second-order hold).
   A master that sets the inputs at the time it evaluates (as FMI intends) is unaffected: the hold spans
   no time.  At a discontinuity the master sets the value after it at the same time: the hold then goes on
   from that value (with the slope before it until the next setting). */
static D ground(const Model *m, const double *r, const double *dr, int j) {
    double h = m->time - m->t_ground[j];
    return dual(r[VR_GROUND + j] + h * r[VR_GROUND_VEL + j] + 0.5 * h * h * m->ground_acc[j],
                dr[VR_GROUND + j] + h * dr[VR_GROUND_VEL + j]);
}
static D ground_vel(const Model *m, const double *r, const double *dr, int j) {
    double h = m->time - m->t_ground[j];
    return dual(r[VR_GROUND_VEL + j] + h * m->ground_acc[j], dr[VR_GROUND_VEL + j]);
}
static void hold_velocity(Model *m, int j, double value) {
    double dt = m->time - m->t_vel[j];
    if (fabs(dt) < HOLD_MIN_SPAN) {  /* too close to the last setting for a slope: a value at (nearly) that time */
        if (dt == 0.0) m->last_vel[j] = value;
        return;
    }
    m->ground_acc[j] = (value - m->last_vel[j]) / dt;
    m->t_vel[j] = m->time;
    m->last_vel[j] = value;
}
static void restart_hold(Model *m) {
    int j;
    for (j = 0; j < N_INPUT; j++) {
        m->ground_acc[j] = 0.0;
        m->t_ground[j] = m->t_vel[j] = m->time;
        m->last_vel[j] = m->r[VR_GROUND_VEL + j];
    }
}

/* Derivatives, outputs and indicators from r[] and the tangents dr[] (states, inputs; parameters have none). */
static int compute(Model *m, double *r, double *dr) {
    D F[ONE(N_FORCE)];
    int i, j;
    for (i = 0; i < N_FORCE; i++) {
        D s = cst(0.0), sd = cst(0.0), yd, zd, top = cst(0.0), top_vel = cst(0.0);
        for (j = 0; j < N_COORD; j++) {
            double a = m->S[i * N_COORD + j], b = m->A[i * N_COORD + j];
            s = add(s, scl(a, dual(r[VR_STATE + j], dr[VR_STATE + j])));
            sd = add(sd, scl(a, dual(r[VR_STATE + N_COORD + j], dr[VR_STATE + N_COORD + j])));
            top = add(top, scl(b, dual(r[VR_STATE + j], dr[VR_STATE + j])));
            top_vel = add(top_vel, scl(b, dual(r[VR_STATE + N_COORD + j], dr[VR_STATE + N_COORD + j])));
        }
        for (j = 0; j < N_INPUT; j++) {
            s = add(s, scl(m->SG[i * N_INPUT + j], ground(m, r, dr, j)));
            sd = add(sd, scl(m->SG[i * N_INPUT + j], ground_vel(m, r, dr, j)));
        }
        int k = MR_INDEX[i];
        D y = cst(0.0), z = cst(0.0), u = cst(0.0);
        if (k >= 0) {
            int iy = VR_STATE + 2 * N_COORD + k, iz = iy + N_MR, iu = iz + N_MR;
            y = dual(r[iy], dr[iy]);
            z = dual(r[iz], dr[iz]);
            u = dual(r[iu], dr[iu]);
        }
        element(m->free_modes, i, m->rows[i], s, sd, y, z, u, m->mode + EV_OFFSET[i], m->ev + EV_OFFSET[i], &F[i], &yd, &zd);
        if (k >= 0) {
            int d = VR_DER + 2 * N_COORD + k, vc = VR_VOLTAGE_CMD + k;
            double eta = m->rows[i][R_VALVE + BW_ETA];
            r[d] = yd.v; dr[d] = yd.d;
            r[d + N_MR] = zd.v; dr[d + N_MR] = zd.d;
            r[d + 2 * N_MR] = -eta * (u.v - r[vc]);
            dr[d + 2 * N_MR] = -eta * (u.d - dr[vc]);
        }
        r[VR_STROKE + i] = s.v; dr[VR_STROKE + i] = s.d;
        r[VR_STROKE_RATE + i] = sd.v; dr[VR_STROKE_RATE + i] = sd.d;
        r[VR_FORCE + i] = F[i].v; dr[VR_FORCE + i] = F[i].d;
        r[VR_TOP + i] = top.v; dr[VR_TOP + i] = top.d;
        r[VR_TOP_VEL + i] = top_vel.v; dr[VR_TOP_VEL + i] = top_vel.d;
    }
    double rhs[ONE(N_COORD)], drhs[ONE(N_COORD)];
    for (i = 0; i < N_COORD; i++) {
        double acc = m->Q0[i], dacc = 0.0;
        for (j = 0; j < N_COORD; j++) {
            acc += -m->K[i * N_COORD + j] * r[VR_STATE + j] - m->C[i * N_COORD + j] * r[VR_STATE + N_COORD + j];
            dacc += -m->K[i * N_COORD + j] * dr[VR_STATE + j] - m->C[i * N_COORD + j] * dr[VR_STATE + N_COORD + j];
        }
        for (j = 0; j < N_FORCE; j++) { acc += m->BF[i * N_FORCE + j] * F[j].v; dacc += m->BF[i * N_FORCE + j] * F[j].d; }
        for (j = 0; j < N_INPUT; j++) {
            D g = ground(m, r, dr, j);
            D gv = ground_vel(m, r, dr, j);
            acc += m->BG[i * N_INPUT + j] * g.v + m->BGD[i * N_INPUT + j] * gv.v;
            dacc += m->BG[i * N_INPUT + j] * g.d + m->BGD[i * N_INPUT + j] * gv.d;
        }
        rhs[i] = acc;
        drhs[i] = dacc;
    }
    for (i = 0; i < N_COORD; i++) {
        double acc = 0.0, dacc = 0.0;
        for (j = 0; j < N_COORD; j++) { acc += m->Minv[i * N_COORD + j] * rhs[j]; dacc += m->Minv[i * N_COORD + j] * drhs[j]; }
        r[VR_DER + i] = r[VR_STATE + N_COORD + i];
        dr[VR_DER + i] = dr[VR_STATE + N_COORD + i];
        r[VR_DER + N_COORD + i] = acc; dr[VR_DER + N_COORD + i] = dacc;
        r[VR_ACC + i] = acc; dr[VR_ACC + i] = dacc;
    }
    for (i = 0; i < NSTATES; i++)
        if (!isfinite(r[VR_DER + i])) {
            logmsg(m, fmi2Error, "logStatusError", "the derivative of state %d is not finite at t = %g s", i, m->time);
            return 0;
        }
    return 1;
}

static int evaluate(Model *m) {
    if (m->fresh) return 1;
    if (!m->built && !build(m)) return 0;
    memset(m->dr, 0, sizeof(m->dr));
    if (!compute(m, m->r, m->dr)) return 0;
    m->fresh = 1;
    return 1;
}

/* Set each mode from the sign of its indicator (an indicator at exactly 0 keeps its mode); 1 if one changed,
   -1 if the model cannot be evaluated.  The indicators do not depend on the modes (they are strokes, rates,
   pushes and Bouc-Wen variables, not forces), so one evaluation settles them. */
static int update_modes(Model *m) {
    int i, changed = 0;
    if (!evaluate(m)) return -1;
    for (i = 0; i < N_EVENT; i++) {
        int want = m->ev[i] > 0.0 ? 1 : (m->ev[i] < 0.0 ? 0 : m->mode[i]);
        if (want != m->mode[i]) { m->mode[i] = want; changed = 1; }
    }
    if (changed) m->fresh = 0;
    return changed;
}

/* Before initialisation ends (and always in Co-Simulation) the switches follow their indicators. */
static void free_switches(Model *m) {
    int i;
    for (i = 0; i < N_EVENT; i++) m->mode[i] = 1;
    m->free_modes = 1;
    m->fresh = 0;
}

/* ---------------------------------------------------------------- FMI 2.0: common */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    Model *m = (Model *)c;
    size_t i;
    for (i = 0; i < n; i++)
        if (!cats[i] || (strcmp(cats[i], "logStatusError") && strcmp(cats[i], "logEvents")))
            return fail(m, "fmi2SetDebugLogging: unknown log category '%s' (logStatusError, logEvents)",
                        cats[i] ? cats[i] : "(null)");
    m->logging = on;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)location; (void)visible;
    if (!cb || !cb->allocateMemory || !cb->freeMemory) return NULL;
    if (!name || !name[0]) {
        if (cb->logger) cb->logger(cb->componentEnvironment, "", fmi2Error, "logStatusError", "%s",
                                   "fmi2Instantiate: the instance name is missing");
        return NULL;
    }
    if (!guid || strcmp(guid, MODEL_GUID) != 0) {
        if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                                   "fmi2Instantiate: GUID %s is not this FMU's %s", guid ? guid : "(null)", MODEL_GUID);
        return NULL;
    }
    if (type != fmi2ModelExchange && !HAS_COSIM) {
        if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError", "%s",
                                   "fmi2Instantiate: this FMU has no Co-Simulation interface (mrgear fmu --cosim)");
        return NULL;
    }
    Model *m = (Model *)cb->allocateMemory(1, sizeof(Model));
    if (!m) return NULL;
    memset(m, 0, sizeof(Model));
    m->name = (char *)cb->allocateMemory(strlen(name) + 1, 1);
    if (!m->name) { cb->freeMemory(m); return NULL; }
    strcpy(m->name, name);
    m->cb = *cb;
    m->type = type;
    m->logging = logging;
    m->state = S_INSTANTIATED;
    memcpy(m->r, START_VALUES, sizeof(START_VALUES));
    free_switches(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return;
    m->cb.freeMemory(m->name);
    m->cb.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start, fmi2Boolean stopDef,
                               fmi2Real stop) {
    Model *m = (Model *)c;
    (void)tolDef; (void)tol;
    if (!allowed_in(m, "fmi2SetupExperiment", IN(S_INSTANTIATED))) return fmi2Error;
    if (stopDef && stop < start) return fail(m, "fmi2SetupExperiment: %s", "the stop time is before the start time");
    m->time = start;
    restart_hold(m);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2EnterInitializationMode", IN(S_INSTANTIATED))) return fmi2Error;
    m->state = S_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2ExitInitializationMode", IN(S_INITIALIZATION))) return fmi2Error;
    restart_hold(m);
    m->built = 0;
    m->fresh = 0;
    if (!evaluate(m)) { m->state = S_ERROR; return fmi2Error; }  /* free switches: each on its indicator's side */
    m->free_modes = m->type != fmi2ModelExchange;                /* Model Exchange: frozen from here on */
    m->state = m->type == fmi2ModelExchange ? S_EVENT : S_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2Terminate", IN(S_EVENT) | IN(S_CONTINUOUS) | IN(S_STEP) | IN(S_ERROR))) return fmi2Error;
    m->state = S_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = (Model *)c;
    memcpy(m->r, START_VALUES, sizeof(START_VALUES));
    m->built = m->fresh = 0;
    m->time = 0.0;
    restart_hold(m);
    m->state = S_INSTANTIATED;
    free_switches(m);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (n == 0) return fmi2OK;
    for (i = 0; i < n; i++)
        if (vr[i] >= N_REAL) return fail(m, "fmi2GetReal: %s", "no such value reference");
    if (!m->built || !m->fresh) {
        if (!evaluate(m)) return fmi2Error;
    }
    for (i = 0; i < n; i++) value[i] = m->r[vr[i]];
    return fmi2OK;
}

/* What may be set (FMI 2.0, section 2.2.7 and the state machines of 3.2.3 and 4.2.4): fixed parameters and
   states with initial = exact before initialisation ends; inputs at any time; calculated variables never. */
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Model *m = (Model *)c;
    size_t i;
    int before_init;
    if (n == 0) return fmi2OK;
    if (!allowed_in(m, "fmi2SetReal", IN(S_INSTANTIATED) | IN(S_INITIALIZATION) | IN(S_EVENT) | IN(S_CONTINUOUS) | IN(S_STEP)))
        return fmi2Error;
    before_init = m->state == S_INSTANTIATED || m->state == S_INITIALIZATION;
    for (i = 0; i < n; i++) {
        fmi2ValueReference k = vr[i];
        if (k >= N_REAL) return fail(m, "fmi2SetReal: %s", "no such value reference");
        if (k >= VR_DER) {
            logmsg(m, fmi2Error, "logStatusError", "fmi2SetReal: variable %u is calculated by the FMU and cannot be set",
                   (unsigned)k);
            return fmi2Error;
        }
        if (k < VR_GROUND && !before_init) {
            logmsg(m, fmi2Error, "logStatusError", "fmi2SetReal: parameter %u has variability fixed: set it before "
                   "fmi2ExitInitializationMode", (unsigned)k);
            return fmi2Error;
        }
        if (k >= VR_STATE && !before_init) {
            logmsg(m, fmi2Error, "logStatusError", "fmi2SetReal: state %u can be set only before initialisation ends "
                   "(then with fmi2SetContinuousStates)", (unsigned)k);
            return fmi2Error;
        }
        if (!isfinite(value[i])) {
            logmsg(m, fmi2Error, "logStatusError", "fmi2SetReal: the value of variable %u is not finite", (unsigned)k);
            return fmi2Error;
        }
    }
    for (i = 0; i < n; i++) {
        m->r[vr[i]] = value[i];
        if (vr[i] < VR_GROUND) m->built = 0;
        if (vr[i] >= VR_GROUND && vr[i] < VR_GROUND_VEL) m->t_ground[vr[i] - VR_GROUND] = m->time;
        if (vr[i] >= VR_GROUND_VEL && vr[i] < VR_VOLTAGE_CMD) hold_velocity(m, vr[i] - VR_GROUND_VEL, value[i]);

    }
    m->fresh = 0;
    return fmi2OK;
}

static fmi2Status no_such(Model *m, size_t n, const char *type) {
    if (n == 0) return fmi2OK;
    return fail(m, "this FMU has no %s variables", type);
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)vr; (void)v; return no_such((Model *)c, n, "Integer"); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)vr; (void)v; return no_such((Model *)c, n, "Boolean"); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)vr; (void)v; return no_such((Model *)c, n, "String"); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)vr; (void)v; return no_such((Model *)c, n, "Integer"); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)vr; (void)v; return no_such((Model *)c, n, "Boolean"); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)vr; (void)v; return no_such((Model *)c, n, "String"); }

static fmi2Status no_state(fmi2Component c) { return fail((Model *)c, "%s", "this FMU cannot get or set its state (canGetAndSetFMUstate = false)"); }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return no_state(c); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return no_state(c); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return no_state(c); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return no_state(c); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return no_state(c); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)b; (void)n; (void)s; return no_state(c); }

/* Knowns: states and inputs; unknowns: derivatives and outputs (exact, forward mode on dual numbers). */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[], size_t nu,
                                        const fmi2ValueReference known[], size_t nk, const fmi2Real dknown[],
                                        fmi2Real dunknown[]) {
    Model *m = (Model *)c;
    double r[N_REAL], dr[N_REAL];
    size_t i;
    if (!allowed_in(m, "fmi2GetDirectionalDerivative", IN(S_INITIALIZATION) | IN(S_EVENT) | IN(S_CONTINUOUS) | IN(S_STEP)
                    | IN(S_TERMINATED))) return fmi2Error;
    if (!m->built && !build(m)) return fmi2Error;
    memcpy(r, m->r, sizeof(r));
    memset(dr, 0, sizeof(dr));
    for (i = 0; i < nk; i++) {
        if (known[i] >= N_REAL || known[i] < VR_GROUND || known[i] >= VR_DER) {
            logmsg(m, fmi2Error, "logStatusError", "fmi2GetDirectionalDerivative: known %u is not an input or a state",
                   (unsigned)known[i]);
            return fmi2Error;
        }
        dr[known[i]] += dknown[i];
    }
    if (!compute(m, r, dr)) return fmi2Error;
    for (i = 0; i < nu; i++) {
        if (unknown[i] >= N_REAL) return fail(m, "fmi2GetDirectionalDerivative: %s", "no such value reference");
        dunknown[i] = dr[unknown[i]];
    }
    m->fresh = 0;  /* compute() wrote the indicators of r[]; recompute them for the next call */
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMI 2.0: Model Exchange */
fmi2Status fmi2EnterEventMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2EnterEventMode", IN(S_EVENT) | IN(S_CONTINUOUS))) return fmi2Error;
    m->state = S_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Model *m = (Model *)c;
    int changed;
    if (!allowed_in(m, "fmi2NewDiscreteStates", IN(S_EVENT))) return fmi2Error;
    changed = update_modes(m);
    if (changed < 0) { m->state = S_ERROR; return fmi2Error; }
    if (changed) logmsg(m, fmi2OK, "logEvents", "t = %.17g s: switches updated", m->time);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2EnterContinuousTimeMode", IN(S_EVENT))) return fmi2Error;
    m->state = S_CONTINUOUS;
    return fmi2OK;
}

/* An event is needed when an indicator is strictly on the other side of its mode: a crossing the solver
   could not see (it started at exactly zero) or stepped over. */
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet, fmi2Boolean *enter, fmi2Boolean *term) {
    Model *m = (Model *)c;
    int i;
    (void)noSet;
    if (!allowed_in(m, "fmi2CompletedIntegratorStep", IN(S_CONTINUOUS))) return fmi2Error;
    if (!evaluate(m)) return fmi2Error;
    *enter = fmi2False;
    *term = fmi2False;
    for (i = 0; i < N_EVENT; i++)
        if ((m->mode[i] && m->ev[i] < 0.0) || (!m->mode[i] && m->ev[i] > 0.0)) *enter = fmi2True;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2SetTime", IN(S_EVENT) | IN(S_CONTINUOUS))) return fmi2Error;
    if (t != m->time) m->fresh = 0;  /* the ground inputs advance with time (ground()) */
    m->time = t;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2SetContinuousStates", IN(S_CONTINUOUS))) return fmi2Error;
    if (n != NSTATES) return fail(m, "fmi2SetContinuousStates: %s", "wrong number of states");
    memcpy(m->r + VR_STATE, x, n * sizeof(double));
    m->fresh = 0;
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2GetDerivatives", RUNNING)) return fmi2Error;
    if (n != NSTATES) return fail(m, "fmi2GetDerivatives: %s", "wrong number of states");
    if (!evaluate(m)) return fmi2Error;
    memcpy(dx, m->r + VR_DER, n * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2GetEventIndicators", RUNNING)) return fmi2Error;
    if (n != N_EVENT) return fail(m, "fmi2GetEventIndicators: %s", "wrong number of event indicators");
    if (n == 0) return fmi2OK;
    if (!evaluate(m)) return fmi2Error;
    memcpy(z, m->ev, n * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Model *m = (Model *)c;
    if (!allowed_in(m, "fmi2GetContinuousStates", RUNNING)) return fmi2Error;
    if (n != NSTATES) return fail(m, "fmi2GetContinuousStates: %s", "wrong number of states");
    memcpy(x, m->r + VR_STATE, n * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Model *m = (Model *)c;
    size_t i;
    if (n != NSTATES) return fail(m, "fmi2GetNominalsOfContinuousStates: %s", "wrong number of states");
    for (i = 0; i < n; i++) x[i] = NOMINAL;  /* analysis/fmu.py STATE_NOMINAL says why */
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMI 2.0: Co-Simulation */
/* Classical RK4 at COSIM_STEP (s) or finer, inputs held over the communication step; every switch follows
   its indicator at every stage (free_modes), as in mrgear's own fixed-step kernels. */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Model *m = (Model *)c;
    double x0[NSTATES], k[4][NSTATES];
    int steps, s, i, stage;
    (void)noSetPrior;
    if (!allowed_in(m, "fmi2DoStep", IN(S_STEP))) return fmi2Error;
    if (!(h > 0.0) || !isfinite(h)) {
        logmsg(m, fmi2Error, "logStatusError", "fmi2DoStep: the communication step %g s must be positive and finite", h);
        return fmi2Error;
    }
    if (fabs(t - m->time) > 1e-9 * (1.0 + fabs(t))) {
        logmsg(m, fmi2Error, "logStatusError", "fmi2DoStep: the communication point %.17g s is not the FMU's time "
               "%.17g s", t, m->time);
        return fmi2Error;
    }
    steps = (int)ceil(h / COSIM_STEP - 1e-9);
    if (steps < 1) steps = 1;
    double dt = h / steps;
    for (s = 0; s < steps; s++) {
        memcpy(x0, m->r + VR_STATE, sizeof(x0));
        for (stage = 0; stage < 4; stage++) {
            static const double frac[4] = {0.0, 0.5, 0.5, 1.0};
            if (stage > 0) {
                for (i = 0; i < NSTATES; i++) m->r[VR_STATE + i] = x0[i] + frac[stage] * dt * k[stage - 1][i];
                m->fresh = 0;
            }
            m->time = t + s * dt + frac[stage] * dt;
            m->fresh = 0;
            if (!evaluate(m)) { m->state = S_ERROR; return fmi2Error; }
            memcpy(k[stage], m->r + VR_DER, sizeof(x0));
        }
        for (i = 0; i < NSTATES; i++)
            m->r[VR_STATE + i] = x0[i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        m->time = t + (s + 1) * dt;
        m->fresh = 0;
    }
    m->time = t + h;
    m->fresh = 0;
    return evaluate(m) ? fmi2OK : fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return fail((Model *)c, "fmi2CancelStep: %s", "fmi2DoStep never returns fmi2Pending"); }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                       const fmi2Real v[]) {
    (void)vr; (void)o; (void)v;
    return n ? fail((Model *)c, "fmi2SetRealInputDerivatives: %s", "canInterpolateInputs is false") : fmi2OK;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                        fmi2Real v[]) {
    (void)vr; (void)o; (void)v;
    return n ? fail((Model *)c, "fmi2GetRealOutputDerivatives: %s", "maxOutputDerivativeOrder is 0") : fmi2OK;
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    Model *m = (Model *)c;
    if (s == fmi2LastSuccessfulTime) { *v = m->time; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
