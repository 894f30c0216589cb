/*
 * fmi2_wrapper.c - FMI 2.0 co-simulation wrapper around a pythonfmu binary (brakesqueal).
 *
 * This library is the FMU's binaries/linux64/<modelIdentifier>.so. It loads the pythonfmu
 * binary that sits beside it as <modelIdentifier>_pythonfmu.so (found from this library's own
 * path with dladdr) and forwards every FMI 2.0 common and co-simulation function to it
 * unchanged, with one exception:
 *
 *   fmi2ExitInitializationMode first reads the String variable with value reference 0
 *   ("initialization_error" in every brakesqueal FMU). Reading it validates the current
 *   parameters; a non-empty value is the reason they are refused (naming the variable and
 *   the valid range). Then the message is logged through the host's logger (status
 *   fmi2Error, category "logStatusError") and fmi2Error is returned without calling the
 *   inner fmi2ExitInitializationMode: the instance stays in initialization mode and usable
 *   (the host may free it, or set valid parameters and call fmi2ExitInitializationMode
 *   again). pythonfmu 0.7.0 itself would turn the slave's exception into fmi2Fatal.
 *
 * The fmi2Component handed to the host is a struct of this library holding the inner
 * component, a copy of the host's callback functions and the instance name.
 *
 * Written from the function signatures of the FMI 2.0 standard. Build:
 *   cc -shared -fPIC -O2 -Wall -Wextra [-I<dir of fmi2Functions.h>] fmi2_wrapper.c -o X.so -ldl
 * Without the standard headers on the include path, the few FMI 2.0 types used here are
 * declared below (same definitions as fmi2TypesPlatform.h / fmi2FunctionTypes.h).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* ---- the inner library --------------------------------------------------------------- */
#define INNER_FUNCTIONS(X)                                                                  \
    X(fmi2GetTypesPlatform) X(fmi2GetVersion) X(fmi2SetDebugLogging) X(fmi2Instantiate)     \
    X(fmi2FreeInstance) X(fmi2SetupExperiment) X(fmi2EnterInitializationMode)               \
    X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset) X(fmi2GetReal)              \
    X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) X(fmi2SetReal) X(fmi2SetInteger)   \
    X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate) X(fmi2SetFMUstate)                \
    X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate)             \
    X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative)                              \
    X(fmi2SetRealInputDerivatives) X(fmi2GetRealOutputDerivatives) X(fmi2DoStep)            \
    X(fmi2CancelStep) X(fmi2GetStatus) X(fmi2GetRealStatus) X(fmi2GetIntegerStatus)         \
    X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)

#define DECLARE_POINTER(name) __typeof__(&name) name;
static struct {
    INNER_FUNCTIONS(DECLARE_POINTER)
} inner;

static void *inner_handle = NULL;
static char inner_error[PATH_MAX + 512] = "";
static pthread_once_t inner_once = PTHREAD_ONCE_INIT;

static void load_inner(void)
{
    static const char anchor = 0; /* any object of this library, for dladdr */
    Dl_info info;
    char self[PATH_MAX], path[PATH_MAX + sizeof INNER_SUFFIX];
    size_t n;

    if (!dladdr(&anchor, &info) || !info.dli_fname) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: dladdr cannot locate the wrapper library");
        return;
    }
    if (!realpath(info.dli_fname, self)) {
        n = strlen(info.dli_fname);
        if (n >= sizeof self) {
            snprintf(inner_error, sizeof inner_error, "FMI wrapper: path too long: %s", info.dli_fname);
            return;
        }
        memcpy(self, info.dli_fname, n + 1);
    }
    n = strlen(self);
    if (n > 3 && strcmp(self + n - 3, ".so") == 0)
        n -= 3;
    memcpy(path, self, n);
    memcpy(path + n, INNER_SUFFIX, sizeof INNER_SUFFIX);

    /* RTLD_LOCAL: the inner fmi2* symbols must not interpose on those of any other FMU */
    inner_handle = dlopen(path, RTLD_LAZY | RTLD_LOCAL);
    if (!inner_handle) {
        const char *why = dlerror();
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: cannot load %s: %s", path, why ? why : "?");
        return;
    }
