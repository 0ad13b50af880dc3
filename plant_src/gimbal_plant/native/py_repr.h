/*
 * Python's repr() of a float, in C: the text a parameter check writes for a
 * number, so that a native block's messages equal its Python twin's
 * (f"must be > 0, got {value!r}").
 */
#ifndef PY_REPR_H
#define PY_REPR_H

#include <stddef.h>

/*
 * Write repr(x) as Python 3 spells it into buf.
 *
 * The shortest decimal digits that read back as x (the nearest such when
 * several), in positional notation for decimal exponents -4 to 15
 * ("0.0001", "123.0", "1000000000000000.0") and scientific notation
 * otherwise ("1e-05", "1.5e+16"); "inf", "-inf", "nan", "-0.0".
 *
 * Parameters
 * ----------
 * x : double
 * buf : char *, size bytes
 *     Receives the text, always NUL-terminated (cut short if size is too
 *     small; 32 bytes always suffice).
 *
 * Returns
 * -------
 * size_t
 *     The length of the full text (as snprintf counts).
 */
size_t py_repr_double(double x, char *buf, size_t size);

#endif
