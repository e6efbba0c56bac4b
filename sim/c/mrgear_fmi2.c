/*
 * mrgear FMI 2.0 runtime: Model Exchange (and Co-Simulation with a fixed-step RK4)
 * for any model mrgear generates.  `mrgear fmu` writes `model.h` (dimensions, value
 * references, the structural matrices as C functions of the parameters, the force
 * element rows) and compiles this file with it.  The element laws mirror
 * sim/force_elements.py and sim/mr_damper.py line by line:
 *
 *   M qdd + C qd + K q = B_F F + B_g xg + B_gd xg' + Q0,  s = S q + S_g xg
 *
 * Every real variable lives in r[] at its value reference; outputs and
 * derivatives are recomputed lazily when an input, a state or the time changed.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"

/* Element kinds, row layout (R_*, ROW) and Bouc-Wen parameter order (BW_*) are defined in model.h,
   written from sim/force_elements.py and sim/mr_damper.py. */

#define NSTATES (2 * N_COORD + 3 * N_MR)
#define ONE(n) ((n) > 0 ? (n) : 1)

typedef struct {
    double r[N_REAL];
    double time;
    int fresh;   /* outputs and derivatives match r[] and time */
    int built;   /* matrices and rows match the parameters */
    double Minv[ONE(N_COORD * N_COORD)], K[ONE(N_COORD * N_COORD)], C[ONE(N_COORD * N_COORD)];
    double BF[ONE(N_COORD * N_FORCE)], BG[ONE(N_COORD * N_INPUT)], BGD[ONE(N_COORD * N_INPUT)];
    double S[ONE(N_FORCE * N_COORD)], SG[ONE(N_FORCE * N_INPUT)], A[ONE(N_FORCE * N_COORD)], Q0[ONE(N_COORD)];
    double rows[ONE(N_FORCE)][ROW];
    fmi2CallbackFunctions cb;
    fmi2String name;
    fmi2Type type;
    int logging;
} Model;

static void logmsg(Model *m, fmi2Status status, const char *msg) {
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, status, "logAll", "%s", msg);
}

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
        logmsg(m, fmi2Error, "the mass matrix is singular: check the mass and inertia parameters");
        return 0;
    }
    m->built = 1;
    return 1;
}

/* Modified Bouc-Wen, eqs (1)-(6): rates of y and z and the force (sim/mr_damper.bouc_wen). */
static void bouc_wen(double x, double xd, double y, double z, double u, const double *p,
                     double *yd, double *zd, double *force) {
    double alpha = p[BW_ALPHA_A] + p[BW_ALPHA_B] * u;
    double c0 = p[BW_C0A] + p[BW_C0B] * u;
    double c1 = p[BW_C1A] + p[BW_C1B] * u;
    double ydot = (alpha * z + c0 * xd + p[BW_K0] * (x - y)) / (c0 + c1);
    double rel = xd - ydot, az = fabs(z), n = p[BW_N];
    double zn1 = n == 2.0 ? az : pow(az, n - 1.0);
    double zn = n == 2.0 ? az * az : pow(az, n);
    *yd = ydot;
    *zd = -p[BW_GAMMA] * fabs(rel) * zn1 * z - p[BW_BETA] * rel * zn + p[BW_A] * rel;
    *force = c1 * ydot + p[BW_K1] * (x - p[BW_X0]);
}

