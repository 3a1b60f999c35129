"""gfortran-compatible number formatting and parsing for the legacy SPHysics files.

Implemented from the output of gfortran 12 (docs/spec/formats.md §inputs, docs/spec/formats.md §outputs); no
SPHysics source is used.

Edit descriptors reproduced exactly:

* ``Ew.d`` (``format_e``): ``0.37500000E+01``, ``-0.12345678E-03``; zero is
  ``0.00000000E+00``; exponents beyond two digits drop the ``E``
  (``0.10000000+101``); NaN / Infinity right-justified; ``*`` when too wide.
* ``ESw.d`` (``format_es``): ``1.0000000E-02`` (INDAT dx, dy, dz).
* ``Iw`` (``format_i``).
* List-directed output (``list_real``, ``list_int``, ``list_str``): a blank
  then ``G16.9`` for default REAL, ``G25.17`` (3-digit exponent) for
  DOUBLE PRECISION, ``I12`` for INTEGER, e.g. ``   2.00000000    ``,
  ``   9.99999997E-07``, ``           5``.

Rounding: gfortran lets the C library round the exact binary value to ``d``
significant digits (round half even); Python's ``%e`` does the same, so the
digits agree bit for bit.
"""

from __future__ import annotations

import math
import re

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "format_e",
    "format_es",
    "format_i",
    "list_int",
    "list_real",
    "list_real_exact",
    "list_str",
    "parse_fortran_float",
    "parse_fortran_int",
]

_SPACE, _MINUS, _PLUS, _ZERO, _DOT, _E = (ord(c) for c in " -+0.E")


def _special(x: float, width: int) -> str | None:
    """Return gfortran's text for NaN / +-Infinity, or None for finite ``x``."""
    if math.isnan(x):
        text = "NaN" if width >= 3 else ""
    elif math.isinf(x):
        long, short = ("Infinity", "Inf") if x > 0 else ("-Infinity", "-Inf")
        text = long if width >= len(long) else short if width >= len(short) else ""
    else:
        return None
    return text.rjust(width) if text else "*" * width


def _exponent_text(exp: int) -> str:
    """Exponent part of ``Ew.d`` / ``ESw.d`` output: ``E+dd``, else ``+ddd`` (4 chars)."""
    sign = "-" if exp < 0 else "+"
    return f"E{sign}{abs(exp):02d}" if abs(exp) <= 99 else f"{sign}{abs(exp):03d}"


def _format_e_scalar(x: float, width: int, digits: int) -> str:
    """Reference (scalar) implementation of gfortran ``Ew.d``; see :func:`format_e`."""
    special = _special(x, width)
    if special is not None:
        return special
    mant, _, exp_s = (f"{x:+#.{digits - 1}e}").partition("e")
    exp = int(exp_s) + 1 if x != 0.0 else 0
    sign = "-" if mant[0] == "-" else ""
    core = "0." + mant[1] + mant[3:] + _exponent_text(exp)
    if len(sign) + len(core) > width:
        core = core[1:]  # gfortran drops the optional leading zero
    text = sign + core
    return text.rjust(width) if len(text) <= width else "*" * width


def format_e(values: ArrayLike, width: int = 16, digits: int = 8) -> str:
    """Format numbers exactly as gfortran's ``Ew.d`` edit descriptor.

    Parameters
    ----------
    values
        A scalar, a 1-D array (one record of ``len(values)`` fields) or a 2-D
        ``(n, k)`` array (``n`` records of ``k`` fields, e.g. ``7E16.8`` rows).
    width, digits
        ``w`` and ``d`` of ``Ew.d``.

    Returns
    -------
    str
        A scalar gives one field; a 1-D array one line without newline; a 2-D
        array ``n`` lines, each terminated by ``"\\n"`` (``""`` for ``n = 0``).

    Notes
    -----
    Vectorised: all values are formatted by a single ``%`` operation into
    fixed-position ``%+#.{d-1}e`` strings, whose bytes numpy rearranges into
    ``0.ddddddddE+xx`` fields. 20 000 x 7 values take about 0.1 s.
    """
    if digits < 1 or width < 1:
        raise ValueError(f"invalid edit descriptor E{width}.{digits}")
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim == 0:
        return _format_e_scalar(float(arr), width, digits)
    if arr.ndim > 2:
        raise ValueError(f"format_e takes a scalar, 1-D or 2-D array, got shape {arr.shape}")
    table = arr.reshape(1, -1) if arr.ndim == 1 else arr
    n, k = table.shape
    if n == 0:
        return ""
    flat = table.ravel()
    fields = _format_e_fields(flat, width, digits)  # (n*k, width) uint8
    lines = np.empty((n, k * width + 1), dtype=np.uint8)
    lines[:, :-1] = fields.reshape(n, k * width)
    lines[:, -1] = ord("\n")
    text = lines.tobytes().decode("ascii")
    return text[:-1] if arr.ndim == 1 else text


