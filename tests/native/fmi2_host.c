/* fmi2_host: a small FMI 2.0 co-simulation host for Windows, run under wine by
 * tests/test_win64.py to load a native FMU's win64 DLL and step it.
 *
 *   fmi2_host DLL GUID IN_VRS OUT_VRS < steps
 *
 * IN_VRS and OUT_VRS are comma-separated value references of Real variables
 * ("" for none). The host loads DLL, instantiates it as a co-simulation slave
 * with GUID, sets up an experiment from time 0 and passes the initialisation
 * mode. Each line of standard input is one step, "t h u1 u2 ...": the inputs
 * are set, fmi2DoStep(t, h) is called and the outputs are printed on one line.
 * Numbers in and out are C99 hexadecimal floats (Python's float.hex and
 * float.fromhex), so no digit is lost either way. Exit status 0, or 1 with
 * the failing call on stderr. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <windows.h>

#include "fmi2Functions.h"

#define MAX_VARS 256
#define MAX_LINE 65536

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    fprintf(stderr, "%s [%s, status %d] %s\n", name, category, (int)status, message);
}

static int fail(const char *what) {
    fprintf(stderr, "fmi2_host: %s\n", what);
    return 1;
}

/* Parse "1,2,3" into vrs; returns the count, or -1 when there are too many. */
static int parse_vrs(const char *text, fmi2ValueReference *vrs) {
    int n = 0;
    const char *p = text;
    while (*p) {
        char *end;
        unsigned long vr = strtoul(p, &end, 10);
        if (end == p || n == MAX_VARS) return -1;
        vrs[n++] = (fmi2ValueReference)vr;
        p = (*end == ',') ? end + 1 : end;
    }
    return n;
}

#define LOAD(type, name)                                                 \
    type *name = (type *)(void (*)(void))GetProcAddress(dll, #name);     \
    if (name == NULL) return fail("the DLL does not export " #name)

int main(int argc, char **argv) {
    if (argc != 5) return fail("usage: fmi2_host DLL GUID IN_VRS OUT_VRS < steps");
    static fmi2ValueReference in_vrs[MAX_VARS], out_vrs[MAX_VARS];
    static fmi2Real u[MAX_VARS], y[MAX_VARS];
    static char line[MAX_LINE];
    int n_in = parse_vrs(argv[3], in_vrs), n_out = parse_vrs(argv[4], out_vrs);
    if (n_in < 0 || n_out < 0) return fail("bad value reference list");

    HMODULE dll = LoadLibraryA(argv[1]);
    if (dll == NULL) return fail("LoadLibrary failed");
    LOAD(fmi2InstantiateTYPE, fmi2Instantiate);
    LOAD(fmi2SetupExperimentTYPE, fmi2SetupExperiment);
    LOAD(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode);
    LOAD(fmi2SetRealTYPE, fmi2SetReal);
    LOAD(fmi2GetRealTYPE, fmi2GetReal);
    LOAD(fmi2DoStepTYPE, fmi2DoStep);
    LOAD(fmi2TerminateTYPE, fmi2Terminate);
    LOAD(fmi2FreeInstanceTYPE, fmi2FreeInstance);

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("win64", fmi2CoSimulation, argv[2], "", &callbacks, fmi2False, fmi2False);
    if (c == NULL) return fail("fmi2Instantiate failed");
    if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning)
        return fail("fmi2SetupExperiment failed");
    if (fmi2EnterInitializationMode(c) > fmi2Warning) return fail("fmi2EnterInitializationMode failed");
    if (fmi2ExitInitializationMode(c) > fmi2Warning) return fail("fmi2ExitInitializationMode failed");

    while (fgets(line, sizeof line, stdin) != NULL) {
        char *p = line, *end;
        double t = strtod(p, &end), h;
        if (end == p) continue; /* a blank line */
        p = end;
        h = strtod(p, &end);
        if (end == p) return fail("a step line without h");
        for (int i = 0; i < n_in; i++) {
            p = end;
            u[i] = strtod(p, &end);
            if (end == p) return fail("a step line with too few inputs");
        }
        if (n_in > 0 && fmi2SetReal(c, in_vrs, (size_t)n_in, u) > fmi2Warning) return fail("fmi2SetReal failed");
        if (fmi2DoStep(c, t, h, fmi2True) > fmi2Warning) return fail("fmi2DoStep failed");
        if (n_out > 0 && fmi2GetReal(c, out_vrs, (size_t)n_out, y) > fmi2Warning) return fail("fmi2GetReal failed");
        for (int i = 0; i < n_out; i++) printf(i ? " %a" : "%a", y[i]);
        printf("\n");
    }
    if (fmi2Terminate(c) > fmi2Warning) return fail("fmi2Terminate failed");
    fmi2FreeInstance(c);
    return 0;
}
