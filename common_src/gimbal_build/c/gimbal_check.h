/*
 * Parameter problems as the Python blocks word them, for a block's
 * <block>_check (docs/NATIVE.md): plain C, no FMI types.
 *
 * A check lists its problems in `why` as "name: message; name: message",
 * each message the one of the Python block's ParameterError, numbers
 * included: gc_repr writes a double as Python's repr() does, so
 * "must be > 0, got -1.0" reads the same from both.
 *
 * Every function here takes `why` of `size` bytes, a C string, and cuts
 * what does not fit, so that a smaller buffer holds the first bytes of
 * the same text; `why` NULL (or `size` 0) only counts.
 */
#ifndef GIMBAL_CHECK_H
#define GIMBAL_CHECK_H

#include <stddef.h>

/* A number as Python prints it. */
typedef struct {
    char text[48];
} GcRepr;

/* Python's repr() of a double, e.g. "0.83", "1e-05", "1000000.0", "-inf", "nan". */
GcRepr gc_repr(double x);

/* Python's f"{x:.<precision>g}" of a finite double (1 <= precision <= 17), e.g. "5000", "-1500.5", "1.23457e+06". */
GcRepr gc_format_g(double x, int precision);

/* Appends "name: <message formatted from format>" to `why`, after "; " when
   `why` is not empty. Returns 1, the number of problems added. */
int gc_problem(char *why, size_t size, const char *name, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Appends more text, formatted from format, to the last problem (a message built in pieces). */
void gc_append(char *why, size_t size, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* The checks every block makes, each adding the Python block's message when the
   value fails and returning the number of problems added (0 or 1). A non-finite
   value passes gc_positive, gc_non_negative and gc_at_most: gc_finite reported it,
   as merge does before validate's ranges. */
int gc_finite(char *why, size_t size, const char *name, double x, const char *message); /* "<message>, got nan" */
int gc_positive(char *why, size_t size, const char *name, double x);                    /* "must be > 0, got ..." */
int gc_non_negative(char *why, size_t size, const char *name, double x);                /* "must be >= 0, got ..." */
int gc_at_most(char *why, size_t size, const char *name, double x, double high);        /* "must be <= high, got ..." */
/* An Enumeration's value: "must be one of <listing>, got <value>" unless 0 <= value < count. */
int gc_item(char *why, size_t size, const char *name, int value, int count, const char *listing);

#endif
