/* Leak check of the HydraulicDamper FMU binary, run under valgrind by scripts/leakcheck.sh.
 *
 * Loads the shipped .so with dlopen, as an importer does, and runs N cycles, each with one
 * Co-Simulation instance:
 *   instantiate / set parameters and inputs / initialize / step and read outputs /
 *   get, serialize, deserialize, set and free FMU states / terminate / free instance,
 * and one Model Exchange instance:
 *   instantiate / set parameters / initialize (indicators and states read in Initialization
 *   Mode) / event iteration / continuous-time mode: set time, inputs and states, get
 *   derivatives, event indicators, outputs, completed integrator step (explicit Euler), an
 *   event in the middle / FMU state get, serialize, deserialize, set, free / terminate / free,
 * plus, on some cycles, debug logging with categories, a rejected call (a NaN parameter on
 * CS, a Co-Simulation function on ME) with the Error-state recovery by fmi2Reset, and an FMU
 * state left for fmi2FreeInstance to release. Every status is checked; any unexpected one
 * makes the program exit with code 1.
 *
 * With FMI3_LIB and TOKEN (the binary of HydraulicDamper-fmi3.fmu and its instantiationToken)
 * the same number of FMI 3.0 cycles follows (tests/leak/leak_fmi3.c: CS and ME instances, FMU
 * states serialized, deserialized and corrupted, derivatives, error paths).
 *
 * Usage: leak_cycles PATH/HydraulicDamper.so GUID [CYCLES=1000 [FMI3_LIB TOKEN]]
 * LEAK_VERBOSE=1 prints the FMU's log messages; LEAK_SELFTEST=1 skips the last
 * fmi2FreeInstance and fmi3FreeInstance of both interfaces, to see that the check does catch
 * a leak (LEAK_SELFTEST=fmi2 or =fmi3: only those of that standard).
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Byte;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;

typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

static fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                    const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
static void (*FreeInstance)(fmi2Component);
static fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
static fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                     fmi2Real);
static fmi2Status (*EnterInitializationMode)(fmi2Component);
static fmi2Status (*ExitInitializationMode)(fmi2Component);
static fmi2Status (*Terminate)(fmi2Component);
static fmi2Status (*Reset)(fmi2Component);
static fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
static fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
static fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
static fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference[], size_t,
                                const fmi2Integer[]);
static fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference[], size_t,
                                const fmi2Boolean[]);
static fmi2Status (*SetRealInputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t,
                                             const fmi2Integer[], const fmi2Real[]);
static fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
static fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
static fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
static fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
static fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
static fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
static fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
/* Model Exchange */
static fmi2Status (*EnterEventMode)(fmi2Component);
static fmi2Status (*NewDiscreteStates)(fmi2Component, fmi2EventInfo *);
static fmi2Status (*EnterContinuousTimeMode)(fmi2Component);
static fmi2Status (*CompletedIntegratorStep)(fmi2Component, fmi2Boolean, fmi2Boolean *,
                                             fmi2Boolean *);
static fmi2Status (*SetTime)(fmi2Component, fmi2Real);
static fmi2Status (*SetContinuousStates)(fmi2Component, const fmi2Real[], size_t);
static fmi2Status (*GetEventIndicators)(fmi2Component, fmi2Real[], size_t);
static fmi2Status (*GetContinuousStates)(fmi2Component, fmi2Real[], size_t);
static fmi2Status (*GetDerivatives)(fmi2Component, fmi2Real[], size_t);
static fmi2Status (*GetNominalsOfContinuousStates)(fmi2Component, fmi2Real[], size_t);

static unsigned long messages;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char buf[4096];
    va_list ap;
    (void)env;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    messages++;
    if (getenv("LEAK_VERBOSE"))
        fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, buf);
}

static int failures;

static void expect(const char *what, int cycle, fmi2Status got, fmi2Status want) {
    if (got != want) {
        fprintf(stderr, "cycle %d: %s returned %d, expected %d\n", cycle, what, (int)got,
                (int)want);
        failures++;
    }
}

