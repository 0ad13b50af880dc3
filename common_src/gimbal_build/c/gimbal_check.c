/* Parameter problems as the Python blocks word them (gimbal_check.h). */
#include "gimbal_check.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/*
 * Python's repr(): the shortest digits that read back as x (the first
 * precision at which printf's correctly rounded %e round-trips), laid out
 * as Python lays them out: positional when the decimal point falls within
 * -4 < decpt <= 16 (with ".0" for an integral value), else d.ddde+XX.
 */
GcRepr gc_repr(double x)
{
    GcRepr r;
    char buf[40], digits[24];
    const char *sign = signbit(x) ? "-" : "";
    int precision, n = 0, decpt, i;
    char *e, *at = r.text;
    size_t room = sizeof r.text;

    if (isnan(x)) {
        snprintf(r.text, sizeof r.text, "nan");
        return r;
    }
    if (isinf(x)) {
        snprintf(r.text, sizeof r.text, "%sinf", sign);
        return r;
    }
    if (x == 0.0) {
        snprintf(r.text, sizeof r.text, "%s0.0", sign);
        return r;
    }
    for (precision = 1; precision < 17; precision++) {
        snprintf(buf, sizeof buf, "%.*e", precision - 1, x);
        if (strtod(buf, NULL) == x) {
            break;
        }
    }
    snprintf(buf, sizeof buf, "%.*e", precision - 1, fabs(x));
    for (e = buf; *e != 'e'; e++) {
        if (*e != '.') {
            digits[n++] = *e;
        }
    }
    while (n > 1 && digits[n - 1] == '0') {
        n--;
    }
    digits[n] = '\0';
    decpt = atoi(e + 1) + 1; /* x = 0.d1d2... * 10^decpt */
    if (decpt <= -4 || decpt > 16) {
        snprintf(r.text, sizeof r.text, "%s%c%s%se%c%02d", sign, digits[0], n > 1 ? "." : "", digits + 1,
                 decpt - 1 < 0 ? '-' : '+', abs(decpt - 1));
        return r;
    }
    i = snprintf(at, room, "%s", sign);
    at += i;
    room -= (size_t)i;
    if (decpt <= 0) {
        snprintf(at, room, "0.%.*s%s", -decpt, "0000", digits);
    } else if (decpt < n) {
        snprintf(at, room, "%.*s.%s", decpt, digits, digits + decpt);
    } else {
        snprintf(at, room, "%s%.*s.0", digits, decpt - n, "0000000000000000");
    }
    return r;
}

int gc_problem(char *why, size_t size, const char *name, const char *format, ...)
{
    size_t used = strlen(why);
    va_list args;
    if (used + 1 >= size) {
        return 1;
    }
    used += (size_t)snprintf(why + used, size - used, "%s%s: ", used > 0 ? "; " : "", name);
    if (used + 1 < size) {
        va_start(args, format);
        vsnprintf(why + used, size - used, format, args);
        va_end(args);
    }
    return 1;
}

int gc_finite(char *why, size_t size, const char *name, double x, const char *message)
{
    return isfinite(x) ? 0 : gc_problem(why, size, name, "%s, got %s", message, gc_repr(x).text);
}

int gc_positive(char *why, size_t size, const char *name, double x)
{
    return !isfinite(x) || x > 0.0 ? 0 : gc_problem(why, size, name, "must be > 0, got %s", gc_repr(x).text);
}

int gc_non_negative(char *why, size_t size, const char *name, double x)
{
    return !isfinite(x) || x >= 0.0 ? 0 : gc_problem(why, size, name, "must be >= 0, got %s", gc_repr(x).text);
}

int gc_at_most(char *why, size_t size, const char *name, double x, double high)
{
    return !isfinite(x) || x <= high ? 0
                                     : gc_problem(why, size, name, "must be <= %s, got %s", gc_repr(high).text,
                                                  gc_repr(x).text);
}

int gc_item(char *why, size_t size, const char *name, int value, int count, const char *listing)
{
    return value >= 0 && value < count ? 0 : gc_problem(why, size, name, "must be one of %s, got %d", listing, value);
}
