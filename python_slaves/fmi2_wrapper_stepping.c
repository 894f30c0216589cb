/* fmi2_wrapper_stepping.c - part of fmi2_wrapper.c (stepping, directional derivatives and input derivatives); compiled as part of it (#include there), not
 * on its own: it uses the types, the record and the helpers declared before its #include. */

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
