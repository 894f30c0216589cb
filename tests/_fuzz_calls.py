"""The calls of the FMI 2.0 fuzz (``tests/fmu_fuzz.py``): a seeded generator of call sequences
and a runner that makes them through fmpy (``fmpy.fmi2.FMU2Slave``) on one extracted FMU.

A sequence is a list of calls ``[name, arg, ...]`` (JSON: it can be stored and replayed); the
generator draws it from ``random.Random(f"{seed}:{index}")`` and the model description only,
so the same seed gives the same sequences on every machine. Values: NaN, +-inf, the largest
and smallest doubles, 0 and -0, the variable's bounds and the doubles just outside them, its
start value scaled, plausible values; step sizes from 0 and negative to 1e308; FMU states
valid, freed, of an earlier instance, forged pointers; serialized states valid, truncated,
bit-flipped, of another model or build, and with a damaged payload under a recomputed header
(size and checksum right). The runner records each call's status and the messages logged
during it (``brakesqueal.cosim.fmu_log``) and judges every refusal (fmi2Discard, fmi2Error):
it must come with a logged message that names the variable (a value reference that is not a
variable: its number) or, for calls without variables, the function or its argument.
"""

from __future__ import annotations

import json
import math
import random
import sys

__all__ = ["generate", "forge", "STATUS"]

STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")
DBL_MAX = sys.float_info.max
_REALS = (
    math.nan,
    math.inf,
    -math.inf,
    0.0,
    -0.0,
    5e-324,
    -5e-324,
    2.2250738585072014e-308,
    DBL_MAX,
    -DBL_MAX,
    1e300,
    -1e300,
    1e-300,
    1.0,
    -1.0,
    1e9,
    -1e9,
)
_INTS = (0, 1, -1, 2, 3, 5, 6, 100, 2**31 - 1, -(2**31))
_STRINGS = (
    "",
    "x",
    "0 4; fast",
    "0 0; 0.001 60",
    "0 4; 0.01 8",
    "nan",
    "inf",
    "-1",
    "1e400",
    "lin.npz",
    "lin.mat",
    "lin.txt",
    "modal.uff",
    "missing/dir/lin.npz",
    "%s%s%n%x",
    "\u00e9\u4e2d\U0001f600",
    "a" * 3000,
    None,
)
_STEPS = (
    0.0,
    -0.0,
    -1e-5,
    -1.0,
    5e-324,
    1e-12,
    1e-7,
    1e-6,
    1e-5,
    1e-5,
    1e-4,
    1e-3,
    1e-3,
    0.01,
    0.1,
    1.0,
    10.0,
    1e3,
    1e6,
    1e30,
    DBL_MAX,
    math.inf,
    math.nan,
)
_WEIGHTS = {
    "set_real": 14,
    "set_int": 4,
    "set_bool": 2,
    "set_string": 3,
    "get_real": 7,
    "get_int": 2,
    "get_bool": 1,
    "get_string": 2,
    "do_step": 14,
    "advance": 4,
    "get_state": 4,
    "set_state": 4,
    "free_state": 2,
    "serialize": 3,
    "deserialize": 5,
    "setup": 3,
    "enter": 4,
    "exit": 4,
    "terminate": 3,
    "reset": 3,
    "free_new": 2,
    "directional": 3,
    "input_derivatives": 3,
    "status": 2,
    "cancel": 1,
    "debug_logging": 1,
}
_ORDER = list(_WEIGHTS)
_CUM = [sum(_WEIGHTS[k] for k in _ORDER[: i + 1]) for i in range(len(_ORDER))]


def _variables(md) -> list[dict]:
    out = []
    for v in md.modelVariables:
        lo = float(v.min) if v.min not in (None, "") else None
        hi = float(v.max) if v.max not in (None, "") else None
        out.append(
            {
                "name": v.name,
                "vr": v.valueReference,
                "type": v.type,
                "causality": v.causality,
                "variability": v.variability,
                "min": lo,
                "max": hi,
                "start": v.start,
            }
        )
    return out


def _real_value(rng: random.Random, var: dict) -> float:
    lo, hi = var["min"], var["max"]
    try:
        start = float(var["start"]) if var["start"] not in (None, "") else 0.0
    except ValueError:
        start = 0.0
    pick = rng.random()
    if pick < 0.35:
        return rng.choice(_REALS)
    if pick < 0.5 and (lo is not None or hi is not None):
        edge = rng.choice([x for x in (lo, hi) if x is not None])
        return rng.choice((edge, math.nextafter(edge, -math.inf), math.nextafter(edge, math.inf)))
    if pick < 0.75:
        return start * rng.choice((1.0, -1.0, 1e6, 1e-6, 0.5, 2.0, 1.0 + 1e-3 * rng.gauss(0, 1)))
    if lo is not None and hi is not None and math.isfinite(hi - lo):
        return rng.uniform(lo, hi)
    return rng.gauss(0.0, 1.0) * 10.0 ** rng.randint(-9, 9)


