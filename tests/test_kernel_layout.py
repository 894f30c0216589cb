"""The ctypes mirror of the stepping kernel's structures (assembly/kernel.py) against the C layout,
field by field: every field's offset and size as ctypes lays it out against ``offsetof`` /
``sizeof`` of the C compiler (``bs_layout`` of assembly/_kernel_layout.c), for the default build
and larger size classes (``KernelSizes``); the layout tables against the declarations of
assembly/_kernel_structs.h; the named status codes against the C enums. Expected values: the C
compiler's layout (a second implementation of the same declarations)."""

import ctypes
import re
from pathlib import Path

import pytest

from brakesqueal.assembly import kernel
from brakesqueal.assembly.kernel import (
    DEFAULT_SIZES,
    MIRRORED,
    AdvanceStatus,
    KernelSizes,
    Model,
    kernel_layout,
    layout_faults,
    load_kernel,
    state_types,
)

pytestmark = pytest.mark.conformance

SOURCE = Path(kernel.__file__).parent
# the default build; the 64-node class of tests/test_nodal_brake.py; the class KernelSizes.fitting
# gives 104 nodes and 2 masses (128 nodes)
BUILDS = [
    DEFAULT_SIZES,
    KernelSizes(maxm=200, maxnc=64, maxmass=32, maxn=256, maxnd=128),
    KernelSizes.fitting(60, 30, 104, 208, 2),
]


def _declared(structure: str) -> list[str]:
    """The field names of a structure in the order _kernel_structs.h declares them."""
    text = re.sub(r"/\*.*?\*/", "", (SOURCE / "_kernel_structs.h").read_text(), flags=re.S)
    body = re.search(r"typedef struct \{([^{}]*)\} %s;" % structure, text).group(1)
    return [
        re.search(r"(\w+)\s*(\[[^\]]*\]\s*)*$", part.strip()).group(1)
        for decl in body.split(";")
        if decl.strip()
        for part in decl.split(",")
    ]


@pytest.mark.parametrize("sizes", BUILDS, ids=lambda s: f"maxnc{s.maxnc}")
def test_every_mirrored_field_has_the_c_offset_and_size(sizes):
    """Each field of Model, NewtonMat and State of the build: the same name at the same position,
    ctypes' offset and size equal to offsetof / sizeof in the library compiled with the build's
    -D flags, and the structures' sizes equal (load_kernel checks the same at every load)."""
    lib = load_kernel(sizes=sizes)
    for structure, mirror in zip(MIRRORED, (Model, *state_types(sizes))):
        total, c_fields = kernel_layout(lib, structure)
        assert [name for name, _, _ in c_fields] == [name for name, _ in mirror._fields_], structure
        for name, offset, size in c_fields:
            field = getattr(mirror, name)
            assert (field.offset, field.size) == (offset, size), f"{structure}.{name}"
        assert total == ctypes.sizeof(mirror), structure
    assert layout_faults(lib, sizes) == []


def test_layout_tables_list_the_declared_fields():
    """bs_layout's tables name every field of _kernel_structs.h in declaration order, no other
    (so that a field added to a structure but not to the table or the mirror fails above); their
    offsets increase and each field fits before the next."""
    lib = load_kernel()
    for structure in MIRRORED:
        total, c_fields = kernel_layout(lib, structure)
        assert [name for name, _, _ in c_fields] == _declared(structure), structure
        ends = [offset + size for _, offset, size in c_fields]
        assert all(end <= nxt for end, (_, nxt, _) in zip(ends, c_fields[1:])) and ends[-1] <= total


def test_the_check_sees_a_wrong_mirror(monkeypatch):
    """A mirror with two fields of the same type swapped (n_modes <-> n_disc_modes: the size check
    alone passes) and one with a field's type wrong (int for a double) are reported by name."""
    lib = load_kernel()
    fields = list(Model._fields_)
    fields[0], fields[1] = fields[1], fields[0]
    swapped = type("Swapped", (ctypes.Structure,), {"_fields_": fields})
    assert ctypes.sizeof(swapped) == ctypes.sizeof(Model)
    monkeypatch.setattr(kernel, "Model", swapped)
    assert any("n_modes" in f for f in layout_faults(lib)), layout_faults(lib)
    typed = [(n, ctypes.c_int) if n == "omega_ref" else (n, t) for n, t in Model._fields_]
    monkeypatch.setattr(kernel, "Model", type("Typed", (ctypes.Structure,), {"_fields_": typed}))
    assert any("omega_ref" in f for f in layout_faults(lib)), layout_faults(lib)


def test_status_codes_are_the_c_enums():
    """kernel.AdvanceStatus has the names and values of enum advance_status of _kernel.c, and the
    kernel returns no bare code: every return of advance() is a named status."""
    text = (SOURCE / "_kernel.c").read_text()
    enum = re.search(r"enum advance_status \{([^}]*)\}", text).group(1)
    c_codes = {name: int(value) for name, value in re.findall(r"ADVANCE_(\w+) = (-?\d+)", enum)}
    assert c_codes == {s.name: s.value for s in AdvanceStatus}
    body = text[text.index("static int advance(") : text.index("int bs_advance(")]
    assert re.findall(r"return ([^;]+);", body) and all(
        r.startswith("ADVANCE_") for r in re.findall(r"return ([^;]+);", body)
    )
