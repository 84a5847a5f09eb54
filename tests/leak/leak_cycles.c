/* Leak check of the HydraulicDamper FMU binary, run under valgrind by scripts/leakcheck.sh.
 *
 * Loads the shipped .so with dlopen, as an importer does, and runs N cycles of
 *   instantiate / set parameters and inputs / initialize / step and read outputs /
 *   get, serialize, deserialize, set and free FMU states / terminate / free instance,
 * plus, on some cycles, debug logging with categories, a rejected set with the Error-state
 * recovery by fmi2Reset, and an FMU state left for fmi2FreeInstance to release.
 * Every status is checked; any unexpected one ends the program with exit code 1.
 *
 * Usage: leak_cycles PATH/HydraulicDamper.so GUID [CYCLES=1000]
 * LEAK_VERBOSE=1 prints the FMU's log messages; LEAK_SELFTEST=1 skips the last
 * fmi2FreeInstance, to see that the check does catch a leak.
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

#define LOAD(var, name)                                                   \
    do {                                                                  \
        *(void **)(&var) = dlsym(lib, name);                              \
        if (!var) {                                                       \
            fprintf(stderr, "missing symbol %s: %s\n", name, dlerror()); \
            return 2;                                                     \
        }                                                                 \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s LIB.so GUID [CYCLES]\n", argv[0]);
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
        if (getenv("LEAK_SELFTEST") && i == cycles - 1)
            continue; /* leak the last instance on purpose: valgrind must report it */
        FreeInstance(c);
    }
    dlclose(lib);
    printf("leak_cycles: %d cycles, %lu log messages, %d unexpected statuses\n", cycles, messages,
           failures);
    return failures ? 1 : 0;
}
