/* The FMI 3.0 part of the leak check (linked into leak_cycles, see leak_cycles.c): loads the
 * binary of HydraulicDamper-fmi3.fmu with dlopen and, per cycle, runs
 * - a Co-Simulation instance: instantiate / debug logging / parameters (Float64, Int32,
 *   Boolean) / fmi3EnterInitializationMode with the experiment / steps with fmi3DoStep's
 *   outputs, outputs, valve, output derivatives / directional and adjoint derivatives /
 *   variable dependencies / FMU state get, update, serialize, deserialize (new and into an
 *   existing state), a corrupt blob refused, restore after the error, free (one state left for
 *   fmi3FreeInstance on some cycles) / terminate / reset / free;
 * - a Model Exchange instance: instantiate / number of states and indicators / parameters /
 *   initialization / event iteration / continuous-time mode (time, inputs, states, derivatives,
 *   event indicators as an array and as Float64 variables, completed integrator step, an event
 *   in the middle) / FMU state round trip / terminate / free;
 * - error paths: refused instantiations (a wrong token, eventModeUsed, Scheduled Execution), a
 *   NaN parameter and an unsupported function (fmi3Error), each recovered with fmi3Reset.
 * Every status is checked against the one expected; an unexpected one counts as a failure.
 * LEAK_SELFTEST=1 (or =fmi3) skips the last fmi3FreeInstance calls (the check must then
 * fail). */
#include <dlfcn.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef double fmi3Float64;
typedef int32_t fmi3Int32;
typedef bool fmi3Boolean;
typedef bool fmi3Clock;
typedef uint8_t fmi3Byte;
typedef const char *fmi3String;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef enum {
    fmi3Independent, fmi3Constant, fmi3Fixed, fmi3Tunable, fmi3Discrete, fmi3Dependent
} fmi3DependencyKind;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String,
                                       fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean *, fmi3Float64 *);

static fmi3Instance (*InstantiateCS)(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                     fmi3Boolean, fmi3Boolean, const fmi3ValueReference[], size_t,
                                     fmi3InstanceEnvironment, fmi3LogMessageCallback,
                                     fmi3IntermediateUpdateCallback);
static fmi3Instance (*InstantiateME)(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                     fmi3InstanceEnvironment, fmi3LogMessageCallback);
static fmi3Instance (*InstantiateSE)(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                     fmi3InstanceEnvironment, fmi3LogMessageCallback, void *,
                                     void *, void *);
static void (*FreeInstance)(fmi3Instance);
static fmi3Status (*SetDebugLogging)(fmi3Instance, fmi3Boolean, size_t, const fmi3String[]);
static fmi3Status (*EnterInitializationMode)(fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64,
                                             fmi3Boolean, fmi3Float64);
static fmi3Status (*ExitInitializationMode)(fmi3Instance);
static fmi3Status (*Terminate)(fmi3Instance);
static fmi3Status (*Reset)(fmi3Instance);
static fmi3Status (*GetFloat64)(fmi3Instance, const fmi3ValueReference[], size_t, fmi3Float64[],
                                size_t);
static fmi3Status (*SetFloat64)(fmi3Instance, const fmi3ValueReference[], size_t,
                                const fmi3Float64[], size_t);
static fmi3Status (*GetInt32)(fmi3Instance, const fmi3ValueReference[], size_t, fmi3Int32[],
                              size_t);
static fmi3Status (*SetInt32)(fmi3Instance, const fmi3ValueReference[], size_t, const fmi3Int32[],
                              size_t);
static fmi3Status (*SetBoolean)(fmi3Instance, const fmi3ValueReference[], size_t,
                                const fmi3Boolean[], size_t);
static fmi3Status (*GetClock)(fmi3Instance, const fmi3ValueReference[], size_t, fmi3Clock[]);
static fmi3Status (*DoStep)(fmi3Instance, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean *,
                            fmi3Boolean *, fmi3Boolean *, fmi3Float64 *);
static fmi3Status (*GetOutputDerivatives)(fmi3Instance, const fmi3ValueReference[], size_t,
                                          const fmi3Int32[], fmi3Float64[], size_t);
static fmi3Status (*GetDirectionalDerivative)(fmi3Instance, const fmi3ValueReference[], size_t,
                                              const fmi3ValueReference[], size_t,
                                              const fmi3Float64[], size_t, fmi3Float64[], size_t);
