/* fmi2_wrapper_instances.c - part of fmi2_wrapper.c (instances and their state machine (FMI 2.0 Sec. 4.2.4)); compiled as part of it (#include there), not
 * on its own: it uses the types, the record and the helpers declared before its #include. */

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
