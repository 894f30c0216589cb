/*
 * fmi2_wrapper.c - FMI 2.0 co-simulation wrapper around a pythonfmu binary (brakesqueal).
 *
 * This library is the FMU's binaries/<platform>/<modelIdentifier>.so. It loads the pythonfmu
 * binary beside it (<modelIdentifier>_pythonfmu.so, found from this library's own path) and
 * forwards the FMI 2.0 calls to it, guarded so that misuse is an fmi2Error with a logged
 * message and a category, never a crash or an fmi2Fatal of pythonfmu:
 *
 * - a state machine (FMI 2.0 Sec. 4.2.4): a call in the wrong state (fmi2DoStep after a failed
 *   initialization, fmi2SetupExperiment after initialization, ...) is refused and changes nothing;
 * - value references and types: every get / set is checked against the FMU record (below); an
 *   unknown value reference, a wrong type, a variable that may not be set in the current state
 *   (an output; a fixed parameter after initialization) or a NULL string is refused;
 * - input values: fmi2SetReal refuses a Real input that is NaN, +-inf or outside its [min, max]
 *   (the model description's, from the component's stated range; in the record) with a logged
 *   message naming the input, the value and the range, and sets none of the values given;
 *   fmi2SetRealInputDerivatives refuses a non-finite derivative the same way;
 * - fmi2ExitInitializationMode first reads the String variable of value reference 0
 *   ("initialization_error"); a non-empty value (the refused parameter, its value and valid
 *   range) is logged and returned as fmi2Error, the instance stays in initialization mode and
 *   usable (set valid parameters and call it again, or free it). pythonfmu 0.7.0 would
 *   destroy the instance with fmi2Fatal;
 * - FMU states: a state handed to fmi2SetFMUstate / fmi2FreeFMUstate must be one this library
 *   made and has not freed (a registry; a foreign pointer is never dereferenced). Serialized
 *   states carry a header (format, model identifier, build hash, payload size, FNV-1a checksum)
 *   that fmi2DeSerializeFMUstate checks before pythonfmu sees the bytes. fmi2GetFMUstate on an
 *   existing state replaces it (pythonfmu would leak the old one); fmi2FreeInstance frees the
 *   instance's states;
 * - log messages of pythonfmu get a category from their status (it sends NULL) and reach the
 *   host whether or not debug logging is on when they are warnings or errors; the message is
 *   passed as data ("%s"), never as a format;
 * - after an fmi2Fatal of pythonfmu (a Python exception it cannot recover from: it has released
 *   the instance's Python objects) no call goes into that instance again; fmi2FreeInstance
 *   leaves it (a small leak) instead of releasing it a second time;
 * - fmi2SetRealInputDerivatives and fmi2GetDirectionalDerivative (pythonfmu 0.7.0 has neither) reach
 *   the slave as fmi2SetReal / fmi2GetReal on value references shifted by DERIVATIVE_VR_OFFSET /
 *   DIRECTIONAL_VR_OFFSET (below), after the value references are checked here;
 * - a host without Python (a C program, a vehicle tool): before the pythonfmu binary is loaded,
 *   the Python runtime recorded at build time is loaded (libpython, RTLD_GLOBAL), initialized
 *   and given the recorded site-packages; finalized by an exit handler (finalize_python).
 *   Environment overrides: BRAKESQUEAL_FMU_LIBPYTHON, BRAKESQUEAL_FMU_PYTHONHOME,
 *   BRAKESQUEAL_FMU_SITE_PACKAGES (':'-separated).
 *
 * The FMU record, resources/brakesqueal_fmu.txt (written by brakesqueal build-fmus), one item a
 * line: "model_identifier X", "guid G", "build_sha256 H", "libpython P", "python_home P",
 * "site_packages P" (repeated), "var <vr> <R|I|B|S> <causality> <variability> <settable> <name>"
 * with causality p(arameter) c(alculated parameter) i(nput) o(utput) l(ocal) n (independent),
 * variability c(onstant) f(ixed) t(unable) d(iscrete) C(ontinuous), settable: 0 never,
 * 1 before initialization ends (start value), 2 also during the run (inputs, tunable);
 * "range <vr> <min> <max> <unit>" after the var line of each Real input.
 * Without a record the checks of value references are off and states are checked by registry.
 *
 * Written from the function signatures of the FMI 2.0 standard. Build:
 *   cc -shared -fPIC -O2 -Wall -Wextra [-I<dir of fmi2Functions.h>] fmi2_wrapper.c -o X.so -ldl -pthread
 * Without the standard headers on the include path, the few FMI 2.0 types used here are
 * declared below (same definitions as fmi2TypesPlatform.h / fmi2FunctionTypes.h).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>

#if defined(__has_include)
#if __has_include("fmi2Functions.h")
#define BRAKESQUEAL_STANDARD_HEADERS 1
#endif
#endif

#ifdef BRAKESQUEAL_STANDARD_HEADERS
#include "fmi2Functions.h"
#else
/* ---- FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h) ------------------------ */
#define fmi2TypesPlatform "default"
#define fmi2Version "2.0"
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment componentEnvironment, fmi2String instanceName,
                                   fmi2Status status, fmi2String category, fmi2String message, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t nobj, size_t size);