/* One force element (sim/force_elements.element_force): F (+F on bottom, -F on top), y', z'. */
static void element(const double *row, double s, double sd, double y, double z, double u,
                    double *F, double *yd, double *zd) {
    int kind = (int)row[R_KIND];
    double c = -s, cd = -sd, f;
    *yd = 0.0;
    *zd = 0.0;
    if (kind == KIND_TIRE) {
        double push = c > 0.0 ? fmax(0.0, row[R_TK] * c + row[R_TC] * cd) : 0.0;
        *F = -push;
        return;
    }
    if (kind == KIND_MR_DAMPER) {
        bouc_wen(s, sd, y, z, u, row + R_VALVE, yd, zd, &f);
        *F = row[R_SCALE] * f;
        return;
    }
    double area = row[R_AREA], preload = row[R_P0] * area, n = row[R_NPOLY], v0 = row[R_V0], gas, stop = 0.0;
    if (row[R_LINEAR] != 0.0) gas = preload * (1.0 + n * area * c / v0);
    else gas = preload * pow(v0 / (v0 - area * c), n);
    if (c > row[R_CMAX]) stop = row[R_KSTOP] * (c - row[R_CMAX]);
    else if (c < 0.0) stop = row[R_KSTOP] * c;
    if (kind == KIND_OLEO) {
        *F = -(gas + stop + row[R_CH] * cd * fabs(cd));
        return;
    }
    bouc_wen(s, sd, y, z, u, row + R_VALVE, yd, zd, &f);
    *F = -(gas + stop - f);
}

/* Derivatives and outputs from r[] (states, inputs, parameters). */
static int evaluate(Model *m) {
    double *r = m->r, F[ONE(N_FORCE)], rhs[ONE(N_COORD)];
    const double *q = r + VR_STATE, *qd = r + VR_STATE + N_COORD, *xg = r + VR_GROUND, *xgd = r + VR_GROUND_VEL;
    int i, j;
    if (m->fresh) return 1;
    if (!m->built && !build(m)) return 0;
    for (i = 0; i < N_FORCE; i++) {
        double s = 0.0, sd = 0.0, yd, zd;
        for (j = 0; j < N_COORD; j++) { s += m->S[i * N_COORD + j] * q[j]; sd += m->S[i * N_COORD + j] * qd[j]; }
        for (j = 0; j < N_INPUT; j++) { s += m->SG[i * N_INPUT + j] * xg[j]; sd += m->SG[i * N_INPUT + j] * xgd[j]; }
        int k = MR_INDEX[i];
        double y = k >= 0 ? r[VR_STATE + 2 * N_COORD + k] : 0.0;
        double z = k >= 0 ? r[VR_STATE + 2 * N_COORD + N_MR + k] : 0.0;
        double u = k >= 0 ? r[VR_STATE + 2 * N_COORD + 2 * N_MR + k] : 0.0;
        element(m->rows[i], s, sd, y, z, u, &F[i], &yd, &zd);
        if (k >= 0) {
            double eta = m->rows[i][R_VALVE + BW_ETA];
            r[VR_DER + 2 * N_COORD + k] = yd;
            r[VR_DER + 2 * N_COORD + N_MR + k] = zd;
            r[VR_DER + 2 * N_COORD + 2 * N_MR + k] = -eta * (u - r[VR_VOLTAGE_CMD + k]);
        }
        double top = 0.0, top_vel = 0.0;
        for (j = 0; j < N_COORD; j++) { top += m->A[i * N_COORD + j] * q[j]; top_vel += m->A[i * N_COORD + j] * qd[j]; }
        r[VR_STROKE + i] = s;
        r[VR_STROKE_RATE + i] = sd;
        r[VR_FORCE + i] = F[i];
        r[VR_TOP + i] = top;
        r[VR_TOP_VEL + i] = top_vel;
    }
    for (i = 0; i < N_COORD; i++) {
        double acc = m->Q0[i];
        for (j = 0; j < N_COORD; j++) acc += -m->K[i * N_COORD + j] * q[j] - m->C[i * N_COORD + j] * qd[j];
        for (j = 0; j < N_FORCE; j++) acc += m->BF[i * N_FORCE + j] * F[j];
        for (j = 0; j < N_INPUT; j++) acc += m->BG[i * N_INPUT + j] * xg[j] + m->BGD[i * N_INPUT + j] * xgd[j];
        rhs[i] = acc;
    }
    for (i = 0; i < N_COORD; i++) {
        double acc = 0.0;
        for (j = 0; j < N_COORD; j++) acc += m->Minv[i * N_COORD + j] * rhs[j];
        r[VR_DER + i] = qd[i];
        r[VR_DER + N_COORD + i] = acc;
        r[VR_ACC + i] = acc;
    }
    for (i = 0; i < NSTATES; i++)
        if (!isfinite(r[VR_DER + i])) { logmsg(m, fmi2Error, "a derivative is not finite"); return 0; }
    m->fresh = 1;
    return 1;
}

