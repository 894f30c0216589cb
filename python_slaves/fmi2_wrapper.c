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

/* ---- the Python runtime of a host without Python --------------------------------------- */
static void *main_thread = NULL;
static int embedded = 0; /* this library started the interpreter */
static void (*restore_thread)(void *) = NULL;
static int (*finalize)(void) = NULL;

/* At exit of a host without Python: finalize the interpreter this library started, on the
   exit handlers' turn (before the shared libraries' finalizers run, which otherwise find
   the heap of the still-running interpreter's extensions, e.g. scipy's libgfortran). */
static void finalize_python(void)
{
    restore_thread(main_thread);
    finalize();
}

static int python_ready(void)
{
    int (*is_initialized)(void);
    void (*initialize)(int);
    int (*run)(const char *);
    void *(*save_thread)(void);
    void (*set_home)(const wchar_t *);
    static wchar_t home[PATH_MAX];
    void *sym = dlsym(RTLD_DEFAULT, "Py_IsInitialized"), *lib = RTLD_DEFAULT;
    const char *path = getenv("BRAKESQUEAL_FMU_LIBPYTHON"), *env_home = getenv("BRAKESQUEAL_FMU_PYTHONHOME");
    const char *env_sites = getenv("BRAKESQUEAL_FMU_SITE_PACKAGES");
    char *code, *w;
    size_t i, n;

    if (sym) {
        memcpy(&is_initialized, &sym, sizeof sym);
        if (is_initialized())
            return 1; /* a Python host (fmpy, ...): nothing to do */
    }
    if (!path || !*path)
        path = record.libpython;
    if (!sym) {
        if (!path || !*path) {
            snprintf(inner_error, sizeof inner_error, "FMI wrapper: no Python in this process and no libpython "
                     "recorded in the FMU: set BRAKESQUEAL_FMU_LIBPYTHON to a libpython3.x.so");
            return 0;
        }
        lib = dlopen(path, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
        if (!lib) {
            const char *why = dlerror();
            snprintf(inner_error, sizeof inner_error, "FMI wrapper: cannot load the Python runtime %s: %s "
                     "(set BRAKESQUEAL_FMU_LIBPYTHON)", path, why ? why : "?");
            return 0;
        }
    }
#define RESOLVE(var, name)                                                                 \
    {                                                                                       \
        void *s = dlsym(lib, name);                                                         \
        memcpy(&var, &s, sizeof s);                                                         \
    }
    RESOLVE(is_initialized, "Py_IsInitialized")
    RESOLVE(initialize, "Py_InitializeEx")
    RESOLVE(run, "PyRun_SimpleString")
    RESOLVE(save_thread, "PyEval_SaveThread")
    RESOLVE(set_home, "Py_SetPythonHome")
    if (!is_initialized || !initialize || !run || !save_thread) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: %s is not a Python 3 runtime", path ? path : "?");
        return 0;
    }
    if (is_initialized())
        return 1;
    if (!env_home || !*env_home)
        env_home = record.python_home;
    if (set_home && env_home && *env_home && mbstowcs(home, env_home, PATH_MAX) < PATH_MAX)
        set_home(home);
    initialize(0); /* no signal handlers: the host keeps its own */
    /* sys.argv, and the site-packages as hex (no quoting problems): appended, .pth files not run */
    n = 256 + (env_sites ? 2 * strlen(env_sites) : 0);
    for (i = 0; i < record.n_site_packages; i++)
        n += 2 * strlen(record.site_packages[i]) + 8;
    code = malloc(n);
    if (code) {
        w = code + sprintf(code, "import sys\nif not getattr(sys, 'argv', None): sys.argv = ['']\n"
                                 "for p in '");
        if (env_sites && *env_sites)
            for (const char *p = env_sites; *p; p++)
                w += *p == ':' ? sprintf(w, " ") : sprintf(w, "%02x", (unsigned char)*p);
        else
            for (i = 0; i < record.n_site_packages; i++) {
                for (const char *p = record.site_packages[i]; *p; p++)
                    w += sprintf(w, "%02x", (unsigned char)*p);
                w += sprintf(w, " ");
            }
        sprintf(w, "'.split():\n    p = bytes.fromhex(p).decode()\n    p in sys.path or sys.path.append(p)\n");
        run(code);
        free(code);
    }
    main_thread = save_thread(); /* release the GIL: pythonfmu takes it per call (PyGILState_Ensure) */
    embedded = 1;
    RESOLVE(restore_thread, "PyEval_RestoreThread")
    RESOLVE(finalize, "Py_FinalizeEx")
    if (restore_thread && finalize)
        atexit(finalize_python); /* before the libraries' own finalizers (scipy's libgfortran) */
    return 1;
}

/* pythonfmu 0.7.0 keeps its interpreter state in a namespace-scope std::shared_ptr (pyState,
   PySlaveInstance.cpp) and resets it in a library destructor (finalizePythonInterpreter).
   The binary cannot be unloaded (it defines STB_GNU_UNIQUE symbols: dlclose leaves it), so at
   exit the C++ exit handlers destroy pyState first and the loader's finalizer then assigns to
   the destroyed pointer: it decrements the freed control block (a use after free valgrind
   shows), which corrupted the heap in some runs ("corrupted double-linked list", segfaults at
   exit). Releasing the state here, from an exit handler registered after pythonfmu's (so it
   runs before them) or before this library unloads it, leaves both of pythonfmu's paths an
   empty pointer. Nothing refers to the state but that pointer (instances do not hold it). */
static void (*inner_release_state)(void) = NULL;
static void release_python_state(void)
{
    void (*release)(void) = inner_release_state;
    inner_release_state = NULL;
    if (release)
        release();
}

