/*
 * Parameter problems as the Python blocks word them, for a block's
 * <block>_check (docs/NATIVE.md): plain C, no FMI types.
 *
 * A check lists its problems in `why` as "name: message; name: message",
 * each message the one of the Python block's ParameterError, numbers
 * included: gc_repr writes a double as Python's repr() does, so
 * "must be > 0, got -1.0" reads the same from both.
 */
#ifndef GIMBAL_CHECK_H
#define GIMBAL_CHECK_H

#include <stddef.h>

/* Python's repr() of a double, e.g. "0.83", "1e-05", "1000000.0", "-inf", "nan". */
typedef struct {
    char text[48];
} GcRepr;

GcRepr gc_repr(double x);

/* Appends "name: <message formatted from format>" to `why` (size bytes, a
   C string), after "; " when `why` is not empty; text beyond `size` is cut.
   Returns 1, the number of problems added. */
int gc_problem(char *why, size_t size, const char *name, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

#endif
