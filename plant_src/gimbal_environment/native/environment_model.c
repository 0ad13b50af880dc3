/*
 * The Environment block's physics (environment_model.h): ship motion and the
 * target's flight, operation by operation as gimbal_environment's Python.
 * Each function names the Python function it reproduces.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "environment_model.h"

/* math.pi, and math.radians's factor (CPython: x * (pi / 180.0)) */
#define ENV_PI 3.14159265358979323846
static const double DEG_TO_RAD = ENV_PI / 180.0;

#define ENV_STR_(x) #x
#define ENV_STR(x) ENV_STR_(x)

/* ------------------------------------------------------------ problems */

/* The "name: message; name: message" text of environment_check; buf NULL counts only. */
typedef struct {
    char *buf;
    size_t size;
    size_t len;
    int count;
} Problems;

static void put(Problems *pr, const char *s, size_t n)
{
    if (pr == NULL || pr->buf == NULL || pr->size == 0) return;
    size_t room = pr->size - 1 - pr->len;
    if (n > room) n = room;
    memcpy(pr->buf + pr->len, s, n);
    pr->len += n;
    pr->buf[pr->len] = '\0';
}

static void put_text(Problems *pr, const char *s) { put(pr, s, strlen(s)); }

static void put_format(Problems *pr, const char *format, ...)
{
    char tmp[128];
    va_list args;
    va_start(args, format);
    int n = vsnprintf(tmp, sizeof tmp, format, args);
    va_end(args);
    if (n > 0) put(pr, tmp, (size_t)n < sizeof tmp ? (size_t)n : sizeof tmp - 1);
}

/* A new problem of parameter `name`: the separator, then "name: ". */
static void begin(Problems *pr, const char *name)
{
    if (pr == NULL) return;
    if (pr->count++ > 0) put_text(pr, "; ");
    put_text(pr, name);
    put_text(pr, ": ");
}

/* Python's repr of an ASCII str: quotes, backslash escapes, \xhh for control characters. */
static void put_repr_text(Problems *pr, const char *s, size_t n)
{
    char quote = (memchr(s, '\'', n) != NULL && memchr(s, '"', n) == NULL) ? '"' : '\'';
    put(pr, &quote, 1);
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c == (unsigned char)quote || c == '\\') {
            char esc[2] = {'\\', (char)c};
            put(pr, esc, 2);
        } else if (c == '\t') {
            put_text(pr, "\\t");
        } else if (c == '\n') {
            put_text(pr, "\\n");
        } else if (c == '\r') {
            put_text(pr, "\\r");
        } else if (c < 0x20 || c == 0x7f) {
            put_format(pr, "\\x%02x", c);
        } else {
            put(pr, (const char *)&s[i], 1);
        }
    }
    put(pr, &quote, 1);
}

/* --------------------------------------------------- numbers as Python prints them */

/* The k significant digits of ax > 0 (correctly rounded by printf) into d; the decimal
 * exponent of the first. Only digits are read, so the locale's decimal point does not matter. */