static void load_inner(void)
{
    static const char anchor = 0; /* any object of this library, for dladdr */
    Dl_info info;
    char self[PATH_MAX], path[PATH_MAX + 64];
    size_t n;
    char *slash;

    if (!dladdr(&anchor, &info) || !info.dli_fname) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: dladdr cannot locate the wrapper library");
        return;
    }
    if (!realpath(info.dli_fname, self))
        copy_path(self, sizeof self, info.dli_fname);
    n = strlen(self);
    if (n + sizeof RECORD_PATH + sizeof INNER_SUFFIX >= sizeof path) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: path too long: %s", self);
        return;
    }
    slash = strrchr(self, '/');
    if (slash) {
        memcpy(path, self, (size_t)(slash - self));
        strcpy(path + (slash - self), RECORD_PATH);
        parse_record(path);
    }
    if (!python_ready())
        return;
    /* in a host without Python, stay loaded: the interpreter started here is finalized at
       exit by finalize_python (a Python host finalizes its own interpreter first and then
       unloads us; pythonfmu's finalizers must not run after that, so no pinning there) */
    if (embedded)
        dlopen(self, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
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
        return;
    }
    {
        void *symbol = dlsym(inner_handle, "finalizePythonInterpreter");
        memcpy(&inner_release_state, &symbol, sizeof symbol);
        if (inner_release_state)
            atexit(release_python_state); /* registered after pythonfmu's ~pyState: runs first */
    }
}

static int inner_loaded(void)
{
    pthread_once(&inner_once, load_inner);
    return inner_handle != NULL;
}

/* Unloading this library unloads the pythonfmu binary too when no instance of it is alive
   (fmpy unloads after every instance). With live instances (a host that exits without
   freeing them) it stays: a dlclose from here inside the loader's exit finalization, after a
   Python host finalized its interpreter, released pythonfmu's objects a second time. */
static int live_instances = 0;
__attribute__((destructor)) static void unload_inner(void)
{
    if (inner_handle && __atomic_load_n(&live_instances, __ATOMIC_SEQ_CST) == 0) {
        release_python_state();
        dlclose(inner_handle);
        inner_handle = NULL;
    }
    free(record.vars);
    free(record.text);
}

/* ---- instances and their state machine (FMI 2.0 Sec. 4.2.4) --------------------------- */
typedef enum { INSTANTIATED, INITIALIZATION, STEP_COMPLETE, STEP_FAILED, TERMINATED, ERROR, FATAL } Machine;
static const char *const machine_names[] = {"instantiated", "initialization mode", "step complete",
                                            "step failed (discarded)", "terminated", "error", "fatal"};
#define IN_STATE(s) (1u << (s))
#define ANY_STATE (IN_STATE(INSTANTIATED) | IN_STATE(INITIALIZATION) | IN_STATE(STEP_COMPLETE) | \
                   IN_STATE(STEP_FAILED) | IN_STATE(TERMINATED) | IN_STATE(ERROR))
#define READABLE (ANY_STATE & ~IN_STATE(INSTANTIATED))
#define INSTANCE_MAGIC 0x42535146u /* "BSQF" */

typedef struct {
    unsigned magic;
    fmi2Component inner;             /* the pythonfmu instance */
    fmi2CallbackFunctions host;      /* copy of the host's callbacks (logger, environment) */
    fmi2CallbackFunctions mine;      /* what pythonfmu gets: our logger, this instance as env */
    char *name;
    Machine state;
    int instantiating, logging;
    int slave_error;                 /* the slave logged an error during the current inner call */
    size_t n_categories;
    char **categories;
    char init_failure[512];          /* why fmi2ExitInitializationMode refused, if it did */
} Instance;

static const char *category_of(fmi2Status status)
{
    switch (status) {
    case fmi2Warning: return "logStatusWarning";
    case fmi2Discard: return "logStatusDiscard";
    case fmi2Error: return "logStatusError";
    case fmi2Fatal: return "logStatusFatal";
    default: return "logAll";
    }
}

static void log_message(fmi2CallbackLogger logger, fmi2ComponentEnvironment env, fmi2String name,
                        fmi2Status status, fmi2String message)
{
    if (logger) /* the message is data, never a format string */
        logger(env, name ? name : "", status, category_of(status), "%s", message);
}

static void log_instance(const Instance *w, fmi2Status status, const char *format, ...)
    __attribute__((format(printf, 3, 4)));
static void log_instance(const Instance *w, fmi2Status status, const char *format, ...)
{
    char text[1024];
    va_list args;

    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    log_message(w->host.logger, w->host.componentEnvironment, w->name, status, text);
}

static int host_wants(const Instance *w, fmi2Status status, const char *category)
{
    size_t i;
    if (status != fmi2OK && status != fmi2Pending)
        return 1; /* warnings and errors always */
    if (!w->logging)
        return 0;
    if (!w->n_categories)
        return 1;
    for (i = 0; i < w->n_categories; i++)
        if (!strcmp(w->categories[i], category))
            return 1;
    return 0;
}

/* pythonfmu's messages: a category from the status where it gives none; the text as data */
static void relay(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                  fmi2String message, ...)
{
    Instance *w = env;
    (void)name;
    if (!w || !w->host.logger)
        return;
    if (w->instantiating && status == fmi2Fatal)
        status = fmi2Error; /* a refused instantiation: NULL is returned, the process is fine */
    if (!category || !*category)
        category = category_of(status);
    if (w->instantiating && message && !strncmp(message, "Fatal py exception encountered: ", 32) &&
        strchr(message, '\n'))
        message = strchr(message, '\n') + 1; /* the Python exception itself */
    if (status >= fmi2Error && !w->instantiating)
        w->slave_error = 1;
    if (host_wants(w, status, category))
        w->host.logger(w->host.componentEnvironment, w->name, status, category, "%s", message ? message : "");
}