static fmi3Status (*GetAdjointDerivative)(fmi3Instance, const fmi3ValueReference[], size_t,
                                          const fmi3ValueReference[], size_t, const fmi3Float64[],
                                          size_t, fmi3Float64[], size_t);
static fmi3Status (*GetNumberOfVariableDependencies)(fmi3Instance, fmi3ValueReference, size_t *);
static fmi3Status (*GetVariableDependencies)(fmi3Instance, fmi3ValueReference, size_t[],
                                             fmi3ValueReference[], size_t[],
                                             fmi3DependencyKind[], size_t);
static fmi3Status (*GetFMUState)(fmi3Instance, fmi3FMUState *);
static fmi3Status (*SetFMUState)(fmi3Instance, fmi3FMUState);
static fmi3Status (*FreeFMUState)(fmi3Instance, fmi3FMUState *);
static fmi3Status (*SerializedFMUStateSize)(fmi3Instance, fmi3FMUState, size_t *);
static fmi3Status (*SerializeFMUState)(fmi3Instance, fmi3FMUState, fmi3Byte[], size_t);
static fmi3Status (*DeserializeFMUState)(fmi3Instance, const fmi3Byte[], size_t, fmi3FMUState *);
/* Model Exchange */
static fmi3Status (*GetNumberOfContinuousStates)(fmi3Instance, size_t *);
static fmi3Status (*GetNumberOfEventIndicators)(fmi3Instance, size_t *);
static fmi3Status (*EnterEventMode)(fmi3Instance);
static fmi3Status (*UpdateDiscreteStates)(fmi3Instance, fmi3Boolean *, fmi3Boolean *,
                                          fmi3Boolean *, fmi3Boolean *, fmi3Boolean *,
                                          fmi3Float64 *);
static fmi3Status (*EnterContinuousTimeMode)(fmi3Instance);
static fmi3Status (*CompletedIntegratorStep)(fmi3Instance, fmi3Boolean, fmi3Boolean *,
                                             fmi3Boolean *);
static fmi3Status (*SetTime)(fmi3Instance, fmi3Float64);
static fmi3Status (*SetContinuousStates)(fmi3Instance, const fmi3Float64[], size_t);
static fmi3Status (*GetContinuousStateDerivatives)(fmi3Instance, fmi3Float64[], size_t);
static fmi3Status (*GetEventIndicators)(fmi3Instance, fmi3Float64[], size_t);
static fmi3Status (*GetContinuousStates)(fmi3Instance, fmi3Float64[], size_t);
static fmi3Status (*GetNominalsOfContinuousStates)(fmi3Instance, fmi3Float64[], size_t);

static unsigned long messages3;
static int failures3;
static int me_steps3;

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message) {
    (void)env;
    messages3++;
    if (getenv("LEAK_VERBOSE"))
        fprintf(stderr, "[fmi3 %d %s] %s\n", (int)status, category, message);
}

static void expect3(const char *what, int cycle, fmi3Status got, fmi3Status want) {
    if (got != want) {
        fprintf(stderr, "cycle %d: fmi3 %s returned %d, expected %d\n", cycle, what, (int)got,
                (int)want);
        failures3++;
    }
}

static void expect_null(const char *what, int cycle, fmi3Instance c) {
    if (c) {
        fprintf(stderr, "cycle %d: fmi3 %s returned an instance, expected NULL\n", cycle, what);
        failures3++;
        FreeInstance(c);
    }
}

static const fmi3ValueReference PAR[] = {100, 101, 102, 103, 104, 105, 106, 107,
                                         108, 109, 112, 113, 114, 115};
static const fmi3Float64 PARV[] = {797.18, 0.7, 0.7, 2.513e-3, 3.1416e-4, 3.1416e-6, 3.1416e-6,
                                   1.4, 1.9e-4, 13.7e5, 1.0, 16000.0, 240.0, 1.86e-3};
static const fmi3ValueReference N_VR[] = {110}, RELIEF_VR[] = {111}, IN_VR[] = {1, 2};
static const fmi3ValueReference OUT_VR[] = {10, 11, 12, 13, 14, 15, 16, 18, 19, 300, 301, 0};
static const fmi3ValueReference VALVE_VR[] = {17};
static const fmi3Int32 N_VAL[] = {2};

/* The FMU-state round trip of one instance: get, update, serialize, deserialize (new and into
 * an existing state), on some cycles a corrupt blob (fmi3Error) and the restore after it; the
 * state s2 is left for fmi3FreeInstance when `keep` is set. */
