/*
 * The step kernel: a span of base steps of the instances that step every base
 * step, taken in C (gimbal_cosim.master.step_kernel explains when and how).
 *
 * Per tick and instance it does what the Python loop does, in the same order:
 * copy the connected outputs into the input arrays (pull), fmi2Set* of every
 * input array (push), fmi2DoStep(t_k, h), fmi2Get* of the outputs read after
 * every step, each Real of them checked finite; the events' modifiers in force
 * (an override or a bias of an input or an output) are applied where the
 * Python loop applies them. The arrays are the master's
 * own (ctypes arrays, by address), so the observers and the Python loop see
 * what the kernel wrote. Times are formed as gimbal_cosim.timebase forms
 * them: t_k = (start_ns + k * base_ns) * 1e-9, h = t_{k+1} - t_k (or the
 * instance's one fixed step).
 *
 * The plan's progress fields say where the kernel is (for a message about a
 * call that never returns) and, on a failure, which call failed: the kernel
 * stops there and the master raises the error the Python loop raises.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

typedef int (*gk_set_fn)(void *c, const unsigned int vr[], size_t n, const void *values);
typedef int (*gk_get_fn)(void *c, const unsigned int vr[], size_t n, void *values);
typedef int (*gk_step_fn)(void *c, double t, double h, int no_set_prior_state);

/* A modifier of one value: an override or a bias (gimbal_cosim.master.manipulators.ACTIONS). */
typedef struct {
    void *dst;           /* the value given (an input) or seen (an output) */
    const void *base;    /* its unmanipulated value */
    int64_t bias;        /* 0: dst = value; 1: dst = base + value */
    int64_t is_real;     /* double, else a 32-bit fmi2Integer or fmi2Boolean */
    double real_value;
    int64_t int_value;
} gk_mod;

/* One fmi2Set* or fmi2Get* call: function, value references, count, values;
   for outputs with modifiers, where their unmanipulated values are kept. */
typedef struct {
    void *fn;
    void *vr;
    int64_t n;
    void *values;
    int64_t check_finite;   /* a Real output port: every value must be finite */
    void *raw;
    int64_t elem_size;
    gk_mod *mods;
    int64_t n_mods;
} gk_port;

/* One connection: copy `size` bytes from an output array's element to an input array's. */
typedef struct {
    void *dst;
    void *src;
    int64_t size;
} gk_copy;

typedef struct {
    void *component;
    void *step;
    gk_copy *copies;
    int64_t n_copies;
    gk_mod *in_mods;
    int64_t n_in_mods;
    gk_port *sets;
    int64_t n_sets;
    gk_port *gets;
    int64_t n_gets;
    double fixed_h;
    int64_t has_fixed_h;
} gk_member;

enum { GK_SET = 0, GK_STEP = 1, GK_GET = 2, GK_NON_FINITE = 3 };

/* The recorder's samples taken in a span: at every tick that is a multiple of
   `every`, once the tick's step is complete, the outputs only observers need
   read from their FMUs (`reads`, each with its component; Reals checked
   finite), then the `n` values at `sources` (all doubles) into row `count` of
   `values`, and the tick into `ticks`. The master bounds a span so that
   `count` stays below `capacity`, and empties it after. A read that fails
   stops the span before that sample (`stopped`): the master takes it again in
   Python, where it fails as it does without the kernel. */
typedef struct {
    int64_t every;
    int64_t n;
    const double **sources;
    double *values;
    int64_t *ticks;
    int64_t capacity;
    int64_t count;
    void **read_components;
    gk_port *reads;
    int64_t n_reads;
    int64_t stopped;
} gk_sampler;

typedef struct {
    int64_t start_ns;
    int64_t base_ns;
    gk_member *members;
    int64_t n_members;
    int64_t jacobi;
    /* where the kernel is, and on a failure what failed */
    volatile int64_t tick;
    volatile int64_t member;
    volatile int64_t call;
    int64_t port;
    int64_t status;
    gk_sampler *sampler;   /* NULL: the observers sample in Python */
} gk_plan;

static double time_of(const gk_plan *p, int64_t k)
{
    return (double)(p->start_ns + k * p->base_ns) * 1e-9;
}

static void modify(const gk_mod *mods, int64_t n)
{
    for (int64_t j = 0; j < n; ++j) {
        const gk_mod *d = &mods[j];
        if (d->is_real) {
            double v = d->real_value;
            if (d->bias)
                v = *(const double *)d->base + v;
            *(double *)d->dst = v;
        } else {
            /* as a ctypes c_int takes a Python int: modulo 2^32 */
            uint32_t v = (uint32_t)d->int_value;
            if (d->bias)
                v = (uint32_t)*(const int32_t *)d->base + v;
            memcpy(d->dst, &v, sizeof v);
        }
    }
}

static void pull(const gk_member *m)
{
    for (int64_t j = 0; j < m->n_copies; ++j)
        memcpy(m->copies[j].dst, m->copies[j].src, (size_t)m->copies[j].size);
    modify(m->in_mods, m->n_in_mods);
}

