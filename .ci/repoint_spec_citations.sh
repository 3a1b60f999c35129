#!/usr/bin/env bash
# Repoint citations of the external SPHysics reference (sphysics_reference.md, by section
# number, also bare "§N.M" in code that meant it) to the project's own specification
# (docs/spec/<page>.md §<name>). Idempotent: rerun it after merging branches that still
# cite the old numbers. Citations of other documents (validation_reference, CF, Toro,
# design.md) are left alone. tests/test_spec_citations.py checks the result.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
S=docs/spec

# section number -> page and heading (longer numbers first is not needed: each pattern
# requires a non-digit after the number)
MAP="
1.2 generator.md §layout
1.3 clocks.md §loop
1.4 numerics.md §neighbours
1.5 options.md §codes
2.1 numerics.md §kernels
2.2 numerics.md §pairs
2.3 numerics.md §eos
2.4 numerics.md §dbc
2.5 numerics.md §corrections
2.6 numerics.md §neighbours
2.7 numerics.md §integrators
2.8 numerics.md §timestep
2.9 numerics.md §filters
2.10 numerics.md §repulsive
2.11 numerics.md §periodic
2.12 riemann.md §riemann
2.13 bodies.md §bodies
3.1 casefile.md §records
3.2 casefile.md §grammar
4.1 formats.md §INDAT
4.2 formats.md §IPART
4.3 formats.md §NORMALS
4.4 formats.md §objects
4.5 formats.md §external
5.1 formats.md §PART
5.2 formats.md §DT
5.3 formats.md §ENERGY
5.4 formats.md §misc-outputs
5.5 clocks.md §legacy-restart
5.6 clocks.md §detail
6.1 motion.md §paddles
6.2 motion.md §gate
6.3 generator.md §beach
6.4 generator.md §body-particles
6.5 motion.md §wedge
6.6 generator.md §other-inputs
3 casefile.md §grammar
4 formats.md §inputs
5 formats.md §outputs
6 generator.md §generator
7 options.md §constants
"

