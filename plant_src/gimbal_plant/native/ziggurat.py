"""NumPy's ziggurat tables for ``Generator.standard_normal``, read from NumPy itself.

The C normal generator (``np_random.c``) must return NumPy's numbers bit for
bit, so it needs NumPy's exact tables ``ki`` (uint64 acceptance bounds),
``wi`` (layer widths over 2**52) and ``fi`` (the density at the layer edges),
256 layers each, and the tail start ``r``. They are not derived from the
published recursion (NumPy's own were computed to more digits than a double
recursion reproduces) but measured from NumPy's behaviour: a PCG64 is put into
states whose next outputs are chosen words, and ``standard_normal`` is called.

The sampler reads one 64-bit word ``w`` as ``idx = w & 0xff``, a sign bit
(bit 8) and a 52-bit ``rabs = (w >> 9) & (2**52 - 1)``; it returns
``x = rabs * wi[idx]`` (signed) at once when ``rabs < ki[idx]``; otherwise
layer 0 samples the tail beyond ``r`` and layers 1..255 draw ``U`` (the next
word's top 53 bits over 2**53) and accept ``x`` when
``(fi[idx-1] - fi[idx]) * U + fi[idx] < exp(-x*x/2)``. Hence:

* ``wi[idx]``: the value returned for ``rabs = 1`` (and ``U = 0``).
* ``ki[idx]``: the least ``rabs`` for which a call consumes more than one
  word (bisection; the number of words consumed is read from the state).
* ``r``: the tail's value for ``U1 = 0``, where the tail returns ``r + 0``;
  the tail's ``1/r``: the one double near ``1/r`` that predicts the tail's
  values ``r + (-inv_r) log1p(-U1)`` for a few hundred chosen ``U1``.
* ``fi[idx]``: with ``fi[idx-1]`` known (``fi[0] = 1``, the density at 0,
  checked at ``x = 0`` with ``U`` near 1, where layer 1 reads it), find an
  ``x`` whose ``e = exp(-x*x/2)`` lies just above ``fi[idx]``, then by
  bisection the least ``U`` that rejects it. Each double near the estimate
  predicts that threshold exactly (the arithmetic is IEEE double, as NumPy's
  C); exactly one must predict the measured one, or the derivation fails.

Every table entry is thereby fixed by NumPy's observed decisions, not assumed.
About 30 000 calls, under a second or so; run when the native plant is built.
"""
import math

import numpy as np

#: PCG64's multiplier (NumPy's default, PCG_DEFAULT_MULTIPLIER_128).
PCG_MULT = (2549297995355413924 << 64) + 4865540595714422341
_M128 = (1 << 128) - 1
_M64 = (1 << 64) - 1
_MULT_INV = pow(PCG_MULT, -1, 1 << 128)
_MANTISSA = (1 << 52) - 1
N_LAYERS = 256


class ZigguratError(RuntimeError):
    """NumPy's standard_normal did not behave as the derivation expects."""


def pcg_output(state: int) -> int:
    """PCG64's XSL-RR output of a 128-bit state."""
    word = ((state >> 64) ^ state) & _M64
    rot = state >> 122
    return ((word >> rot) | (word << (64 - rot))) & _M64 if rot else word


class _Probe:
    """A PCG64 put into states whose next two outputs are chosen words."""

    MAX_WORDS = 8

    def __init__(self):
        self.bg = np.random.PCG64(0)
        self.gen = np.random.Generator(self.bg)

    def normal(self, first: int, second: int = 0):
        """``standard_normal()`` when the next outputs are ``first`` and ``second``.

        A state with high half 0 outputs its low half and one with high half 1
        its low half xor 1, so the two states are ``first`` and
        ``2**64 + (second ^ 1)`` (never equal); the increment links them.

        Returns
        -------
        (float, int)
            The value and the number of words consumed (``MAX_WORDS`` means
            that many or more).
        """
        s1, s2 = first, (1 << 64) | (second ^ 1)
        inc = (s2 - PCG_MULT * s1) & _M128
        s0 = ((s1 - inc) * _MULT_INV) & _M128
        self.bg.state = {"bit_generator": "PCG64", "state": {"state": s0, "inc": inc},
                         "has_uint32": 0, "uinteger": 0}
        value = float(self.gen.standard_normal())
        end = self.bg.state["state"]["state"]
        state = s1
        for words in range(1, self.MAX_WORDS):
            if state == end:
                return value, words
            state = (PCG_MULT * state + inc) & _M128
        return value, self.MAX_WORDS


def _word(idx: int, rabs: int, negative: bool = False) -> int:
    return idx | (int(negative) << 8) | (rabs << 9)


def _uniform_word(k: int) -> int:
    """The word whose next_double is ``k / 2**53``."""
    return k << 11


def _least(lo: int, hi: int, pred) -> int:
    """Least ``n`` in ``[lo, hi]`` with ``pred(n)`` (``pred`` monotone, ``pred(hi)`` assumed)."""
    while lo < hi:
        mid = (lo + hi) // 2
        if pred(mid):
            hi = mid
        else:
            lo = mid + 1
    return lo


def _wedge_value(d: float, f: float, k: int) -> float:
    """The left side of the wedge test, ``d * U + f``, for ``U = k / 2**53``, in doubles."""
    return d * (k * (1.0 / 9007199254740992.0)) + f


def _threshold(rejects):
    """The least ``k`` in ``[1, 2**53)`` for which ``rejects(k)`` (monotone), None if none."""
    top = (1 << 53) - 1
    return _least(1, top, rejects) if rejects(top) else None


