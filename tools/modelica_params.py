"""Write the parameter declarations and asserts of the Modelica library from the parameter schema.

The friction laws (``modelica/BrakeSqueal/Components/FrictionLaws/*.mo``) and the line contact
(``Components/LineContact.mo``) hold their parameters between ``// schema:KEY`` and
``// /schema`` and their range asserts between ``// schema-asserts:KEY`` and ``// /schema``;
both are generated from the tables of brakesqueal.schema (``KEY``: a friction law of
``components.friction.FRICTION_PARAMS`` or ``contact``), so names, defaults, docs and ranges
are the ones the Python components validate with, and every assert's text is the Python
ParameterError's. ``tests/test_modelica_schema.py`` checks that the committed files are the
generated ones.

Usage: ``python tools/modelica_params.py [--check]``.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

from brakesqueal.components.contact import CONTACT_PARAMS
from brakesqueal.components.friction import FRICTION_PARAMS
from brakesqueal.schema import Param, ParamTable

LIBRARY = Path(__file__).resolve().parents[1] / "modelica" / "BrakeSqueal" / "Components"
FILES = {
    "constant": "FrictionLaws/Constant.mo",
    "smoothed_coulomb": "FrictionLaws/SmoothCoulomb.mo",
    "stribeck": "FrictionLaws/Stribeck.mo",
    "pilipchuk_ibrahim": "FrictionLaws/PilipchukIbrahim.mo",
    "thesis": "FrictionLaws/Thesis.mo",
    "contact": "LineContact.mo",
}
# the contact's keys the Modelica line contact has (the location is in the exported pin data)
TABLES = {**FRICTION_PARAMS, "contact": CONTACT_PARAMS.select(*(n for n in CONTACT_PARAMS.names if n != "location"))}
_TYPES = {
    "-": "BrakeSqueal.Units.SI.PerUnit",
    "m": "BrakeSqueal.Units.SI.Length",
    "m/s": "BrakeSqueal.Units.SI.Velocity",
    "N/m^2": "BrakeSqueal.Units.StiffnessPerLength",
    "N s/m^2": "BrakeSqueal.Units.DampingPerLength",
    "deg": "BrakeSqueal.Units.NonSI.Angle_deg",
}
_BLOCK = re.compile(r"(  // schema(-asserts)?:(\w+)\n)(.*?)(  // /schema)", re.S)


def _number(x: float) -> str:
    return repr(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


def _declaration(p: Param) -> str:
    if p.kind == "bool":
        kind, value = "Boolean", "true" if p.default else "false"
    elif p.kind == "int":
        kind, value = "Integer", str(p.default)
    else:
        kind, value = _TYPES[p.unit], _number(p.default)
    return f'  parameter {kind} {p.name} = {value} "{p.doc.replace(chr(34), chr(39))}";\n'


def _assert(cond: str, key: str, name: str, rule: str) -> str:
    return f'  assert({cond}, "{key} = " + String({name}) + " is invalid: {rule}");\n'


def _asserts(p: Param, key: str) -> str:
    """The asserts of one parameter, in the order and with the words of Param.check."""
    u = f" {p.unit}" if p.unit not in ("-", "1") else ""
    out, guard = "", ""
    if p.sign == "positive":
        out += _assert(f"{p.name} > 0", key, p.name, f"must be > 0{u}")
        guard = f"{p.name} <= 0 or "
    elif p.sign == "nonnegative":
        out += _assert(f"{p.name} >= 0", key, p.name, f"must be >= 0{u}")
        guard = f"{p.name} < 0 or "
    parts = []
    if math.isfinite(p.lo):
        parts.append(f"{p.name} {'>' if p.lo_open else '>='} {_number(p.lo)}")
    if math.isfinite(p.hi):
        parts.append(f"{p.name} {'<' if p.hi_open else '<='} {_number(p.hi)}")
    if parts:  # the sign rule, when it fails, speaks first (guard), as in Python
        left, right = "(" if p.lo_open else "[", ")" if p.hi_open else "]"
        rule = f"must lie in {left}{p.lo:g}, {p.hi:g}{right}{u}"
        cond = " and ".join(parts)
        out += _assert(f"{guard}({cond})" if guard else cond, key, p.name, rule)
    return out


def generated(text: str) -> str:
    """``text`` with every marked block written from its table."""

    def block(m):
        table: ParamTable = TABLES[m.group(3)]
        if m.group(2):
            body = "".join(_asserts(p, table.key(p.name)) for p in table)
        else:
            body = "".join(_declaration(p) for p in table)
        return m.group(1) + body + m.group(5)

    return _BLOCK.sub(block, text)


def main(argv: list[str]) -> int:
    differ = False
    for rel in FILES.values():
        path = LIBRARY / rel
        text = path.read_text()
        new = generated(text)
        differ |= new != text
        if "--check" not in argv:
            path.write_text(new)
    return 1 if differ and "--check" in argv else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
