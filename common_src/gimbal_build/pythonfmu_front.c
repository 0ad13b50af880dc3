/* The FMI 2.0 front of a gimbal-cosim pythonfmu FMU (Linux).

   binaries/linux64/<modelIdentifier>.so is this library; pythonfmu's own
   library, unchanged, sits beside it as libpythonfmu-export.so. This one
   loads that one from its own directory and forwards every FMI 2.0 function
   to it, with one difference: a call during which the Python slave reported
   an error returns fmi2Error. The slave reports by calling
   gimbal_front_report_error() (through ctypes, on the thread of the call:
   pythonfmu runs the slave's Python in the caller's thread), because
   pythonfmu 0.7.0 has no way to return fmi2Error from Python: it answers
   fmi2OK from every call that returns normally, fmi2Discard from a doStep
   that returns False, and fmi2Fatal from a Python exception
   (docs/INTEROP.md, "How an FMU fails").

   The flag is thread-local and cleared at the start of each call, so a
   report belongs to the call it happens in. Nothing else changes: the
   status of a call is pythonfmu's unless it is better than fmi2Error and
   the slave reported an error.

   When pythonfmu's library cannot be loaded (in a host without Python:
   libpython not loaded), this library still loads; fmi2Instantiate then
   logs the loader's message and returns NULL. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#define INNER_FILE "libpythonfmu-export.so"

/* X(name, parameter list, argument list) of every function that returns fmi2Status. */
#define STATUS_FUNCTIONS(X) \
    X(fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]), \
      (c, on, n, categories)) \
    X(fmi2SetupExperiment, (fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start, \
                            fmi2Boolean stop_defined, fmi2Real stop), \
      (c, tol_defined, tol, start, stop_defined, stop)) \
    X(fmi2EnterInitializationMode, (fmi2Component c), (c)) \
    X(fmi2ExitInitializationMode, (fmi2Component c), (c)) \
    X(fmi2Terminate, (fmi2Component c), (c)) \
    X(fmi2Reset, (fmi2Component c), (c)) \
    X(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (c, vr, n, v)) \
    X(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]), (c, vr, n, v)) \
    X(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]), (c, vr, n, v)) \
    X(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]), (c, vr, n, v)) \
    X(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]), (c, vr, n, v)) \
    X(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]), \
      (c, vr, n, v)) \
    X(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]), \
      (c, vr, n, v)) \
    X(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]), \
      (c, vr, n, v)) \
    X(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s)) \
    X(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (c, s)) \
    X(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s)) \
    X(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *size), (c, s, size)) \
    X(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size), \
      (c, s, bytes, size)) \
    X(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *s), \
      (c, bytes, size, s)) \
    X(fmi2GetDirectionalDerivative, (fmi2Component c, const fmi2ValueReference unknown[], size_t n_unknown, \
                                     const fmi2ValueReference known[], size_t n_known, \
                                     const fmi2Real dv_known[], fmi2Real dv_unknown[]), \
      (c, unknown, n_unknown, known, n_known, dv_known, dv_unknown)) \
    X(fmi2SetRealInputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n, \
                                    const fmi2Integer order[], const fmi2Real v[]), (c, vr, n, order, v)) \
    X(fmi2GetRealOutputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n, \
                                     const fmi2Integer order[], fmi2Real v[]), (c, vr, n, order, v)) \
    X(fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior_state), \
      (c, t, h, no_prior_state)) \
    X(fmi2CancelStep, (fmi2Component c), (c)) \
    X(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Status *v), (c, k, v)) \
    X(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Real *v), (c, k, v)) \
    X(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Integer *v), (c, k, v)) \
    X(fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v), (c, k, v)) \
    X(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind k, fmi2String *v), (c, k, v))

