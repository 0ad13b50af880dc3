/*
 * The Environment's C physics module with its internals exported, for
 * tests/test_native_environment.py: it includes the module's source, so the
 * static helpers (CPython's random, Python's float() grammar) are called as
 * the module calls them.
 */
#include "environment_model.c"

size_t probe_params_size(void) { return sizeof(EnvironmentParams); }

size_t probe_model_size(void) { return sizeof(EnvironmentModel); }

void probe_default_params(EnvironmentParams *p) { environment_default_params(p); }

void probe_random_draws(unsigned long long seed, int n, double *out) { random_draws(seed, n, out); }

/* target._number of the token s[0..n): 1 and *value if a finite number. */
int probe_number(const char *s, size_t n, double *value) { return py_number(s, n, value); }