#define LOAD_POINTER(name)                                                                 \
    {                                                                                       \
        void *symbol = dlsym(inner_handle, #name);                                          \
        memcpy(&inner.name, &symbol, sizeof symbol);                                        \
    }
    INNER_FUNCTIONS(LOAD_POINTER)
    if (!inner.fmi2Instantiate || !inner.fmi2FreeInstance) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: %s lacks fmi2Instantiate / fmi2FreeInstance", path);
        dlclose(inner_handle);
        inner_handle = NULL;
        memset(&inner, 0, sizeof inner);
    }
}

static int inner_loaded(void)
{
    pthread_once(&inner_once, load_inner);
    return inner_handle != NULL;
}

/* Unloading this library (host's dlclose, or process exit) unloads the inner one too, as a
   host would have unloaded the pythonfmu binary itself. */
__attribute__((destructor)) static void unload_inner(void)
{
    if (inner_handle) {
        dlclose(inner_handle);
        inner_handle = NULL;
    }
}

/* ---- instances ----------------------------------------------------------------------- */
typedef struct {
    fmi2Component inner;              /* the pythonfmu instance */
    fmi2CallbackFunctions functions;  /* copy of the host's callbacks (logger, environment) */
    char *instance_name;
} Instance;

static void log_message(fmi2CallbackLogger logger, fmi2ComponentEnvironment env, fmi2String name,
                        fmi2Status status, fmi2String category, fmi2String message)
{
    if (logger) /* the message is data, never a format string */
        logger(env, name ? name : "", status, category, "%s", message);
}

static void log_instance(const Instance *w, fmi2Status status, fmi2String category, fmi2String message)
{
    log_message(w->functions.logger, w->functions.componentEnvironment, w->instance_name, status, category,
                message);
}

const char *fmi2GetTypesPlatform(void)
{
    if (inner_loaded() && inner.fmi2GetTypesPlatform)
        return inner.fmi2GetTypesPlatform();
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    if (inner_loaded() && inner.fmi2GetVersion)
        return inner.fmi2GetVersion();
    return fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Instance *w;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    fmi2ComponentEnvironment env = functions ? functions->componentEnvironment : NULL;

    if (!inner_loaded()) {
        log_message(logger, env, instanceName, fmi2Error, "logStatusError", inner_error);
        return NULL;
    }
    w = calloc(1, sizeof *w);
    if (!w || !(w->instance_name = strdup(instanceName ? instanceName : ""))) {
        free(w);
        log_message(logger, env, instanceName, fmi2Error, "logStatusError", "FMI wrapper: out of memory");
        return NULL;
    }
    if (functions)
        w->functions = *functions;
    w->inner = inner.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, visible,
                                     loggingOn);
    if (!w->inner) {
        free(w->instance_name);
        free(w);
        return NULL;
    }
    return w;
}

void fmi2FreeInstance(fmi2Component c)
{
    Instance *w = c;
    if (!w)
        return;
    inner.fmi2FreeInstance(w->inner);
    free(w->instance_name);
    free(w);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *w = c;
    const fmi2ValueReference vr[1] = {INITIALIZATION_ERROR_VR};
    fmi2String message[1] = {NULL};
    fmi2Status status;

    if (!w)
        return fmi2Error;
    if (!inner.fmi2ExitInitializationMode) {
        log_instance(w, fmi2Error, "logStatusError", "FMI wrapper: fmi2ExitInitializationMode is not provided");
        return fmi2Error;
    }
    if (inner.fmi2GetString) {
        status = inner.fmi2GetString(w->inner, vr, 1, message);
        if (status == fmi2Fatal) /* the inner instance is gone: no further call into it */
            return fmi2Fatal;
        if ((status == fmi2OK || status == fmi2Warning) && message[0] && message[0][0]) {
            log_instance(w, fmi2Error, "logStatusError", message[0]);
            return fmi2Error;
        }
    }
    return inner.fmi2ExitInitializationMode(w->inner);
}

/* ---- everything else: forwarded unchanged -------------------------------------------- */
static fmi2Status missing(fmi2Component c, const char *function)
{
    char text[128];
    snprintf(text, sizeof text, "FMI wrapper: %s is not provided by the pythonfmu binary", function);
    log_instance(c, fmi2Error, "logStatusError", text);
    return fmi2Error;
}