static int me_steps;

int run_fmi3(const char *so, const char *token, int cycles); /* leak_fmi3.c */

/* One Model Exchange instance through its life; `leak` skips fmi2FreeInstance (self-test). */
static void me_cycle(int i, const char *guid, const fmi2CallbackFunctions *cb, int leak) {
    const fmi2ValueReference par[] = {100, 113, 114}, in_vr[] = {1, 2}, n_vr[] = {110};
    const fmi2Real parv[] = {797.18, 16000.0, 240.0};
    const fmi2Integer n_val[] = {2};
    const fmi2ValueReference out_vr[] = {10, 11, 12, 13, 14, 15, 16, 18, 19};
    const fmi2ValueReference valve_vr[] = {17};
    const fmi2String cats[] = {"logValveEvents", "logCalls", "noSuchCategory"};
    fmi2Real out[9], x[1], dx[1], z[4], nominal[1]; /* 4 event indicators: the valves' and the stops' (D17) */
    fmi2Integer valve;
    fmi2EventInfo ei;
    fmi2Boolean enter = 0, term = 0;
    fmi2Component c = Instantiate("leak-me", fmi2ModelExchange, guid, "file:///tmp/", cb, 0,
                                  i % 2 == 0);
    if (!c) {
        fprintf(stderr, "cycle %d: fmi2Instantiate(ModelExchange) returned NULL\n", i);
        failures++;
        return;
    }
    if (i % 5 == 0)
        expect("ME SetDebugLogging", i, SetDebugLogging(c, 1, 3, cats), fmi2Warning);
    if (i % 10 == 3) { /* a Co-Simulation function on an ME instance: Error, then Reset */
        expect("ME DoStep", i, DoStep(c, 0.0, 1e-3, 1), fmi2Error);
        expect("ME Reset", i, Reset(c), fmi2OK);
    }
    expect("ME GetNominals(instantiated)", i, GetNominalsOfContinuousStates(c, nominal, 1),
           fmi2OK);
    expect("ME SetReal(parameters)", i, SetReal(c, par, 3, parv), fmi2OK);
    expect("ME SetInteger(n)", i, SetInteger(c, n_vr, 1, n_val), fmi2OK);
    expect("ME SetupExperiment", i, SetupExperiment(c, 1, 1e-6, 0.0, 0, 0.0), fmi2OK);
    expect("ME EnterInitializationMode", i, EnterInitializationMode(c), fmi2OK);
    const fmi2Real in0[] = {0.0, 0.1 * (1 + i % 3)};
    expect("ME SetReal(inputs, init)", i, SetReal(c, in_vr, 2, in0), fmi2OK);
    expect("ME GetEventIndicators(init)", i, GetEventIndicators(c, z, 4), fmi2OK);
    expect("ME GetContinuousStates(init)", i, GetContinuousStates(c, x, 1), fmi2OK);
    expect("ME ExitInitializationMode", i, ExitInitializationMode(c), fmi2OK);
    expect("ME NewDiscreteStates", i, NewDiscreteStates(c, &ei), fmi2OK);
    expect("ME EnterContinuousTimeMode", i, EnterContinuousTimeMode(c), fmi2OK);
    double t = 0.0, h = 1e-3;
    for (int k = 0; k < 10; k++) {
        /* v_rel sweeps through the relief-valve opening velocity on some cycles */
        const fmi2Real in[] = {0.01 * k, (k % 2 ? 0.3 : -0.2) * (1 + i % 4)};
        expect("ME SetTime", i, SetTime(c, t), fmi2OK);
        expect("ME SetReal(inputs)", i, SetReal(c, in_vr, 2, in), fmi2OK);
        expect("ME GetContinuousStates", i, GetContinuousStates(c, x, 1), fmi2OK);
        expect("ME GetDerivatives", i, GetDerivatives(c, dx, 1), fmi2OK);
        expect("ME GetEventIndicators", i, GetEventIndicators(c, z, 4), fmi2OK);
        expect("ME GetReal(outputs)", i, GetReal(c, out_vr, 9, out), fmi2OK);
        x[0] += h * dx[0];
        t += h;
        expect("ME SetTime(end)", i, SetTime(c, t), fmi2OK);
        expect("ME SetContinuousStates", i, SetContinuousStates(c, x, 1), fmi2OK);
        expect("ME CompletedIntegratorStep", i, CompletedIntegratorStep(c, 1, &enter, &term),
               fmi2OK);
        me_steps++;
        if (k == 5 || enter) { /* an event: update the valve, back to continuous time */
            expect("ME EnterEventMode", i, EnterEventMode(c), fmi2OK);
            expect("ME NewDiscreteStates(event)", i, NewDiscreteStates(c, &ei), fmi2OK);
            expect("ME GetInteger(valve)", i, GetInteger(c, valve_vr, 1, &valve), fmi2OK);
            expect("ME EnterContinuousTimeMode(event)", i, EnterContinuousTimeMode(c), fmi2OK);
        }
    }
    expect("ME GetNominals", i, GetNominalsOfContinuousStates(c, nominal, 1), fmi2OK);

    fmi2FMUstate s = NULL, s2 = NULL;
    size_t size = 0;
    expect("ME GetFMUstate", i, GetFMUstate(c, &s), fmi2OK);
    expect("ME SerializedFMUstateSize", i, SerializedFMUstateSize(c, s, &size), fmi2OK);
    fmi2Byte *buf = malloc(size);
    expect("ME SerializeFMUstate", i, SerializeFMUstate(c, s, buf, size), fmi2OK);
    expect("ME DeSerializeFMUstate", i, DeSerializeFMUstate(c, buf, size, &s2), fmi2OK);
    free(buf);
    const fmi2Real x_other[] = {123.0};
    expect("ME SetContinuousStates(other)", i, SetContinuousStates(c, x_other, 1), fmi2OK);
    expect("ME SetFMUstate", i, SetFMUstate(c, s2), fmi2OK);
    expect("ME GetDerivatives(after restore)", i, GetDerivatives(c, dx, 1), fmi2OK);
    expect("ME FreeFMUstate", i, FreeFMUstate(c, &s), fmi2OK);
    if (i % 3 != 0) /* otherwise fmi2FreeInstance must release it */
        expect("ME FreeFMUstate(deserialized)", i, FreeFMUstate(c, &s2), fmi2OK);
    expect("ME EnterEventMode(end)", i, EnterEventMode(c), fmi2OK);
    expect("ME Terminate", i, Terminate(c), fmi2OK);
    if (i % 4 == 1)
        expect("ME Reset(after terminate)", i, Reset(c), fmi2OK);
    if (!leak)
        FreeInstance(c);
}