static void state_round_trip(fmi3Instance c, int i, int keep) {
    fmi3FMUState s = NULL, s2 = NULL, s3 = NULL;
    size_t size = 0;
    expect3("GetFMUState", i, GetFMUState(c, &s), fmi3OK);
    expect3("GetFMUState(update)", i, GetFMUState(c, &s), fmi3OK);
    expect3("SerializedFMUStateSize", i, SerializedFMUStateSize(c, s, &size), fmi3OK);
    fmi3Byte *buf = malloc(size);
    expect3("SerializeFMUState", i, SerializeFMUState(c, s, buf, size), fmi3OK);
    expect3("DeserializeFMUState", i, DeserializeFMUState(c, buf, size, &s2), fmi3OK);
    expect3("DeserializeFMUState(into existing)", i, DeserializeFMUState(c, buf, size, &s2),
            fmi3OK);
    if (i % 7 == 0) { /* a corrupt blob: fmi3Error, then fmi3SetFMUState restores the instance */
        buf[size / 2] ^= 0x10;
        expect3("DeserializeFMUState(corrupt)", i, DeserializeFMUState(c, buf, size, &s3),
                fmi3Error);
        expect3("DeserializeFMUState(short)", i, DeserializeFMUState(c, buf, size - 1, &s3),
                fmi3Error);
    }
    free(buf);
    expect3("SetFMUState", i, SetFMUState(c, s2), fmi3OK);
    expect3("FreeFMUState", i, FreeFMUState(c, &s), fmi3OK);
    if (!keep)
        expect3("FreeFMUState(deserialized)", i, FreeFMUState(c, &s2), fmi3OK);
}

static void cs_cycle3(int i, const char *token, int leak) {
    const fmi3String cats[] = {"logValveEvents", "logCalls", "logStatusError", "noSuchCategory"};
    fmi3Float64 out[12], der[1], sens[2];
    fmi3Int32 valve;
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    fmi3Instance c = InstantiateCS("leak3", token, "file:///tmp/", false, i % 2, false, false,
                                   NULL, 0, NULL, logger3, NULL);
    if (!c) {
        fprintf(stderr, "cycle %d: fmi3InstantiateCoSimulation returned NULL\n", i);
        failures3++;
        return;
    }
    if (i % 5 == 0) /* an unknown category gives fmi3Warning */
        expect3("SetDebugLogging", i, SetDebugLogging(c, true, 4, cats), fmi3Warning);
    if (i % 10 == 3) { /* a rejected set and an unsupported function, each recovered by Reset */
        const fmi3Float64 bad[] = {797.18, 0.0 / 0.0};
        const fmi3ValueReference badvr[] = {100, 113};
        fmi3Clock clk[1];
        expect3("SetFloat64(NaN)", i, SetFloat64(c, badvr, 2, bad, 2), fmi3Error);
        expect3("Reset", i, Reset(c), fmi3OK);
        expect3("GetClock", i, GetClock(c, VALVE_VR, 1, clk), fmi3Error);
        expect3("Reset(after GetClock)", i, Reset(c), fmi3OK);
    }
    const fmi3Boolean relief_val[] = {i % 3 != 0};
    expect3("SetFloat64(parameters)", i, SetFloat64(c, PAR, 14, PARV, 14), fmi3OK);
    expect3("SetInt32(n)", i, SetInt32(c, N_VR, 1, N_VAL, 1), fmi3OK);
    expect3("SetBoolean(relief)", i, SetBoolean(c, RELIEF_VR, 1, relief_val, 1), fmi3OK);
    expect3("EnterInitializationMode", i, EnterInitializationMode(c, false, 0.0, 0.0, true, 1.0),
            fmi3OK);
    expect3("ExitInitializationMode", i, ExitInitializationMode(c), fmi3OK);
    double t = 0.0, h = 1e-3;
    for (int k = 0; k < 10; k++) {
        const fmi3Float64 in[] = {0.01 * k, (k % 2 ? 0.3 : -0.2) * (1 + i % 4)};
        expect3("SetFloat64(inputs)", i, SetFloat64(c, IN_VR, 2, in, 2), fmi3OK);
        expect3("DoStep", i, DoStep(c, t, h, true, &ev, &term, &early, &last), fmi3OK);
        if (ev || term || early || last != t + h) {
            fprintf(stderr, "cycle %d: fmi3DoStep outputs %d %d %d %g\n", i, ev, term, early,
                    last);
            failures3++;
        }
        t += h;
        expect3("GetFloat64(outputs)", i, GetFloat64(c, OUT_VR, 12, out, 12), fmi3OK);
        expect3("GetInt32(valve)", i, GetInt32(c, VALVE_VR, 1, &valve, 1), fmi3OK);
        if (k == 5) {
            const fmi3ValueReference f_vr[] = {10};
            const fmi3Int32 order[] = {1};
            expect3("GetOutputDerivatives", i, GetOutputDerivatives(c, f_vr, 1, order, der, 1),
                    fmi3OK);
        }
    }
    /* directional and adjoint derivatives of f and lossPower w.r.t. the inputs */
    const fmi3ValueReference unk[] = {10, 18}, kn[] = {2};
    const fmi3Float64 seed1[] = {1.0}, seed2[] = {1.0, 0.5};
    expect3("GetDirectionalDerivative", i,
            GetDirectionalDerivative(c, unk, 2, kn, 1, seed1, 1, sens, 2), fmi3OK);
    expect3("GetAdjointDerivative", i, GetAdjointDerivative(c, unk, 2, kn, 1, seed2, 2, sens, 1),
            fmi3OK);
    size_t nd = 0;
    expect3("GetNumberOfVariableDependencies", i, GetNumberOfVariableDependencies(c, 10, &nd),
            fmi3OK);
    if (nd > 0 && nd < 8) {
        size_t ed[8], ei[8];
        fmi3ValueReference ind[8];
        fmi3DependencyKind kinds[8];
        expect3("GetVariableDependencies", i,
                GetVariableDependencies(c, 10, ed, ind, ei, kinds, nd), fmi3OK);
    }
    state_round_trip(c, i, i % 3 == 0);
    expect3("DoStep(after restore)", i, DoStep(c, t, h, false, &ev, &term, &early, &last),
            fmi3OK);
    expect3("Terminate", i, Terminate(c), fmi3OK);
    if (i % 4 == 1)
        expect3("Reset(after terminate)", i, Reset(c), fmi3OK);
    if (!leak)
        FreeInstance(c);
}

