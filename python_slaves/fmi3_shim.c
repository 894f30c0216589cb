/* FMI 3.0 shim of the brakesqueal FMUs (built by brakesqueal build-fmus --fmi 3).
 *
 * It becomes binaries/x86_64-linux/<id>.so of each FMI 3.0 FMU, in front of pythonfmu3's
 * binary, moved beside it as libbrakesqueal_pythonfmu3.so (a DT_NEEDED entry with rpath
 * $ORIGIN: every FMI function this file does not define is pythonfmu3's, found through this
 * library's handle). pythonfmu3 0.3.4 returns fmi3OK from fmi3ExitInitializationMode and
 * fmi3SetFloat64 unless Python raises, and a Python exception is fmi3Fatal (and frees the
 * Python object). The brakesqueal slaves (python_slaves/_fmi3.py) therefore never raise: they
 * log a refusal with status fmi3Error (a refused parameter at fmi3ExitInitializationMode; at
 * fmi3Set<Type> a NaN, infinite or out-of-range input, a variable not settable now or of another
 * type; at fmi3Get<Type> a value reference of another type or of no variable). This shim relays the log messages of each instance it created to the host's callback
 * and returns fmi3Error from these calls when the instance logged an error during the call: the
 * status the FMI 2.0 FMUs return (python_slaves/fmi2_wrapper.c). It also provides
 * fmi3GetDirectionalDerivative, which pythonfmu3 0.3.4 does not: through fmi3SetFloat64 /
 * fmi3GetFloat64 on value references shifted by DIRECTIONAL_VR_OFFSET, as the FMI 2.0 wrapper
 * reaches the slave; and hands the start time of fmi3EnterInitializationMode, which
 * pythonfmu3 drops, to the slave.
 *
 * Compiled with -DBRAKESQUEAL_STUB it is the empty link-time stand-in whose soname is the
 * DT_NEEDED name.
 */
#ifdef BRAKESQUEAL_STUB
int brakesqueal_pythonfmu3_stub = 0;
#else
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>

#include "fmi3FunctionTypes.h"

#define EXPORT __attribute__((visibility("default")))
#define INNER_NAME "libbrakesqueal_pythonfmu3.so" /* INNER_NAME in brakesqueal/cosim/build_fmi3.py */
#define DIRECTIONAL_VR_OFFSET 0x20000000u       /* DIRECTIONAL_VR_OFFSET in python_slaves/_fmi3.py */
#define START_TIME_VR 0x10000000u               /* START_TIME_VR in python_slaves/_fmi3.py */

typedef struct Relay {
    fmi3Instance inner;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int errors; /* messages with status >= fmi3Error logged during the current call */
    struct Relay *next;
} Relay;

static Relay *relays = NULL;
static pthread_mutex_t relays_lock = PTHREAD_MUTEX_INITIALIZER;

/* pythonfmu3's entry points of the functions defined here (resolved once) */
static struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_initialization;
    fmi3ExitInitializationModeTYPE *exit_initialization;
    fmi3SetFloat64TYPE *set_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3SetBooleanTYPE *set_boolean;
    fmi3SetStringTYPE *set_string;
    fmi3GetFloat64TYPE *get_float64;
    fmi3GetInt32TYPE *get_int32;
    fmi3GetBooleanTYPE *get_boolean;
    fmi3GetStringTYPE *get_string;
} inner;
static pthread_once_t inner_once = PTHREAD_ONCE_INIT;

