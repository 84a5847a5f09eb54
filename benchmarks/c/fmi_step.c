/* The FMI step benchmark of issue 9: one process, one run, the same loop of inputs.
 *
 *   bare   the damper force f = f_gas + f_damp in C, with the same operations as the FMU
 *          (one pow() for the gas column, the relief cap in the form the FMU uses by default:
 *          its reliefSplit is read at start), nothing else;
 *   cs     fmi2SetReal(s_rel, v_rel) + fmi2DoStep + fmi2GetReal(f) through the C ABI of the
 *          shipped binary (dlopen), a Co-Simulation instance, logging off;
 *   me     what a Model Exchange host calls per integrator stage: fmi2SetTime,
 *          fmi2SetReal(s_rel, v_rel), fmi2GetDerivatives, fmi2GetEventIndicators,
 *          fmi2GetReal(f), on a Model Exchange instance in continuous-time mode.
 * A third argument N runs each loop once with N iterations (for callgrind).
 *
 * Each variant runs REPS times over N_INPUTS input pairs that cover both valve regimes (so no
 * cache of the FMU can hit); the median ns per iteration and the ratios cs/bare and me/bare are
 * printed as "BENCH <name> <value>" lines. Usage: fmi_step <path to HydraulicDamper.so> <guid>
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define N_INPUTS 4096
static int REPS = 41, ITERS = 200000;

static double S[N_INPUTS], V[N_INPUTS];

static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c,
                   fmi2String m, ...) {
    (void)e; (void)n; (void)s; (void)c; (void)m;
}

/* The default parameters of the FMU and the derived values of eqs. (3), (9), (10), (15). */
typedef struct { double v0, ar, p0, gamma, c, alpha, lim, q_open, cap; } P;

static P params(int split) {
    double rho = 797.18, cd1 = 0.7, ap = 2.513e-3, ar = 3.1416e-4, a1 = 3.1416e-6, n = 2.0;
    double lambda = (n * a1 / a1) * (n * a1 / a1) * (ar / ap) * (ar / ap);
    P p;
    p.v0 = 1.9e-4; p.ar = ar; p.p0 = 13.7e5; p.gamma = 1.4;
    p.c = rho / (2.0 * n * n * cd1 * cd1) * (ap / a1) * (ap / a1);
    p.alpha = ap + lambda * ar;
    p.lim = 1.0 * 16000.0 * 1.86e-3 / p.alpha;
    /* An open valve, docs/model.md D7: the paper's eq. (11) caps the whole force alpha*p12;
     * the split form caps only the piston's A_P*p12, the foot orifice keeps A_R*lambda*raw. */
    p.q_open = split ? ar * lambda : 0.0;
    p.cap = split ? ap * p.lim : p.alpha * p.lim;
    return p;
}

