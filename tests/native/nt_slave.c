/*
 * NtSlave: a tiny native FMI 2.0 co-simulation slave for the master's tests
 * (tests/test_native_fmus.py), with compile-time variants that each take
 * one capability away, as FMUs from other tools may:
 *
 *   NT_NO_STATE      canGetAndSetFMUstate=false: the state functions fail
 *   NT_FIXED_STEP    canHandleVariableCommunicationStepSize=false: a doStep
 *                    whose step size differs from the first one fails
 *                    (by more than NT_STEP_RTOL relative, default 0: exactly)
 *   NT_UNIQUE_NAMES  fmi2Instantiate fails while another live instance in
 *                    the process has the same name
 *   NT_PRINTF_LOG    logs a message with printf arguments at
 *                    fmi2ExitInitializationMode (as the FMI logger allows)
 *
 * Variables (valueReference): k (0, parameter, default 1), u (1, input),
 * y = k u (2, output, also in initialisation mode), t_end (3, output: the
 * end time of the last step, the start time before it), steps (4, output:
 * number of steps taken).
 */
#define _POSIX_C_SOURCE 200809L /* setenv */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef NT_GUID
#error "NT_GUID must be defined"
#endif
#ifndef NT_STEP_RTOL
#define NT_STEP_RTOL 0.0
#endif

enum { VR_K, VR_U, VR_Y, VR_T_END, VR_STEPS, N_VARS };

typedef struct {
    double v[N_VARS];
    double h0; /* first step size, 0 before the first step */
    int phase; /* 0 instantiated, 1 initialisation, 2 stepping */
} State;

typedef struct {
    State s;
    fmi2CallbackFunctions cb;
    char *name;
} Component;

static void error(const Component *c, const char *message)
{
    if (c->cb.logger != NULL) {
        c->cb.logger(c->cb.componentEnvironment, c->name, fmi2Error, "logStatusError", message);
    }
}

#ifdef NT_UNIQUE_NAMES
/* The live names, process-wide: in the environment, because an importer may
   load each instance from its own copy of this library (fmpy extracts the
   FMU per instance), and each copy has its own static variables. */
#define NT_REGISTRY "NT_SLAVE_LIVE_INSTANCES"

static int registry_find(const char *name, const char **at)
{
    const char *list = getenv(NT_REGISTRY), *p;
    size_t n = strlen(name);
    for (p = list; p != NULL && *p != '\0'; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL) {
        if (strncmp(p, name, n) == 0 && (p[n] == '\n' || p[n] == '\0')) {
            *at = p;
            return 1;
        }
    }
    return 0;
}

static int registry_add(const char *name)
{
    const char *list = getenv(NT_REGISTRY), *at;
    char *next;
    size_t old;
    int ok;
    if (registry_find(name, &at)) {
        return 0;
    }
    old = list ? strlen(list) : 0;
    next = (char *)malloc(old + strlen(name) + 2);
    if (next == NULL) {
        return 0;
    }
    strcpy(next, list ? list : "");
    strcat(next, name);
    strcat(next, "\n");
    ok = setenv(NT_REGISTRY, next, 1) == 0;
    free(next);
    return ok;
}

static void registry_remove(const char *name)
{
    const char *list = getenv(NT_REGISTRY), *at;
    char *next;
    size_t before, n = strlen(name) + 1;
    if (!registry_find(name, &at)) {
        return;
    }
    next = (char *)malloc(strlen(list) + 1);
    if (next == NULL) {
        return;
    }
    before = (size_t)(at - list);
    memcpy(next, list, before);
    strcpy(next + before, at + n);
    setenv(NT_REGISTRY, next, 1);
    free(next);
}
#endif

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging)
{
    Component *c;
    (void)resources; (void)visible; (void)logging;
    if (cb == NULL || name == NULL || type != fmi2CoSimulation || guid == NULL || strcmp(guid, NT_GUID) != 0) {
        return NULL;
    }
#ifdef NT_UNIQUE_NAMES
    if (!registry_add(name)) {
        if (cb->logger != NULL) {
            cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                       "fmi2Instantiate: this instance name is already in use in this process");
        }
        return NULL;
    }
#endif
    c = (Component *)calloc(1, sizeof *c);
    if (c == NULL || (c->name = (char *)malloc(strlen(name) + 1)) == NULL) {
        free(c);
        return NULL;
    }
    strcpy(c->name, name);
    c->cb = *cb;
    c->s.v[VR_K] = 1.0;
    return c;
}