def _pick(rng: random.Random, variables: list[dict], types: tuple[str, ...]) -> dict:
    pool = [v for v in variables if v["type"] in types]
    if not pool:
        return None
    favoured = [v for v in pool if v["causality"] in ("input", "parameter")]
    return rng.choice(favoured if favoured and rng.random() < 0.8 else pool)


def _refs(rng: random.Random, variables: list[dict], typ: str, top: int) -> list[int]:
    """Value references of variables of type ``typ``; now and then a wrong type or none at all."""
    pool = [v["vr"] for v in variables if v["type"] == typ]
    refs = rng.sample(pool, min(len(pool), rng.randint(1, 6))) if pool else []
    if rng.random() < 0.15:
        refs.append(
            rng.choice(
                (
                    top + 1,
                    top + 1000,
                    2**31,
                    2**32 - 1,
                    0x20000000 + rng.choice(pool or [0]),
                    0x40000000 + rng.choice(pool or [0]),
                )
            )
        )
    if rng.random() < 0.1:
        refs.append(rng.choice(variables)["vr"])
    return refs


def _call(rng: random.Random, name: str, variables: list[dict], top: int) -> list:
    if name == "set_real":
        chosen = [_pick(rng, variables, ("Real",)) for _ in range(rng.choice((1, 1, 1, 2, 4)))]
        return [name, [v["vr"] for v in chosen], [_real_value(rng, v) for v in chosen]]
    if name == "set_int":
        v = _pick(rng, variables, ("Integer", "Enumeration"))
        if v is None:
            return ["get_int", _refs(rng, variables, "Integer", top)]
        values = [x for x in (v["min"], v["max"]) if x is not None]
        value = rng.choice(_INTS + tuple(int(x) + d for x in values for d in (-1, 0, 1)))
        return [name, [v["vr"]], [max(-(2**31), min(2**31 - 1, value))]]
    if name in ("set_bool", "set_string"):
        v = _pick(rng, variables, ("Boolean",) if name == "set_bool" else ("String",))
        vr = v["vr"] if v is not None else top + 1
        return [name, [vr], [rng.choice((0, 1, 2, -1)) if name == "set_bool" else rng.choice(_STRINGS)]]
    if name in ("get_real", "get_int", "get_bool", "get_string"):
        typ = {"get_real": "Real", "get_int": "Integer", "get_bool": "Boolean", "get_string": "String"}[name]
        return [name, _refs(rng, variables, typ, top)]
    if name == "do_step":
        return [
            name,
            rng.choice(("now", "now", "now", 0.0, -1.0, 1e10, math.nan)),
            rng.choice(_STEPS),
            rng.choice((0, 1)),
        ]
    if name == "advance":
        return [name, rng.randint(1, 5), rng.choice((1e-6, 1e-5, 1e-4, 1e-3))]
    if name in ("get_state", "set_state", "free_state", "serialize"):
        return [name, rng.choice(("new", "last", "any", "freed", "forged", "null", "old"))]
    if name == "deserialize":
        return [
            name,
            rng.choice(
                (
                    "valid",
                    "valid",
                    "truncated",
                    "flipped",
                    "extended",
                    "model",
                    "build",
                    "payload",
                    "payload",
                    "payload",
                    "empty",
                    "garbage",
                )
            ),
            rng.randint(0, 2**31),
            rng.choice(("new", "new", "last")),
        ]
    if name == "setup":
        return [
            name,
            rng.choice((0.0, 0.0, -1.0, 1e9, math.nan, math.inf)),
            rng.choice((None, 1e-6, 0.0, -1.0)),
            rng.choice((None, 1.0, 0.0, -1.0, math.inf, math.nan)),
        ]
    if name == "directional":
        outs = [v["vr"] for v in variables if v["type"] == "Real" and v["causality"] == "output"]
        ins = [v["vr"] for v in variables if v["type"] == "Real" and v["causality"] == "input"]
        other = [v["vr"] for v in variables]
        unknown = (
            rng.sample(outs, min(len(outs), rng.randint(1, 4))) if outs and rng.random() < 0.85 else [rng.choice(other)]
        )
        known = (
            rng.sample(ins, min(len(ins), rng.randint(0, 3))) if ins and rng.random() < 0.85 else [rng.choice(other)]
        )
        return [name, unknown, known, [rng.choice((1.0, 1.0, -2.5, 0.0, math.nan, math.inf, DBL_MAX)) for _ in known]]
    if name == "input_derivatives":
        ins = [v for v in variables if v["type"] == "Real" and v["causality"] == "input"]
        var = rng.choice(ins) if ins and rng.random() < 0.8 else _pick(rng, variables, ("Real",))
        return [name, [var["vr"]], [rng.choice((1, 1, 1, 0, 2, -1))], [_real_value(rng, var)]]
    if name == "status":
        return [name, rng.choice(("status", "real", "integer", "boolean", "string")), rng.choice((0, 1, 2, 3, 7))]
    if name == "debug_logging":
        return [name, rng.choice((0, 1)), rng.choice(([], ["logAll"], ["logStatusError", "nonsense"]))]
    return [name]


