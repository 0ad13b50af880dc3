/*
 * The gimbal controller's cascade PI in C, the physics of ControllerC.fmu
 * (docs/NATIVE.md): the cascade_pi, rate and torque modes of
 * controller_src/gimbal_controller (model.py, discrete.py, params.py) with
 * the same discretisation and operation order, so that its outputs equal
 * the Python model's bit for bit for the same inputs and step sizes:
 *
 *   r --pre-filter--> r_f;  rate_cmd = PI_pos(r_f - angle) + rate_ref
 *   torque_cmd = PI_rate(rate_cmd - gyro)
 *
 * PI in parallel form Kp + Ki/s with the integral by the trapezoidal rule;
 * optional clamping anti-windup at the torque limits; first-order pre-filter
 * discretised with the matched pole, started at the measured angle on the
 * first step; sample time = the step size h. Before the first step the
 * outputs are observe()'s: the rate loop's proportional part only.
 */
#include "controller_model.h"

#include <math.h>

#include "gimbal_check.h"

static const double PI = 3.14159265358979323846;

/* ---------------------------------------------------------------- the check */
/* The item's name of a value, for messages; NULL for no item. */
static const char *mode_name(int value)
{
    switch (value) {
#define X(id, v, name) case v: return name;
        CONTROLLER_MODE_ITEMS(X)
#undef X
    default: return NULL;
    }
}

static int implemented_mode(int mode)
{
    return mode == CONTROLLER_MODE_CASCADE_PI || mode == CONTROLLER_MODE_RATE || mode == CONTROLLER_MODE_TORQUE;
}

static int item_anti_windup(const ControllerParams *p, char *why, size_t size)
{
    return gc_item(why, size, "anti_windup", p->anti_windup, CONTROLLER_ANTI_WINDUP_COUNT,
                   CONTROLLER_ANTI_WINDUP_LISTING);
}

static int item_mode(const ControllerParams *p, char *why, size_t size)
{
    const char *name = mode_name(p->mode);
    if (implemented_mode(p->mode)) {
        return 0;
    }
    return gc_problem(why, size, "mode", "must be one of cascade_pi = %d, rate = %d, torque = %d (this native "
                      "block does not implement the LQI modes), got %d%s%s%s", CONTROLLER_MODE_CASCADE_PI,
                      CONTROLLER_MODE_RATE, CONTROLLER_MODE_TORQUE, p->mode, name ? " (" : "", name ? name : "",
                      name ? ")" : "");
}

/* params.validate, in its order: each parameter's type (table order), then >= 0, then > 0. */
int controller_check(const ControllerParams *p, char *why, size_t size)
{
    int n = 0;
    why[0] = '\0';
#define NONE(name)
#define FINITE(name) n += gc_finite(why, size, #name, p->name, "must be a finite number");
#define ITEM(name) n += item_##name(p, why, size);
    CONTROLLER_PARAMETERS(FINITE, NONE, NONE, ITEM)
#define NON_NEGATIVE(name) n += gc_non_negative(why, size, #name, p->name);
    CONTROLLER_PARAMETERS(NON_NEGATIVE, NONE, NONE, NONE)
    n += gc_positive(why, size, "torque_limit_outer", p->torque_limit_outer);
    n += gc_positive(why, size, "torque_limit_inner", p->torque_limit_inner);
#undef NONE
#undef FINITE
#undef ITEM
#undef NON_NEGATIVE
    return n;
}

