/*
 * The Environment's C physics module with its internals exported, for
 * tests/test_native_environment.py: it includes the module's source, so the
 * static helpers (CPython's random, Python's number formatting and float()
 * grammar) are called as the module calls them.
 */
#include "environment_model.c"

size_t probe_params_size(void) { return sizeof(EnvironmentParams); }

size_t probe_model_size(void) { return sizeof(EnvironmentModel); }

void probe_default_params(EnvironmentParams *p) { environment_default_params(p); }

void probe_random_draws(unsigned long long seed, int n, double *out) { random_draws(seed, n, out); }

/* repr(x) (g6 = 0) or f"{x:.6g}" (g6 = 1) into buf; its length. */
int probe_format(double x, int g6, char *buf, size_t size)
{
    Problems pr = {buf, size, 0, 0};
    if (size > 0) buf[0] = '\0';
    if (g6)
        put_g6(&pr, x);
    else
        put_repr(&pr, x);
    return (int)pr.len;
}

/* target._number of the token s[0..n): 1 and *value if a finite number. */
int probe_number(const char *s, size_t n, double *value) { return py_number(s, n, value); }

/* n steps of h from t = 0, for timing the step without the cost of a ctypes call. */
double probe_run_steps(EnvironmentModel *m, int n, double h)
{
    double y[ENV_N_OUTPUTS], sum = 0.0;
    for (int k = 0; k < n; k++) {
        environment_step(m, k * h, h, NULL, y);
        sum += y[0];
    }
    return sum;
}