static void me_cycle3(int i, const char *token, int leak) {
    const fmi3ValueReference par[] = {100, 113, 114};
    const fmi3Float64 parv[] = {797.18, 16000.0, 240.0};
    const fmi3ValueReference z_vr[] = {300, 301, 302, 303};
    fmi3Float64 out[12], x[1], dx[1], z[4], zv[4], nominal[1]; /* the valves' and the stops' (D17) */
    fmi3Int32 valve;
    fmi3Boolean need, term, nomc, valc, nextdef, enter = false, term2 = false;
    fmi3Float64 next;
    size_t nx = 0, nz = 0;
    fmi3Instance c = InstantiateME("leak3-me", token, "file:///tmp/", false, i % 2 == 0, NULL,
                                   logger3);
    if (!c) {
        fprintf(stderr, "cycle %d: fmi3InstantiateModelExchange returned NULL\n", i);
        failures3++;
        return;
    }
    if (i % 10 == 3) { /* a Co-Simulation function on an ME instance: Error, then Reset */
        fmi3Boolean a, b, e;
        fmi3Float64 l;
        expect3("ME DoStep", i, DoStep(c, 0.0, 1e-3, true, &a, &b, &e, &l), fmi3Error);
        expect3("ME Reset", i, Reset(c), fmi3OK);
    }
    expect3("ME GetNumberOfContinuousStates", i, GetNumberOfContinuousStates(c, &nx), fmi3OK);
    expect3("ME GetNumberOfEventIndicators", i, GetNumberOfEventIndicators(c, &nz), fmi3OK);
    if (nx != 1 || nz != 4) {
        fprintf(stderr, "cycle %d: nx = %zu, nz = %zu\n", i, nx, nz);
        failures3++;
    }
    expect3("ME SetFloat64(parameters)", i, SetFloat64(c, par, 3, parv, 3), fmi3OK);
    expect3("ME SetInt32(n)", i, SetInt32(c, N_VR, 1, N_VAL, 1), fmi3OK);
    expect3("ME EnterInitializationMode", i,
            EnterInitializationMode(c, true, 1e-6, 0.0, false, 0.0), fmi3OK);
    const fmi3Float64 in0[] = {0.0, 0.1 * (1 + i % 3)};
    expect3("ME SetFloat64(inputs, init)", i, SetFloat64(c, IN_VR, 2, in0, 2), fmi3OK);
    expect3("ME GetEventIndicators(init)", i, GetEventIndicators(c, z, 4), fmi3OK);
    expect3("ME GetContinuousStates(init)", i, GetContinuousStates(c, x, 1), fmi3OK);
    expect3("ME ExitInitializationMode", i, ExitInitializationMode(c), fmi3OK);
    expect3("ME UpdateDiscreteStates", i,
            UpdateDiscreteStates(c, &need, &term, &nomc, &valc, &nextdef, &next), fmi3OK);
    expect3("ME EnterContinuousTimeMode", i, EnterContinuousTimeMode(c), fmi3OK);
    double t = 0.0, h = 1e-3;
    for (int k = 0; k < 10; k++) {
        const fmi3Float64 in[] = {0.01 * k, (k % 2 ? 0.3 : -0.2) * (1 + i % 4)};
        expect3("ME SetTime", i, SetTime(c, t), fmi3OK);
        expect3("ME SetFloat64(inputs)", i, SetFloat64(c, IN_VR, 2, in, 2), fmi3OK);
        expect3("ME GetContinuousStates", i, GetContinuousStates(c, x, 1), fmi3OK);
        expect3("ME GetContinuousStateDerivatives", i, GetContinuousStateDerivatives(c, dx, 1),
                fmi3OK);
        expect3("ME GetEventIndicators", i, GetEventIndicators(c, z, 4), fmi3OK);
        expect3("ME GetFloat64(indicators)", i, GetFloat64(c, z_vr, 4, zv, 4), fmi3OK);
        expect3("ME GetFloat64(outputs)", i, GetFloat64(c, OUT_VR, 12, out, 12), fmi3OK);
        x[0] += h * dx[0];
        t += h;
        expect3("ME SetTime(end)", i, SetTime(c, t), fmi3OK);
        expect3("ME SetContinuousStates", i, SetContinuousStates(c, x, 1), fmi3OK);
        expect3("ME CompletedIntegratorStep", i, CompletedIntegratorStep(c, true, &enter, &term2),
                fmi3OK);
        me_steps3++;
        if (k == 5 || enter) { /* an event: update the valve, back to continuous time */
            expect3("ME EnterEventMode", i, EnterEventMode(c), fmi3OK);
            expect3("ME UpdateDiscreteStates(event)", i,
                    UpdateDiscreteStates(c, &need, &term, &nomc, &valc, &nextdef, &next), fmi3OK);
            expect3("ME GetInt32(valve)", i, GetInt32(c, VALVE_VR, 1, &valve, 1), fmi3OK);
            expect3("ME EnterContinuousTimeMode(event)", i, EnterContinuousTimeMode(c), fmi3OK);
        }
    }
    expect3("ME GetNominals", i, GetNominalsOfContinuousStates(c, nominal, 1), fmi3OK);
    state_round_trip(c, i, i % 3 == 0);
    expect3("ME GetContinuousStateDerivatives(after restore)", i,
            GetContinuousStateDerivatives(c, dx, 1), fmi3OK);
    expect3("ME EnterEventMode(end)", i, EnterEventMode(c), fmi3OK);
    expect3("ME Terminate", i, Terminate(c), fmi3OK);
    if (i % 4 == 1)
        expect3("ME Reset(after terminate)", i, Reset(c), fmi3OK);
    if (!leak)
        FreeInstance(c);
}