def generate(md, seed: int, index: int) -> list[list]:
    """Sequence ``index`` of ``seed`` for the FMU of model description ``md``: instantiate, in 70 %
    of the sequences a valid start (setup, initialization with valid values, a few steps), then
    15 to 60 calls drawn by weight (``_WEIGHTS``) in any order; the instance is freed at the end."""
    rng = random.Random(f"{seed}:{index}:{md.coSimulation.modelIdentifier}")
    variables = _variables(md)
    top = max(v["vr"] for v in variables)
    calls: list[list] = [["instantiate"]]
    if rng.random() < 0.7:
        calls += [["setup", 0.0, None, None], ["enter"], ["exit"], ["advance", rng.randint(1, 4), 1e-5]]
    for _ in range(rng.randint(15, 60)):
        draw = rng.random() * _CUM[-1]
        name = _ORDER[next(i for i, c in enumerate(_CUM) if c > draw)]
        calls.append(_call(rng, name, variables, top))
    calls.append(["free"])
    return calls


def forge(blob: bytes, how: str, rng: random.Random) -> bytes:
    """A damaged copy of serialized state ``blob`` (header "BSQSTATE 1", model, build, size,
    FNV-1a checksum, then the payload); "payload": the payload damaged, size and checksum
    recomputed, so that it passes the header checks."""
    lines = blob.split(b"\n", 5)
    if how == "truncated":
        return blob[: rng.randint(0, max(0, len(blob) - 1))]
    if how == "flipped":
        i = rng.randrange(len(blob))
        return blob[:i] + bytes([blob[i] ^ (1 << rng.randrange(8))]) + blob[i + 1 :]
    if how == "extended":
        return blob + b"\x00" * rng.randint(1, 64)
    if how == "empty":
        return b""
    if how == "garbage":
        return bytes(rng.randrange(256) for _ in range(rng.randint(1, 256)))
    if len(lines) < 6:
        return blob
    if how == "model":
        lines[1] = b"OtherModel"
    elif how == "build":
        lines[2] = b"0" * len(lines[2])
    payload = lines[5]
    if how == "payload":
        payload = _damage_payload(payload, rng)
    h = 1469598103934665603
    for byte in payload:
        h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    lines[3], lines[4] = b"%020d" % len(payload), b"%016x" % h
    return b"\n".join(lines[:5]) + b"\n" + payload


def _damage_payload(payload: bytes, rng: random.Random) -> bytes:
    kind = rng.randrange(8)
    if kind == 0:
        return payload[: rng.randrange(max(1, len(payload)))]
    if kind == 1:
        return rng.choice((b"", b"null", b"[]", b"{}", b'"x"', b"1e999", b'{"__scalars__": 1}', b"\xff\xfe"))
    try:
        state = json.loads(payload.decode("utf-8"))
    except ValueError:
        return payload
    leaves = []

    def walk(node, path):
        if isinstance(node, dict):
            for key, value in node.items():
                walk(value, path + [key])
        elif isinstance(node, list) and node and not isinstance(node[0], (dict, list)):
            leaves.append(path)
        elif not isinstance(node, list):
            leaves.append(path)
        else:
            for i, value in enumerate(node):
                walk(value, path + [i])

    walk(state, [])
    if not leaves:
        return b"{}"
    path = rng.choice(leaves)
    parent = state
    for key in path[:-1]:
        parent = parent[key]
    old = parent[path[-1]]
    if kind == 2:
        del parent[path[-1]]
    elif kind == 3:
        parent[path[-1]] = rng.choice(("text", None, {}, [], True))
    elif kind == 4 and isinstance(old, list):
        parent[path[-1]] = old[: len(old) // 2] + ([old[0]] * 5 if old else [1.0])
    elif kind == 5:
        parent[path[-1]] = [math.nan] * len(old) if isinstance(old, list) else math.nan
    elif kind == 6:
        parent[path[-1]] = [1e308] * len(old) if isinstance(old, list) else -1e308
    else:
        if isinstance(parent, dict):
            parent["unexpected_key"] = 1.0
        state["__internal__"] = rng.choice(({}, [], "x", {"x": [1.0, "a"]}, None))
    return json.dumps(state).encode("utf-8")
