/* Test access to the C actuators' structs (tests/test_native_actuators.py): their sizes,
   and the state as model.py's per-axis [i, xi, V, zb, zm], outer then inner. */
#include "actuators_model.h"

size_t probe_params_size(void) { return sizeof(ActuatorsParams); }

size_t probe_model_size(void) { return sizeof(ActuatorsModel); }

void probe_set_state(ActuatorsModel *m, const double s[10])
{
    int k;
    for (k = 0; k < 2; k++) {
        m->x[k] = (ActuatorsState){s[5 * k], s[5 * k + 1], s[5 * k + 2], s[5 * k + 3], s[5 * k + 4]};
    }
}

void probe_get_state(const ActuatorsModel *m, double s[10])
{
    int k;
    for (k = 0; k < 2; k++) {
        const ActuatorsState *x = &m->x[k];
        s[5 * k] = x->i;
        s[5 * k + 1] = x->xi;
        s[5 * k + 2] = x->V;
        s[5 * k + 3] = x->zb;
        s[5 * k + 4] = x->zm;
    }
}
