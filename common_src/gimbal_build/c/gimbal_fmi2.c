/*
 * The generic FMI 2.0 co-simulation layer of the native blocks: every
 * fmi2 function, over the one block of the library (gf_block,
 * gimbal_fmi2.h; docs/NATIVE.md).
 *
 * - Life cycle: instantiated -> initialization mode -> step mode ->
 *   terminated, and failed after a bad parameter set; a call out of order
 *   returns fmi2Error with a logged message naming the call and the phase.
 * - Values: Real parameters, inputs and outputs; Integer (and Enumeration)
 *   and String parameters, a String copied into its fixed field on set
 *   (one too long for it refused, or kept cut and refused by the check).
 *   Parameters are fixed once initialised; outputs cannot be set.
 * - Initialisation: in initialization mode the outputs follow the current
 *   parameters and inputs through the block's observe (when its check
 *   passes); fmi2ExitInitializationMode checks the parameters (one log
 *   message naming every bad one, fmi2Error, later steps refused), builds
 *   the model (init) and publishes observe's outputs. After fmi2DoStep the
 *   outputs are the step's; a block's lazy outputs are computed when read.
 * - FMU state: one block of bytes per instance (the layer's header, the
 *   Params struct, the inputs, the outputs, the block's POD Model), copied
 *   by get/set and serialised after the GUID, which deserialisation checks.
 * - Logging: messages formatted here and handed to the host's logger as
 *   plain text (every '%' doubled: the logger takes a printf format).
 *   Errors always (category logStatusError), the parameters at
 *   initialisation with debug logging on (logInfo).
 */
#include <math.h>
#include <stdalign.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "gimbal_fmi2.h"

#define B (&gf_block)

/* Room for a check's list of problems, and for one log message. */
enum { WHY_SIZE = 8192, MESSAGE_SIZE = WHY_SIZE + 512 };

/* The life cycle of FMI 2.0 co-simulation, as bits for the allowed-phase checks. */
enum {
    PHASE_INSTANTIATED = 1,
    PHASE_INITIALIZATION = 2,
    PHASE_STEPPING = 4,
    PHASE_TERMINATED = 8,
    PHASE_FAILED = 16
};

/* The layer's own part of an instance's state. */
typedef struct {
    int phase;
    int stale;          /* the lazy outputs are not yet those of the current state */
    double start_time;  /* s, of fmi2SetupExperiment */
    double time;        /* s, the end of the last step */
} Header;

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    int log_info;
    size_t size;            /* bytes of `state` */
    unsigned char *state;   /* Header, Params, u, y, Model: what an FMU state copies */
    Header *h;
    unsigned char *params;
    double *u, *y;
    void *model;
} Component;

static size_t aligned(size_t n)
{
    const size_t a = alignof(max_align_t);
    return (n + a - 1) / a * a;
}

/* The byte offsets of the parts of `state`; returns its size. */
static size_t layout(size_t offsets[4])
{
    offsets[0] = aligned(sizeof(Header));
    offsets[1] = offsets[0] + aligned(B->params_size);
    offsets[2] = offsets[1] + aligned(B->n_inputs * sizeof(double));
    offsets[3] = offsets[2] + aligned(B->n_outputs * sizeof(double));
    return offsets[3] + aligned(B->model_size);
}

/* ------------------------------------------------------------------ logging */
static void vlog(const Component *c, fmi2Status status, const char *category, const char *format, va_list args)
{
    char text[MESSAGE_SIZE], safe[2 * MESSAGE_SIZE];
    size_t i, j;
    int n;
    if (c->cb.logger == NULL || (status == fmi2OK && !c->log_info)) {
        return;
    }
    n = snprintf(text, sizeof text, "%s: ", B->model_identifier);
    vsnprintf(text + n, sizeof text - (size_t)n, format, args);
    for (i = 0, j = 0; text[i] != '\0' && j + 2 < sizeof safe; i++) {
        safe[j++] = text[i];
        if (text[i] == '%') {
            safe[j++] = '%';
        }
    }
    safe[j] = '\0';
    c->cb.logger(c->cb.componentEnvironment, c->name, status, category, safe);
}

#if defined(__GNUC__)
#define GF_PRINTF(i, j) __attribute__((format(printf, i, j)))
#else
#define GF_PRINTF(i, j)
#endif

