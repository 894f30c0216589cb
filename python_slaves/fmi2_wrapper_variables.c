/* fmi2_wrapper_variables.c - part of fmi2_wrapper.c (get / set of variables, checked against the FMU record); compiled as part of it (#include there), not
 * on its own: it uses the types, the record and the helpers declared before its #include. */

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
