/*
 * Python's float repr() in C (py_repr.h).
 *
 * The digits: for p = 1, 2, ... 17 the correctly rounded p-digit decimal
 * (printf's %.*e), the first that strtod reads back as x; when it does not,
 * the next p-digit decimal up may still (x a power of two, whose rounding
 * interval is narrower below), and it is then the nearest that does. This
 * is the shortest round-trip string of Python's repr (David Gay's mode 0).
 * The layout is CPython's: positional for decimal exponents -4 to 15, else
 * scientific with a signed exponent of at least two digits.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "py_repr.h"

/* Shortest digits of x (> 0, finite) into d, without trailing zeros; returns
 * the decimal exponent of the first digit. */
static int shortest_digits(double x, char d[24])
{
    char text[40];
    int p;
    for (p = 1; p <= 17; p++) {
        unsigned long long mantissa = 0, candidate;
        int exponent, delta;
        const char *c;
        snprintf(text, sizeof text, "%.*e", p - 1, x);
        for (c = text; *c != 'e'; c++) {
            if (*c >= '0' && *c <= '9') {  /* any locale's decimal point skipped */
                mantissa = 10 * mantissa + (unsigned long long)(*c - '0');
            }
        }
        exponent = atoi(c + 1);
        for (delta = 0; delta <= 1; delta++) {
            char back[40];
            int n;
            candidate = mantissa + (unsigned long long)delta;
            snprintf(back, sizeof back, "%llue%d", candidate, exponent - (p - 1));
            if (strtod(back, NULL) != x) {
                continue;
            }
            n = snprintf(d, 24, "%llu", candidate);
            exponent += n - p;  /* 99..9 + 1 gained a digit */
            while (n > 1 && d[n - 1] == '0') {
                d[--n] = '\0';
            }
            return exponent;
        }
    }
    /* 17 significant digits always read back; not reached */
    snprintf(text, sizeof text, "%.16e", x);
    d[0] = text[0];
    memcpy(d + 1, text + 2, 16);
    d[17] = '\0';
    return atoi(strchr(text, 'e') + 1);
}

size_t py_repr_double(double x, char *buf, size_t size)
{
    char digits[24], out[48], *o = out;
    const char *sign = signbit(x) ? "-" : "";
    int exponent, n, i;
    if (isnan(x)) {
        return (size_t)snprintf(buf, size, "nan");
    }
    if (isinf(x)) {
        return (size_t)snprintf(buf, size, "%sinf", sign);
    }
    if (x == 0.0) {
        return (size_t)snprintf(buf, size, "%s0.0", sign);
    }
    exponent = shortest_digits(fabs(x), digits);
    n = (int)strlen(digits);
    if (exponent < -4 || exponent >= 16) {          /* d.ddde+XX */
        *o++ = digits[0];
        if (n > 1) {
            *o++ = '.';
            for (i = 1; i < n; i++) {
                *o++ = digits[i];
            }
        }
        o += snprintf(o, 8, "e%c%02d", exponent < 0 ? '-' : '+', abs(exponent));
    } else if (exponent < 0) {                      /* 0.000ddd */
        *o++ = '0';
        *o++ = '.';
        for (i = 0; i < -exponent - 1; i++) {
            *o++ = '0';
        }
        for (i = 0; i < n; i++) {
            *o++ = digits[i];
        }
    } else {                                        /* ddd00.0, ddd.ddd */
        for (i = 0; i <= exponent; i++) {
            *o++ = i < n ? digits[i] : '0';
        }
        *o++ = '.';
        if (exponent + 1 < n) {
            for (i = exponent + 1; i < n; i++) {
                *o++ = digits[i];
            }
        } else {
            *o++ = '0';
        }
    }
    *o = '\0';
    return (size_t)snprintf(buf, size, "%s%s", sign, out);
}