typedef void (*fmi2CallbackFreeMemory)(void *obj);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment componentEnvironment, fmi2Status status);

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define FMI2_Export __attribute__((visibility("default")))

/* ---- FMI 2.0 common and co-simulation functions (fmi2Functions.h) --------------------- */
FMI2_Export const char *fmi2GetTypesPlatform(void);
FMI2_Export const char *fmi2GetVersion(void);
FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[]);
FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn);
FMI2_Export void fmi2FreeInstance(fmi2Component c);
FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime);
FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c);
FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c);
FMI2_Export fmi2Status fmi2Terminate(fmi2Component c);
FMI2_Export fmi2Status fmi2Reset(fmi2Component c);
FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]);
FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Integer value[]);
FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Boolean value[]);
FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2String value[]);
FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[]);
FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Integer value[]);
FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Boolean value[]);
FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[]);
FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate);
FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size);
FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                             size_t size);
FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                               fmi2FMUstate *FMUstate);
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]);
FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[]);
FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[]);
FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint);
FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c);
FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value);
FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value);
FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value);
FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value);
FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value);
#endif

/* value reference of the String variable "initialization_error" of the brakesqueal slaves */
#define INITIALIZATION_ERROR_VR 0u
/* the inner binary: <this library's name without ".so"> + INNER_SUFFIX, same folder */
#define INNER_SUFFIX "_pythonfmu.so"
/* the FMU record, relative to the folder of this library (binaries/<platform>/) */
#define RECORD_PATH "/../../resources/brakesqueal_fmu.txt"
#define STATE_MAGIC "BSQSTATE 1\n"

/* ---- the inner library --------------------------------------------------------------- */
#define INNER_FUNCTIONS(X)                                                                  \
    X(fmi2SetDebugLogging) X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetupExperiment)    \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate)           \
    X(fmi2Reset) X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString)        \
    X(fmi2SetReal) X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate)  \
    X(fmi2SetFMUstate) X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize)                    \
    X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative)     \
    X(fmi2GetRealOutputDerivatives) X(fmi2DoStep) X(fmi2GetStatus) X(fmi2GetRealStatus)     \
    X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)

#define DECLARE_POINTER(name) __typeof__(&name) name;
static struct {
    INNER_FUNCTIONS(DECLARE_POINTER)
} inner;

static void *inner_handle = NULL;
static char inner_error[PATH_MAX + 512] = "";
static pthread_once_t inner_once = PTHREAD_ONCE_INIT;

