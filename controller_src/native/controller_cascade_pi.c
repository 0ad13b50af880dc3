/*
 * ControllerC: the gimbal controller's cascade PI as a native FMI 2.0
 * co-simulation slave, a stand-in for a block exported by another tool
 * (docs/NATIVE.md).
 *
 * It implements the cascade_pi, rate and torque modes of Controller.fmu
 * (controller_src/gimbal_controller: model.py, discrete.py, params.py) with
 * the same discretisation and operation order, so that its outputs equal the
 * Python model's bit for bit for the same inputs and step sizes:
 *
 *   r --pre-filter--> r_f;  rate_cmd = PI_pos(r_f - angle) + rate_ref
 *   torque_cmd = PI_rate(rate_cmd - gyro)
 *
 * PI in parallel form Kp + Ki/s with the integral by the trapezoidal rule;
 * optional clamping anti-windup at the torque limits; first-order pre-filter
 * discretised with the matched pole, started at the measured angle on the
 * first step; sample time = the communication step of each fmi2DoStep.
 * In initialisation mode the outputs follow the current inputs as the Python
 * model's observe(): the rate loop's proportional part only.
 *
 * The variables (names, value references, start values) come from the
 * generated controller_c_interface.h (controller_src/native/fmu_build.py).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "controller_c_interface.h"

enum { CC_PARAMETER, CC_INPUT, CC_OUTPUT };

enum {
#define X(id, vr, name, start, causality) R_##id,
    CC_REALS(X)
#undef X
    N_REALS
};

enum {
#define X(id, vr, name, start, causality) I_##id,
    CC_INTEGERS(X)
#undef X
    N_INTEGERS
};

typedef struct {
    fmi2ValueReference vr;
    const char *name;
    double start;
    int causality;
} RealInfo;

static const RealInfo REALS[N_REALS] = {
#define X(id, vr, name, start, causality) {vr, name, start, causality},
    CC_REALS(X)
#undef X
};

/* The Integer-accessed variables: the Enumeration parameters mode and anti_windup. */
typedef struct {
    fmi2ValueReference vr;
    const char *name;
    fmi2Integer start;
    int causality;
} IntegerInfo;

static const IntegerInfo INTEGERS[N_INTEGERS] = {
#define X(id, vr, name, start, causality) {vr, name, start, causality},
    CC_INTEGERS(X)
#undef X
};

static const double PI = 3.14159265358979323846;

/* The items' values of Controller.fmu's Enumerations (ControllerMode, AntiWindup). */
enum {
#define X(id, value, name) MODE_##id = value,
    CC_ITEMS_MODE(X)
#undef X
};
enum {
#define X(id, value, name) ANTI_WINDUP_##id = value,
    CC_ITEMS_ANTI_WINDUP(X)
#undef X
};

/* The item's name of a value, for messages; NULL for no item. */
static const char *mode_name(fmi2Integer value)
{
    switch (value) {
#define X(id, v, name) case v: return name;
        CC_ITEMS_MODE(X)
#undef X
    default: return NULL;
    }
}

static const char *anti_windup_name(fmi2Integer value)
{
    switch (value) {
#define X(id, v, name) case v: return name;
        CC_ITEMS_ANTI_WINDUP(X)
#undef X
    default: return NULL;
    }
}

/* The modes this block implements: Controller.fmu's but the LQI ones. */
static int implemented_mode(fmi2Integer mode)
{
    return mode == MODE_CASCADE_PI || mode == MODE_RATE || mode == MODE_TORQUE;
}

/* The life cycle of FMI 2.0 co-simulation, as bits for the allowed-phase checks. */
enum {
    PHASE_INSTANTIATED = 1,
    PHASE_INITIALIZATION = 2,
    PHASE_STEPPING = 4,
    PHASE_TERMINATED = 8,
    PHASE_FAILED = 16
};