args=(
  # protect the section signs of other documents
  -e 's/(validation_reference(\.md)?`{0,2}) §/\1 @SECT@/g'
  -e 's/(CF|Toro 2009|design guide|design\.md) §/\1 @SECT@/g'
  # the reference named without a section
  -e "s|\`\.\./docs/sphysics_reference\.md\`|\`$S/formats.md\`|g"
  -e "s|sphysics_reference\.md, \"known defects\"|$S/compat.md §defects|g"
  # drop the file name: its sections become bare numbers, mapped below (a name that ends a
  # line is dropped too: its section number starts the next line)
  -e 's/`{0,2}sphysics_reference\.md`{0,2} §/§/g'
  -e 's/ ?`{0,2}sphysics_reference\.md`{0,2}$//'
  # ranges and phrases first
  -e "s|§5\.2–§5\.4|$S/formats.md §DT, $S/formats.md §ENERGY, $S/formats.md §misc-outputs|g"
  -e "s|§6\.1-6\.2|$S/motion.md §paddles, $S/motion.md §gate|g"
  -e "s|§2\.2-2\.5|$S/numerics.md §pairs, $S/numerics.md §eos, $S/numerics.md §dbc, $S/numerics.md §corrections|g"
  -e "s|§2\.13 \"When the update runs\"|$S/bodies.md §body-update|g"
  -e "s|§2\.13 \"Update\", steps 1-5|$S/bodies.md §body-update|g"
  -e "s|§2\.13 step 5|$S/bodies.md §body-update|g"
  -e "s|§2\.13, update step 3|$S/bodies.md §friction|g"
  -e "s|([Bb]ed friction[^§]{0,60})§2\.13|\1$S/bodies.md §friction|g"
  -e "s|(b's normal \()§2\.13|\1$S/bodies.md §contact|g"
  -e "s|(contact force of )§2\.13|\1$S/bodies.md §contact|g"
  -e "s|(worked by hand from )§2\.12|\1$S/riemann.md §muscl|g"
  -e "s|(minmod limiter[^§]{0,40})§2\.12|\1$S/riemann.md §muscl|g"
  -e "s|(HLLC[^§]{0,40})§2\.12|\1$S/riemann.md §hllc|g"
  -e "s|(Parshikov; )§2\.12|\1$S/riemann.md §parshikov|g"
  -e "s|(Vila; )§2\.12|\1$S/riemann.md §vila|g"
)
while read -r num page sect; do
  [ -n "$num" ] || continue
  re=${num//./\\.}
  args+=(-e "s#§${re}([^0-9.]|\.[^0-9]|\.\$|\$)#$S/$page $sect\1#g")
done <<< "$MAP"
args+=(-e 's/@SECT@/§/g')

mapfile -t files < <(git grep -l -I -E 'sphysics_reference|§' -- . ':!docs/spec' ':!.ci/repoint_spec_citations.sh')
[ "${#files[@]}" -gt 0 ] || exit 0
sed -E -i "${args[@]}" "${files[@]}"
printf 'repointed citations in %d files\n' "${#files[@]}"

# Longer citations can push comment and docstring lines past the line limits (ruff: 110,
# gfortran free form: 132): break such a line at its last blank before the limit and
# continue the comment or docstring on the next line with the same indentation.
python3 - "${files[@]}" <<'PY'
import io, re, sys, tokenize

def blank_before(body, lo, limit):
    """The last blank in body[lo:limit + 1] that does not split a citation from its section."""
    cut = body.rfind(" ", lo, limit + 1)
    while cut > lo and body[cut + 1:cut + 2] == "\u00a7":
        cut = body.rfind(" ", lo, cut)
    return cut

def reflow_python(lines, limit=110):
    src = "".join(lines)
    kinds = {}  # line number -> (token type, start column, token start line)
    try:
        for tok in tokenize.generate_tokens(io.StringIO(src).readline):
            if tok.type in (tokenize.COMMENT, tokenize.STRING):
                for row in range(tok.start[0], tok.end[0] + 1):
                    kinds.setdefault(row, []).append(tok)
    except (tokenize.TokenError, SyntaxError):
        return lines, []
    out, left = [], []
    for n, line in enumerate(lines, 1):
        body = line.rstrip("\n")
        if len(body) > limit:
            cut = blank_before(body, 0, limit)
            indent = re.match(r"\s*", body).group()
            tok = next((t for t in kinds.get(n, []) if (t.start[0] < n or t.start[1] < cut)
                        and (t.end[0] > n or t.end[1] > cut)), None)
            prefix = None
            if cut > len(indent) and tok is not None:
                if tok.type == tokenize.COMMENT:
                    prefix = indent + "# "
                elif tok.string.startswith(('"""', "'''")) or tok.start[0] != tok.end[0]:
                    prefix = indent
            if prefix is None:
                left.append(n)
            while prefix is not None and len(body) > limit:
                cut = blank_before(body, len(prefix), limit)
                if cut <= len(prefix):
                    left.append(n)
                    break
                out.append(body[:cut].rstrip() + "\n")
                body = prefix + body[cut + 1:].lstrip()
        out.append(body + "\n" if line.endswith("\n") else body)
    return out, left

def reflow_fortran(lines, limit=132):
    out, left = [], []
    for n, line in enumerate(lines, 1):
        body = line.rstrip("\n")
        while len(body) > limit:
            bang = body.find("!")
            cut = blank_before(body, 0, limit)
            if bang < 0 or cut <= bang:
                left.append(n)
                break
            indent = re.match(r"\s*", body).group()
            marker = "!>" if body[bang:bang + 2] == "!>" and not body[:bang].strip() else "!"
            out.append(body[:cut].rstrip() + "\n")
            body = indent + marker + " " + body[cut + 1:].lstrip()
        out.append(body + "\n" if line.endswith("\n") else body)
    return out, left

for path in sys.argv[1:]:
    if not path.endswith((".py", ".f90")):
        continue
    with open(path, encoding="utf-8") as fh:
        lines = fh.readlines()
    new, left = (reflow_python if path.endswith(".py") else reflow_fortran)(lines)
    if new != lines:
        with open(path, "w", encoding="utf-8") as fh:
            fh.writelines(new)
    for n in left:
        print(f"{path}:{n}: still longer than the line limit (shorten by hand)")
PY