def _format_e_fields(flat: np.ndarray, width: int, digits: int) -> np.ndarray:
    """Vectorised core of :func:`format_e`: return an ``(m, width)`` uint8 array."""
    m = flat.size
    pos = digits + 7  # '%-+#W.{d-1}e' is "+d.ddde+xx[x]" left-justified in W
    fmt = f"%-+#{pos}.{digits - 1}e"
    raw = np.frombuffer((fmt * m % tuple(flat.tolist())).encode("ascii"), dtype=np.uint8).reshape(m, pos)
    finite = np.isfinite(flat)
    esign = np.where(raw[:, digits + 3] == _MINUS, -1, 1)
    e_dig = raw[:, digits + 4 : digits + 7].astype(np.int64) - _ZERO
    three = raw[:, digits + 6] != _SPACE
    exp10 = np.where(
        three, e_dig[:, 0] * 100 + e_dig[:, 1] * 10 + e_dig[:, 2], e_dig[:, 0] * 10 + e_dig[:, 1]
    )
    exp = np.where(flat == 0.0, 0, esign * exp10 + 1)
    negative = raw[:, 0] == _MINUS
    # core: [sign] '0' '.' d digits, 4 exponent chars  -> digits + 7 columns
    core = np.empty((m, digits + 7), dtype=np.uint8)
    core[:, 0] = np.where(negative, _MINUS, _SPACE)
    core[:, 1] = _ZERO
    core[:, 2] = _DOT
    core[:, 3] = raw[:, 1]
    core[:, 4 : digits + 3] = raw[:, 3 : digits + 2]
    aexp = np.abs(exp)
    big = aexp > 99
    esign_ch = np.where(exp < 0, _MINUS, _PLUS)
    core[:, digits + 3] = np.where(big, esign_ch, _E)
    core[:, digits + 4] = np.where(big, _ZERO + aexp // 100, esign_ch)
    core[:, digits + 5] = _ZERO + (aexp // 10) % 10
    core[:, digits + 6] = _ZERO + aexp % 10
    out = np.full((m, width), _SPACE, dtype=np.uint8)
    needed = digits + 6 + negative  # characters of the full text
    slow = ~finite | (needed > width)
    if width >= digits + 7:
        out[:, width - digits - 7 :] = core
    elif width == digits + 6:  # fits positives only: drop the sign slot
        out[:] = core[:, 1:]
    for i in np.flatnonzero(slow):  # NaN, Inf, dropped leading zero, asterisks
        out[i] = np.frombuffer(_format_e_scalar(float(flat[i]), width, digits).encode("ascii"), np.uint8)
    return out


def format_es(x: float, width: int = 13, digits: int = 7) -> str:
    """gfortran ``ESw.d``: one digit before the point, e.g. ``1.0000000E-02``.

    Zero is ``0.0000000E+00``; a field too narrow is all ``*`` (as gfortran).
    """
    special = _special(x, width)
    if special is not None:
        return special
    mant, _, exp_s = f"{x:#.{digits}e}".partition("e")
    text = mant + _exponent_text(int(exp_s))
    return text.rjust(width) if len(text) <= width else "*" * width


def format_i(n: int, width: int) -> str:
    """gfortran ``Iw``: right-justified integer, ``*`` when too wide."""
    text = str(int(n))
    return text.rjust(width) if len(text) <= width else "*" * width


def _g_core(x: float, d: int, edigits: int) -> str:
    """Fortran ``1PGw.d`` mantissa/exponent text for list-directed output, without padding."""
    if x == 0.0:
        return ("-" if math.copysign(1.0, x) < 0 else "") + "0." + "0" * (d - 1)
    mant, _, exp_s = f"{x:#.{d - 1}e}".partition("e")
    k = int(exp_s) + 1  # decimal exponent of 0.ddd form, after rounding to d digits
    sign, digs = ("-", mant[1] + mant[3:]) if mant[0] == "-" else ("", mant[0] + mant[2:])
    if 0 <= k <= d:
        return sign + (digs[:k] if k else "0") + "." + digs[k:]
    return f"{mant}E{'-' if k - 1 < 0 else '+'}{abs(k - 1):0{edigits}d}"


def list_real(x: float, double: bool = False) -> str:
    """One REAL item as gfortran list-directed output writes it (leading blank included).

    Parameters
    ----------
    x
        The value.
    double
        ``False``: default REAL, ``" " + G16.9`` (17 characters, e.g.
        ``"   2.00000000    "``, ``"   9.99999997E-07"``); ``True``: DOUBLE
        PRECISION, ``" " + G25.17`` with 3-digit exponent.
    """
    w, d, e = (25, 17, 3) if double else (16, 9, 2)
    special = _special(x, w)
    if special is not None:
        return " " + special
    core = _g_core(x, d, e)
    if "E" not in core:
        core += " " * (e + 2)  # G editing in F form pads with the exponent's width
    return " " + core.rjust(w)


def list_real_exact(x: float) -> str:
    """:func:`list_real` as default REAL if 9 digits give back ``x`` exactly, else as DOUBLE PRECISION.

    Values that came from a single-precision SPHysics file are written as
    gfortran wrote them; any other float64 keeps all its digits.
    """
    single = list_real(x)
    if not math.isfinite(x) or parse_fortran_float(single) == x:
        return single
    return list_real(x, double=True)


def list_int(n: int) -> str:
    """One INTEGER item as gfortran list-directed output writes it (``I12`` incl. blank)."""
    return str(int(n)).rjust(12)


def list_str(s: str, length: int = 40) -> str:
    """One CHARACTER*length item as list-directed output writes it (blank, then padded)."""
    return " " + s.ljust(length)


_FLOAT_RE = re.compile(
    r"""^(?P<mant>[+-]?(?:\d+\.?\d*|\.\d+))
        (?:(?:[EeDdQq](?P<exp1>[+-]?\d+))|(?P<exp2>[+-]\d+))?$""",
    re.VERBOSE,
)
_SPECIAL_RE = re.compile(r"^[+-]?(?:inf|infinity|nan(?:\([0-9a-z_]*\))?)$", re.IGNORECASE)


def parse_fortran_float(token: str) -> float:
    """Parse a Fortran real as list-directed or ``E``/``F`` input accepts it.

    Accepts ``1``, ``1.``, ``.5``, ``-0.1E+01``, ``1.0d-6`` (D and Q exponents),
    ``0.10000000+100`` (exponent without letter, as gfortran writes beyond
    ``E+99``), ``NaN`` and ``Infinity``; leading/trailing blanks are ignored.

    Raises
    ------
    ValueError
        If ``token`` is not a Fortran real.
    """
    t = token.strip()
    m = _FLOAT_RE.match(t)
    if m is None:
        if _SPECIAL_RE.match(t):
            return float(t.split("(")[0])
        raise ValueError(f"not a Fortran real: {token!r}")
    exp = m.group("exp1") or m.group("exp2")
    return float(m.group("mant") + ("e" + exp if exp else ""))


_INT_RE = re.compile(r"^[+-]?\d+$")


def parse_fortran_int(token: str, *, allow_integral_real: bool = True) -> int:
    """Parse an integer; with ``allow_integral_real`` also ``5123.``/``1.0E+03``.

    Raises
    ------
    ValueError
        If ``token`` is not an integer (or an integral, finite real).
    """
    t = token.strip()
    if _INT_RE.match(t):
        return int(t)
    if allow_integral_real:
        v = parse_fortran_float(t)  # raises ValueError
        if math.isfinite(v) and v == int(v):
            return int(v)
    raise ValueError(f"not an integer: {token!r}")