/* Per axis [outer, inner]: the parameters' indices. */
static const int KP_POS[2] = {R_KP_POS_OUTER, R_KP_POS_INNER};
static const int KI_POS[2] = {R_KI_POS_OUTER, R_KI_POS_INNER};
static const int KP_RATE[2] = {R_KP_RATE_OUTER, R_KP_RATE_INNER};
static const int KI_RATE[2] = {R_KI_RATE_OUTER, R_KI_RATE_INNER};
static const int PREFILTER_HZ[2] = {R_PREFILTER_HZ_OUTER, R_PREFILTER_HZ_INNER};
static const int TORQUE_LIMIT[2] = {R_TORQUE_LIMIT_OUTER, R_TORQUE_LIMIT_INNER};

/* One axis: pre-filter output and both PI integrators with their last errors. */
typedef struct {
    double rf, x_pos, e_pos, x_rate, e_rate;
    int started;
} Axis;

/* Everything fmi2GetFMUstate saves: plain data, copied and serialised as bytes. */
typedef struct {
    double real[N_REALS];
    fmi2Integer integer[N_INTEGERS];
    Axis axis[2];
    int phase;
    int mode;          /* the mode parameter, once checked */
    double u_max[2];   /* N m; INFINITY without anti-windup */
    double time;       /* s, end of the last step */
} State;

typedef struct {
    State s;
    fmi2CallbackFunctions cb;
    char *name;
    int log_info;
} Component;

/* ------------------------------------------------------------------ logging */
static void logf_(const Component *c, fmi2Status status, const char *category, const char *format, ...)
{
    char text[2048], safe[4096];
    size_t i, j;
    va_list args;
    if (c->cb.logger == NULL || (status == fmi2OK && !c->log_info)) {
        return;
    }
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    /* the logger takes a printf format: a '%' in the text reaches it as "%%" */
    for (i = 0, j = 0; text[i] != '\0' && j + 2 < sizeof safe; i++) {
        safe[j++] = text[i];
        if (text[i] == '%') {
            safe[j++] = '%';
        }
    }
    safe[j] = '\0';
    c->cb.logger(c->cb.componentEnvironment, c->name, status, category, safe);
}

#define LOG_ERROR(c, ...) logf_((c), fmi2Error, "logStatusError", __VA_ARGS__)

static const char *phase_name(int phase)
{
    switch (phase) {
    case PHASE_INSTANTIATED: return "instantiated";
    case PHASE_INITIALIZATION: return "initialization mode";
    case PHASE_STEPPING: return "step mode";
    case PHASE_TERMINATED: return "terminated";
    default: return "failed";
    }
}

/* True if the call is allowed in the current phase, otherwise logs why not. */
static int allowed(Component *c, const char *function, int phases)
{
    if (c == NULL) {
        return 0;
    }
    if ((c->s.phase & phases) == 0) {
        LOG_ERROR(c, "%s: %s is not allowed when the instance is %s", CC_MODEL_IDENTIFIER, function,
                  phase_name(c->s.phase));
        return 0;
    }
    return 1;
}

/* -------------------------------------------------------------- parameters */
static int append(char *buf, size_t size, const char *format, ...)
{
    size_t used = strlen(buf);
    va_list args;
    if (used + 1 < size) {
        va_start(args, format);
        vsnprintf(buf + used, size - used, format, args);
        va_end(args);
    }
    return 1;
}