static int push(gk_plan *p, const gk_member *m)
{
    p->call = GK_SET;
    for (int64_t j = 0; j < m->n_sets; ++j) {
        const gk_port *s = &m->sets[j];
        int status = ((gk_set_fn)s->fn)(m->component, s->vr, (size_t)s->n, s->values);
        if (status > 1) {
            p->port = j;
            p->status = status;
            return -1;
        }
    }
    return 0;
}

static int step(gk_plan *p, const gk_member *m, double t, double t1)
{
    double h = m->has_fixed_h ? m->fixed_h : t1 - t;
    p->call = GK_STEP;
    int status = ((gk_step_fn)m->step)(m->component, t, h, 1);
    if (status > 1) {
        p->status = status;
        return -1;
    }
    return 0;
}

static int read_outputs(gk_plan *p, const gk_member *m)
{
    p->call = GK_GET;
    for (int64_t j = 0; j < m->n_gets; ++j) {
        const gk_port *g = &m->gets[j];
        int status = ((gk_get_fn)g->fn)(m->component, g->vr, (size_t)g->n, g->values);
        if (status > 1) {
            p->port = j;
            p->status = status;
            return -1;
        }
        if (g->n_mods) {
            memcpy(g->raw, g->values, (size_t)(g->n * g->elem_size));
            modify(g->mods, g->n_mods);
        }
        if (g->check_finite) {
            const double *v = (const double *)g->values;
            for (int64_t i = 0; i < g->n; ++i) {
                if (!isfinite(v[i])) {
                    p->call = GK_NON_FINITE;
                    p->port = j;
                    return -1;
                }
            }
        }
    }
    return 0;
}

/* The sample at `tick`, if one is due; -1 if a read failed (`stopped`). */
static int sample(gk_sampler *s, int64_t tick)
{
    if (tick % s->every || s->count >= s->capacity)
        return 0;
    for (int64_t j = 0; j < s->n_reads; ++j) {
        const gk_port *r = &s->reads[j];
        if (((gk_get_fn)r->fn)(s->read_components[j], r->vr, (size_t)r->n, r->values) > 1) {
            s->stopped = 1;
            return -1;
        }
        if (r->check_finite) {
            const double *v = (const double *)r->values;
            for (int64_t i = 0; i < r->n; ++i) {
                if (!isfinite(v[i])) {
                    s->stopped = 1;
                    return -1;
                }
            }
        }
    }
    double *row = s->values + s->count * s->n;
    for (int64_t j = 0; j < s->n; ++j)
        row[j] = *s->sources[j];
    s->ticks[s->count++] = tick;
    return 0;
}

/* Ticks k0 .. k1-1; returns the number completed (k1 - k0 unless a call failed). */
static int64_t run_span(gk_plan *p, int64_t k0, int64_t k1)
{
    for (int64_t k = k0; k < k1; ++k) {
        /* the step to k is complete: the recorder's sample at k */
        if (k > k0 && p->sampler && sample(p->sampler, k))
            return k - k0;
        double t = time_of(p, k), t1 = time_of(p, k + 1);
        p->tick = k;
        if (p->jacobi) {
            for (int64_t i = 0; i < p->n_members; ++i)
                pull(&p->members[i]);
            for (int64_t i = 0; i < p->n_members; ++i) {
                p->member = i;
                if (push(p, &p->members[i]) || step(p, &p->members[i], t, t1))
                    return k - k0;
            }
            for (int64_t i = 0; i < p->n_members; ++i) {
                p->member = i;
                if (read_outputs(p, &p->members[i]))
                    return k - k0;
            }
        } else {
            for (int64_t i = 0; i < p->n_members; ++i) {
                const gk_member *m = &p->members[i];
                p->member = i;
                pull(m);
                if (push(p, m) || step(p, m, t, t1) || read_outputs(p, m))
                    return k - k0;
            }
        }
    }
    p->member = -1;
    if (p->sampler)
        sample(p->sampler, k1);
    return k1 - k0;
}

static PyObject *py_run_span(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "run_span(plan_address, k0, k1)");
        return NULL;
    }
    void *plan = PyLong_AsVoidPtr(args[0]);
    long long k0 = PyLong_AsLongLong(args[1]);
    long long k1 = PyLong_AsLongLong(args[2]);
    if (PyErr_Occurred())
        return NULL;
    int64_t done;
    /* The FMUs' calls run without the GIL held here, as ctypes calls them: a
       pythonfmu FMU takes it itself, and its log callback (ctypes) too. */
    Py_BEGIN_ALLOW_THREADS
    done = run_span((gk_plan *)plan, (int64_t)k0, (int64_t)k1);
    Py_END_ALLOW_THREADS
    return PyLong_FromLongLong((long long)done);
}

static PyMethodDef methods[] = {
    {"run_span", (PyCFunction)(void (*)(void))py_run_span, METH_FASTCALL,
     "run_span(plan_address, k0, k1) -> ticks completed: the plan's instances from tick k0 to k1."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_step_kernel",
    "The master's step kernel in C (gimbal_cosim.master.step_kernel).", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__step_kernel(void)
{
    PyObject *m = PyModule_Create(&module);
    if (m == NULL)
        return NULL;
    PyObject *all = Py_BuildValue("[s]", "run_span");
    if (all == NULL || PyModule_AddObject(m, "__all__", all) < 0) {
        Py_XDECREF(all);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
