/*
 * fmu_host.c - a host without Python that runs a brakesqueal FMU as a vehicle tool would:
 * dlopen the FMU's binary, instantiate, set up, initialize, a few fmi2DoStep, read outputs,
 * terminate, free, dlclose (tests/test_integrator.py; docs/fmus.md "FMUs in other hosts").
 *
 *   cc -std=c11 -O2 -o fmu_host tests/c_host/fmu_host.c -ldl
 *   ./fmu_host <unzipped FMU folder> <modelIdentifier> <guid> <steps> <step size [s]> <output vr> ...
 *
 * Prints one line per step: time and the outputs; log messages go to stderr. Exit status 0
 * when every call returned fmi2OK, 1 otherwise. Nothing about Python is set here: the FMU's
 * wrapper finds the Python runtime recorded when it was built.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef void (*Logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} Callbacks;

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *message, ...)
{
    va_list args;
    (void)env;
    fprintf(stderr, "[%s %d %s] ", name, (int)status, category ? category : "(NULL category)");
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

#define LOAD(var, name)                                                                    \
    void *var##_sym = dlsym(lib, name);                                                     \
    if (!var##_sym) {                                                                       \
        fprintf(stderr, "missing %s\n", name);                                              \
        return 1;                                                                           \
    }                                                                                       \
    memcpy(&var, &var##_sym, sizeof var##_sym);
#define CHECK(call)                                                                        \
    if ((call) != fmi2OK) {                                                                 \
        fprintf(stderr, "failed: %s\n", #call);                                             \
        failed = 1;                                                                         \
    }

int main(int argc, char **argv)
{
    char path[PATH_MAX], uri[PATH_MAX + 16];
    fmi2Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
    fmi2Status (*setup)(fmi2Component, int, double, double, int, double);
    fmi2Status (*enter)(fmi2Component), (*exit_init)(fmi2Component), (*terminate)(fmi2Component);
    fmi2Status (*step)(fmi2Component, double, double, int);
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, double *);
    void (*free_instance)(fmi2Component);
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference vr[32];
    double y[32], t = 0.0, h;
    int i, k, n, steps, failed = 0;
    void *lib;
    fmi2Component c;

    if (argc < 7) {
        fprintf(stderr, "usage: %s <FMU folder> <modelIdentifier> <guid> <steps> <step> <vr> ...\n", argv[0]);
        return 2;
    }
    n = argc - 6 < 32 ? argc - 6 : 32;
    for (i = 0; i < n; i++)
        vr[i] = (fmi2ValueReference)strtoul(argv[6 + i], NULL, 10);
    steps = atoi(argv[4]);
    h = strtod(argv[5], NULL);
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 1;
    }
    LOAD(instantiate, "fmi2Instantiate")
    LOAD(setup, "fmi2SetupExperiment")
    LOAD(enter, "fmi2EnterInitializationMode")
    LOAD(exit_init, "fmi2ExitInitializationMode")
    LOAD(step, "fmi2DoStep")
    LOAD(get_real, "fmi2GetReal")
    LOAD(terminate, "fmi2Terminate")
    LOAD(free_instance, "fmi2FreeInstance")
    c = instantiate("host", 1, argv[3], uri, &cb, 0, 0);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        return 1;
    }
    CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0))
    CHECK(enter(c))
    CHECK(exit_init(c))
    for (k = 0; k < steps && !failed; k++) {
        CHECK(step(c, t, h, 1))
        t += h;
        CHECK(get_real(c, vr, (size_t)n, y))
        printf("%.9g", t);
        for (i = 0; i < n; i++)
            printf(" %.17g", y[i]);
        printf("\n");
    }
    CHECK(terminate(c))
    free_instance(c);
    dlclose(lib);
    return failed;
}