static int digits_of(double ax, int k, char *d)
{
    char buf[48];
    const char *c;
    int n = 0;
    snprintf(buf, sizeof buf, "%.*e", k - 1, ax);
    for (c = buf; *c && *c != 'e'; c++)
        if (*c >= '0' && *c <= '9') d[n++] = *c;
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

/* The shortest digits that read back as ax > 0, the nearest of them (Python's repr, dtoa
 * mode 0), without trailing zeros, into d (>= 24 bytes); returns decpt: ax = 0.d * 10^decpt.
 * For k digits the candidates are the nearest k-digit decimal and its two neighbours (one of
 * these is in the rounding interval if any k-digit decimal is). */
static int shortest_digits(double ax, char *d)
{
    for (int k = 1; k <= 17; k++) {
        char dig[24];
        int e10 = digits_of(ax, k, dig) - (k - 1);
        unsigned long long m = strtoull(dig, NULL, 10);
        unsigned long long candidates[3] = {m, m - 1, m + 1};
        for (int c = 0; c < 3; c++) {
            if (candidates[c] == 0 || !reads_back(candidates[c], e10, ax)) continue;
            int n = snprintf(d, 24, "%llu", candidates[c]);
            int decpt = n + e10;
            while (n > 1 && d[n - 1] == '0') d[--n] = '\0';
            return decpt;
        }
    }
    return 0; /* not reached: 17 digits always read back */
}

/* Digits d (no trailing zeros) with decimal point position decpt, laid out as Python does:
 * scientific when decpt < -3 or decpt > fixed_max (repr: 16; '.6g': 6), else fixed, with
 * ".0" after an integer when add_dot_0 (repr). */
static void put_digits(Problems *pr, int negative, const char *d, int decpt, int fixed_max, int add_dot_0)
{
    int n = (int)strlen(d);
    if (negative) put_text(pr, "-");
    if (decpt < -3 || decpt > fixed_max) {
        put(pr, d, 1);
        if (n > 1) {
            put_text(pr, ".");
            put(pr, d + 1, (size_t)(n - 1));
        }
        int e = decpt - 1;
        put_format(pr, "e%c%02d", e < 0 ? '-' : '+', e < 0 ? -e : e);
    } else if (decpt <= 0) {
        put_text(pr, "0.");
        for (int i = 0; i < -decpt; i++) put_text(pr, "0");
        put(pr, d, (size_t)n);
    } else if (decpt >= n) {
        put(pr, d, (size_t)n);
        for (int i = n; i < decpt; i++) put_text(pr, "0");
        if (add_dot_0) put_text(pr, ".0");
    } else {
        put(pr, d, (size_t)decpt);
        put_text(pr, ".");
        put(pr, d + decpt, (size_t)(n - decpt));
    }
}

/* repr(x) of a Python float. */
static void put_repr(Problems *pr, double x)
{
    if (isnan(x)) {
        put_text(pr, "nan");
    } else if (isinf(x)) {
        put_text(pr, x < 0 ? "-inf" : "inf");
    } else if (x == 0.0) {
        put_text(pr, signbit(x) ? "-0.0" : "0.0");
    } else {
        char d[24];
        int decpt = shortest_digits(fabs(x), d);
        put_digits(pr, x < 0, d, decpt, 16, 1);
    }
}

/* f"{x:.6g}" of a finite Python float. */
static void put_g6(Problems *pr, double x)
{
    if (x == 0.0) {
        put_text(pr, signbit(x) ? "-0" : "0");
        return;
    }
    char d[24];
    int decpt = digits_of(fabs(x), 6, d) + 1;
    int n = (int)strlen(d);
    while (n > 1 && d[n - 1] == '0') d[--n] = '\0';
    put_digits(pr, x < 0, d, decpt, 6, 0);
}

/* ------------------------------------------- random.Random(seed).random() (CPython) */

enum { MT_N = 624, MT_M = 397 };

typedef struct {
    uint32_t mt[MT_N];
    int next;
} Mt19937;

static void mt_init_genrand(Mt19937 *r, uint32_t s)
{
    r->mt[0] = s;
    for (int i = 1; i < MT_N; i++)
        r->mt[i] = (uint32_t)(1812433253u * (r->mt[i - 1] ^ (r->mt[i - 1] >> 30)) + (uint32_t)i);
    r->next = MT_N;
}

static void mt_init_by_array(Mt19937 *r, const uint32_t *key, int length)
{
    int i = 1, j = 0;
    mt_init_genrand(r, 19650218u);
    for (int k = MT_N > length ? MT_N : length; k > 0; k--) {
        r->mt[i] = (uint32_t)((r->mt[i] ^ ((r->mt[i - 1] ^ (r->mt[i - 1] >> 30)) * 1664525u))
                              + key[j] + (uint32_t)j);
        i++;
        j++;
        if (i >= MT_N) {
            r->mt[0] = r->mt[MT_N - 1];
            i = 1;
        }
        if (j >= length) j = 0;
    }
    for (int k = MT_N - 1; k > 0; k--) {
        r->mt[i] = (uint32_t)((r->mt[i] ^ ((r->mt[i - 1] ^ (r->mt[i - 1] >> 30)) * 1566083941u))
                              - (uint32_t)i);
        i++;
        if (i >= MT_N) {
            r->mt[0] = r->mt[MT_N - 1];
            i = 1;
        }
    }
    r->mt[0] = 0x80000000u;
}

static uint32_t mt_next(Mt19937 *r)
{
    if (r->next >= MT_N) {
        for (int k = 0; k < MT_N; k++) {
            uint32_t y = (r->mt[k] & 0x80000000u) | (r->mt[(k + 1) % MT_N] & 0x7fffffffu);
            r->mt[k] = r->mt[(k + MT_M) % MT_N] ^ (y >> 1) ^ ((y & 1u) ? 0x9908b0dfu : 0u);
        }
        r->next = 0;
    }
    uint32_t y = r->mt[r->next++];
    y ^= y >> 11;
    y ^= (y << 7) & 0x9d2c5680u;
    y ^= (y << 15) & 0xefc60000u;
    y ^= y >> 18;
    return y;
}

/* random.random(): 53 bits from two draws. */
static double mt_random(Mt19937 *r)
{
    uint32_t a = mt_next(r) >> 5, b = mt_next(r) >> 6;
    return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0);
}

