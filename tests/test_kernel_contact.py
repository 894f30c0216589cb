"""The node-parallel contact law of the kernel's low-rank Newton (assembly/_kernel_contact.c):
its branch-free arctangent against numpy's, mu(V), dmu/dV against the scalar law of the kernel
(bs_friction, glibc's atan) and the closed form of eq. (5.5), and d2mu/dV2 (the Taylor remainder
that lets the Newton stop without a last law evaluation) against differences of dmu/dV."""

import ctypes

import numpy as np
import pytest

from brakesqueal.assembly.kernel import LAW_IDS, load_kernel
from brakesqueal.components.friction import FRICTION_LAWS, ThesisFriction

pytestmark = pytest.mark.validation

_PTR = ctypes.POINTER(ctypes.c_double)
_EPS = np.finfo(float).eps


def _p(a):
    return a.ctypes.data_as(_PTR)


def _lib():
    lib = load_kernel()
    lib.bs_atan.argtypes = [ctypes.c_int, _PTR, _PTR]
    lib.bs_atan.restype = None
    lib.bs_friction_n.argtypes = [ctypes.c_int, _PTR, ctypes.c_int, _PTR, _PTR, _PTR, _PTR]
    lib.bs_friction_n.restype = None
    return lib


def _law(lib, fn, law, v):
    """mu, dmu (and d2mu from the node-parallel law) at v"""
    ident, names = LAW_IDS[law.name]
    p = np.array([getattr(law, k) for k in names], float)
    out = [np.empty_like(v) for _ in range(3 if fn == "bs_friction_n" else 2)]
    getattr(lib, fn)(ident, _p(p), v.size, _p(v), *[_p(o) for o in out])
    return out


def _velocities():
    """V = (Omega r + s') / V0 over both sliding directions, the steep region |V| < 1e-3 of
    (5.5) and far out (|V| up to 1e3)"""
    a = np.logspace(-9, 3, 4001)
    return np.concatenate([-a[::-1], [0.0], a, np.linspace(-5.0, 5.0, 10001)])


def test_arctangent_within_two_ulp_of_numpy():
    """Cephes' atan states a peak relative error of 2.4e-16 (about 1.1 eps) over -10..10; with
    numpy's own rounding (0.5 ulp) the two may differ by 2 eps relative. Checked over 1e-300..1e300,
    both signs, and at the reduction boundaries 0.66 and tan(3 pi / 8)."""
    lib = _lib()
    a = np.concatenate(
        [
            np.logspace(-300, 300, 60001),
            np.linspace(0.0, 10.0, 100001),
            np.nextafter(0.66, [0.0, 1.0]),
            [0.66],
            np.nextafter(np.tan(3 * np.pi / 8), [0.0, 10.0]),
            [np.tan(3 * np.pi / 8)],
            [np.inf],
        ]
    )
    x = np.concatenate([-a, a])
    y = np.empty_like(x)
    lib.bs_atan(x.size, _p(x), _p(y))
    ref = np.arctan(x)
    assert np.all(np.abs(y - ref) <= 2 * _EPS * np.abs(ref))
    assert np.all(np.signbit(y) == np.signbit(x))


def test_node_parallel_thesis_law_equals_the_scalar_law():
    """Eq. (5.5) node-parallel (arctangent above, 1 / den reused) against the kernel's scalar law
    and against the closed form (components.friction). The low-rank Newton converges to
    newton_tol = 1e-6 N on the nodal forces mu P~ with P~ below the 98 N load: mu to 1e-15 absolute
    (rounding of the terms of size mu_d = 0.15) keeps the forces 1e-13 N apart, 1e-7 of that
    tolerance; dmu/dV only enters the Newton tangent, held to 1e-13 relative."""
    lib = _lib()
    v = _velocities()
    law = ThesisFriction()
    mu, dmu, _ = _law(lib, "bs_friction_n", law, v)
    mu_s, dmu_s = _law(lib, "bs_friction", law, v)
    np.testing.assert_allclose(mu, mu_s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dmu, dmu_s, rtol=1e-13, atol=0)
    np.testing.assert_allclose(mu, law.mu(v), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(dmu, law.dmu(v), rtol=1e-10, atol=1e-12 * np.abs(law.dmu(v)).max())


@pytest.mark.parametrize("name", sorted(set(FRICTION_LAWS) - {"thesis"}))
def test_node_parallel_other_laws_are_the_scalar_law(name):
    """The other laws go through the scalar friction(): identical numbers."""
    lib = _lib()
    v = _velocities()
    law = FRICTION_LAWS[name]()
    mu, dmu, d2mu = _law(lib, "bs_friction_n", law, v)
    mu_s, dmu_s = _law(lib, "bs_friction", law, v)
    assert np.array_equal(mu, mu_s) and np.array_equal(dmu, dmu_s)
    # no second derivative (NaN: the Newton then always evaluates the law) but for the constant law
    assert np.all(d2mu == 0.0) if name == "constant" else np.all(np.isnan(d2mu))


def test_second_derivative_of_the_thesis_law():
    """d2mu/dV2 of (5.5) against central differences of dmu/dV (step h = 1e-6 of the local scale
    max(|V|, 1e-3): truncation ~1e-12 relative; round-off of the differences below
    1e-12 |dmu| / h, ~4000 eps), to 1e-6 relative; it enters only the stopping estimate of the Newton
    (the remainder is accepted below newton_tol / 10), where 1e-6 relative is immaterial."""
    lib = _lib()
    v = _velocities()
    law = ThesisFriction()
    _, _, d2mu = _law(lib, "bs_friction_n", law, v)
    h = 1e-6 * np.maximum(np.abs(v), 1e-3)
    _, dp, _ = _law(lib, "bs_friction_n", law, v + h)
    _, dm, _ = _law(lib, "bs_friction_n", law, v - h)
    fd = (dp - dm) / (2 * h)
    scale = np.maximum(np.abs(d2mu), np.abs(fd))
    assert np.all(np.abs(d2mu - fd) <= 1e-6 * scale + 1e-12 * np.abs(law.dmu(v)) / h)
