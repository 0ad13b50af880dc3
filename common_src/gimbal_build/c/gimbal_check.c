/* Parameter problems as the Python blocks word them (gimbal_check.h). */
#include "gimbal_check.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------ numbers as Python prints them */

/* The k significant digits of ax > 0, correctly rounded (printf's %e), into d (>= 24
   bytes); returns the decimal exponent of the first. Only the digits are read, so the
   locale's decimal point does not matter. */
static int digits_of(double ax, int k, char *d)
{
    char buf[48];
    const char *c;
    int n = 0;
    snprintf(buf, sizeof buf, "%.*e", k - 1, ax);
    for (c = buf; *c != '\0' && *c != 'e'; c++) {
        if (*c >= '0' && *c <= '9') {
            d[n++] = *c;
        }
    }
    d[n] = '\0';
    return *c == 'e' ? atoi(c + 1) : 0;
}

/* m * 10^e10 reads back (strtod, correctly rounded) as ax. */
static int reads_back(unsigned long long m, int e10, double ax)
{
    char buf[48];
    snprintf(buf, sizeof buf, "%llue%d", m, e10);
    return strtod(buf, NULL) == ax;
}

/* The shortest digits that read back as ax > 0, the nearest of them (repr, David Gay's
   dtoa mode 0), without trailing zeros, into d (>= 24 bytes); returns decpt, where
   ax = 0.d * 10^decpt. For k digits the candidates are the nearest k-digit decimal and
   its two neighbours: at a power of two the rounding interval is lopsided, and the
   nearest may fall outside it while a neighbour is inside. */
static int shortest_digits(double ax, char *d)
{
    int k, c, n;
    for (k = 1; k <= 17; k++) {
        char dig[24];
        int e10 = digits_of(ax, k, dig) - (k - 1);
        unsigned long long m = strtoull(dig, NULL, 10);
        unsigned long long candidates[3] = {m, m - 1, m + 1};
        for (c = 0; c < 3; c++) {
            if (candidates[c] == 0 || !reads_back(candidates[c], e10, ax)) {
                continue;
            }
            n = snprintf(d, 24, "%llu", candidates[c]);
            k = n + e10;
            while (n > 1 && d[n - 1] == '0') {
                d[--n] = '\0';
            }
            return k;
        }
    }
    return 0; /* not reached: 17 digits always read back */
}

/* Digits d (no trailing zeros) with the decimal point at decpt, laid out as Python does:
   d.ddde+XX when decpt < -3 or decpt > fixed_max (repr: 16; 'g': the precision), else
   positional, with ".0" after an integer when add_dot_0 (repr). */
static GcRepr layout(int negative, const char *d, int decpt, int fixed_max, int add_dot_0)
{
    static const char ZEROS[] = "0000000000000000";
    GcRepr r;
    const char *sign = negative ? "-" : "";
    int n = (int)strlen(d);
    if (decpt < -3 || decpt > fixed_max) {
        snprintf(r.text, sizeof r.text, "%s%c%s%se%c%02d", sign, d[0], n > 1 ? "." : "", d + 1,
                 decpt - 1 < 0 ? '-' : '+', abs(decpt - 1));
    } else if (decpt <= 0) {
        snprintf(r.text, sizeof r.text, "%s0.%.*s%s", sign, -decpt, ZEROS, d);
    } else if (decpt >= n) {
        snprintf(r.text, sizeof r.text, "%s%s%.*s%s", sign, d, decpt - n, ZEROS, add_dot_0 ? ".0" : "");
    } else {
        snprintf(r.text, sizeof r.text, "%s%.*s.%s", sign, decpt, d, d + decpt);
    }
    return r;
}

/* nan, inf, -inf and the signed zeros as repr writes them; 0 for any other x. */
static int special(double x, const char *zero, GcRepr *r)
{
    if (isnan(x)) {
        snprintf(r->text, sizeof r->text, "nan");
    } else if (isinf(x)) {
        snprintf(r->text, sizeof r->text, "%sinf", x < 0 ? "-" : "");
    } else if (x == 0.0) {
        snprintf(r->text, sizeof r->text, "%s%s", signbit(x) ? "-" : "", zero);
    } else {
        return 0;
    }
    return 1;
}

GcRepr gc_repr(double x)
{
    GcRepr r;
    char d[24];
    int decpt;
    if (special(x, "0.0", &r)) {
        return r;
    }
    decpt = shortest_digits(fabs(x), d);
    return layout(x < 0, d, decpt, 16, 1);
}

GcRepr gc_format_g(double x, int precision)
{
    GcRepr r;
    char d[24];
    int decpt, n;
    precision = precision < 1 ? 1 : precision > 17 ? 17 : precision;
    if (special(x, "0", &r)) {
        return r;
    }
    decpt = digits_of(fabs(x), precision, d) + 1;
    n = (int)strlen(d);
    while (n > 1 && d[n - 1] == '0') {
        d[--n] = '\0';
    }
    return layout(x < 0, d, decpt, precision, 0);
}

/* ------------------------------------------------------------------ problems */

static void vappend(char *why, size_t size, const char *format, va_list args)
{
    size_t used;
    if (why == NULL || size == 0) {
        return;
    }
    used = strlen(why);
    if (used + 1 < size) {
        vsnprintf(why + used, size - used, format, args);
    }
}

static void append(char *why, size_t size, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vappend(why, size, format, args);
    va_end(args);
}

int gc_problem(char *why, size_t size, const char *name, const char *format, ...)
{
    va_list args;
    if (why == NULL || size == 0) {
        return 1;
    }
    append(why, size, "%s%s: ", why[0] != '\0' ? "; " : "", name);
    va_start(args, format);
    vappend(why, size, format, args);
    va_end(args);
    return 1;
}

void gc_append(char *why, size_t size, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vappend(why, size, format, args);
    va_end(args);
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