/* random.Random(seed) for a non-negative int: the key is its 32-bit words, little end
 * first, as few as hold it ([0] for 0). */
static void mt_seed(Mt19937 *r, unsigned long long seed)
{
    uint32_t key[2] = {(uint32_t)(seed & 0xffffffffu), (uint32_t)(seed >> 32)};
    mt_init_by_array(r, key, key[1] != 0 ? 2 : 1);
}

/* n draws of random.Random(seed).random() into out. */
static void random_draws(unsigned long long seed, int n, double *out)
{
    Mt19937 r;
    mt_seed(&r, seed);
    for (int i = 0; i < n; i++) out[i] = mt_random(&r);
}

/* ------------------------------------------------------------------ motion */

/* motion.evaluate: angles, rates, accelerations at t into y[0..8]. */
static void evaluate(const double terms[ENV_N_AXES][ENV_N_COMPONENTS][3], double t, double *y)
{
    for (int axis = 0; axis < ENV_N_AXES; axis++) {
        double x = 0.0, v = 0.0, a = 0.0;
        for (int i = 0; i < ENV_N_COMPONENTS; i++) {
            double amp = terms[axis][i][0], w = terms[axis][i][1], p = terms[axis][i][2];
            double arg = w * t + p;
            double s = amp * sin(arg);
            x = x + s;
            v = v + amp * w * cos(arg);
            a = a - w * w * s;
        }
        y[axis] = x;
        y[ENV_N_AXES + axis] = v;
        y[2 * ENV_N_AXES + axis] = a;
    }
}

/* params.components then motion.angular_terms: the preset's table or the custom
 * parameters, amplitudes times scale, phases drawn for seed > 0, w = 2 pi f. */
static void motion_terms(const EnvironmentParams *p, double terms[ENV_N_AXES][ENV_N_COMPONENTS][3])
{
    double base[ENV_N_AXES][ENV_N_COMPONENTS][3];
    double phases[ENV_N_AXES * ENV_N_COMPONENTS];
    if (p->preset == ENV_PRESET_CUSTOM) {
#define X(a, i, amp, freq, phase) \
        base[a][i][0] = p->amp;   \
        base[a][i][1] = p->freq;  \
        base[a][i][2] = p->phase;
        ENV_CUSTOM_COMPONENTS(X)
#undef X
    } else if (p->preset >= 0 && p->preset < ENV_N_PRESETS) {
        memcpy(base, ENV_PRESET_TABLES[p->preset], sizeof base);
    } else {
        memset(base, 0, sizeof base); /* not a checked parameter set */
    }
    if (p->seed > 0) { /* motion.random_phases */
        random_draws((unsigned long long)p->seed, ENV_N_AXES * ENV_N_COMPONENTS, phases);
        for (int k = 0; k < ENV_N_AXES * ENV_N_COMPONENTS; k++) phases[k] = 2.0 * ENV_PI * phases[k];
    }
    for (int a = 0; a < ENV_N_AXES; a++)
        for (int i = 0; i < ENV_N_COMPONENTS; i++) {
            terms[a][i][0] = p->scale * base[a][i][0];
            terms[a][i][1] = 2.0 * ENV_PI * base[a][i][1];
            terms[a][i][2] = p->seed > 0 ? phases[a * ENV_N_COMPONENTS + i] : base[a][i][2];
        }
}

/* ------------------------------------------------------------ path text */