static Instance *instance_of(fmi2Component c)
{
    Instance *w = c;
    return w && w->magic == INSTANCE_MAGIC ? w : NULL;
}

static fmi2Status refuse(Instance *w, const char *function, const char *why)
{
    log_instance(w, fmi2Error, "%s: %s", function, why);
    return fmi2Error;
}

/* the variables of a call, for messages: "'a', 'b', 'c', ... (7 variables)"; a value reference
   that is not a variable as its number */
static void describe_refs(char *out, size_t n, const fmi2ValueReference vr[], size_t nvr)
{
    size_t i, used = 0;
    out[0] = 0;
    for (i = 0; vr && i < nvr && i < 3 && used < n; i++) {
        const Variable *v = record.loaded && vr[i] < record.n_vars && record.vars[vr[i]].type ? &record.vars[vr[i]]
                                                                                               : NULL;
        if (v)
            used += (size_t)snprintf(out + used, n - used, "%s'%s'", i ? ", " : "", v->name);
        else
            used += (size_t)snprintf(out + used, n - used, "%svalue reference %u", i ? ", " : "", (unsigned)vr[i]);
    }
    if (nvr > 3 && used < n)
        snprintf(out + used, n - used, ", ... (%zu variables)", nvr);
}

/* a call in the wrong state; ``subject`` (may be NULL or empty): the variables it concerns */
static fmi2Status wrong_state_of(Instance *w, const char *function, const char *subject)
{
    const char *of = subject && *subject ? " of " : "";
    if (w->state == FATAL) {
        log_instance(w, fmi2Fatal, "%s%s%s: the instance is unusable after an earlier fmi2Fatal: only "
                     "fmi2FreeInstance is allowed", function, of, of[0] ? subject : "");
        return fmi2Fatal;
    }
    log_instance(w, fmi2Error, "%s%s%s is not allowed in state '%s'%s%s%s (FMI 2.0 Sec. 4.2.4); nothing was changed",
                 function, of, of[0] ? subject : "", machine_names[w->state],
                 w->init_failure[0] ? " (fmi2ExitInitializationMode refused: " : "", w->init_failure,
                 w->init_failure[0] ? ")" : "");
    return fmi2Error;
}

static fmi2Status wrong_state(Instance *w, const char *function)
{
    return wrong_state_of(w, function, NULL);
}

/* an inner result, and what it does to the state machine; a call during which the slave
   logged an error (a refusal it could not return: pythonfmu 0.7.0 gives a Python method no
   status but fmi2Fatal by exception) is fmi2Error */
static fmi2Status track(Instance *w, fmi2Status status)
{
    if (status == fmi2Fatal)
        w->state = FATAL;
    else if (w->slave_error && status <= fmi2Warning)
        status = fmi2Error;
    w->slave_error = 0;
    return status;
}

