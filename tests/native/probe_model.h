/* GfProbe, the generic FMI layer's test block (tests/test_native_layer.py): a
   parameter of every kind, one input, an eager output and two lazy ones. */
#ifndef PROBE_MODEL_H
#define PROBE_MODEL_H

#include <stddef.h>

#include "probe_params.h"

typedef struct {
    ProbeParams p;
    double u;            /* the held input */
    double lazy_calls;   /* how often probe_lazy_outputs ran */
} ProbeModel;

int probe_check(const ProbeParams *p, char *why, size_t size);
void probe_init(ProbeModel *m, const ProbeParams *p);
void probe_observe(ProbeModel *m, double t, const double *u, double *y);
void probe_step(ProbeModel *m, double t, double h, const double *u, double *y);
void probe_advance(ProbeModel *m, double t, double h, const double *u, double *y);
void probe_lazy_outputs(ProbeModel *m, double *y);

#endif
