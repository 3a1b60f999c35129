"""The seed files and their mutations for the input fuzzer (``fuzz_inputs.py``, issue 14 item 5)."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from pathlib import Path

from hypothesis import strategies as st

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
LEGACY = REPO / "tests" / "data" / "legacy_sphysics"  # the paths of tests/conftest.py
DEMO = LEGACY / "demo_cases"


@dataclasses.dataclass(frozen=True)
class Source:
    """A seed file and what it is: ``case``, ``indat``, ``ipart`` or ``gauges``."""

    kind: str
    path: Path
    run: str = ""  # the reference run directory (indat, ipart)

    @property
    def label(self) -> str:
        return str(self.path.relative_to(REPO))


def sources() -> list[Source]:
    """Every seed file, in a fixed order."""
    cases = sorted(DEMO.glob("*.txt")) + sorted((REPO / "inputs").glob("*.txt"))
    out = [Source("case", p) for p in cases]
    for run in ("case1_dambreak", "case3_flap_beach"):
        out.append(Source("indat", LEGACY / run / "INDAT", run))
        out.append(Source("ipart", LEGACY / run / "IPART", run))
    out += [Source("gauges", p) for p in sorted((REPO / "inputs").glob("*.gauges.csv"))]
    return out


# --- mutations ------------------------------------------------------------------------------------

WORDS = [
    "NaN",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "Infinity",
    "1e309",
    "-1e309",
    "1e-320",
    "0",
    "-0",
    "-1",
    "-2",
    "1e30",
    "-1e30",
    "99999999999999999999",
    "2147483648",
    "-2147483649",
    "0x10",
    "1d3",
    "1.0D-5",
    "1.e",
    ".",
    "e5",
    "+",
    "-",
    "",
    " ",
    ",",
    ",,",
    ", ,",
    "abc",
    "True",
    "None",
    "\u00e9t\u00e9",
    "\u00a0",
    "\t",
    "1,2",
    "3*1.0",
    "'x'",
    '"',
    "*",
    "/",
    "!",
    "#",
    "1/0",
    "0.0.0",
    "1e",
    "--1",
    "1_000",
    "\ufeff",
    "\x00",
    "\x1b[31m",
    "\r",
    "\u2028",
    "\U0001f600",
    "name,x",
    "name,x_from_paddle",
    "1.5",
    "1",
    "2",
    "3",
    "5",
    "0.001",
    "1e-9",
    "1e-12",
    "1000000",
]

_index = st.integers(0, 2**20)
_value = st.one_of(
    st.integers(-(10**12), 10**12).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(-1e3, 1e3).map(lambda x: f"{x:.4g}"),
    st.sampled_from(WORDS),
    st.text(max_size=8),
)
MUTATION = st.one_of(
    st.tuples(st.just("delete_line"), _index),
    st.tuples(st.just("duplicate_line"), _index),
    st.tuples(st.just("swap_lines"), _index, _index),
    st.tuples(st.just("insert_line"), _index, _value),
    st.tuples(st.just("token"), _index, _index, _value),
    st.tuples(st.just("token"), _index, _index, _value),
    st.tuples(st.just("token"), _index, _index, _value),
    st.tuples(st.just("truncate"), _index),
    st.tuples(st.just("flip"), _index, st.integers(0, 7)),
    st.tuples(st.just("bom")),
    st.tuples(
        st.just("insert_bytes"),
        _index,
        st.one_of(
            st.sampled_from([b"\x00", b"\x1b", b"\xff\xfe", b"\x80", b"\x00" * 16]),
            st.binary(min_size=1, max_size=12),
        ),
    ),
    st.tuples(st.just("line_ends"), st.sampled_from([b"\r\n", b"\r", b"\n"])),
    st.tuples(st.just("empty")),
)
EXAMPLE = st.lists(MUTATION, min_size=1, max_size=3)
"""The mutations of one example; the seed files take turns (example k uses ``sources()[k % n]``)."""


def mutate(data: bytes, ops: Sequence[tuple]) -> bytes:
    """Apply the mutations ``ops`` (see `MUTATION`) to ``data`` in order."""
    for op in ops:
        name, args = op[0], op[1:]
        lines = data.splitlines(keepends=True)
        n = len(lines)
        if name == "delete_line" and n:
            del lines[args[0] % n]
        elif name == "duplicate_line" and n:
            i = args[0] % n
            lines.insert(i, lines[i])
        elif name == "swap_lines" and n:
            i, j = args[0] % n, args[1] % n
            lines[i], lines[j] = lines[j], lines[i]
        elif name == "insert_line":
            lines.insert(args[0] % (n + 1), args[1].encode("utf-8", "surrogatepass") + b"\n")
        elif name == "token" and n:
            i = args[0] % n
            tokens = list(re.finditer(rb"[^\s,]+", lines[i]))
            new = args[2].encode("utf-8", "surrogatepass")
            if tokens:
                m = tokens[args[1] % len(tokens)]
                lines[i] = lines[i][: m.start()] + new + lines[i][m.end() :]
            else:
                lines[i] = new + lines[i]
        elif name == "truncate":
            data = data[: args[0] % (len(data) + 1)]
            continue
        elif name == "flip" and data:
            pos = args[0] % len(data)
            data = data[:pos] + bytes([data[pos] ^ (1 << args[1])]) + data[pos + 1 :]
            continue
        elif name == "bom":
            data = b"\xef\xbb\xbf" + data
            continue
        elif name == "insert_bytes":
            pos = args[0] % (len(data) + 1)
            data = data[:pos] + args[1] + data[pos:]
            continue
        elif name == "line_ends":
            data = re.sub(rb"\r\n|\r|\n", args[0], data)
            continue
        elif name == "empty":
            data = b""
            continue
        data = b"".join(lines)
    return data