/* Checks every parameter; returns the number of problems, listed in `why` as "name: what". */
static int check_parameters(const State *s, char *why, size_t size)
{
    int problems = 0, i;
    why[0] = '\0';
    for (i = 0; i < N_REALS; i++) {
        double v = s->real[i];
        if (REALS[i].causality != CC_PARAMETER) {
            continue;
        }
        if (!isfinite(v)) {
            problems += append(why, size, "\n  %s: must be a finite number, got %g", REALS[i].name, v);
        } else if ((i == R_TORQUE_LIMIT_OUTER || i == R_TORQUE_LIMIT_INNER) && !(v > 0.0)) {
            problems += append(why, size, "\n  %s: must be > 0, got %.17g", REALS[i].name, v);
        } else if (v < 0.0) {
            problems += append(why, size, "\n  %s: must be >= 0, got %.17g", REALS[i].name, v);
        }
    }
    if (!implemented_mode(s->integer[I_MODE])) {
        const char *name = mode_name(s->integer[I_MODE]);
        problems += append(why, size, "\n  mode: must be one of cascade_pi = %d, rate = %d, torque = %d (this "
                                      "native block does not implement the LQI modes), got %d%s%s%s",
                           MODE_CASCADE_PI, MODE_RATE, MODE_TORQUE, (int)s->integer[I_MODE],
                           name ? " (" : "", name ? name : "", name ? ")" : "");
    }
    if (anti_windup_name(s->integer[I_ANTI_WINDUP]) == NULL) {
        problems += append(why, size, "\n  anti_windup: must be one of none = %d, clamp = %d, got %d",
                           ANTI_WINDUP_NONE, ANTI_WINDUP_CLAMP, (int)s->integer[I_ANTI_WINDUP]);
    }
    return problems;
}

/* Takes the (valid) parameters into the state: mode and the anti-windup limits. */
static void apply_parameters(State *s)
{
    int clamp = s->integer[I_ANTI_WINDUP] == ANTI_WINDUP_CLAMP, k;
    s->mode = (int)s->integer[I_MODE];
    for (k = 0; k < 2; k++) {
        s->u_max[k] = clamp ? s->real[TORQUE_LIMIT[k]] : INFINITY;
    }
}

/* -------------------------------------------------------------- the model */
/* Python's min(a, b) and max(a, b): the first argument unless the second is smaller / larger. */
static double py_min(double a, double b) { return b < a ? b : a; }
static double py_max(double a, double b) { return b > a ? b : a; }

/* One PI sample (discrete.py pi_step): returns u, updates *x, sets *saturated. */
static double pi_step(double *x, double e_prev, double e, double kp, double ki, double h, double u_max,
                      int *saturated)
{
    double x0 = *x;
    double x_new = x0 + ki * h * 0.5 * (e + e_prev);
    double u = kp * e + x_new;
    double limit;
    if (-u_max <= u && u <= u_max) {
        *x = x_new;
        *saturated = 0;
        return u;
    }
    limit = copysign(u_max, u);
    if ((x_new - x0) * limit > 0.0) {
        /* an increment into the limit is taken only up to where the output reaches it */
        double x_cap = limit - kp * e;
        x_new = limit > 0.0 ? py_max(py_min(x_new, x_cap), x0) : py_min(py_max(x_new, x_cap), x0);
    }
    u = kp * e + x_new;
    *x = x_new;
    *saturated = 1;
    return u > u_max ? u_max : (u < -u_max ? -u_max : u);
}

/* One sample of axis k (model.py ControllerModel._axis); out = torque, rate_cmd, r_f. */
static void axis_step(State *s, int k, double h, double r, double angle, double gyro, double rate_ref,
                      double torque_in, double out[3])
{
    Axis *ax = &s->axis[k];
    double fc = s->real[PREFILTER_HZ[k]];
    double a, rf, e_pos, x_pos, rate_cmd, e_rate, x_rate, torque;
    int saturated;
    if (s->mode == MODE_TORQUE) {
        out[0] = torque_in;
        out[1] = 0.0;
        out[2] = r;
        return;
    }
    if (!ax->started) { /* the pre-filter starts at the measured angle */
        ax->rf = angle;
        ax->started = 1;
    }
    a = fc > 0.0 ? exp(-2.0 * PI * fc * h) : 0.0;
    rf = a * ax->rf + (1.0 - a) * r;
    if (s->mode == MODE_CASCADE_PI) {
        int unused;
        e_pos = rf - angle;
        x_pos = ax->x_pos;
        rate_cmd = pi_step(&x_pos, ax->e_pos, e_pos, s->real[KP_POS[k]], s->real[KI_POS[k]], h, INFINITY,
                           &unused) + rate_ref;
    } else {
        e_pos = 0.0;
        x_pos = 0.0;
        rate_cmd = rate_ref;
    }
    e_rate = rate_cmd - gyro;
    x_rate = ax->x_rate;
    torque = pi_step(&x_rate, ax->e_rate, e_rate, s->real[KP_RATE[k]], s->real[KI_RATE[k]], h, s->u_max[k],
                     &saturated);
    if (saturated && (x_pos - ax->x_pos) * torque > 0.0) {
        x_pos = ax->x_pos; /* the rate loop is at its limit: the position integrator holds too */
    }
    ax->rf = rf;
    ax->x_pos = x_pos;
    ax->e_pos = e_pos;
    ax->x_rate = x_rate;
    ax->e_rate = e_rate;
    out[0] = torque;
    out[1] = rate_cmd;
    out[2] = rf;
}