/* Instantiations that must be refused (and leave nothing behind). */
static void refused3(int i, const char *token) {
    const fmi3ValueReference req[] = {1};
    expect_null("InstantiateCoSimulation(wrong token)", i,
                InstantiateCS("leak3", "{00000000-0000-0000-0000-000000000000}", NULL, false,
                              true, false, false, NULL, 0, NULL, logger3, NULL));
    expect_null("InstantiateCoSimulation(eventModeUsed)", i,
                InstantiateCS("leak3", token, NULL, false, true, true, false, NULL, 0, NULL,
                              logger3, NULL));
    expect_null("InstantiateCoSimulation(intermediate variables)", i,
                InstantiateCS("leak3", token, NULL, false, false, false, false, req, 1, NULL,
                              logger3, NULL));
    expect_null("InstantiateModelExchange(blank name)", i,
                InstantiateME("  ", token, NULL, false, true, NULL, logger3));
    expect_null("InstantiateScheduledExecution", i,
                InstantiateSE("leak3", token, NULL, false, true, NULL, logger3, NULL, NULL, NULL));
}

#define LOAD3(var, name)                                                  \
    do {                                                                  \
        *(void **)(&var) = dlsym(lib, name);                              \
        if (!var) {                                                       \
            fprintf(stderr, "missing symbol %s: %s\n", name, dlerror()); \
            return 2;                                                     \
        }                                                                 \
    } while (0)