__attribute__((noinline)) static double bare_f(const P *p, double s, double v) {
    double ratio = pow(p->v0 / (p->v0 + p->ar * s), p->gamma);
    double p30 = -(1.0 - ratio) * p->p0;
    double f_gas = -p30 * p->ar;
    double raw = p->c * v * fabs(v);
    double f_damp = (p->c * v * v >= p->lim) ? p->q_open * raw + p->cap * (v > 0 ? 1.0 : -1.0)
                                             : p->alpha * raw;
    return f_gas + f_damp;
}

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e9 + t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); \
    if (!name) { fprintf(stderr, "missing %s\n", #name); return 1; }

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: %s lib.so guid\n", argv[0]); return 2; }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
    LOAD(fmi2Instantiate) LOAD(fmi2FreeInstance) LOAD(fmi2SetupExperiment)
    LOAD(fmi2EnterInitializationMode) LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal)
    LOAD(fmi2GetReal) LOAD(fmi2DoStep) LOAD(fmi2SetTime) LOAD(fmi2GetDerivatives)
    LOAD(fmi2GetEventIndicators) LOAD(fmi2NewDiscreteStates) LOAD(fmi2EnterContinuousTimeMode)
    LOAD(fmi2GetBoolean)

    unsigned long long x = 0x2545f4914f6cdd1dULL;
    for (int i = 0; i < N_INPUTS; i++) {
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        S[i] = 0.05 * ((double)(x >> 11) / (double)(1ULL << 53) * 2.0 - 1.0);
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        V[i] = 0.05 * ((double)(x >> 11) / (double)(1ULL << 53) * 2.0 - 1.0);
    }
    fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
    fmi2Component cs = fmi2Instantiate("cs", fmi2CoSimulation, argv[2], "", &cb, 0, 0);
    fmi2Component me = fmi2Instantiate("me", fmi2ModelExchange, argv[2], "", &cb, 0, 0);
    if (!cs || !me) { fprintf(stderr, "instantiate failed\n"); return 1; }
    fmi2Component both[2] = {cs, me};
    for (int k = 0; k < 2; k++) {
        if (fmi2SetupExperiment(both[k], 0, 0, 0.0, 0, 0) || fmi2EnterInitializationMode(both[k]) ||
            fmi2ExitInitializationMode(both[k])) { fprintf(stderr, "init failed\n"); return 1; }
    }
    fmi2EventInfo ei;
    if (fmi2NewDiscreteStates(me, &ei) || fmi2EnterContinuousTimeMode(me)) return 1;

    const fmi2ValueReference split_vr[1] = {116}; /* reliefSplit */
    fmi2Boolean split = 0;
    if (fmi2GetBoolean(cs, split_vr, 1, &split)) { fprintf(stderr, "reliefSplit?\n"); return 1; }
    P p = params(split != 0);
    const fmi2ValueReference in[2] = {1, 2}, fvr[1] = {10};
    if (argc > 3) { REPS = 1; ITERS = atoi(argv[3]); }
    double tb[41], tc[41], tm[41], sink = 0.0, t = 0.0, h = 1e-4, check = 0.0;
    for (int r = 0; r < REPS; r++) {
        double a = now_ns();
        for (int i = 0; i < ITERS; i++) {
            int j = i & (N_INPUTS - 1);
            sink += bare_f(&p, S[j], V[j]);
        }
        double b = now_ns();
        for (int i = 0; i < ITERS; i++) {
            int j = i & (N_INPUTS - 1);
            double u[2] = {S[j], V[j]}, f;
            fmi2SetReal(cs, in, 2, u);
            fmi2DoStep(cs, t, h, fmi2True);
            t += h;
            fmi2GetReal(cs, fvr, 1, &f);
            sink += f;
        }
        double c = now_ns();
        for (int i = 0; i < ITERS; i++) {
            int j = i & (N_INPUTS - 1);
            double u[2] = {S[j], V[j]}, f, dx[1], z[4]; /* the valves' and the stops' indicators (D17) */
            fmi2SetTime(me, i * h);
            fmi2SetReal(me, in, 2, u);
            fmi2GetDerivatives(me, dx, 1);
            fmi2GetEventIndicators(me, z, 4);
            fmi2GetReal(me, fvr, 1, &f);
            sink += f + dx[0] + z[0];
        }
        double d = now_ns();
        tb[r] = (b - a) / ITERS; tc[r] = (c - b) / ITERS; tm[r] = (d - c) / ITERS;
    }
    /* The FMU's f equals the bare formula (the comparison computes the same thing). */
    for (int j = 0; j < N_INPUTS; j++) {
        double u[2] = {S[j], V[j]}, f;
        fmi2SetReal(cs, in, 2, u);
        fmi2GetReal(cs, fvr, 1, &f);
        double e = fabs(f - bare_f(&p, S[j], V[j])) / fmax(1.0, fabs(f));
        if (e > check) check = e;
    }
    qsort(tb, REPS, sizeof tb[0], cmp); qsort(tc, REPS, sizeof tc[0], cmp); qsort(tm, REPS, sizeof tm[0], cmp);
    double mb = tb[REPS / 2], mc = tc[REPS / 2], mm = tm[REPS / 2];
    printf("BENCH bare_force_ns %.2f\nBENCH fmi_cs_step_ns %.2f\nBENCH fmi_me_stage_ns %.2f\n", mb, mc, mm);
    printf("BENCH cs_step_over_bare %.3f\nBENCH me_stage_over_bare %.3f\n", mc / mb, mm / mb);
    printf("BENCH max_rel_diff_f %.3g\n(sink %g)\n", check, sink);
    fmi2FreeInstance(cs);
    fmi2FreeInstance(me);
    return check < 1e-12 ? 0 : 3;
}