/* ---- the FMU record ------------------------------------------------------------------ */
typedef struct {
    char type;        /* R I B S, 0: no such value reference */
    char causality;   /* p c i o l n */
    char settable;    /* 0, 1 (before the end of initialization), 2 (also during the run) */
    char has_range;   /* a Real input with a "range" line: lo <= value <= hi, finite */
    double lo, hi;
    const char *name;
    const char *unit; /* of the range ("1": none) */
} Variable;

static struct {
    int loaded;
    char *text; /* the file; names point into it */
    const char *model, *guid, *build, *libpython, *python_home;
    const char *site_packages[8];
    size_t n_site_packages;
    Variable *vars;
    size_t n_vars;
} record;

static void copy_path(char *dst, size_t n, const char *src)
{
    snprintf(dst, n, "%s", src);
}

static void parse_record(const char *path)
{
    FILE *fh = fopen(path, "rb");
    long size;
    char *line, *next;

    if (!fh)
        return;
    if (fseek(fh, 0, SEEK_END) != 0 || (size = ftell(fh)) < 0 || fseek(fh, 0, SEEK_SET) != 0 ||
        !(record.text = malloc((size_t)size + 1)) || fread(record.text, 1, (size_t)size, fh) != (size_t)size) {
        fclose(fh);
        free(record.text);
        record.text = NULL;
        return;
    }
    fclose(fh);
    record.text[size] = 0;
    for (line = record.text; line && *line; line = next) {
        unsigned vr;
        char type, causality, variability, settable;
        int used = 0;
        double lo, hi;

        next = strchr(line, '\n');
        if (next)
            *next++ = 0;
        if (!strncmp(line, "model_identifier ", 17))
            record.model = line + 17;
        else if (!strncmp(line, "guid ", 5))
            record.guid = line + 5;
        else if (!strncmp(line, "build_sha256 ", 13))
            record.build = line + 13;
        else if (!strncmp(line, "libpython ", 10))
            record.libpython = line + 10;
        else if (!strncmp(line, "python_home ", 12))
            record.python_home = line + 12;
        else if (!strncmp(line, "site_packages ", 14) && record.n_site_packages < 8)
            record.site_packages[record.n_site_packages++] = line + 14;
        else if (sscanf(line, "var %u %c %c %c %c %n", &vr, &type, &causality, &variability, &settable, &used) == 5 &&
                 used > 0 && vr < 1000000u) {
            if (vr >= record.n_vars) {
                size_t n = vr + 64;
                Variable *grown = realloc(record.vars, n * sizeof *grown);
                if (!grown)
                    continue;
                memset(grown + record.n_vars, 0, (n - record.n_vars) * sizeof *grown);
                record.vars = grown;
                record.n_vars = n;
            }
            record.vars[vr].type = type;
            record.vars[vr].causality = causality;
            record.vars[vr].settable = (char)(settable - '0');
            record.vars[vr].name = line + used;
        } else if (sscanf(line, "range %u %lf %lf %n", &vr, &lo, &hi, &used) == 3 && used > 0 && vr < record.n_vars &&
                   record.vars[vr].type == 'R') {
            record.vars[vr].has_range = 1;
            record.vars[vr].lo = lo;
            record.vars[vr].hi = hi;
            record.vars[vr].unit = line + used;
        }
    }
    record.loaded = record.model != NULL;
}

#include "fmi2_wrapper_python.c"  /* the Python runtime of a host without Python (loaded, initialized and finalized by this library) */
#include "fmi2_wrapper_instances.c"  /* instances and their state machine (FMI 2.0 Sec. 4.2.4) */
#include "fmi2_wrapper_registry.c"  /* the registry of FMU states and the header of serialized states */
#include "fmi2_wrapper_variables.c"  /* get / set of variables, checked against the FMU record */
#include "fmi2_wrapper_states.c"  /* the FMU state functions (get, set, free, serialize, deserialize) */
#include "fmi2_wrapper_stepping.c"  /* stepping, directional derivatives and input derivatives */