static void error(const Component *c, const char *format, ...) GF_PRINTF(2, 3);
static void info(const Component *c, const char *format, ...) GF_PRINTF(2, 3);

static void error(const Component *c, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(c, fmi2Error, "logStatusError", format, args);
    va_end(args);
}

static void info(const Component *c, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(c, fmi2OK, "logInfo", format, args);
    va_end(args);
}

static const char *phase_name(int phase)
{
    switch (phase) {
    case PHASE_INSTANTIATED: return "instantiated";
    case PHASE_INITIALIZATION: return "in initialization mode";
    case PHASE_STEPPING: return "in step mode";
    case PHASE_TERMINATED: return "terminated";
    default: return "failed";
    }
}

/* True if the call is allowed in the current phase, otherwise logs why not. */
static int allowed(const Component *c, const char *function, int phases)
{
    if (c == NULL) {
        return 0;
    }
    if ((c->h->phase & phases) == 0) {
        error(c, "%s is not allowed when the instance is %s", function, phase_name(c->h->phase));
        return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------ values */
static void reset_state(Component *c)
{
    size_t i;
    memset(c->state, 0, c->size);
    B->defaults(c->params);
    for (i = 0; i < B->n_variables; i++) {
        const GfVariable *v = &B->variables[i];
        if (v->name != NULL && v->causality == GF_INPUT) {
            c->u[v->offset] = v->start;
        } else if (v->name != NULL && v->causality == GF_OUTPUT) {
            c->y[v->offset] = v->start;
        }
    }
    c->h->phase = PHASE_INSTANTIATED;
}

static const char *const TYPE_NAMES[] = {"Real", "Integer or Enumeration", "String"};

/* The variable of `vr` if it has `type`, otherwise NULL (logged). */
static const GfVariable *variable(const Component *c, const char *function, fmi2ValueReference vr, GfType type)
{
    const GfVariable *v = vr < B->n_variables ? &B->variables[vr] : NULL;
    if (v == NULL || v->name == NULL || v->type != type) {
        error(c, "%s: no %s variable has valueReference %u", function, TYPE_NAMES[type], (unsigned)vr);
        return NULL;
    }
    return v;
}

/* True if a parameter may be set now (logged if not). */
static int settable(const Component *c, const char *function, const GfVariable *v)
{
    if (v->causality == GF_OUTPUT) {
        error(c, "%s: %s is an output", function, v->name);
        return 0;
    }
    if (c->h->phase == PHASE_TERMINATED) {
        error(c, "%s: the instance is terminated", function);
        return 0;
    }
    if (v->causality == GF_PARAMETER && (c->h->phase & (PHASE_INSTANTIATED | PHASE_INITIALIZATION)) == 0) {
        error(c, "%s: parameter %s is fixed after initialisation", function, v->name);
        return 0;
    }
    return 1;
}

static int arrays(const Component *c, const char *function, size_t nvr, const void *vr, const void *value)
{
    if (c == NULL) {
        return 0;
    }
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        error(c, "%s called with a null array", function);
        return 0;
    }
    return 1;
}

/* In initialization mode the outputs follow the current parameters and
   inputs; bad parameters leave them as they are (reported at
   fmi2ExitInitializationMode). */
static void follow_inputs(Component *c)
{
    char why[WHY_SIZE];
    why[0] = '\0';
    if (B->check(c->params, why, sizeof why) == 0) {
        B->init(c->model, c->params);
        B->observe(c->model, c->h->start_time, c->u, c->y);
        c->h->stale = 0;
    }
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!arrays(c, "fmi2GetReal", nvr, vr, value)) {
        return fmi2Error;
    }
    if (c->h->phase == PHASE_INITIALIZATION) {
        follow_inputs(c);
    }
    for (i = 0; i < nvr; i++) {
        const GfVariable *v = variable(c, "fmi2GetReal", vr[i], GF_REAL);
        if (v == NULL) {
            return fmi2Error;
        }
        if (v->causality == GF_PARAMETER) {
            memcpy(&value[i], c->params + v->offset, sizeof(double));
        } else if (v->causality == GF_INPUT) {
            value[i] = c->u[v->offset];
        } else {
            if (c->h->stale && v->offset >= B->n_eager) {
                B->lazy(c->model, c->y);
                c->h->stale = 0;
            }
            value[i] = c->y[v->offset];
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!arrays(c, "fmi2SetReal", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const GfVariable *v = variable(c, "fmi2SetReal", vr[i], GF_REAL);
        if (v == NULL || !settable(c, "fmi2SetReal", v)) {
            return fmi2Error;
        }
        if (v->causality == GF_PARAMETER) {
            memcpy(c->params + v->offset, &value[i], sizeof(double));
        } else {
            c->u[v->offset] = value[i];
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!arrays(c, "fmi2GetInteger", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const GfVariable *v = variable(c, "fmi2GetInteger", vr[i], GF_INTEGER);
        int x;
        if (v == NULL) {
            return fmi2Error;
        }
        memcpy(&x, c->params + v->offset, sizeof x);
        value[i] = x;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!arrays(c, "fmi2SetInteger", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const GfVariable *v = variable(c, "fmi2SetInteger", vr[i], GF_INTEGER);
        int x = value[i];
        if (v == NULL || !settable(c, "fmi2SetInteger", v)) {
            return fmi2Error;
        }
        memcpy(c->params + v->offset, &x, sizeof x);
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!arrays(c, "fmi2GetString", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const GfVariable *v = variable(c, "fmi2GetString", vr[i], GF_STRING);
        if (v == NULL) {
            return fmi2Error;
        }
        value[i] = (fmi2String)(c->params + v->offset);
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    Component *c = (Component *)comp;
    size_t i, n;
    if (!arrays(c, "fmi2SetString", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const GfVariable *v = variable(c, "fmi2SetString", vr[i], GF_STRING);
        if (v == NULL || !settable(c, "fmi2SetString", v)) {
            return fmi2Error;
        }
        if (value[i] == NULL) {
            error(c, "fmi2SetString: %s: a null string", v->name);
            return fmi2Error;
        }
        n = strlen(value[i]);
        if (n >= v->size && !v->cut) {
            error(c, "fmi2SetString: %s: %zu characters, at most %zu fit", v->name, n, v->size - 1);
            return fmi2Error;
        }
        if (n >= v->size) {
            n = v->size - 1; /* longer than the check allows: refused at fmi2ExitInitializationMode */
        }
        memcpy(c->params + v->offset, value[i], n);
        c->params[v->offset + n] = '\0';
    }
    return fmi2OK;
}

/* No Boolean variables: an empty call is fine, any reference is an error. */
static fmi2Status no_booleans(fmi2Component comp, const char *function, const fmi2ValueReference vr[], size_t nvr)
{
    const Component *c = (const Component *)comp;
    if (c == NULL) {
        return fmi2Error;
    }
    if (nvr > 0) {
        error(c, "%s: no Boolean variable has valueReference %u", function, vr ? (unsigned)vr[0] : 0u);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    (void)value;
    return no_booleans(c, "fmi2GetBoolean", vr, nvr);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    (void)value;
    return no_booleans(c, "fmi2SetBoolean", vr, nvr);
}

/* ------------------------------------------------------ FMI 2.0: common */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (c == NULL) {
        return fmi2Error;
    }
    if (nCategories == 0) {
        c->log_info = loggingOn != fmi2False;
        return fmi2OK;
    }
    for (i = 0; i < nCategories; i++) {
        if (categories[i] != NULL && strcmp(categories[i], "logInfo") == 0) {
            c->log_info = loggingOn != fmi2False;
        } else if (categories[i] == NULL || strcmp(categories[i], "logStatusError") != 0) {
            error(c, "unknown log category '%s' (logStatusError, logInfo)", categories[i] ? categories[i] : "(null)");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Component probe, *c;
    size_t offsets[4];
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL) {
        return NULL;
    }
    memset(&probe, 0, sizeof probe);
    probe.cb = *functions;
    probe.name = (char *)(instanceName ? instanceName : "?");
    if (instanceName == NULL || instanceName[0] == '\0') {
        error(&probe, "fmi2Instantiate needs a non-empty instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        error(&probe, "only co-simulation is implemented (fmuType %d)", (int)fmuType);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, B->guid) != 0) {
        error(&probe, "GUID %s does not match this binary's %s", fmuGUID ? fmuGUID : "(null)", B->guid);
        return NULL;
    }
    c = (Component *)calloc(1, sizeof *c);
    if (c != NULL) {
        c->size = layout(offsets);
        c->name = (char *)malloc(strlen(instanceName) + 1);
        c->state = (unsigned char *)malloc(c->size);
    }
    if (c == NULL || c->name == NULL || c->state == NULL) {
        error(&probe, "out of memory");
        if (c != NULL) {
            free(c->name);
            free(c->state);
        }
        free(c);
        return NULL;
    }
    strcpy(c->name, instanceName);
    c->cb = *functions;
    c->log_info = loggingOn != fmi2False;
    c->h = (Header *)c->state;
    c->params = c->state + offsets[0];
    c->u = (double *)(c->state + offsets[1]);
    c->y = (double *)(c->state + offsets[2]);
    c->model = c->state + offsets[3];
    reset_state(c);
    return c;
}

void fmi2FreeInstance(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (c != NULL) {
        free(c->state);
        free(c->name);
        free(c);
    }
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Component *c = (Component *)comp;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!allowed(c, "fmi2SetupExperiment", PHASE_INSTANTIATED)) {
        return fmi2Error;
    }
    c->h->start_time = startTime;
    c->h->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (!allowed(c, "fmi2EnterInitializationMode", PHASE_INSTANTIATED)) {
        return fmi2Error;
    }
    c->h->phase = PHASE_INITIALIZATION;
    return fmi2OK;
}

/* The parameters' values, for the logInfo line at initialisation. */
static void log_parameters(const Component *c)
{
    char text[WHY_SIZE];
    size_t i, used = 0;
    text[0] = '\0';
    for (i = 0; i < B->n_variables && used + 1 < sizeof text; i++) {
        const GfVariable *v = &B->variables[i];
        const unsigned char *at = c->params + v->offset;
        const char *sep = used > 0 ? ", " : "";
        double x;
        int k;
        if (v->name == NULL || v->causality != GF_PARAMETER) {
            continue;
        }
        if (v->type == GF_REAL) {
            memcpy(&x, at, sizeof x);
            used += (size_t)snprintf(text + used, sizeof text - used, "%s%s = %.17g", sep, v->name, x);
        } else if (v->type == GF_INTEGER) {
            memcpy(&k, at, sizeof k);
            used += (size_t)snprintf(text + used, sizeof text - used, "%s%s = %d", sep, v->name, k);
        } else {
            used += (size_t)snprintf(text + used, sizeof text - used, "%s%s = '%s'", sep, v->name, (const char *)at);
        }
    }
    info(c, "initialised at t = %.17g s with %s", c->h->start_time, text);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    Component *c = (Component *)comp;
    char why[WHY_SIZE];
    const char *more;
    int problems;
    if (!allowed(c, "fmi2ExitInitializationMode", PHASE_INITIALIZATION)) {
        return fmi2Error;
    }
    why[0] = '\0';
    problems = B->check(c->params, why, sizeof why);
    if (problems > 0) {
        c->h->phase = PHASE_FAILED;
        more = strlen(why) + 1 < sizeof why ? "" : " ... (cut)"; /* the list filled the buffer */
        if (problems == 1) {
            error(c, "invalid parameter %s%s", why, more);
        } else {
            error(c, "%d invalid parameters: %s%s", problems, why, more);
        }
        return fmi2Error;
    }
    B->init(c->model, c->params);
    B->observe(c->model, c->h->start_time, c->u, c->y);
    c->h->stale = 0;
    c->h->phase = PHASE_STEPPING;
    if (c->log_info) {
        log_parameters(c);
    }
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (!allowed(c, "fmi2Terminate", PHASE_INITIALIZATION | PHASE_STEPPING | PHASE_FAILED)) {
        return fmi2Error;
    }
    c->h->phase = PHASE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (c == NULL) {
        return fmi2Error;
    }
    reset_state(c);
    return fmi2OK;
}

/* ------------------------------------------------------ FMI 2.0: state */
/* An FMU state is a copy of the instance's `state` bytes. */
static unsigned char *state_copy(const Component *c, fmi2FMUstate *FMUstate, const char *function)
{
    unsigned char *copy = *FMUstate != NULL ? (unsigned char *)*FMUstate : (unsigned char *)malloc(c->size);
    if (copy == NULL) {
        error(c, "%s: out of memory", function);
    }
    return copy;
}

fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate)
{
    Component *c = (Component *)comp;
    unsigned char *copy;
    if (c == NULL || FMUstate == NULL) {
        return fmi2Error;
    }
    copy = state_copy(c, FMUstate, "fmi2GetFMUstate");
    if (copy == NULL) {
        return fmi2Error;
    }
    memcpy(copy, c->state, c->size);
    *FMUstate = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate FMUstate)
{
    Component *c = (Component *)comp;
    if (c == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL) {
        error(c, "fmi2SetFMUstate: null state");
        return fmi2Error;
    }
    memcpy(c->state, FMUstate, c->size);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate)
{
    if (comp == NULL) {
        return fmi2Error;
    }
    if (FMUstate != NULL) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

/* Serialised: the GUID (with its terminating NUL), then the state's bytes. A
   state is only read back by the same build, which the GUID identifies. */
static size_t serial_size(const Component *c) { return strlen(B->guid) + 1 + c->size; }

fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    if (comp == NULL || size == NULL) {
        return fmi2Error;
    }
    *size = serial_size((const Component *)comp);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    Component *c = (Component *)comp;
    size_t n = strlen(B->guid) + 1;
    if (c == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL || serializedState == NULL || size < serial_size(c)) {
        error(c, "fmi2SerializeFMUstate: needs a state and %zu bytes", serial_size(c));
        return fmi2Error;
    }
    memcpy(serializedState, B->guid, n);
    memcpy(serializedState + n, FMUstate, c->size);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    Component *c = (Component *)comp;
    size_t n = strlen(B->guid) + 1;
    unsigned char *copy;
    if (c == NULL || FMUstate == NULL) {
        return fmi2Error;
    }
    if (serializedState == NULL || size != serial_size(c) || memcmp(serializedState, B->guid, n) != 0) {
        error(c, "fmi2DeSerializeFMUstate: not a state of this FMU (%zu bytes, expected %zu beginning with "
                 "its GUID)", size, serial_size(c));
        return fmi2Error;
    }
    copy = state_copy(c, FMUstate, "fmi2DeSerializeFMUstate");
    if (copy == NULL) {
        return fmi2Error;
    }
    memcpy(copy, serializedState + n, c->size);
    *FMUstate = copy;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component comp, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    const Component *c = (const Component *)comp;
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    if (c != NULL) {
        error(c, "fmi2GetDirectionalDerivative is not provided");
    }
    return fmi2Error;
}

/* ------------------------------------------------ FMI 2.0: co-simulation */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    const Component *c = (const Component *)comp;
    (void)vr; (void)nvr; (void)order; (void)value;
    if (c != NULL) {
        error(c, "fmi2SetRealInputDerivatives: the inputs are held over a step (canInterpolateInputs=false)");
    }
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    const Component *c = (const Component *)comp;
    (void)vr; (void)nvr; (void)order; (void)value;
    if (c != NULL) {
        error(c, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    }
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Component *c = (Component *)comp;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) {
        return fmi2Error;
    }
    if (c->h->phase == PHASE_FAILED) {
        error(c, "doStep refused at t = %.9g s: the initialisation failed", currentCommunicationPoint);
        return fmi2Error;
    }
    if (!allowed(c, "fmi2DoStep", PHASE_STEPPING)) {
        return fmi2Error;
    }
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize)) {
        error(c, "doStep at t = %.9g s: the step size must be > 0 and finite, got %g", currentCommunicationPoint,
              communicationStepSize);
        return fmi2Error;
    }
    B->step(c->model, currentCommunicationPoint, communicationStepSize, c->u, c->y);
    c->h->stale = B->n_eager < B->n_outputs;
    c->h->time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component comp)
{
    const Component *c = (const Component *)comp;
    if (c != NULL) {
        error(c, "fmi2CancelStep: steps are never asynchronous");
    }
    return fmi2Error;
}

/* Status inquiries: doStep never returns fmi2Pending, so there is nothing to report (fmi2Discard). */
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value)
{
    const Component *c = (const Component *)comp;
    if (c != NULL && value != NULL && s == fmi2LastSuccessfulTime) {
        *value = c->h->time;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