/* str.isspace of an ASCII character (str.split and str.strip split and strip these). */
static int is_space(unsigned char c)
{
    return c == ' ' || (c >= 0x09 && c <= 0x0d) || (c >= 0x1c && c <= 0x1f);
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* The end of `digit (["_"] digit)*` from i (float()'s digitpart), or i if none. */
static size_t digit_part(const char *s, size_t n, size_t i)
{
    if (i >= n || !is_digit(s[i])) return i;
    i++;
    for (;;) {
        if (i < n && is_digit(s[i]))
            i++;
        else if (i + 1 < n && s[i] == '_' && is_digit(s[i + 1]))
            i += 2;
        else
            return i;
    }
}

/* target._number: float(token) if the ASCII token is a finite number. The grammar is
 * float()'s ([sign] (digitpart "." [digitpart] | [digitpart] "." digitpart | digitpart)
 * [("e"|"E") [sign] digitpart]; inf and nan are never finite); the value is strtod's of the
 * digits without '_' and '.' as "<sign><digits>e<exponent>" (correctly rounded, as float(),
 * and independent of the locale's decimal point). */
static int py_number(const char *s, size_t n, double *value)
{
    static const long EXPONENT_CAP = 1000000; /* far beyond any double; keeps the sum in range */
    char buf[ENV_MAX_PATH_LENGTH + 32];
    size_t i = 0, len = 0, mark;
    long exponent = 0, fraction = 0;
    int int_digits, frac_digits = 0;
    if (n > ENV_MAX_PATH_LENGTH) return 0;
    if (i < n && (s[i] == '+' || s[i] == '-')) {
        if (s[i] == '-') buf[len++] = '-';
        i++;
    }
    mark = i;
    i = digit_part(s, n, i);
    int_digits = i > mark;
    for (size_t k = mark; k < i; k++)
        if (s[k] != '_') buf[len++] = s[k];
    if (i < n && s[i] == '.') {
        mark = ++i;
        i = digit_part(s, n, i);
        frac_digits = i > mark;
        for (size_t k = mark; k < i; k++)
            if (s[k] != '_') {
                buf[len++] = s[k];
                fraction++;
            }
    }
    if (!int_digits && !frac_digits) return 0;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        int negative = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
        mark = i;
        i = digit_part(s, n, i);
        if (i == mark) return 0;
        for (size_t k = mark; k < i; k++)
            if (s[k] != '_' && exponent < EXPONENT_CAP) exponent = 10 * exponent + (s[k] - '0');
        if (negative) exponent = -exponent;
    }
    if (i != n) return 0;
    snprintf(buf + len, sizeof buf - len, "e%ld", exponent - fraction);
    *value = strtod(buf, NULL);
    return isfinite(*value);
}

enum {
#define X(id, kind, count, a0, a1, a2) KIND_##id,
    ENV_SEGMENT_KINDS(X)
#undef X
    N_KINDS
};

typedef struct {
    const char *name;
    int count;
    const char *args[3];
} KindInfo;

static const KindInfo KINDS[N_KINDS] = {
#define X(id, kind, count, a0, a1, a2) {kind, count, {a0, a1, a2}},
    ENV_SEGMENT_KINDS(X)
#undef X
};

/* One parsed segment (target.Segment): text points into the path text. */
typedef struct {
    int index;
    const char *text;
    size_t len;
    int kind;
    double args[3];
} Segment;

enum { SEGMENT_BLANK = -1, SEGMENT_BAD = 0, SEGMENT_OK = 1 };

static void strip(const char **s, size_t *n)
{
    while (*n > 0 && is_space((unsigned char)(*s)[0])) {
        (*s)++;
        (*n)--;
    }
    while (*n > 0 && is_space((unsigned char)(*s)[*n - 1])) (*n)--;
}

/* f"segment {index} {text!r}: " of a problem of target_path. */
static void begin_segment(Problems *pr, const Segment *seg)
{
    begin(pr, "target_path");
    put_format(pr, "segment %d ", seg->index);
    put_repr_text(pr, seg->text, seg->len);
    put_text(pr, ": ");
}

/* One ';'-separated piece [s, s + n) of the (stripped, lower-case) text with its 1-based
 * index: target.parse_path's checks, each problem into pr (may be NULL). */
static int parse_segment(const char *s, size_t n, int index, Segment *seg, Problems *pr)
{
    const char *tokens[4];
    size_t lengths[4], i = 0;
    int count = 0;
    strip(&s, &n);
    if (n == 0) return SEGMENT_BLANK;
    seg->index = index;
    seg->text = s;
    seg->len = n;
    while (i < n) { /* piece.split(): the first four tokens and their count */
        while (i < n && is_space((unsigned char)s[i])) i++;
        if (i >= n) break;
        size_t start = i;
        while (i < n && !is_space((unsigned char)s[i])) i++;
        if (count < 4) {
            tokens[count] = s + start;
            lengths[count] = i - start;
        }
        count++;
    }
    seg->kind = -1;
    for (int k = 0; k < N_KINDS; k++)
        if (strlen(KINDS[k].name) == lengths[0] && memcmp(KINDS[k].name, tokens[0], lengths[0]) == 0)
            seg->kind = k;
    if (seg->kind < 0) {
        begin_segment(pr, seg);
        put_text(pr, "unknown kind ");
        put_repr_text(pr, tokens[0], lengths[0]);
        put_text(pr, " (" ENV_SEGMENT_GRAMMAR ")");
        return SEGMENT_BAD;
    }
    const KindInfo *kind = &KINDS[seg->kind];
    if (count - 1 != kind->count) {
        begin_segment(pr, seg);
        put_format(pr, "%s takes %d number(s) (", kind->name, kind->count);
        for (int a = 0; a < kind->count; a++) {
            if (a > 0) put_text(pr, " ");
            put_text(pr, kind->args[a]);
        }
        put_format(pr, "), got %d", count - 1);
        return SEGMENT_BAD;
    }
    int bad = 0;
    for (int a = 0; a < kind->count; a++)
        if (!py_number(tokens[a + 1], lengths[a + 1], &seg->args[a])) {
            if (bad++ == 0) {
                begin_segment(pr, seg);
                put_text(pr, "not a finite number: ");
            } else {
                put_text(pr, ", ");
            }
            put_text(pr, kind->args[a]);
            put_text(pr, " = ");
            put_repr_text(pr, tokens[a + 1], lengths[a + 1]);
        }
    if (bad) return SEGMENT_BAD;
    if ((seg->kind == KIND_STRAIGHT || seg->kind == KIND_TURN) && seg->args[0] < 0.0) {
        begin_segment(pr, seg);
        put_text(pr, "duration T must be >= 0 s, got ");
        put_repr(pr, seg->args[0]);
        return SEGMENT_BAD;
    }
    return SEGMENT_OK;
}

/* The next ';'-separated piece of text[*from, len) parsed, or 0 after the last one. */
static int next_segment(const char *text, size_t len, size_t *from, int *index, Segment *seg,
                        Problems *pr, int *status)
{
    if (*from > len) return 0;
    size_t end = *from;
    while (end < len && text[end] != ';') end++;
    *status = parse_segment(text + *from, end - *from, ++*index, seg, pr);
    *from = end + 1;
    return 1;
}

/* target.parse_path's problems of the stripped, lower-case text (the segment count first). */
static void syntax_problems(const char *text, size_t len, Problems *pr)
{
    Segment seg;
    size_t from = 0;
    int index = 0, status, count = 0;
    while (next_segment(text, len, &from, &index, &seg, NULL, &status))
        count += status != SEGMENT_BLANK;
    if (count > ENV_MAX_SEGMENTS) {
        begin(pr, "target_path");
        put_format(pr, "%d segments, at most %d allowed", count, ENV_MAX_SEGMENTS);
    }
    from = 0;
    index = 0;
    while (next_segment(text, len, &from, &index, &seg, pr, &status))
        continue;
}

/* ------------------------------------------------------------ flight path */

/* target.piece_state: position and velocity tau s after the start of piece, into y[0..5]. */
static void piece_state(const EnvironmentPiece *pc, double tau, double *y)
{
    const double x0 = pc->p0[0], y0 = pc->p0[1], z0 = pc->p0[2];
    const double vx0 = pc->v0[0], vy0 = pc->v0[1], vz0 = pc->v0[2];
    if (pc->omega == 0.0) {
        y[0] = x0 + vx0 * tau;
        y[1] = y0 + vy0 * tau;
        y[2] = z0 + vz0 * tau;
        y[3] = vx0;
        y[4] = vy0;
        y[5] = vz0;
        return;
    }
    const double omega = pc->omega;
    /* target._turn_integrals */
    const double half = sin(0.5 * omega * tau);
    const double s = sin(omega * tau) / omega, one_minus_c = 2.0 * half * half / omega;
    const double c = cos(omega * tau), sn = sin(omega * tau);
    y[0] = x0 + s * vx0 - one_minus_c * vy0;
    y[1] = y0 + one_minus_c * vx0 + s * vy0;
    y[2] = z0 + vz0 * tau;
    y[3] = c * vx0 - sn * vy0;
    y[4] = sn * vx0 + c * vy0;
    y[5] = vz0;
}

static EnvironmentPiece make_piece(double t0, const double *p0, const double *v0, double omega)
{
    EnvironmentPiece pc = {t0, {p0[0], p0[1], p0[2]}, {v0[0], v0[1], v0[2]}, omega};
    return pc;
}

/* The pieces of a path as compile_path pushes them; out NULL keeps only the last one. */
typedef struct {
    EnvironmentPiece *out;
    int capacity;
    int n;
    EnvironmentPiece last;
} Pieces;

/* compile_path's push: a piece starting when the last one does replaces it. */
static void push(Pieces *list, EnvironmentPiece pc)
{
    if (list->last.t0 != pc.t0) list->n++;
    list->last = pc;
    if (list->out != NULL && list->n <= list->capacity) list->out[list->n - 1] = pc;
}

/* target.compile_path over the well-formed segments of the text; its problems (a `to` that
 * cannot be flown, skipped) into pr (may be NULL). */
static void compile_path(const char *text, size_t len, const double position[3], const double velocity[3],
                         Pieces *list, Problems *pr)
{
    Segment seg;
    size_t from = 0;
    int index = 0, status;
    double t = 0.0;
    list->n = 1;
    list->last = make_piece(0.0, position, velocity, 0.0);
    if (list->out != NULL && list->capacity > 0) list->out[0] = list->last;
    while (next_segment(text, len, &from, &index, &seg, NULL, &status)) {
        if (status != SEGMENT_OK) continue;
        const EnvironmentPiece last = list->last;
        double here[6];
        piece_state(&last, t - last.t0, here);
        if (seg.kind == KIND_STRAIGHT) {
            if (seg.args[0] > 0.0 && last.omega != 0.0) push(list, make_piece(t, here, here + 3, 0.0));
            t += seg.args[0];
        } else if (seg.kind == KIND_TURN) {
            if (seg.args[0] > 0.0) {
                push(list, make_piece(t, here, here + 3, seg.args[1] * DEG_TO_RAD));
                t += seg.args[0];
            }
        } else { /* KIND_TO */
            const double vx = here[3], vy = here[4], vz = here[5];
            const double speed = sqrt(vx * vx + vy * vy + vz * vz);
            const double dx = seg.args[0] - here[0], dy = seg.args[1] - here[1], dz = seg.args[2] - here[2];
            const double distance = sqrt(dx * dx + dy * dy + dz * dz);
            if (speed == 0.0) {
                begin_segment(pr, &seg);
                put_text(pr, "the speed is 0 m/s at the start of this segment, "
                             "so the point is never reached");
                continue;
            }
            if (distance <= ENV_WAYPOINT_TOLERANCE_M) {
                begin_segment(pr, &seg);
                put_text(pr, "the point is the current position (");
                for (int k = 0; k < 3; k++) {
                    if (k > 0) put_text(pr, ", ");
                    put_g6(pr, here[k]);
                }
                put_text(pr, ") m, no direction to fly");
                continue;
            }
            const double leg[3] = {speed * dx / distance, speed * dy / distance, speed * dz / distance};
            push(list, make_piece(t, here, leg, 0.0));
            t += distance / speed;
            push(list, make_piece(t, seg.args, leg, 0.0)); /* exactly at the point */
        }
    }
    if (list->last.omega != 0.0) { /* straight on after a final turn */
        const EnvironmentPiece last = list->last;
        double end[6];
        piece_state(&last, t - last.t0, end);
        push(list, make_piece(t, end, end + 3, 0.0));
    }
}

/* target.target_state: the piece by bisect_right over the start times; before 0 the
 * straight line through the start state. */
static void target_state(const EnvironmentModel *m, double t, double *y)
{
    int lo = 0, hi = m->n_pieces;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (t < m->pieces[mid].t0)
            hi = mid;
        else
            lo = mid + 1;
    }
    EnvironmentPiece pc = m->pieces[lo > 0 ? lo - 1 : 0];
    if (t < pc.t0) pc.omega = 0.0;
    piece_state(&pc, t - pc.t0, y);
}