def _near(value, n=16):
    """``value`` and the ``n`` doubles either side of it."""
    out = [value]
    for _ in range(n):
        out.append(math.nextafter(out[-1], math.inf))
        out.insert(0, math.nextafter(out[0], -math.inf))
    return out


def _fi_entry(probe: _Probe, idx: int, wi: float, ki: int, f_prev: float) -> float:
    """``fi[idx]`` (module docstring), given ``fi[idx-1] = f_prev``."""
    def accepts(rabs, k):
        value, words = probe.normal(_word(idx, rabs), _uniform_word(k))
        return words == 2 and value == rabs * wi

    # An x in the wedge whose density e lies just above fi[idx]: the last x
    # accepted with U = 0, i.e. with fi[idx] < e.
    top = _MANTISSA
    if accepts(top, 0):
        rabs_e = top
    else:
        if not accepts(ki, 0):
            raise ZigguratError(f"layer {idx}: the wedge rejects its inner edge with U = 0")
        rabs_e = _least(ki, top, lambda n: not accepts(n, 0)) - 1
    x = rabs_e * wi
    e = math.exp(-0.5 * x * x)
    # The least U that rejects this x: fi[idx] + (fi[idx-1] - fi[idx]) U >= e.
    k_star = _threshold(lambda k: not accepts(rabs_e, k))
    if k_star is None:
        raise ZigguratError(f"layer {idx}: no U rejects an x at the layer's outer edge")
    # Candidates around the estimate from U; each predicts its own threshold.
    estimate = e - (f_prev - e) * (k_star / 9007199254740992.0)
    matches = [f for f in _near(estimate)
               if f < e and _threshold(lambda k: not _wedge_value(f_prev - f, f, k) < e) == k_star]
    if len(matches) != 1:
        raise ZigguratError(f"layer {idx}: {len(matches)} candidates for fi match NumPy's decisions")
    return matches[0]


def _check_top_density(probe: _Probe, f1: float):
    """Check ``fi[0] = 1`` (the density at 0), which only layer 1's wedge test
    reads, as ``fi[0] - fi[1]``: at ``x = 0`` (density 1) the least ``U`` that
    rejects depends on it; 1 must be the one double near 1 predicting NumPy's."""
    def rejects(k):
        return probe.normal(_word(1, 0), _uniform_word(k))[1] != 2

    measured = _threshold(rejects)
    matches = [f0 for f0 in _near(1.0)
               if _threshold(lambda k: not _wedge_value(f0 - f1, f1, k) < 1.0) == measured]
    if matches != [1.0]:
        raise ZigguratError(f"layer 0: the density at 0 is not 1 ({matches} fit NumPy's decisions)")


def _tail_inverse(probe: _Probe, tail: int, r: float, n: int = 400) -> float:
    """The tail's ``1/r`` (module docstring): the one double near ``1/r`` that
    predicts every accepted tail value ``r + (-inv_r) log1p(-U1)``."""
    candidates = _near(1.0 / r, 8)
    accepted = 0
    for j in range(n):
        log_u = -0.5 - 3.5 * j / n  # log1p(-U1) from -0.5 to -4
        k = int(-math.expm1(log_u) * 9007199254740992.0)
        value, words = probe.normal(tail, _uniform_word(k))
        if words != 3:
            continue  # rejected: the value comes from later words
        accepted += 1
        u1 = k * (1.0 / 9007199254740992.0)
        candidates = [c for c in candidates if r + -c * math.log1p(-u1) == value]
    if accepted < n // 4 or len(candidates) != 1:
        raise ZigguratError(f"the tail's 1/r: {len(candidates)} candidates fit {accepted} samples")
    return candidates[0]


def derive_tables():
    """NumPy's ziggurat tables and tail start, measured (module docstring).

    Returns
    -------
    dict
        ``ki`` (list of int), ``wi``, ``fi`` (lists of float, 256 each),
        ``r`` (float, the start of the tail) and ``inv_r`` (its reciprocal as
        the tail uses it).

    Raises
    ------
    ZigguratError
        When NumPy's sampler does not behave as the algorithm described above.
    """
    probe = _Probe()
    wi, ki, fi = [], [], []
    for idx in range(N_LAYERS):
        value, words = probe.normal(_word(idx, 1), _uniform_word(0))
        if words > 2 or value <= 0.0:
            raise ZigguratError(f"layer {idx}: rabs = 1 did not return at once")
        wi.append(value)
        if probe.normal(_word(idx, 0))[1] > 1:
            ki.append(0)
        elif probe.normal(_word(idx, _MANTISSA))[1] == 1:
            ki.append(_MANTISSA + 1)
        else:
            ki.append(_least(0, _MANTISSA, lambda n: probe.normal(_word(idx, n))[1] > 1))
    tail = _word(0, _MANTISSA & ~(1 << 8))  # beyond ki[0], positive
    r, words = probe.normal(tail, _uniform_word(0))
    if words != 3 or not r > 0.0:
        raise ZigguratError("the tail did not return r for U1 = 0")
    inv_r = _tail_inverse(probe, tail, r)
    fi.append(1.0)
    for idx in range(1, N_LAYERS):
        fi.append(_fi_entry(probe, idx, wi[idx], ki[idx], fi[idx - 1]))
    _check_top_density(probe, fi[1])
    return {"ki": ki, "wi": wi, "fi": fi, "r": r, "inv_r": inv_r}
