#!/usr/bin/env python3
"""The validation table of docs/validation.md, from the output of `ebullition validate --json`.

Usage:
    cargo run --release -p ebullition -- validate --json > v.json
    python3 docs/tools/validation_table.py v.json
    cargo run --release -p ebullition -- validate --quick --json | python3 docs/tools/validation_table.py

Reads the JSON array that `validate --json` prints (one element per check, with the keys
"case", "quantity", "value", "reference", "error", "error_kind", "tolerance", "pass",
"params") from the file named as the argument, or from stdin, and prints a Markdown table with
the columns case, quantity, value, reference, error, tolerance and pass. Values and errors
get four significant digits, references and tolerances their shortest exact form where it is
short; a missing value (JSON null) prints as an en dash, a report-only check (no tolerance) as
"report". The case id is printed once for its first check. Exit status: 0, or 1
if any check failed, 2 if the input is not such an array.

Python 3 standard library only.
"""

import json
import math
import sys

COLUMNS = ("case", "quantity", "value", "reference", "error", "tolerance", "pass")
DIGITS = 4


def number(x, digits=DIGITS):
    """A number in `digits` significant digits: fixed notation for 1e-3 <= |x| < 1e5,
    scientific otherwise; integers stay integers; None and non-finite values as a dash."""
    if x is None or isinstance(x, bool):
        return "–"
    if isinstance(x, int):
        return str(x)
    if not isinstance(x, float):
        return str(x)
    if not math.isfinite(x):
        return "–"
    if x == 0.0:
        return "0"
    a = abs(x)
    if 1e-3 <= a < 1e5:
        decimals = max(digits - 1 - math.floor(math.log10(a)), 0)
        s = f"{x:.{decimals}f}"
        if "." in s:
            s = s.rstrip("0").rstrip(".")
        return s
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def exact(x):
    """A reference or tolerance: its shortest round-trip form when that is short (17.3,
    1.000001, 4.4e-11), else four significant digits."""
    if isinstance(x, float) and math.isfinite(x) and x != 0.0:
        s = repr(x)
        if len(s) <= 10:
            return s[:-2] if s.endswith(".0") else s.replace("e-0", "e-").replace("e+", "e")
    return number(x)


def cell(text):
    """Escapes what would break a Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def error_text(check):
    e = check.get("error")
    if e is None:
        return "–"
    s = number(e)
    if check.get("error_kind") == "relative" and check.get("reference") is not None:
        s += " (rel.)"
    return s


def tolerance_text(check):
    t = check.get("tolerance")
    if t is None:
        return "report"
    params = check.get("params") or {}
    if t == 0 and "lower" in params and "upper" in params:
        return f"in [{exact(params['lower'])}, {exact(params['upper'])}]"
    return exact(t)


def rows(checks):
    previous = None
    for c in checks:
        case = c.get("case", "")
        yield (
            f"`{case}`" if case != previous else "",
            cell(c.get("quantity", "")),
            number(c.get("value")),
            exact(c.get("reference")),
            error_text(c),
            tolerance_text(c),
            "pass" if c.get("pass") else "**FAIL**",
        )
        previous = case


def table(checks):
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(r) + " |" for r in rows(checks)]
    return "\n".join(lines)


def main(argv):
    if len(argv) > 2 or (len(argv) == 2 and argv[1] in ("-h", "--help")):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        if len(argv) == 2 and argv[1] != "-":
            with open(argv[1], encoding="utf-8") as f:
                data = json.load(f)
        else:
            data = json.load(sys.stdin)
    except (OSError, ValueError) as e:
        print(f"error: cannot read the validate --json output: {e}", file=sys.stderr)
        return 2
    if not isinstance(data, list) or not all(isinstance(c, dict) for c in data):
        print("error: expected a JSON array of checks (validate --json)", file=sys.stderr)
        return 2
    try:
        print(table(data))
    except BrokenPipeError:
        return 0
    failed = sum(1 for c in data if not c.get("pass"))
    cases = {c.get("case") for c in data}
    failed_cases = {c.get("case") for c in data if not c.get("pass")}
    print()
    print(f"{len(data)} checks in {len(cases)} cases; "
          f"{len(cases) - len(failed_cases)} of {len(cases)} cases passed"
          + (f" ({failed} checks failed)" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