/* --------------------------------------------------------------- the block */

/* The length of a char array's text, at most size (no terminator within it). */
static size_t text_length(const char *s, size_t size)
{
    size_t n = 0;
    while (n < size && s[n] != '\0') n++;
    return n;
}

/* target.text_problems: the message, or NULL for a readable text. */
static const char *unreadable(const char *raw, size_t n)
{
    if (n > ENV_MAX_PATH_LENGTH) return "longer than " ENV_STR(ENV_MAX_PATH_LENGTH) " bytes";
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)raw[i] >= 0x80) return "not ASCII text (the segments are written in ASCII)";
    return NULL;
}

/* The text as params.validate passes it on (merge): stripped and lower-case; its length. */
static size_t normalised(const char *raw, size_t n, char *out)
{
    strip(&raw, &n);
    for (size_t i = 0; i < n; i++)
        out[i] = (raw[i] >= 'A' && raw[i] <= 'Z') ? (char)(raw[i] - 'A' + 'a') : raw[i];
    out[n] = '\0';
    return n;
}

int environment_check(const EnvironmentParams *p, char *why, size_t size)
{
    Problems pr = {why, size, 0, 0};
    if (why != NULL && size > 0) why[0] = '\0';
    /* gimbal_common.params.merge: the values' types */
#define REAL(name)                                  \
    if (!isfinite(p->name)) {                       \
        begin(&pr, #name);                          \
        put_text(&pr, "must be finite, got ");      \
        put_repr(&pr, p->name);                     \
    }
#define ENUM(name, count, listing)                         \
    if (p->name < 0 || p->name >= (count)) {               \
        begin(&pr, #name);                                 \
        put_text(&pr, "must be one of " listing ", got "); \
        put_format(&pr, "%d", p->name);                    \
    }
    ENV_MERGE_CHECKS(REAL, ENUM)
#undef REAL
#undef ENUM
    /* params.validate: the ranges */
#define X(name)                                   \
    if (isfinite(p->name) && p->name < 0.0) {     \
        begin(&pr, #name);                        \
        put_text(&pr, "must be >= 0, got ");      \
        put_repr(&pr, p->name);                   \
    }
    ENV_NON_NEGATIVE(X)
#undef X
    if (p->seed < 0) {
        begin(&pr, "seed");
        put_format(&pr, "must be >= 0, got %d", p->seed);
    }
    /* target_path: the text as given, then its segments against the start state */
    const size_t n = text_length(p->target_path, sizeof p->target_path);
    const char *why_unreadable = unreadable(p->target_path, n);
    if (why_unreadable != NULL) {
        begin(&pr, "target_path");
        put_text(&pr, why_unreadable);
        return pr.count;
    }
    char text[ENV_MAX_PATH_LENGTH + 1];
    const size_t len = normalised(p->target_path, n, text);
    syntax_problems(text, len, &pr);
    double position[3], velocity[3];
    int finite = 1;
#define X(i, name) finite &= isfinite(position[i] = p->name) != 0;
    ENV_START(X)
#undef X
#define X(i, name) finite &= isfinite(velocity[i] = p->name) != 0;
    ENV_VELOCITY(X)
#undef X
    if (finite) {
        Pieces list = {.out = NULL};
        compile_path(text, len, position, velocity, &list, &pr);
    }
    return pr.count;
}

void environment_init(EnvironmentModel *m, const EnvironmentParams *p)
{
    double position[3], velocity[3];
    char text[ENV_MAX_PATH_LENGTH + 1];
    memset(m, 0, sizeof *m);
    motion_terms(p, m->terms);
#define X(i, name) position[i] = p->name;
    ENV_START(X)
#undef X
#define X(i, name) velocity[i] = p->name;
    ENV_VELOCITY(X)
#undef X
    size_t n = text_length(p->target_path, sizeof p->target_path);
    size_t len = unreadable(p->target_path, n) == NULL ? normalised(p->target_path, n, text) : 0;
    text[len] = '\0';
    Pieces list = {.out = m->pieces, .capacity = ENV_MAX_PIECES};
    compile_path(text, len, position, velocity, &list, NULL);
    m->n_pieces = list.n < ENV_MAX_PIECES ? list.n : ENV_MAX_PIECES;
    environment_observe(m, 0.0, NULL, NULL);
}

void environment_observe(EnvironmentModel *m, double t, const double *u, double *y)
{
    (void)u;
    m->t = t;
    evaluate(m->terms, t, m->y);
    target_state(m, t, m->y + 3 * ENV_N_AXES);
    if (y != NULL) memcpy(y, m->y, sizeof m->y);
}

void environment_step(EnvironmentModel *m, double t, double h, const double *u, double *y)
{
    environment_observe(m, t + h, u, y);
}