#define LOAD(var, name)                                                   \
    do {                                                                  \
        *(void **)(&var) = dlsym(lib, name);                              \
        if (!var) {                                                       \
            fprintf(stderr, "missing symbol %s: %s\n", name, dlerror()); \
            return 2;                                                     \
        }                                                                 \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 3 || argc == 5) {
        fprintf(stderr, "usage: %s LIB.so GUID [CYCLES [FMI3_LIB.so TOKEN]]\n", argv[0]);
        return 2;
    }
    const char *guid = argv[2];
    int cycles = argc > 3 ? atoi(argv[3]) : 1000;
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen %s: %s\n", argv[1], dlerror());
        return 2;
    }
    LOAD(Instantiate, "fmi2Instantiate");
    LOAD(FreeInstance, "fmi2FreeInstance");
    LOAD(SetDebugLogging, "fmi2SetDebugLogging");
    LOAD(SetupExperiment, "fmi2SetupExperiment");
    LOAD(EnterInitializationMode, "fmi2EnterInitializationMode");
    LOAD(ExitInitializationMode, "fmi2ExitInitializationMode");
    LOAD(Terminate, "fmi2Terminate");
    LOAD(Reset, "fmi2Reset");
    LOAD(GetReal, "fmi2GetReal");
    LOAD(GetInteger, "fmi2GetInteger");
    LOAD(SetReal, "fmi2SetReal");
    LOAD(SetInteger, "fmi2SetInteger");
    LOAD(SetBoolean, "fmi2SetBoolean");
    LOAD(SetRealInputDerivatives, "fmi2SetRealInputDerivatives");
    LOAD(DoStep, "fmi2DoStep");
    LOAD(GetFMUstate, "fmi2GetFMUstate");
    LOAD(SetFMUstate, "fmi2SetFMUstate");
    LOAD(FreeFMUstate, "fmi2FreeFMUstate");
    LOAD(SerializedFMUstateSize, "fmi2SerializedFMUstateSize");
    LOAD(SerializeFMUstate, "fmi2SerializeFMUstate");
    LOAD(DeSerializeFMUstate, "fmi2DeSerializeFMUstate");
    LOAD(EnterEventMode, "fmi2EnterEventMode");
    LOAD(NewDiscreteStates, "fmi2NewDiscreteStates");
    LOAD(EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode");
    LOAD(CompletedIntegratorStep, "fmi2CompletedIntegratorStep");
    LOAD(SetTime, "fmi2SetTime");
    LOAD(SetContinuousStates, "fmi2SetContinuousStates");
    LOAD(GetEventIndicators, "fmi2GetEventIndicators");
    LOAD(GetContinuousStates, "fmi2GetContinuousStates");
    LOAD(GetDerivatives, "fmi2GetDerivatives");
    LOAD(GetNominalsOfContinuousStates, "fmi2GetNominalsOfContinuousStates");

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    /* Parameters (vr 100..115 without 110, 111) and the inputs s_rel, v_rel. */
    const fmi2ValueReference par[] = {100, 101, 102, 103, 104, 105, 106, 107,
                                      108, 109, 112, 113, 114, 115};
    const fmi2Real parv[] = {797.18, 0.7, 0.7, 2.513e-3, 3.1416e-4, 3.1416e-6, 3.1416e-6,
                             1.4, 1.9e-4, 13.7e5, 1.0, 16000.0, 240.0, 1.86e-3};
    const fmi2ValueReference n_vr[] = {110}, relief_vr[] = {111}, in_vr[] = {1, 2};
    const fmi2Integer n_val[] = {2};
    const fmi2ValueReference out_vr[] = {10, 11, 12, 13, 14, 15, 16, 18, 19, 200, 201, 202};
    const fmi2ValueReference valve_vr[] = {17};
    const fmi2String cats[] = {"logValveEvents", "logCalls", "logStatusError", "noSuchCategory"};
    fmi2Real out[12];
    fmi2Integer valve;

    for (int i = 0; i < cycles; i++) {
        fmi2Component c =
            Instantiate("leak", fmi2CoSimulation, guid, "file:///tmp/", &cb, 0, i % 2);
        if (!c) {
            fprintf(stderr, "cycle %d: fmi2Instantiate returned NULL\n", i);
            return 1;
        }
        if (i % 5 == 0) /* an unknown category gives fmi2Warning */
            expect("SetDebugLogging", i, SetDebugLogging(c, 1, 4, cats), fmi2Warning);
        if (i % 10 == 3) { /* a rejected set, the Error state, and fmi2Reset */
            const fmi2Real bad[] = {797.18, 0.0 / 0.0};
            const fmi2ValueReference badvr[] = {100, 113};
            expect("SetReal(NaN)", i, SetReal(c, badvr, 2, bad), fmi2Error);
            expect("Reset", i, Reset(c), fmi2OK);
        }
        const fmi2Boolean relief_val[] = {i % 3 != 0};
        expect("SetReal(parameters)", i, SetReal(c, par, 14, parv), fmi2OK);
        expect("SetInteger(n)", i, SetInteger(c, n_vr, 1, n_val), fmi2OK);
        expect("SetBoolean(relief)", i, SetBoolean(c, relief_vr, 1, relief_val), fmi2OK);
        expect("SetupExperiment", i, SetupExperiment(c, 0, 0.0, 0.0, 1, 1.0), fmi2OK);
        expect("EnterInitializationMode", i, EnterInitializationMode(c), fmi2OK);
        expect("ExitInitializationMode", i, ExitInitializationMode(c), fmi2OK);

        double t = 0.0, h = 1e-3;
        for (int k = 0; k < 10; k++) {
            const fmi2Real in[] = {0.01 * k, (k % 2 ? 0.3 : -0.2) * (1 + i % 4)};
            expect("SetReal(inputs)", i, SetReal(c, in_vr, 2, in), fmi2OK);
            if (k == 5) {
                const fmi2Integer order[] = {1, 1};
                const fmi2Real der[] = {0.1, 2.0};
                expect("SetRealInputDerivatives", i, SetRealInputDerivatives(c, in_vr, 2, order, der),
                       fmi2OK);
            }
            expect("DoStep", i, DoStep(c, t, h, 1), fmi2OK);
            t += h;
            expect("GetReal(outputs)", i, GetReal(c, out_vr, 12, out), fmi2OK);
            expect("GetInteger(valve)", i, GetInteger(c, valve_vr, 1, &valve), fmi2OK);
        }

        fmi2FMUstate s = NULL, s2 = NULL;
        size_t size = 0;
        expect("GetFMUstate", i, GetFMUstate(c, &s), fmi2OK);
        expect("GetFMUstate(update)", i, GetFMUstate(c, &s), fmi2OK);
        expect("SerializedFMUstateSize", i, SerializedFMUstateSize(c, s, &size), fmi2OK);
        fmi2Byte *buf = malloc(size);
        expect("SerializeFMUstate", i, SerializeFMUstate(c, s, buf, size), fmi2OK);
        expect("DeSerializeFMUstate", i, DeSerializeFMUstate(c, buf, size, &s2), fmi2OK);
        expect("DeSerializeFMUstate(into existing)", i, DeSerializeFMUstate(c, buf, size, &s2),
               fmi2OK);
        buf[0] ^= 1; /* a corrupt blob is refused: Error, then Reset below */
        fmi2FMUstate s3 = NULL;
        if (i % 7 == 0)
            expect("DeSerializeFMUstate(corrupt)", i, DeSerializeFMUstate(c, buf, size, &s3),
                   fmi2Error);
        free(buf);
        expect("SetFMUstate", i, SetFMUstate(c, s2), fmi2OK);
        expect("DoStep(after restore)", i, DoStep(c, t, h, 0), fmi2OK);
        expect("FreeFMUstate", i, FreeFMUstate(c, &s), fmi2OK);
        if (i % 3 != 0) /* otherwise fmi2FreeInstance must release it */
            expect("FreeFMUstate(deserialized)", i, FreeFMUstate(c, &s2), fmi2OK);
        expect("Terminate", i, Terminate(c), fmi2OK);
        if (i % 4 == 1)
            expect("Reset(after terminate)", i, Reset(c), fmi2OK);
        const char *st = getenv("LEAK_SELFTEST");
        if (st && strcmp(st, "fmi3") != 0 && i == cycles - 1) {
            /* leak the last instances on purpose: valgrind must report them */
            me_cycle(i, guid, &cb, 1);
            continue;
        }
        FreeInstance(c);
        me_cycle(i, guid, &cb, 0);
    }
    dlclose(lib);
    printf("leak_cycles: %d cycles (CS + ME instances), %d ME integrator steps, %lu log messages, "
           "%d unexpected statuses\n",
           cycles, me_steps, messages, failures);
    int rc3 = argc > 5 ? run_fmi3(argv[4], argv[5], cycles) : 0;
    if (rc3 == 2)
        return 2;
    return failures || rc3 ? 1 : 0;
}
