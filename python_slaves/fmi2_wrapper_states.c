/* fmi2_wrapper_states.c - part of fmi2_wrapper.c (the FMU state functions (get, set, free, serialize, deserialize)); compiled as part of it (#include there), not
 * on its own: it uses the types, the record and the helpers declared before its #include. */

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