static void write_outputs(State *s, const double outer[3], const double inner[3])
{
    s->real[R_TORQUE_CMD_OUTER] = outer[0];
    s->real[R_TORQUE_CMD_INNER] = inner[0];
    s->real[R_RATE_CMD_OUTER] = outer[1];
    s->real[R_RATE_CMD_INNER] = inner[1];
    s->real[R_ETA_REF_FILTERED] = outer[2];
    s->real[R_EPS_REF_FILTERED] = inner[2];
}

static void step(State *s, double h)
{
    const double *u = s->real;
    double outer[3], inner[3];
    axis_step(s, 0, h, u[R_ETA_REF], u[R_ETA], u[R_GYRO_OUTER], u[R_RATE_REF_OUTER], u[R_TORQUE_IN_OUTER], outer);
    axis_step(s, 1, h, u[R_EPS_REF], u[R_EPS], u[R_GYRO_INNER], u[R_RATE_REF_INNER], u[R_TORQUE_IN_INNER], inner);
    write_outputs(s, outer, inner);
}

/* Outputs before the first step (model.py observe): the pre-filter sits at the measured angle. */
static void observe(State *s)
{
    const double *u = s->real;
    double out[2][3];
    const double angle[2] = {u[R_ETA], u[R_EPS]};
    const double gyro[2] = {u[R_GYRO_OUTER], u[R_GYRO_INNER]};
    const double rate_ref[2] = {u[R_RATE_REF_OUTER], u[R_RATE_REF_INNER]};
    int k;
    if (s->mode == MODE_TORQUE) {
        const double outer[3] = {u[R_TORQUE_IN_OUTER], 0.0, u[R_ETA_REF]};
        const double inner[3] = {u[R_TORQUE_IN_INNER], 0.0, u[R_EPS_REF]};
        write_outputs(s, outer, inner);
        return;
    }
    for (k = 0; k < 2; k++) {
        double torque = s->real[KP_RATE[k]] * (rate_ref[k] - gyro[k]);
        out[k][0] = py_max(-s->u_max[k], py_min(s->u_max[k], torque));
        out[k][1] = rate_ref[k];
        out[k][2] = angle[k];
    }
    write_outputs(s, out[0], out[1]);
}

static void reset_state(State *s)
{
    int i;
    memset(s, 0, sizeof *s);
    for (i = 0; i < N_REALS; i++) {
        s->real[i] = REALS[i].start;
    }
    for (i = 0; i < N_INTEGERS; i++) {
        s->integer[i] = INTEGERS[i].start;
    }
    s->phase = PHASE_INSTANTIATED;
}

static int real_index(fmi2ValueReference vr)
{
    int i;
    for (i = 0; i < N_REALS; i++) {
        if (REALS[i].vr == vr) {
            return i;
        }
    }
    return -1;
}