void fmi2FreeInstance(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (c == NULL) {
        return;
    }
#ifdef NT_UNIQUE_NAMES
    registry_remove(c->name);
#endif
    free(c->name);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop)
{
    Component *c = (Component *)comp;
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    c->s.v[VR_T_END] = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp)
{
    ((Component *)comp)->s.phase = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    Component *c = (Component *)comp;
    c->s.phase = 2;
    c->s.v[VR_Y] = c->s.v[VR_K] * c->s.v[VR_U];
#ifdef NT_PRINTF_LOG
    if (c->cb.logger != NULL) {
        c->cb.logger(c->cb.componentEnvironment, c->name, fmi2OK, "logAll",
                     "initialised %s with k = %g", c->name, c->s.v[VR_K]);
    }
#endif
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component comp)
{
    Component *c = (Component *)comp;
    memset(&c->s, 0, sizeof c->s);
    c->s.v[VR_K] = 1.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t n, fmi2Real value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (c->s.phase == 1) {
        c->s.v[VR_Y] = c->s.v[VR_K] * c->s.v[VR_U];
    }
    for (i = 0; i < n; i++) {
        if (vr[i] >= N_VARS) {
            error(c, "fmi2GetReal: unknown valueReference");
            return fmi2Error;
        }
        value[i] = c->s.v[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t n, const fmi2Real value[])
{
    Component *c = (Component *)comp;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != VR_K && vr[i] != VR_U) {
            error(c, "fmi2SetReal: only k and u can be set");
            return fmi2Error;
        }
        c->s.v[vr[i]] = value[i];
    }
    return fmi2OK;
}

static fmi2Status none(fmi2Component comp, size_t n)
{
    if (n > 0) {
        error((Component *)comp, "no Integer, Boolean or String variables");
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[])
{ (void)vr; (void)v; return none(c, n); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[])
{ (void)vr; (void)v; return none(c, n); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[])
{ (void)vr; (void)v; return none(c, n); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[])
{ (void)vr; (void)v; return none(c, n); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[])
{ (void)vr; (void)v; return none(c, n); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[])
{ (void)vr; (void)v; return none(c, n); }

#ifdef NT_NO_STATE
static fmi2Status no_state(fmi2Component comp, const char *function)
{
    Component *c = (Component *)comp;
    if (c != NULL && c->cb.logger != NULL) {
        c->cb.logger(c->cb.componentEnvironment, c->name, fmi2Error, "logStatusError",
                     function);
    }
    return fmi2Error;
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s)
{ (void)s; return no_state(c, "fmi2GetFMUstate is not supported (canGetAndSetFMUstate=false)"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s)
{ (void)s; return no_state(c, "fmi2SetFMUstate is not supported (canGetAndSetFMUstate=false)"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s)
{ (void)s; return no_state(c, "fmi2FreeFMUstate is not supported (canGetAndSetFMUstate=false)"); }
#else
fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *s)
{
    State *copy = *s != NULL ? (State *)*s : (State *)malloc(sizeof(State));
    if (copy == NULL) {
        return fmi2Error;
    }
    *copy = ((Component *)comp)->s;
    *s = copy;
    return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate s)
{
    ((Component *)comp)->s = *(State *)s;
    return fmi2OK;
}
fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *s)
{
    (void)comp;
    free(*s);
    *s = NULL;
    return fmi2OK;
}
#endif

/* canSerializeFMUstate=false in every variant */
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size)
{ (void)s; (void)size; error((Component *)c, "no serialisation"); return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t size)
{ (void)s; (void)b; (void)size; error((Component *)c, "no serialisation"); return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t size, fmi2FMUstate *s)
{ (void)s; (void)b; (void)size; error((Component *)c, "no serialisation"); return fmi2Error; }

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[])
{ (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du; error((Component *)c, "not provided"); return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer o[], const fmi2Real v[])
{ (void)vr; (void)n; (void)o; (void)v; error((Component *)c, "not provided"); return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer o[], fmi2Real v[])
{ (void)vr; (void)n; (void)o; (void)v; error((Component *)c, "not provided"); return fmi2Error; }

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{
    Component *c = (Component *)comp;
    (void)noSetPrior;
    if (c->s.phase != 2) {
        error(c, "fmi2DoStep before fmi2ExitInitializationMode");
        return fmi2Error;
    }
#ifdef NT_FIXED_STEP
    if (c->s.h0 == 0.0) {
        c->s.h0 = h;
    } else if (fabs(h - c->s.h0) > NT_STEP_RTOL * c->s.h0) {
        error(c, "fmi2DoStep: the step size differs from the first one "
                 "(canHandleVariableCommunicationStepSize=false)");
        return fmi2Error;
    }
#endif
    c->s.v[VR_Y] = c->s.v[VR_K] * c->s.v[VR_U];
    c->s.v[VR_T_END] = t + h;
    c->s.v[VR_STEPS] += 1.0;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { error((Component *)c, "not asynchronous"); return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
{ (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v)
{ (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v)
{ (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v)
{ (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v)
{ (void)c; (void)s; (void)v; return fmi2Discard; }