/* ---------------------------------------------------------------- FMI 2.0: common */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)n; (void)cats;
    ((Model *)c)->logging = on;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)location; (void)visible;
    if (!cb || !cb->allocateMemory || !cb->freeMemory) return NULL;
    if (!guid || strcmp(guid, MODEL_GUID) != 0) {
        if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logAll", "GUID mismatch");
        return NULL;
    }
    Model *m = (Model *)cb->allocateMemory(1, sizeof(Model));
    if (!m) return NULL;
    memset(m, 0, sizeof(Model));
    m->cb = *cb;
    m->name = name;
    m->type = type;
    m->logging = logging;
    memcpy(m->r, START_VALUES, sizeof(START_VALUES));
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Model *m = (Model *)c;
    if (m) m->cb.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start, fmi2Boolean stopDef,
                               fmi2Real stop) {
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    ((Model *)c)->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    m->built = 0;
    m->fresh = 0;
    return evaluate(m) ? fmi2OK : fmi2Error;
}
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = (Model *)c;
    memcpy(m->r, START_VALUES, sizeof(START_VALUES));
    m->built = m->fresh = 0;
    m->time = 0.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Model *m = (Model *)c;
    size_t i;
    if (n > 0 && !evaluate(m)) return fmi2Error;
    for (i = 0; i < n; i++) {
        if (vr[i] >= N_REAL) return fmi2Error;
        value[i] = m->r[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Model *m = (Model *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] >= N_REAL) return fmi2Error;
        m->r[vr[i]] = value[i];
        if (vr[i] < VR_GROUND) m->built = 0; /* a parameter */
    }
    m->fresh = 0;
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)c; (void)s; (void)n; return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)c; (void)s; (void)b; (void)n; return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)c; (void)b; (void)n; (void)s; return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz;
    return fmi2Error;
}

/* ---------------------------------------------------------------- FMI 2.0: Model Exchange */
fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    (void)c;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet, fmi2Boolean *enter, fmi2Boolean *term) {
    (void)c; (void)noSet;
    *enter = fmi2False;
    *term = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
    Model *m = (Model *)c;
    m->time = t;
    return fmi2OK;
}
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Model *m = (Model *)c;
    if (n != NSTATES) return fmi2Error;
    memcpy(m->r + VR_STATE, x, n * sizeof(double));
    m->fresh = 0;
    return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Model *m = (Model *)c;
    if (n != NSTATES || !evaluate(m)) return fmi2Error;
    memcpy(dx, m->r + VR_DER, n * sizeof(double));
    return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { (void)c; (void)z; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Model *m = (Model *)c;
    if (n != NSTATES) return fmi2Error;
    memcpy(x, m->r + VR_STATE, n * sizeof(double));
    return fmi2OK;
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    size_t i;
    (void)c;
    if (n != NSTATES) return fmi2Error;
    for (i = 0; i < n; i++) x[i] = 1.0; /* FMI's default nominal (analysis/fmu.py says why) */
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMI 2.0: Co-Simulation */
/* Classical RK4 at COSIM_STEP (s) or finer; inputs held over the communication step. */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Model *m = (Model *)c;
    double x0[NSTATES], k[4][NSTATES];
    int steps = (int)ceil(h / COSIM_STEP - 1e-9), s, i, stage;
    (void)noSetPrior;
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
            if (!evaluate(m)) return fmi2Error;
            memcpy(k[stage], m->r + VR_DER, sizeof(x0));
        }
        for (i = 0; i < NSTATES; i++)
            m->r[VR_STATE + i] = x0[i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        m->fresh = 0;
    }
    m->time = t + h;
    return evaluate(m) ? fmi2OK : fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                       const fmi2Real v[]) { (void)c; (void)vr; (void)o; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                        fmi2Real v[]) { (void)c; (void)vr; (void)o; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    Model *m = (Model *)c;
    if (s == fmi2LastSuccessfulTime) { *v = m->time; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