static int integer_index(fmi2ValueReference vr)
{
    int i;
    for (i = 0; i < N_INTEGERS; i++) {
        if (INTEGERS[i].vr == vr) {
            return i;
        }
    }
    return -1;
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
            LOG_ERROR(c, "%s: unknown log category '%s' (logStatusError, logInfo)", CC_MODEL_IDENTIFIER,
                      categories[i] ? categories[i] : "(null)");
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
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL) {
        return NULL;
    }
    memset(&probe, 0, sizeof probe);
    probe.cb = *functions;
    probe.name = (char *)(instanceName ? instanceName : "?");
    if (instanceName == NULL || instanceName[0] == '\0') {
        LOG_ERROR(&probe, "%s: fmi2Instantiate needs a non-empty instance name", CC_MODEL_IDENTIFIER);
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        LOG_ERROR(&probe, "%s: only co-simulation is implemented (fmuType %d)", CC_MODEL_IDENTIFIER, (int)fmuType);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, CC_GUID) != 0) {
        LOG_ERROR(&probe, "%s: GUID %s does not match this binary's %s", CC_MODEL_IDENTIFIER,
                  fmuGUID ? fmuGUID : "(null)", CC_GUID);
        return NULL;
    }
    c = (Component *)calloc(1, sizeof *c);
    if (c != NULL) {
        c->name = (char *)malloc(strlen(instanceName) + 1);
    }
    if (c == NULL || c->name == NULL) {
        LOG_ERROR(&probe, "%s: out of memory", CC_MODEL_IDENTIFIER);
        free(c);
        return NULL;
    }
    strcpy(c->name, instanceName);
    c->cb = *functions;
    c->log_info = loggingOn != fmi2False;
    reset_state(&c->s);
    return c;
}