static void resolve_inner(void)
{
    void *handle = dlopen(INNER_NAME, RTLD_LAZY | RTLD_NOLOAD); /* loaded with this library */
    if (handle == NULL)
        return;
    inner.instantiate = (fmi3InstantiateCoSimulationTYPE *)dlsym(handle, "fmi3InstantiateCoSimulation");
    inner.free_instance = (fmi3FreeInstanceTYPE *)dlsym(handle, "fmi3FreeInstance");
    inner.enter_initialization = (fmi3EnterInitializationModeTYPE *)dlsym(handle, "fmi3EnterInitializationMode");
    inner.exit_initialization = (fmi3ExitInitializationModeTYPE *)dlsym(handle, "fmi3ExitInitializationMode");
    inner.set_float64 = (fmi3SetFloat64TYPE *)dlsym(handle, "fmi3SetFloat64");
    inner.set_int32 = (fmi3SetInt32TYPE *)dlsym(handle, "fmi3SetInt32");
    inner.set_boolean = (fmi3SetBooleanTYPE *)dlsym(handle, "fmi3SetBoolean");
    inner.set_string = (fmi3SetStringTYPE *)dlsym(handle, "fmi3SetString");
    inner.get_float64 = (fmi3GetFloat64TYPE *)dlsym(handle, "fmi3GetFloat64");
    inner.get_int32 = (fmi3GetInt32TYPE *)dlsym(handle, "fmi3GetInt32");
    inner.get_boolean = (fmi3GetBooleanTYPE *)dlsym(handle, "fmi3GetBoolean");
    inner.get_string = (fmi3GetStringTYPE *)dlsym(handle, "fmi3GetString");
    dlclose(handle); /* balances the reference RTLD_NOLOAD took; the library stays (a dependency) */
}

static void relay_log(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    Relay *r = (Relay *)env;
    if (status >= fmi3Error)
        r->errors++;
    if (r->log != NULL)
        r->log(r->env, status, category, message);
}

static Relay *relay_of(fmi3Instance c)
{
    Relay *r;
    pthread_mutex_lock(&relays_lock);
    for (r = relays; r != NULL && r->inner != c; r = r->next)
        ;
    pthread_mutex_unlock(&relays_lock);
    return r;
}

EXPORT fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                                fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                                fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                                const fmi3ValueReference requiredIntermediateVariables[],
                                                size_t nRequiredIntermediateVariables,
                                                fmi3InstanceEnvironment instanceEnvironment,
                                                fmi3LogMessageCallback logMessage,
                                                fmi3IntermediateUpdateCallback intermediateUpdate)
{
    fmi3InstantiateCoSimulationTYPE *f;
    Relay *r = calloc(1, sizeof *r);
    fmi3Instance c;
    pthread_once(&inner_once, resolve_inner);
    f = inner.instantiate;
    (void)intermediateUpdate; /* pythonfmu3 0.3.4 has no intermediate update */
    if (f == NULL || r == NULL) {
        if (logMessage != NULL)
            logMessage(instanceEnvironment, fmi3Fatal, "logStatusFatal",
                       f == NULL ? "brakesqueal FMI 3.0 shim: " INNER_NAME " (pythonfmu3) not loaded" : "out of memory");
        free(r);
        return NULL;
    }
    r->env = instanceEnvironment;
    r->log = logMessage;
    c = f(instanceName, instantiationToken, resourcePath, visible, loggingOn, eventModeUsed, earlyReturnAllowed,
          requiredIntermediateVariables, nRequiredIntermediateVariables, r, relay_log, NULL);
    if (c == NULL) {
        free(r);
        return NULL;
    }
    r->inner = c;
    pthread_mutex_lock(&relays_lock);
    r->next = relays;
    relays = r;
    pthread_mutex_unlock(&relays_lock);
    return c;
}

EXPORT void fmi3FreeInstance(fmi3Instance c)
{
    Relay **p, *r = NULL;
    pthread_once(&inner_once, resolve_inner);
    if (inner.free_instance != NULL)
        inner.free_instance(c);
    pthread_mutex_lock(&relays_lock);
    for (p = &relays; *p != NULL; p = &(*p)->next) {
        if ((*p)->inner == c) {
            r = *p;
            *p = r->next;
            break;
        }
    }
    pthread_mutex_unlock(&relays_lock);
    free(r);
}

/* fmi3Error when the instance logged an error during the call (and the call returned less) */
static fmi3Status checked(Relay *r, fmi3Status status)
{
    return (r != NULL && r->errors > 0 && status < fmi3Error) ? fmi3Error : status;
}

/* pythonfmu3 0.3.4 drops startTime; the slave gets it first, as fmi3SetFloat64 on START_TIME_VR
   (FMI 2.0: fmi2SetupExperiment before fmi2EnterInitializationMode) */
EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                              fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    const fmi3ValueReference vr = START_TIME_VR;
    Relay *r = relay_of(c);
    fmi3Status status;
    pthread_once(&inner_once, resolve_inner);
    if (inner.enter_initialization == NULL || inner.set_float64 == NULL)
        return fmi3Fatal;
    if (r != NULL)
        r->errors = 0;
    status = inner.set_float64(c, &vr, 1, &startTime, 1);
    if (status <= fmi3Warning)
        status = inner.enter_initialization(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
    return checked(r, status);
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c)
{
    Relay *r = relay_of(c);
    pthread_once(&inner_once, resolve_inner);
    if (inner.exit_initialization == NULL)
        return fmi3Fatal;
    if (r != NULL)
        r->errors = 0;
    return checked(r, inner.exit_initialization(c));
}

/* fmi3Set<Type> / fmi3Get<Type>: pythonfmu3's, fmi3Error when the instance logged a refusal during it */
#define CHECKED_ACCESS(function, member, Type, qualifier)                                                \
    EXPORT fmi3Status function(fmi3Instance c, const fmi3ValueReference valueReferences[],            \
                               size_t nValueReferences, qualifier Type values[], size_t nValues)         \
    {                                                                                                    \
        Relay *r = relay_of(c);                                                                          \
        pthread_once(&inner_once, resolve_inner);                                                        \
        if (inner.member == NULL)                                                                        \
            return fmi3Fatal;                                                                            \
        if (r != NULL)                                                                                   \
            r->errors = 0;                                                                               \
        return checked(r, inner.member(c, valueReferences, nValueReferences, values, nValues));          \
    }
#define NOTHING
CHECKED_ACCESS(fmi3SetFloat64, set_float64, fmi3Float64, const)
CHECKED_ACCESS(fmi3SetInt32, set_int32, fmi3Int32, const)
CHECKED_ACCESS(fmi3SetBoolean, set_boolean, fmi3Boolean, const)
CHECKED_ACCESS(fmi3SetString, set_string, fmi3String, const)
CHECKED_ACCESS(fmi3GetFloat64, get_float64, fmi3Float64, NOTHING)
CHECKED_ACCESS(fmi3GetInt32, get_int32, fmi3Int32, NOTHING)
CHECKED_ACCESS(fmi3GetBoolean, get_boolean, fmi3Boolean, NOTHING)
CHECKED_ACCESS(fmi3GetString, get_string, fmi3String, NOTHING)

/* value references + DIRECTIONAL_VR_OFFSET (NULL if out of memory) */
static fmi3ValueReference *shifted(const fmi3ValueReference vr[], size_t n)
{
    fmi3ValueReference *out = malloc((n ? n : 1) * sizeof *out);
    size_t i;
    for (i = 0; out != NULL && i < n; i++)
        out[i] = vr[i] + DIRECTIONAL_VR_OFFSET;
    return out;
}

/* pythonfmu3 0.3.4 returns fmi3Error here; the slave computes it (python_slaves/_fmi3.py): the
   seed as fmi3SetFloat64 on the knowns + DIRECTIONAL_VR_OFFSET, the result as fmi3GetFloat64 on
   the unknowns + DIRECTIONAL_VR_OFFSET; a refusal is logged (and a NaN returned): fmi3Error */
EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                               const fmi3ValueReference knowns[], size_t nKnowns,
                                               const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                               size_t nSensitivity)
{
    Relay *r = relay_of(c);
    fmi3ValueReference *k, *u;
    fmi3Status status;
    size_t i;
    pthread_once(&inner_once, resolve_inner);
    if (inner.set_float64 == NULL || inner.get_float64 == NULL)
        return fmi3Fatal;
    if (r == NULL || (nKnowns && (knowns == NULL || seed == NULL)) || (nUnknowns && (unknowns == NULL ||
                                                                                    sensitivity == NULL)))
        return fmi3Error;
    k = shifted(knowns, nKnowns);
    u = shifted(unknowns, nUnknowns);
    if (k == NULL || u == NULL) {
        free(k);
        free(u);
        return fmi3Error;
    }
    r->errors = 0;
    status = inner.set_float64(c, k, nKnowns, seed, nSeed);
    if (status <= fmi3Warning && r->errors == 0)
        status = inner.get_float64(c, u, nUnknowns, sensitivity, nSensitivity);
    free(k);
    free(u);
    for (i = 0; status <= fmi3Warning && i < nSensitivity; i++)
        if (isnan(sensitivity[i]))
            status = fmi3Error;
    return checked(r, status);
}
#endif