void controller_init(ControllerModel *m, const ControllerParams *p)
{
    int clamp = p->anti_windup == CONTROLLER_ANTI_WINDUP_CLAMP;
    *m = (ControllerModel){.p = *p};
    m->u_max[0] = clamp ? p->torque_limit_outer : INFINITY;
    m->u_max[1] = clamp ? p->torque_limit_inner : INFINITY;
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

/* One axis' gains, per axis [outer, inner]. */
typedef struct {
    double kp_pos, ki_pos, kp_rate, ki_rate, prefilter_hz;
} Gains;

static Gains gains(const ControllerParams *p, int k)
{
    return k == 0 ? (Gains){p->Kp_pos_outer, p->Ki_pos_outer, p->Kp_rate_outer, p->Ki_rate_outer,
                            p->prefilter_hz_outer}
                  : (Gains){p->Kp_pos_inner, p->Ki_pos_inner, p->Kp_rate_inner, p->Ki_rate_inner,
                            p->prefilter_hz_inner};
}

/* One sample of axis k (model.py ControllerModel._axis); out = torque, rate_cmd, r_f. */
static void axis_step(ControllerModel *m, int k, double h, double r, double angle, double gyro, double rate_ref,
                      double torque_in, double out[3])
{
    ControllerAxis *ax = &m->axis[k];
    const Gains g = gains(&m->p, k);
    double a, rf, e_pos, x_pos, rate_cmd, e_rate, x_rate, torque;
    int saturated;
    if (m->p.mode == CONTROLLER_MODE_TORQUE) {
        out[0] = torque_in;
        out[1] = 0.0;
        out[2] = r;
        return;
    }
    if (!ax->started) { /* the pre-filter starts at the measured angle */
        ax->rf = angle;
        ax->started = 1;
    }
    a = g.prefilter_hz > 0.0 ? exp(-2.0 * PI * g.prefilter_hz * h) : 0.0;
    rf = a * ax->rf + (1.0 - a) * r;
    if (m->p.mode == CONTROLLER_MODE_CASCADE_PI) {
        int unused;
        e_pos = rf - angle;
        x_pos = ax->x_pos;
        rate_cmd = pi_step(&x_pos, ax->e_pos, e_pos, g.kp_pos, g.ki_pos, h, INFINITY, &unused) + rate_ref;
    } else {
        e_pos = 0.0;
        x_pos = 0.0;
        rate_cmd = rate_ref;
    }
    e_rate = rate_cmd - gyro;
    x_rate = ax->x_rate;
    torque = pi_step(&x_rate, ax->e_rate, e_rate, g.kp_rate, g.ki_rate, h, m->u_max[k], &saturated);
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

static void write_outputs(double *y, const double outer[3], const double inner[3])
{
    y[CONTROLLER_Y_TORQUE_CMD_OUTER] = outer[0];
    y[CONTROLLER_Y_TORQUE_CMD_INNER] = inner[0];
    y[CONTROLLER_Y_RATE_CMD_OUTER] = outer[1];
    y[CONTROLLER_Y_RATE_CMD_INNER] = inner[1];
    y[CONTROLLER_Y_ETA_REF_FILTERED] = outer[2];
    y[CONTROLLER_Y_EPS_REF_FILTERED] = inner[2];
}

void controller_step(ControllerModel *m, double t, double h, const double *u, double *y)
{
    double outer[3], inner[3];
    (void)t;
    axis_step(m, 0, h, u[CONTROLLER_U_ETA_REF], u[CONTROLLER_U_ETA], u[CONTROLLER_U_GYRO_OUTER],
              u[CONTROLLER_U_RATE_REF_OUTER], u[CONTROLLER_U_TORQUE_IN_OUTER], outer);
    axis_step(m, 1, h, u[CONTROLLER_U_EPS_REF], u[CONTROLLER_U_EPS], u[CONTROLLER_U_GYRO_INNER],
              u[CONTROLLER_U_RATE_REF_INNER], u[CONTROLLER_U_TORQUE_IN_INNER], inner);
    write_outputs(y, outer, inner);
}

void controller_observe(ControllerModel *m, double t, const double *u, double *y)
{
    const double ref[2] = {u[CONTROLLER_U_ETA_REF], u[CONTROLLER_U_EPS_REF]};
    const double angle[2] = {u[CONTROLLER_U_ETA], u[CONTROLLER_U_EPS]};
    const double gyro[2] = {u[CONTROLLER_U_GYRO_OUTER], u[CONTROLLER_U_GYRO_INNER]};
    const double rate_ref[2] = {u[CONTROLLER_U_RATE_REF_OUTER], u[CONTROLLER_U_RATE_REF_INNER]};
    const double torque_in[2] = {u[CONTROLLER_U_TORQUE_IN_OUTER], u[CONTROLLER_U_TORQUE_IN_INNER]};
    double out[2][3];
    int k;
    (void)t;
    for (k = 0; k < 2; k++) {
        if (m->p.mode == CONTROLLER_MODE_TORQUE) {
            out[k][0] = torque_in[k];
            out[k][1] = 0.0;
            out[k][2] = ref[k];
        } else {
            double torque = gains(&m->p, k).kp_rate * (rate_ref[k] - gyro[k]);
            out[k][0] = py_max(-m->u_max[k], py_min(m->u_max[k], torque));
            out[k][1] = rate_ref[k];
            out[k][2] = angle[k];
        }
    }
    write_outputs(y, out[0], out[1]);
}