#define ENTER_AS(function, needed, allowed)                                                \
    Instance *w = instance_of(c);                                                           \
    if (!w)                                                                                 \
        return fmi2Error;                                                                   \
    w->slave_error = 0;                                                                     \
    if (!(IN_STATE(w->state) & (allowed)))                                                  \
        return wrong_state(w, #function);                                                   \
    if (!inner.needed)                                                                      \
        return refuse(w, #function, "not provided by the pythonfmu binary");
#define ENTER(function, allowed) ENTER_AS(function, function, allowed)
/* the same for a call on variables vr[0 .. nvr-1]: a refusal in the wrong state names them */
#define ENTER_VARS(function, needed, allowed, vr, nvr)                                     \
    Instance *w = instance_of(c);                                                           \
    if (!w)                                                                                 \
        return fmi2Error;                                                                   \
    w->slave_error = 0;                                                                     \
    if (!(IN_STATE(w->state) & (allowed))) {                                                \
        char subject_[256];                                                                 \
        describe_refs(subject_, sizeof subject_, vr, nvr);                                  \
        return wrong_state_of(w, #function, subject_);                                      \
    }                                                                                       \
    if (!inner.needed)                                                                      \
        return refuse(w, #function, "not provided by the pythonfmu binary");

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Instance *w;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    fmi2ComponentEnvironment env = functions ? functions->componentEnvironment : NULL;
    char text[1024];

    if (!inner_loaded()) {
        log_message(logger, env, instanceName, fmi2Error, inner_error);
        return NULL;
    }
    if (fmuType != fmi2CoSimulation || !fmuResourceLocation ||
        (record.loaded && record.guid && (!fmuGUID || strcmp(fmuGUID, record.guid)))) {
        snprintf(text, sizeof text, "fmi2Instantiate: %s",
                 fmuType != fmi2CoSimulation ? "this FMU supports co-simulation only (fmuType = fmi2CoSimulation)"
                 : !fmuResourceLocation ? "fmuResourceLocation is NULL"
                                        : "fmuGUID does not match the guid of this FMU's modelDescription.xml");
        log_message(logger, env, instanceName, fmi2Error, text);
        return NULL;
    }
    w = calloc(1, sizeof *w);
    if (!w || !(w->name = strdup(instanceName ? instanceName : ""))) {
        free(w);
        log_message(logger, env, instanceName, fmi2Error, "FMI wrapper: out of memory");
        return NULL;
    }
    w->magic = INSTANCE_MAGIC;
    if (functions)
        w->host = *functions;
    w->mine = w->host;
    w->mine.logger = relay;
    w->mine.componentEnvironment = w;
    w->logging = loggingOn;
    w->instantiating = 1; /* pythonfmu logs only with loggingOn: relay filters for the host */
    w->inner = inner.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &w->mine, visible,
                                     fmi2True);
    w->instantiating = 0;
    if (!w->inner) {
        log_instance(w, fmi2Error, "fmi2Instantiate: the Python slave of %s could not be created (see the "
                     "message before)", record.model ? record.model : "this FMU");
        free(w->name);
        free(w);
        return NULL;
    }
    __atomic_add_fetch(&live_instances, 1, __ATOMIC_SEQ_CST);
    return w;
}

/* ---- FMU states ------------------------------------------------------------------------ */
typedef struct State {
    struct State *next;
    Instance *owner;
    fmi2FMUstate inner;
    Machine captured;
} State;

static State *states = NULL;
static pthread_mutex_t states_lock = PTHREAD_MUTEX_INITIALIZER;

static State *find_state(fmi2FMUstate s)
{
    State *p;
    pthread_mutex_lock(&states_lock);
    for (p = states; p && (void *)p != s; p = p->next)
        ;
    pthread_mutex_unlock(&states_lock);
    return p;
}

static void unlink_state(State *s)
{
    State **p;
    pthread_mutex_lock(&states_lock);
    for (p = &states; *p && *p != s; p = &(*p)->next)
        ;
    if (*p)
        *p = s->next;
    pthread_mutex_unlock(&states_lock);
}

static State *new_state(Instance *w, fmi2FMUstate inner_state)
{
    State *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->owner = w;
    s->inner = inner_state;
    s->captured = w->state;
    pthread_mutex_lock(&states_lock);
    s->next = states;
    states = s;
    pthread_mutex_unlock(&states_lock);
    return s;
}

static void free_states_of(Instance *w, int call_inner)
{
    State *p, *next, *keep = NULL, *mine = NULL;
    pthread_mutex_lock(&states_lock); /* unlinked under the lock, released outside it */
    for (p = states; p; p = next) {
        next = p->next;
        if (p->owner == w) {
            p->next = mine;
            mine = p;
        } else {
            p->next = keep;
            keep = p;
        }
    }
    states = keep;
    pthread_mutex_unlock(&states_lock);
    for (p = mine; p; p = next) {
        next = p->next;
        if (call_inner && inner.fmi2FreeFMUstate)
            inner.fmi2FreeFMUstate(w->inner, &p->inner);
        free(p);
    }
}

void fmi2FreeInstance(fmi2Component c)
{
    Instance *w = instance_of(c);
    size_t i;
    if (!w)
        return;
    free_states_of(w, w->state != FATAL);
    if (w->state != FATAL) /* after fmi2Fatal pythonfmu has released its objects once already */
        inner.fmi2FreeInstance(w->inner);
    for (i = 0; i < w->n_categories; i++)
        free(w->categories[i]);
    free(w->categories);
    w->magic = 0;
    free(w->name);
    free(w);
    __atomic_sub_fetch(&live_instances, 1, __ATOMIC_SEQ_CST);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    size_t i;
    char **copy = NULL;
    ENTER(fmi2SetDebugLogging, ANY_STATE)
    if (nCategories && !categories)
        return refuse(w, "fmi2SetDebugLogging", "categories is NULL");
    if (nCategories && !(copy = calloc(nCategories, sizeof *copy)))
        return refuse(w, "fmi2SetDebugLogging", "out of memory");
    for (i = 0; i < nCategories; i++)
        copy[i] = strdup(categories[i] ? categories[i] : "");
    for (i = 0; i < w->n_categories; i++)
        free(w->categories[i]);
    free(w->categories);
    w->categories = copy;
    w->n_categories = nCategories;
    w->logging = loggingOn;
    return fmi2OK; /* pythonfmu keeps logging everything to relay, which filters */
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    ENTER(fmi2SetupExperiment, IN_STATE(INSTANTIATED))
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime)) ||
        (toleranceDefined && !(tolerance > 0)))
        return refuse(w, "fmi2SetupExperiment", "startTime must be finite, stopTime >= startTime, tolerance > 0");
    return track(w, inner.fmi2SetupExperiment(w->inner, toleranceDefined, tolerance, startTime, stopTimeDefined,
                                              stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    fmi2Status status;
    ENTER(fmi2EnterInitializationMode, IN_STATE(INSTANTIATED))
    status = track(w, inner.fmi2EnterInitializationMode(w->inner));
    if (status <= fmi2Warning)
        w->state = INITIALIZATION;
    return status;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    const fmi2ValueReference vr[1] = {INITIALIZATION_ERROR_VR};
    fmi2String message[1] = {NULL};
    fmi2Status status;
    ENTER(fmi2ExitInitializationMode, IN_STATE(INITIALIZATION))
    if (inner.fmi2GetString) {
        status = track(w, inner.fmi2GetString(w->inner, vr, 1, message));
        if (status == fmi2Fatal) /* the inner instance is gone: no further call into it */
            return fmi2Fatal;
        if (status <= fmi2Warning && message[0] && message[0][0]) {
            snprintf(w->init_failure, sizeof w->init_failure, "%s", message[0]);
            log_instance(w, fmi2Error, "%s", message[0]);
            return fmi2Error;
        }
    }
    status = track(w, inner.fmi2ExitInitializationMode(w->inner));
    if (status <= fmi2Warning) {
        w->state = STEP_COMPLETE;
        w->init_failure[0] = 0;
    }
    return status;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    fmi2Status status;
    ENTER(fmi2Terminate, IN_STATE(STEP_COMPLETE) | IN_STATE(STEP_FAILED) | IN_STATE(ERROR))
    status = track(w, inner.fmi2Terminate(w->inner));
    if (status <= fmi2Warning)
        w->state = TERMINATED;
    return status;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fmi2Status status;
    ENTER(fmi2Reset, ANY_STATE)
    status = track(w, inner.fmi2Reset(w->inner));
    if (status <= fmi2Warning) {
        w->state = INSTANTIATED;
        w->init_failure[0] = 0;
    }
    return status;
}

/* ---- variables ------------------------------------------------------------------------- */
static const char *type_name(char type)
{
    return type == 'R' ? "Real" : type == 'I' ? "Integer" : type == 'B' ? "Boolean" : "String";
}

/* 1 if every value reference exists, has the type and (set) may be set now; else logs why */
static int check_access(Instance *w, const char *function, const fmi2ValueReference vr[], size_t nvr,
                        const void *values, char type, int set)
{
    size_t i;
    if (nvr && (!vr || !values)) {
        refuse(w, function, "vr or value is NULL");
        return 0;
    }
    if (!record.loaded)
        return 1;
    for (i = 0; i < nvr; i++) {
        const Variable *v = vr[i] < record.n_vars ? &record.vars[vr[i]] : NULL;
        if (!v || !v->type) {
            log_instance(w, fmi2Error, "%s: value reference %u is not a variable of %s; nothing was %s", function,
                         (unsigned)vr[i], record.model, set ? "set" : "read");
            return 0;
        }
        if (v->type != type) {
            log_instance(w, fmi2Error, "%s: value reference %u is the %s variable '%s', not a %s; nothing was %s",
                         function, (unsigned)vr[i], type_name(v->type), v->name, type_name(type),
                         set ? "set" : "read");
            return 0;
        }
        if (set) {
            int during_run = w->state == STEP_COMPLETE || w->state == STEP_FAILED;
            int allowed = during_run ? v->settable == 2
                                     : (w->state == INSTANTIATED || w->state == INITIALIZATION) && v->settable >= 1;
            if (!allowed) {
                log_instance(w, fmi2Error, "%s: '%s' cannot be set %s (%s); nothing was set", function, v->name,
                             during_run ? "during the run" : "in this state",
                             v->settable == 0 ? "it is calculated by the FMU"
                             : v->settable == 1 ? "a fixed parameter: set it before fmi2ExitInitializationMode"
                                                : machine_names[w->state]);
                return 0;
            }
        }
    }
    return 1;
}

#define SET_STATES (IN_STATE(INSTANTIATED) | IN_STATE(INITIALIZATION) | IN_STATE(STEP_COMPLETE) | IN_STATE(STEP_FAILED))
#define ACCESS(function, Type, code, set, qualifier)                                       \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, qualifier Type value[]) \
    {                                                                                       \
        ENTER_VARS(function, function, (set) ? SET_STATES : READABLE, vr, nvr)             \
        if (!check_access(w, #function, vr, nvr, value, code, set))                         \
            return fmi2Error;                                                               \
        return track(w, inner.function(w->inner, vr, nvr, value));                          \
    }
#define NOTHING
ACCESS(fmi2GetReal, fmi2Real, 'R', 0, NOTHING)
ACCESS(fmi2GetInteger, fmi2Integer, 'I', 0, NOTHING)
ACCESS(fmi2GetBoolean, fmi2Boolean, 'B', 0, NOTHING)
ACCESS(fmi2GetString, fmi2String, 'S', 0, NOTHING)
ACCESS(fmi2SetInteger, fmi2Integer, 'I', 1, const)
ACCESS(fmi2SetBoolean, fmi2Boolean, 'B', 1, const)

/* x as Python's repr writes a float (shortest digits that read back as x; fixed notation for
   exponents -4 .. 15, "10000.0"), so that the wrapper's messages read as the slaves' */
static void format_real(char *out, size_t n, double x)
{
    char buf[40];
    int p, e;
    if (isnan(x) || isinf(x)) {
        snprintf(out, n, "%s", isnan(x) ? "nan" : x > 0 ? "inf" : "-inf");
        return;
    }
    for (p = 0; p < 17; p++) {
        snprintf(buf, sizeof buf, "%.*e", p, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    e = atoi(strchr(buf, 'e') + 1);
    if (e < -4 || e >= 16) {
        snprintf(out, n, "%s", buf);
        return;
    }
    snprintf(out, n, "%.*f%s", p - e > 0 ? p - e : 0, x, p - e > 0 ? "" : ".0");
}

/* 1 if every Real input among vr has a finite value inside its range; else logs the first bad one */
static int check_input_values(Instance *w, const char *function, const fmi2ValueReference vr[], size_t nvr,
                              const fmi2Real value[])
{
    char text[48], lo[40], hi[40], range[128];
    size_t i;
    if (!record.loaded)
        return 1;
    for (i = 0; i < nvr; i++) {
        const Variable *v = &record.vars[vr[i]]; /* vr checked by check_access */
        double x = value[i];
        int finite_only;
        if (!v->has_range || (isfinite(x) && x >= v->lo && x <= v->hi))
            continue;
        format_real(text, sizeof text, x);
        format_real(lo, sizeof lo, v->lo);
        format_real(hi, sizeof hi, v->hi);
        finite_only = v->lo <= -DBL_MAX && v->hi >= DBL_MAX;
        if (finite_only)
            snprintf(range, sizeof range, "must be finite");
        else
            snprintf(range, sizeof range, "must be in [%s, %s]%s%s", lo, hi, strcmp(v->unit, "1") ? " " : "",
                     strcmp(v->unit, "1") ? v->unit : "");
        log_instance(w, fmi2Error, "%s: %s = %s is invalid: %s (%s; nothing was set)", w->name, v->name, text, range,
                     function);
        return 0;
    }
    return 1;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    ENTER_VARS(fmi2SetReal, fmi2SetReal, SET_STATES, vr, nvr)
    if (!check_access(w, "fmi2SetReal", vr, nvr, value, 'R', 1) || !check_input_values(w, "fmi2SetReal", vr, nvr, value))
        return fmi2Error;
    return track(w, inner.fmi2SetReal(w->inner, vr, nvr, value));
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    size_t i;
    ENTER_VARS(fmi2SetString, fmi2SetString, SET_STATES, vr, nvr)
    if (!check_access(w, "fmi2SetString", vr, nvr, value, 'S', 1))
        return fmi2Error;
    for (i = 0; i < nvr; i++)
        if (!value[i]) {
            const Variable *v = record.loaded ? &record.vars[vr[i]] : NULL; /* vr checked by check_access */
            log_instance(w, fmi2Error, "fmi2SetString: the value of '%s' (value reference %u) is NULL; nothing was set",
                         v ? v->name : "?", (unsigned)vr[i]);
            return fmi2Error;
        }
    return track(w, inner.fmi2SetString(w->inner, vr, nvr, value));
}

/* ---- FMU state functions ------------------------------------------------------------ */
static State *known_state(Instance *w, const char *function, fmi2FMUstate s)
{
    State *p = s ? find_state(s) : NULL;
    if (!p)
        log_instance(w, fmi2Error, "%s: the FMU state %p was not made by %s (or is freed); nothing was changed",
                     function, s, record.model ? record.model : "this FMU");
    return p;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    fmi2FMUstate fresh = NULL;
    fmi2Status status;
    State *old = NULL;
    ENTER(fmi2GetFMUstate, ANY_STATE)
    if (!FMUstate)
        return refuse(w, "fmi2GetFMUstate", "FMUstate is NULL");
    if (*FMUstate && !(old = known_state(w, "fmi2GetFMUstate", *FMUstate)))
        return fmi2Error;
    status = track(w, inner.fmi2GetFMUstate(w->inner, &fresh));
    if (status > fmi2Warning)
        return status;
    if (old) { /* updated in place (FMI 2.0): the previous inner state is released */
        if (inner.fmi2FreeFMUstate)
            inner.fmi2FreeFMUstate(w->inner, &old->inner);
        old->inner = fresh;
        old->captured = w->state;
        old->owner = w;
        return status;
    }
    if (!(*FMUstate = new_state(w, fresh))) {
        inner.fmi2FreeFMUstate(w->inner, &fresh);
        return refuse(w, "fmi2GetFMUstate", "out of memory");
    }
    return status;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    fmi2Status status;
    State *s;
    ENTER(fmi2SetFMUstate, ANY_STATE)
    if (!(s = known_state(w, "fmi2SetFMUstate", FMUstate)))
        return fmi2Error;
    status = track(w, inner.fmi2SetFMUstate(w->inner, s->inner));
    if (status <= fmi2Warning && (w->state == STEP_FAILED || w->state == ERROR) && s->captured == STEP_COMPLETE)
        w->state = STEP_COMPLETE; /* rolled back to a good state */
    return status;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    State *s;
    ENTER(fmi2FreeFMUstate, ANY_STATE)
    if (!FMUstate || !*FMUstate)
        return fmi2OK;
    if (!(s = known_state(w, "fmi2FreeFMUstate", *FMUstate)))
        return fmi2Error;
    unlink_state(s);
    inner.fmi2FreeFMUstate(w->inner, &s->inner);
    free(s);
    *FMUstate = NULL;
    return fmi2OK;
}

/* serialized: STATE_MAGIC, model identifier, build hash, payload size (20 digits) and its
   FNV-1a 64 checksum (16 hex digits), one a line; then pythonfmu's bytes */
static uint64_t fnv1a(const fmi2Byte *data, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    size_t i;
    for (i = 0; i < n; i++)
        h = (h ^ (unsigned char)data[i]) * 1099511628211ull;
    return h;
}

static int state_header(char *out, size_t n, size_t payload, uint64_t checksum)
{
    return snprintf(out, n, "%s%s\n%s\n%020llu\n%016llx\n", STATE_MAGIC, record.model ? record.model : "",
                    record.build ? record.build : "", (unsigned long long)payload, (unsigned long long)checksum);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    size_t payload = 0;
    fmi2Status status;
    State *s;
    ENTER(fmi2SerializedFMUstateSize, ANY_STATE)
    if (!size)
        return refuse(w, "fmi2SerializedFMUstateSize", "size is NULL");
    if (!(s = known_state(w, "fmi2SerializedFMUstateSize", FMUstate)))
        return fmi2Error;
    status = track(w, inner.fmi2SerializedFMUstateSize(w->inner, s->inner, &payload));
    if (status <= fmi2Warning)
        *size = (size_t)state_header(NULL, 0, payload, 0) + payload;
    return status;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    size_t payload = 0, head;
    char header[512];
    fmi2Status status;
    State *s;
    ENTER(fmi2SerializeFMUstate, ANY_STATE)
    if (!serializedState)
        return refuse(w, "fmi2SerializeFMUstate", "serializedState is NULL");
    if (!(s = known_state(w, "fmi2SerializeFMUstate", FMUstate)) || !inner.fmi2SerializedFMUstateSize)
        return fmi2Error;
    status = track(w, inner.fmi2SerializedFMUstateSize(w->inner, s->inner, &payload));
    if (status > fmi2Warning)
        return status;
    head = (size_t)state_header(NULL, 0, payload, 0);
    if (head >= sizeof header || size < head + payload) {
        log_instance(w, fmi2Error, "fmi2SerializeFMUstate: size = %zu is too small: the state needs %zu bytes "
                     "(fmi2SerializedFMUstateSize)", size, head + payload);
        return fmi2Error;
    }
    status = track(w, inner.fmi2SerializeFMUstate(w->inner, s->inner, serializedState + head, payload));
    if (status > fmi2Warning)
        return status;
    state_header(header, sizeof header, payload, fnv1a(serializedState + head, payload));
    memcpy(serializedState, header, head);
    return status;
}

/* the payload of a serialized state of this very FMU build, or NULL (logged why) */
static const fmi2Byte *check_serialized(Instance *w, const fmi2Byte *data, size_t size, size_t *payload)
{
    const char *model = record.model ? record.model : "", *build = record.build ? record.build : "";
    size_t nm = strlen(model), nb = strlen(build), m = sizeof STATE_MAGIC - 1;
    size_t head = m + nm + nb + 2 + 21 + 17;
    unsigned long long n = 0, sum = 0;
    char field[24];
    const char *why = NULL;

    if (!data || size < m || memcmp(data, STATE_MAGIC, m))
        why = "is not a serialized brakesqueal FMU state (no header)";
    else if (size < m + nm + 1 || memcmp(data + m, model, nm) || data[m + nm] != '\n')
        why = "is the state of another model";
    else if (size < m + nm + 1 + nb + 1 || memcmp(data + m + nm + 1, build, nb) || data[m + nm + 1 + nb] != '\n')
        why = "is the state of another build of this model (other sources): states are exchanged between FMUs "
              "built from the same sources only";
    else if (size < head)
        why = "is truncated (header)";
    else {
        memcpy(field, data + m + nm + nb + 2, 20);
        field[20] = 0;
        n = strtoull(field, NULL, 10);
        memcpy(field, data + m + nm + nb + 2 + 21, 16);
        field[16] = 0;
        sum = strtoull(field, NULL, 16);
        if (n != size - head)
            why = "has the wrong size (its header gives another payload size)";
        else if (sum != fnv1a(data + head, (size_t)n))
            why = "is damaged (checksum)";
    }
    if (why) {
        log_instance(w, fmi2Error, "fmi2DeSerializeFMUstate: the state given (%zu bytes) %s; this FMU is %s, build %.12s; "
                     "nothing was changed", size, why, model, build);
        return NULL;
    }
    *payload = (size_t)n;
    return data + head;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    fmi2FMUstate fresh = NULL;
    const fmi2Byte *payload;
    size_t n = 0;
    fmi2Status status;
    State *old = NULL;
    ENTER(fmi2DeSerializeFMUstate, ANY_STATE)
    if (!FMUstate)
        return refuse(w, "fmi2DeSerializeFMUstate", "FMUstate is NULL");
    if (*FMUstate && !(old = known_state(w, "fmi2DeSerializeFMUstate", *FMUstate)))
        return fmi2Error;
    if (!(payload = check_serialized(w, serializedState, size, &n)))
        return fmi2Error;
    status = track(w, inner.fmi2DeSerializeFMUstate(w->inner, payload, n, &fresh));
    if (status > fmi2Warning) {
        if (fresh && status != fmi2Fatal && inner.fmi2FreeFMUstate)
            inner.fmi2FreeFMUstate(w->inner, &fresh);
        return status;
    }
    if (old) {
        inner.fmi2FreeFMUstate(w->inner, &old->inner);
        old->inner = fresh;
        old->captured = STEP_COMPLETE;
        return status;
    }
    if (!(*FMUstate = new_state(w, fresh)))
        return refuse(w, "fmi2DeSerializeFMUstate", "out of memory");
    ((State *)*FMUstate)->captured = STEP_COMPLETE;
    return status;
}

/* ---- stepping ------------------------------------------------------------------------ */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmi2Status status;
    ENTER(fmi2DoStep, IN_STATE(STEP_COMPLETE))
    if (!isfinite(currentCommunicationPoint) || !(communicationStepSize > 0) || !isfinite(communicationStepSize)) {
        log_instance(w, fmi2Error, "fmi2DoStep: currentCommunicationPoint = %g, communicationStepSize = %g is "
                     "invalid: must be finite and > 0 s; nothing was done", currentCommunicationPoint,
                     communicationStepSize);
        return fmi2Error;
    }
    status = track(w, inner.fmi2DoStep(w->inner, currentCommunicationPoint, communicationStepSize,
                                       noSetFMUStatePriorToCurrentPoint));
    if (status == fmi2Discard)
        w->state = STEP_FAILED;
    else if (status == fmi2Error)
        w->state = ERROR;
    return status;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Instance *w = instance_of(c);
    if (!w)
        return fmi2Error;
    return refuse(w, "fmi2CancelStep", "no asynchronous step is in progress (fmi2DoStep never returns fmi2Pending)");
}

#define STATUS_QUERY(function, Type)                                                       \
    fmi2Status function(fmi2Component c, const fmi2StatusKind s, Type *value)               \
    {                                                                                       \
        ENTER(function, READABLE)                                                          \
        if (!value)                                                                         \
            return refuse(w, #function, "value is NULL");                                   \
        return track(w, inner.function(w->inner, s, value));                                \
    }
STATUS_QUERY(fmi2GetStatus, fmi2Status)
STATUS_QUERY(fmi2GetRealStatus, fmi2Real)
STATUS_QUERY(fmi2GetIntegerStatus, fmi2Integer)
STATUS_QUERY(fmi2GetBooleanStatus, fmi2Boolean)
STATUS_QUERY(fmi2GetStringStatus, fmi2String)

/* ---- directional derivatives (providesDirectionalDerivative) ------------ */
/* pythonfmu 0.7.0 does not implement fmi2GetDirectionalDerivative. The brakesqueal slaves take
   the seed as fmi2SetReal on known vr + DIRECTIONAL_VR_OFFSET and give the derivative as fmi2GetReal
   on unknown vr + DIRECTIONAL_VR_OFFSET (DIRECTIONAL_VR_OFFSET in python_slaves/_fmi2.py); a NaN in
   the result is a refusal the slave has logged. What the derivative is (the bodies' step compliance,
   the contact's tangent): the FMU's documentation/index.html. */
#define DIRECTIONAL_VR_OFFSET 0x20000000u
static int shift_refs(const fmi2ValueReference vr[], size_t n, fmi2ValueReference *out)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] >= DIRECTIONAL_VR_OFFSET)
            return 0;
        out[i] = vr[i] + DIRECTIONAL_VR_OFFSET;
    }
    return 1;
}

/* 1 if every value reference is a Real of the causality wanted ('o' unknowns, 'i' knowns); else logs */
static int check_directional(Instance *w, const fmi2ValueReference vr[], size_t n, char causality)
{
    size_t i;
    for (i = 0; i < n; i++) {
        const Variable *v = record.loaded && vr[i] < record.n_vars ? &record.vars[vr[i]] : NULL;
        if (vr[i] >= DIRECTIONAL_VR_OFFSET || (record.loaded && (!v || v->type != 'R' || v->causality != causality))) {
            char what[160];
            describe_refs(what, sizeof what, vr + i, 1);
            log_instance(w, fmi2Error, "fmi2GetDirectionalDerivative: %s is not a Real %s of %s; nothing was computed",
                         what, causality == 'o' ? "output (unknown)" : "input (known)",
                         record.model ? record.model : "this FMU");
            return 0;
        }
    }
    return 1;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    fmi2ValueReference local[128], *refs = local;
    fmi2Status status;
    size_t i, n = nUnknown > nKnown ? nUnknown : nKnown;
    ENTER_VARS(fmi2GetDirectionalDerivative, fmi2GetReal,
               IN_STATE(INITIALIZATION) | IN_STATE(STEP_COMPLETE) | IN_STATE(STEP_FAILED) | IN_STATE(TERMINATED),
               vUnknown_ref, nUnknown)
    if (nUnknown == 0)
        return fmi2OK;
    if (!vUnknown_ref || !dvUnknown || (nKnown && (!vKnown_ref || !dvKnown)))
        return refuse(w, "fmi2GetDirectionalDerivative", "a value reference or value array is NULL");
    if (!check_directional(w, vUnknown_ref, nUnknown, 'o') || !check_directional(w, vKnown_ref, nKnown, 'i'))
        return fmi2Error;
    if (n > sizeof local / sizeof local[0] && !(refs = malloc(n * sizeof *refs)))
        return refuse(w, "fmi2GetDirectionalDerivative", "out of memory");
    status = fmi2OK;
    if (nKnown) { /* the seed; no known variable: the derivative in no direction, 0 */
        shift_refs(vKnown_ref, nKnown, refs);
        status = track(w, inner.fmi2SetReal(w->inner, refs, nKnown, dvKnown));
    }
    if (status <= fmi2Warning) {
        shift_refs(vUnknown_ref, nUnknown, refs);
        status = track(w, inner.fmi2GetReal(w->inner, refs, nUnknown, dvUnknown));
    }
    if (refs != local)
        free(refs);
    if (status > fmi2Warning)
        return status;
    for (i = 0; i < nUnknown; i++)
        if (isnan(dvUnknown[i])) {
            char what[160];
            describe_refs(what, sizeof what, vUnknown_ref + i, 1);
            log_instance(w, fmi2Error, "fmi2GetDirectionalDerivative: the derivative of %s is NaN (a NaN or infinite "
                         "seed, or refused by %s: see any message before)", what,
                         record.model ? record.model : "the slave");
            return fmi2Error;
        }
    return status;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    ENTER(fmi2GetRealOutputDerivatives, READABLE)
    return track(w, inner.fmi2GetRealOutputDerivatives(w->inner, vr, nvr, order, value));
}

/* ---- input derivatives (canInterpolateInputs) ------------------------ */
/* pythonfmu 0.7.0 does not implement fmi2SetRealInputDerivatives. The brakesqueal slaves take
   the first derivative of input vr as fmi2SetReal on vr + DERIVATIVE_VR_OFFSET (the first-order
   hold of their force inputs; DERIVATIVE_VR_OFFSET in python_slaves/_fmi2.py); only order 1. */
#define DERIVATIVE_VR_OFFSET 0x40000000u
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    fmi2ValueReference local[64], *shifted = local;
    fmi2Status status;
    size_t i;
    ENTER_VARS(fmi2SetRealInputDerivatives, fmi2SetReal, IN_STATE(INITIALIZATION) | IN_STATE(STEP_COMPLETE), vr, nvr)

    if (nvr == 0)
        return fmi2OK;
    if (!vr || !order || !value)
        return refuse(w, "fmi2SetRealInputDerivatives", "vr, order or value is NULL");
    for (i = 0; i < nvr; i++) {
        const Variable *v = record.loaded && vr[i] < record.n_vars ? &record.vars[vr[i]] : NULL;
        char what[160];
        describe_refs(what, sizeof what, vr + i, 1);
        if (order[i] != 1 || vr[i] >= DERIVATIVE_VR_OFFSET) {
            log_instance(w, fmi2Error, "fmi2SetRealInputDerivatives: order %d of %s: only order 1 is supported "
                         "(maxOutputDerivativeOrder = 0); nothing was set", (int)order[i], what);
            return fmi2Error;
        }
        if (record.loaded && (!v || v->type != 'R' || v->causality != 'i')) {
            log_instance(w, fmi2Error, "fmi2SetRealInputDerivatives: %s is not a Real input of %s; nothing was set",
                         what, record.model);
            return fmi2Error;
        }
        if (!isfinite(value[i])) {
            char text[48];
            format_real(text, sizeof text, value[i]);
            log_instance(w, fmi2Error, "%s: the derivative of %s = %s is invalid: must be finite "
                         "(fmi2SetRealInputDerivatives; nothing was set)", w->name, v ? v->name : "an input", text);
            return fmi2Error;
        }
    }
    if (nvr > sizeof local / sizeof local[0] && !(shifted = malloc(nvr * sizeof *shifted)))
        return refuse(w, "fmi2SetRealInputDerivatives", "out of memory");
    for (i = 0; i < nvr; i++)
        shifted[i] = vr[i] + DERIVATIVE_VR_OFFSET;
    status = track(w, inner.fmi2SetReal(w->inner, shifted, nvr, value));
    if (shifted != local)
        free(shifted);
    return status;
}