#define FORWARD(name, params, args)                                                        \
    fmi2Status name params                                                                  \
    {                                                                                       \
        if (!c)                                                                             \
            return fmi2Error;                                                               \
        if (!inner.name)                                                                    \
            return missing(c, #name);                                                       \
        return inner.name args;                                                             \
    }
#define IN(c) (((Instance *)(c))->inner)

FORWARD(fmi2SetDebugLogging,
        (fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]),
        (IN(c), loggingOn, nCategories, categories))
FORWARD(fmi2SetupExperiment,
        (fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
         fmi2Boolean stopTimeDefined, fmi2Real stopTime),
        (IN(c), toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime))
FORWARD(fmi2EnterInitializationMode, (fmi2Component c), (IN(c)))
FORWARD(fmi2Terminate, (fmi2Component c), (IN(c)))
FORWARD(fmi2Reset, (fmi2Component c), (IN(c)))
FORWARD(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2SetInteger,
        (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2SetBoolean,
        (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]),
        (IN(c), vr, nvr, value))
FORWARD(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *FMUstate), (IN(c), FMUstate))
FORWARD(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate FMUstate), (IN(c), FMUstate))
FORWARD(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *FMUstate), (IN(c), FMUstate))
FORWARD(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate FMUstate, size_t *size),
        (IN(c), FMUstate, size))
FORWARD(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size),
        (IN(c), FMUstate, serializedState, size))
FORWARD(fmi2DeSerializeFMUstate,
        (fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate),
        (IN(c), serializedState, size, FMUstate))
FORWARD(fmi2GetDirectionalDerivative,
        (fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
         const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]),
        (IN(c), vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown))

/* ---- input derivatives (canInterpolateInputs; issue 16 item 4) ------------------------ */
/* pythonfmu 0.7.0 does not implement fmi2SetRealInputDerivatives. The brakesqueal slaves take
   the first derivative of input vr as fmi2SetReal on vr + DERIVATIVE_VR_OFFSET (the first-order
   hold of their force inputs; DERIVATIVE_VR_OFFSET in python_slaves/_fmi2.py); only order 1. */
#define DERIVATIVE_VR_OFFSET 0x40000000u
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    fmi2ValueReference local[64], *shifted = local;
    fmi2Status status;
    char text[160];
    size_t i;

    if (!c)
        return fmi2Error;
    if (!inner.fmi2SetReal)
        return missing(c, "fmi2SetReal");
    if (nvr == 0)
        return fmi2OK;
    if (!vr || !order || !value) {
        log_instance(c, fmi2Error, "logStatusError", "fmi2SetRealInputDerivatives: NULL argument");
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        if (order[i] != 1 || vr[i] >= DERIVATIVE_VR_OFFSET) {
            snprintf(text, sizeof text, "fmi2SetRealInputDerivatives: order %d of value reference %u: only "
                     "order 1 is supported (maxOutputDerivativeOrder = 0)", (int)order[i], (unsigned)vr[i]);
            log_instance(c, fmi2Error, "logStatusError", text);
            return fmi2Error;
        }
    }
    if (nvr > sizeof local / sizeof local[0] && !(shifted = malloc(nvr * sizeof *shifted))) {
        log_instance(c, fmi2Error, "logStatusError", "fmi2SetRealInputDerivatives: out of memory");
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++)
        shifted[i] = vr[i] + DERIVATIVE_VR_OFFSET;
    status = inner.fmi2SetReal(IN(c), shifted, nvr, value);
    if (shifted != local)
        free(shifted);
    return status;
}

FORWARD(fmi2GetRealOutputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], fmi2Real value[]),
        (IN(c), vr, nvr, order, value))
FORWARD(fmi2DoStep,
        (fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
         fmi2Boolean noSetFMUStatePriorToCurrentPoint),
        (IN(c), currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint))
FORWARD(fmi2CancelStep, (fmi2Component c), (IN(c)))
FORWARD(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Status *value), (IN(c), s, value))
FORWARD(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Real *value), (IN(c), s, value))
FORWARD(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Integer *value), (IN(c), s, value))
FORWARD(fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value), (IN(c), s, value))
FORWARD(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind s, fmi2String *value), (IN(c), s, value))
