/* fmi2_wrapper_registry.c - part of fmi2_wrapper.c (the registry of FMU states and the header of serialized states); compiled as part of it (#include there), not
 * on its own: it uses the types, the record and the helpers declared before its #include. */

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
