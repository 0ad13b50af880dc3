/* GfProbe (probe_model.h): y = gain u + offset (+ 1 on the ramp) at once; the label's
   length and the count of lazy computations when read. */
#include "probe_model.h"

#include <math.h>
#include <string.h>

#include "gimbal_check.h"

int probe_check(const ProbeParams *p, char *why, size_t size)
{
    int n = 0;
    why[0] = '\0';
    if (!isfinite(p->gain)) {
        n += gc_problem(why, size, "gain", "must be finite, got %s", gc_repr(p->gain).text);
    }
    if (p->offset < 0) {
        n += gc_problem(why, size, "offset", "must be >= 0, got %d", p->offset);
    }
    if (strcmp(p->label, "bad") == 0) {
        n += gc_problem(why, size, "label", "must not be 'bad'");
    }
    if (p->shape < 0 || p->shape >= PROBE_SHAPE_COUNT) {
        n += gc_problem(why, size, "shape", "must be one of %s, got %d", PROBE_SHAPE_LISTING, p->shape);
    }
    if (strlen(p->tag) > PROBE_TAG_MAX_LENGTH) {
        n += gc_problem(why, size, "tag", "longer than %d bytes", PROBE_TAG_MAX_LENGTH);
    }
    return n;
}

void probe_init(ProbeModel *m, const ProbeParams *p)
{
    *m = (ProbeModel){.p = *p};
}

static double eager(const ProbeModel *m)
{
    return m->p.gain * m->u + m->p.offset + (m->p.shape == PROBE_SHAPE_RAMP ? 1.0 : 0.0);
}

void probe_lazy_outputs(ProbeModel *m, double *y)
{
    m->lazy_calls += 1.0;
    y[PROBE_Y_N_LABEL] = (double)strlen(m->p.label);
    y[PROBE_Y_LAZY_CALLS] = m->lazy_calls;
}

void probe_advance(ProbeModel *m, double t, double h, const double *u, double *y)
{
    (void)t;
    (void)h;
    m->u = u[PROBE_U_U];
    y[PROBE_Y_Y] = eager(m);
}

void probe_step(ProbeModel *m, double t, double h, const double *u, double *y)
{
    probe_advance(m, t, h, u, y);
    probe_lazy_outputs(m, y);
}

void probe_observe(ProbeModel *m, double t, const double *u, double *y)
{
    (void)t;
    m->u = u[PROBE_U_U];
    y[PROBE_Y_Y] = eager(m);
    y[PROBE_Y_N_LABEL] = (double)strlen(m->p.label);
    y[PROBE_Y_LAZY_CALLS] = m->lazy_calls;
}