/* pythonfmu's functions, found in its library when this one is loaded (NULL: not loaded). */
static struct {
#define FIELD(name, params, args) name##TYPE *name;
    STATUS_FUNCTIONS(FIELD)
#undef FIELD
    fmi2InstantiateTYPE *fmi2Instantiate;
    fmi2FreeInstanceTYPE *fmi2FreeInstance;
    void (*finalizePythonInterpreter)(void);
} inner;

/* Why pythonfmu's library is not loaded, for fmi2Instantiate to log. */
static char load_error[4096 + 512];

/* Set by gimbal_front_report_error during the current call on this thread. */
static _Thread_local int reported_error;

/* The slave's report: the call in progress on this thread returns fmi2Error. */
FMI2_Export void gimbal_front_report_error(void)
{
    reported_error = 1;
}

__attribute__((constructor)) static void load_inner(void)
{
    Dl_info self;
    if (!dladdr(&inner, &self) || !self.dli_fname) {   /* an object of this library: its path */
        snprintf(load_error, sizeof load_error, "cannot find the path of the FMU's library");
        return;
    }
    char path[4096];
    const char *slash = strrchr(self.dli_fname, '/');
    int dir_len = slash ? (int)(slash - self.dli_fname) + 1 : 0;
    if (snprintf(path, sizeof path, "%.*s%s", dir_len, self.dli_fname, INNER_FILE) >= (int)sizeof path) {
        snprintf(load_error, sizeof load_error, "the FMU's path is too long: %s", self.dli_fname);
        return;
    }
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);   /* never closed: pythonfmu's library cannot be unloaded */
    if (!lib) {
        snprintf(load_error, sizeof load_error,
                 "cannot load pythonfmu's library: %s (a host that is not a Python program must load "
                 "libpython first, e.g. with LD_PRELOAD)", dlerror());
        return;
    }
    *(void **)&inner.fmi2Instantiate = dlsym(lib, "fmi2Instantiate");
    *(void **)&inner.fmi2FreeInstance = dlsym(lib, "fmi2FreeInstance");
    *(void **)&inner.finalizePythonInterpreter = dlsym(lib, "finalizePythonInterpreter");
#define LOOKUP(name, params, args) *(void **)&inner.name = dlsym(lib, #name);
    STATUS_FUNCTIONS(LOOKUP)
#undef LOOKUP
    if (!inner.fmi2Instantiate)
        snprintf(load_error, sizeof load_error, "%s has no fmi2Instantiate", path);
}

#define FORWARD(name, params, args)                                       \
    FMI2_Export fmi2Status name params                                    \
    {                                                                     \
        if (!inner.name)                                                  \
            return fmi2Error;                                             \
        reported_error = 0;                                               \
        fmi2Status status = inner.name args;                              \
        return reported_error && status < fmi2Error ? fmi2Error : status; \
    }
STATUS_FUNCTIONS(FORWARD)
#undef FORWARD

FMI2_Export const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

FMI2_Export const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                          const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                                          fmi2Boolean logging_on)
{
    if (!inner.fmi2Instantiate) {
        if (functions && functions->logger) {
            char message[2 * sizeof load_error];   /* the logger formats its message: '%' doubled */
            size_t k = 0;
            for (const char *p = load_error; *p && k + 2 < sizeof message; p++) {
                if (*p == '%')
                    message[k++] = '%';
                message[k++] = *p;
            }
            message[k] = '\0';
            functions->logger(functions->componentEnvironment, name, fmi2Fatal, "logStatusFatal", message);
        }
        return NULL;
    }
    return inner.fmi2Instantiate(name, type, guid, resources, functions, visible, logging_on);
}

FMI2_Export void fmi2FreeInstance(fmi2Component c)
{
    if (inner.fmi2FreeInstance)
        inner.fmi2FreeInstance(c);
}

/* pythonfmu's own export, for hosts that reset its interpreter state themselves. */
FMI2_Export void finalizePythonInterpreter(void)
{
    if (inner.finalizePythonInterpreter)
        inner.finalizePythonInterpreter();
}