/* Runs the FMI 3.0 cycles; returns 0, 1 (unexpected statuses) or 2 (cannot load). */
int run_fmi3(const char *so, const char *token, int cycles) {
    void *lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen %s: %s\n", so, dlerror());
        return 2;
    }
    LOAD3(InstantiateCS, "fmi3InstantiateCoSimulation");
    LOAD3(InstantiateME, "fmi3InstantiateModelExchange");
    LOAD3(InstantiateSE, "fmi3InstantiateScheduledExecution");
    LOAD3(FreeInstance, "fmi3FreeInstance");
    LOAD3(SetDebugLogging, "fmi3SetDebugLogging");
    LOAD3(EnterInitializationMode, "fmi3EnterInitializationMode");
    LOAD3(ExitInitializationMode, "fmi3ExitInitializationMode");
    LOAD3(Terminate, "fmi3Terminate");
    LOAD3(Reset, "fmi3Reset");
    LOAD3(GetFloat64, "fmi3GetFloat64");
    LOAD3(SetFloat64, "fmi3SetFloat64");
    LOAD3(GetInt32, "fmi3GetInt32");
    LOAD3(SetInt32, "fmi3SetInt32");
    LOAD3(SetBoolean, "fmi3SetBoolean");
    LOAD3(GetClock, "fmi3GetClock");
    LOAD3(DoStep, "fmi3DoStep");
    LOAD3(GetOutputDerivatives, "fmi3GetOutputDerivatives");
    LOAD3(GetDirectionalDerivative, "fmi3GetDirectionalDerivative");
    LOAD3(GetAdjointDerivative, "fmi3GetAdjointDerivative");
    LOAD3(GetNumberOfVariableDependencies, "fmi3GetNumberOfVariableDependencies");
    LOAD3(GetVariableDependencies, "fmi3GetVariableDependencies");
    LOAD3(GetFMUState, "fmi3GetFMUState");
    LOAD3(SetFMUState, "fmi3SetFMUState");
    LOAD3(FreeFMUState, "fmi3FreeFMUState");
    LOAD3(SerializedFMUStateSize, "fmi3SerializedFMUStateSize");
    LOAD3(SerializeFMUState, "fmi3SerializeFMUState");
    LOAD3(DeserializeFMUState, "fmi3DeserializeFMUState");
    LOAD3(GetNumberOfContinuousStates, "fmi3GetNumberOfContinuousStates");
    LOAD3(GetNumberOfEventIndicators, "fmi3GetNumberOfEventIndicators");
    LOAD3(EnterEventMode, "fmi3EnterEventMode");
    LOAD3(UpdateDiscreteStates, "fmi3UpdateDiscreteStates");
    LOAD3(EnterContinuousTimeMode, "fmi3EnterContinuousTimeMode");
    LOAD3(CompletedIntegratorStep, "fmi3CompletedIntegratorStep");
    LOAD3(SetTime, "fmi3SetTime");
    LOAD3(SetContinuousStates, "fmi3SetContinuousStates");
    LOAD3(GetContinuousStateDerivatives, "fmi3GetContinuousStateDerivatives");
    LOAD3(GetEventIndicators, "fmi3GetEventIndicators");
    LOAD3(GetContinuousStates, "fmi3GetContinuousStates");
    LOAD3(GetNominalsOfContinuousStates, "fmi3GetNominalsOfContinuousStates");

    const char *st = getenv("LEAK_SELFTEST");
    int selftest = st != NULL && strcmp(st, "fmi2") != 0;
    for (int i = 0; i < cycles; i++) {
        int leak = selftest && i == cycles - 1;
        cs_cycle3(i, token, leak);
        me_cycle3(i, token, leak);
        if (i % 4 == 0)
            refused3(i, token);
    }
    dlclose(lib);
    printf("leak_cycles: FMI 3.0: %d cycles (CS + ME instances), %d ME integrator steps, %lu log "
           "messages, %d unexpected statuses\n",
           cycles, me_steps3, messages3, failures3);
    return failures3 ? 1 : 0;
}