void fmi2FreeInstance(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (c != NULL) {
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
    c->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (!allowed(c, "fmi2EnterInitializationMode", PHASE_INSTANTIATED)) {
        return fmi2Error;
    }
    c->s.phase = PHASE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    Component *c = (Component *)comp;
    char why[2048];
    int problems, k;
    if (!allowed(c, "fmi2ExitInitializationMode", PHASE_INITIALIZATION)) {
        return fmi2Error;
    }
    problems = check_parameters(&c->s, why, sizeof why);
    if (problems > 0) {
        c->s.phase = PHASE_FAILED;
        if (problems == 1) {
            LOG_ERROR(c, "%s: invalid parameter %s", CC_MODEL_IDENTIFIER, why + 3);
        } else {
            LOG_ERROR(c, "%s: %d invalid parameters:%s", CC_MODEL_IDENTIFIER, problems, why);
        }
        return fmi2Error;
    }
    apply_parameters(&c->s);
    for (k = 0; k < 2; k++) {
        memset(&c->s.axis[k], 0, sizeof c->s.axis[k]);
    }
    observe(&c->s);
    c->s.phase = PHASE_STEPPING;
    logf_(c, fmi2OK, "logInfo", "%s: mode %s, anti_windup %s", CC_MODEL_IDENTIFIER, mode_name(c->s.mode),
          anti_windup_name(c->s.integer[I_ANTI_WINDUP]));
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (!allowed(c, "fmi2Terminate", PHASE_INITIALIZATION | PHASE_STEPPING | PHASE_FAILED)) {
        return fmi2Error;
    }
    c->s.phase = PHASE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (c == NULL) {
        return fmi2Error;
    }
    reset_state(&c->s);
    return fmi2OK;
}

/* ------------------------------------------------------ FMI 2.0: values */
static int check_arrays(Component *c, const char *function, size_t nvr, const void *vr, const void *value)
{
    if (c == NULL) {
        return 0;
    }
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        LOG_ERROR(c, "%s: %s called with a null array", CC_MODEL_IDENTIFIER, function);
        return 0;
    }
    return 1;
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!check_arrays(c, "fmi2GetReal", nvr, vr, value)) {
        return fmi2Error;
    }
    if (c->s.phase == PHASE_INITIALIZATION) {
        /* outputs follow the current parameters and inputs; bad parameters
           leave them as they are (reported at fmi2ExitInitializationMode) */
        char why[2048];
        if (check_parameters(&c->s, why, sizeof why) == 0) {
            apply_parameters(&c->s);
            observe(&c->s);
        }
    }
    for (i = 0; i < nvr; i++) {
        int k = real_index(vr[i]);
        if (k < 0) {
            LOG_ERROR(c, "%s: fmi2GetReal: no Real variable has valueReference %u", CC_MODEL_IDENTIFIER,
                      (unsigned)vr[i]);
            return fmi2Error;
        }
        value[i] = c->s.real[k];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!check_arrays(c, "fmi2SetReal", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        int k = real_index(vr[i]);
        if (k < 0) {
            LOG_ERROR(c, "%s: fmi2SetReal: no Real variable has valueReference %u", CC_MODEL_IDENTIFIER,
                      (unsigned)vr[i]);
            return fmi2Error;
        }
        if (REALS[k].causality == CC_OUTPUT) {
            LOG_ERROR(c, "%s: fmi2SetReal: %s is an output", CC_MODEL_IDENTIFIER, REALS[k].name);
            return fmi2Error;
        }
        if (REALS[k].causality == CC_PARAMETER && (c->s.phase & (PHASE_INSTANTIATED | PHASE_INITIALIZATION)) == 0) {
            LOG_ERROR(c, "%s: fmi2SetReal: parameter %s is fixed after initialisation", CC_MODEL_IDENTIFIER,
                      REALS[k].name);
            return fmi2Error;
        }
        if (c->s.phase == PHASE_TERMINATED) {
            LOG_ERROR(c, "%s: fmi2SetReal: the instance is terminated", CC_MODEL_IDENTIFIER);
            return fmi2Error;
        }
        c->s.real[k] = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!check_arrays(c, "fmi2GetInteger", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        int k = integer_index(vr[i]);
        if (k < 0) {
            LOG_ERROR(c, "%s: fmi2GetInteger: no Integer or Enumeration variable has valueReference %u",
                      CC_MODEL_IDENTIFIER, (unsigned)vr[i]);
            return fmi2Error;
        }
        value[i] = c->s.integer[k];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    Component *c = (Component *)comp;
    size_t i;
    if (!check_arrays(c, "fmi2SetInteger", nvr, vr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        int k = integer_index(vr[i]);
        if (k < 0) {
            LOG_ERROR(c, "%s: fmi2SetInteger: no Integer or Enumeration variable has valueReference %u",
                      CC_MODEL_IDENTIFIER, (unsigned)vr[i]);
            return fmi2Error;
        }
        /* every Integer variable is a parameter: fixed once initialised */
        if ((c->s.phase & (PHASE_INSTANTIATED | PHASE_INITIALIZATION)) == 0) {
            LOG_ERROR(c, "%s: fmi2SetInteger: parameter %s is fixed after initialisation", CC_MODEL_IDENTIFIER,
                      INTEGERS[k].name);
            return fmi2Error;
        }
        c->s.integer[k] = value[i];
    }
    return fmi2OK;
}

/* No Boolean or String variables: an empty call is fine, any reference is an error. */
static fmi2Status no_variables(fmi2Component comp, const char *function, const fmi2ValueReference vr[], size_t nvr)
{
    Component *c = (Component *)comp;
    if (c == NULL) {
        return fmi2Error;
    }
    if (nvr > 0) {
        LOG_ERROR(c, "%s: %s: no such variable (valueReference %u)", CC_MODEL_IDENTIFIER, function,
                  vr ? (unsigned)vr[0] : 0u);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    (void)value;
    return no_variables(c, "fmi2GetBoolean", vr, nvr);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    (void)value;
    return no_variables(c, "fmi2SetBoolean", vr, nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    (void)value;
    return no_variables(c, "fmi2GetString", vr, nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    (void)value;
    return no_variables(c, "fmi2SetString", vr, nvr);
}

/* ------------------------------------------------------ FMI 2.0: state */
fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate)
{
    Component *c = (Component *)comp;
    State *copy;
    if (c == NULL || FMUstate == NULL) {
        return fmi2Error;
    }
    copy = *FMUstate != NULL ? (State *)*FMUstate : (State *)malloc(sizeof(State));
    if (copy == NULL) {
        LOG_ERROR(c, "%s: fmi2GetFMUstate: out of memory", CC_MODEL_IDENTIFIER);
        return fmi2Error;
    }
    *copy = c->s;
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
        LOG_ERROR(c, "%s: fmi2SetFMUstate: null state", CC_MODEL_IDENTIFIER);
        return fmi2Error;
    }
    c->s = *(const State *)FMUstate;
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

/* Serialised: the GUID (with its terminating NUL), then the State's bytes. A
   state is only read back by the same binary, which the GUID identifies. */
#define SERIAL_SIZE (sizeof CC_GUID + sizeof(State))

fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    if (comp == NULL || size == NULL) {
        return fmi2Error;
    }
    *size = SERIAL_SIZE;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    Component *c = (Component *)comp;
    if (c == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL || serializedState == NULL || size < SERIAL_SIZE) {
        LOG_ERROR(c, "%s: fmi2SerializeFMUstate: needs a state and %u bytes", CC_MODEL_IDENTIFIER,
                  (unsigned)SERIAL_SIZE);
        return fmi2Error;
    }
    memcpy(serializedState, CC_GUID, sizeof CC_GUID);
    memcpy(serializedState + sizeof CC_GUID, FMUstate, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    Component *c = (Component *)comp;
    State *copy;
    if (c == NULL || FMUstate == NULL) {
        return fmi2Error;
    }
    if (serializedState == NULL || size != SERIAL_SIZE || memcmp(serializedState, CC_GUID, sizeof CC_GUID) != 0) {
        LOG_ERROR(c, "%s: fmi2DeSerializeFMUstate: not a state of this FMU (%u bytes, expected %u beginning "
                  "with its GUID)", CC_MODEL_IDENTIFIER, (unsigned)size, (unsigned)SERIAL_SIZE);
        return fmi2Error;
    }
    copy = *FMUstate != NULL ? (State *)*FMUstate : (State *)malloc(sizeof(State));
    if (copy == NULL) {
        LOG_ERROR(c, "%s: fmi2DeSerializeFMUstate: out of memory", CC_MODEL_IDENTIFIER);
        return fmi2Error;
    }
    memcpy(copy, serializedState + sizeof CC_GUID, sizeof(State));
    *FMUstate = copy;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component comp, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    Component *c = (Component *)comp;
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    if (c != NULL) {
        LOG_ERROR(c, "%s: fmi2GetDirectionalDerivative is not provided", CC_MODEL_IDENTIFIER);
    }
    return fmi2Error;
}

/* ------------------------------------------------ FMI 2.0: co-simulation */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    Component *c = (Component *)comp;
    (void)vr; (void)nvr; (void)order; (void)value;
    if (c != NULL) {
        LOG_ERROR(c, "%s: fmi2SetRealInputDerivatives: the inputs are held over a step "
                  "(canInterpolateInputs=false)", CC_MODEL_IDENTIFIER);
    }
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    Component *c = (Component *)comp;
    (void)vr; (void)nvr; (void)order; (void)value;
    if (c != NULL) {
        LOG_ERROR(c, "%s: fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0", CC_MODEL_IDENTIFIER);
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
    if (c->s.phase == PHASE_FAILED) {
        LOG_ERROR(c, "%s: doStep refused at t = %.9g s: the initialisation failed", CC_MODEL_IDENTIFIER,
                  currentCommunicationPoint);
        return fmi2Error;
    }
    if (!allowed(c, "fmi2DoStep", PHASE_STEPPING)) {
        return fmi2Error;
    }
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize)) {
        LOG_ERROR(c, "%s: doStep at t = %.9g s: the step size must be > 0 and finite, got %g", CC_MODEL_IDENTIFIER,
                  currentCommunicationPoint, communicationStepSize);
        return fmi2Error;
    }
    step(&c->s, communicationStepSize);
    c->s.time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component comp)
{
    Component *c = (Component *)comp;
    if (c != NULL) {
        LOG_ERROR(c, "%s: fmi2CancelStep: steps are never asynchronous", CC_MODEL_IDENTIFIER);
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
    Component *c = (Component *)comp;
    if (c != NULL && value != NULL && s == fmi2LastSuccessfulTime) {
        *value = c->s.time;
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
