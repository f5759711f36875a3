"""SPH smoothing kernels W(r, h) and their radial derivatives, in 2D and 3D.

Both kernels have compact support r < 2h (q = r/h < 2). Each is given as three small Numba
functions of (r, h, dim):

- ``w(r, h, dim)``      the kernel value W,
- ``dwdr(r, h, dim)``   the radial derivative dW/dr (<= 0),
- ``fac(r, h, dim)``    (dW/dr)/r, so that the gradient is  ∇_a W_ab = fac · r_ab  with
                        r_ab = r_a − r_b; it stays finite at r = 0, so no division by r.

The registry ``KERNELS`` maps the scene's name (``fluid.numerics.kernel``) to a `Kernel`. Inside
the particle loops the kernel is chosen by its integer ``id`` through `kernel_w` /
`kernel_fac` (one branch per pair, predictable; Numba cannot cache functions that take other
jitted functions as arguments). Adding a kernel: three functions, one branch, one registry line.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

SUPPORT = 2.0  # support radius in units of h, for every kernel here

# --------------------------------------------------------------------------------------------
# Cubic spline (Monaghan & Lattanzio 1985; the paper's kernel), q = r/h:
#   W = σ_d [1 − 3/2 q² + 3/4 q³]   0 <= q < 1
#   W = σ_d / 4 (2 − q)³             1 <= q < 2,    0 otherwise
#   σ_2 = 10 / (7 π h²),  σ_3 = 1 / (π h³)
# --------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def cubic_sigma(h, dim):
    """Normalisation σ_d of the cubic spline: 10/(7πh²) in 2D, 1/(πh³) in 3D."""
    if dim == 2:
        return 10.0 / (7.0 * math.pi * h * h)
    return 1.0 / (math.pi * h * h * h)


@njit(cache=True, inline="always")
def cubic_w(r, h, dim):
    """Cubic spline W(r, h) (Monaghan & Lattanzio 1985)."""
    q = r / h
    s = cubic_sigma(h, dim)
    if q < 1.0:
        return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * s * t * t * t
    return 0.0


@njit(cache=True, inline="always")
def cubic_dwdr(r, h, dim):
    """dW/dr of the cubic spline: σ/h (−3q + 9/4 q²) for q < 1, −3/4 σ/h (2 − q)² for q < 2."""
    q = r / h
    s = cubic_sigma(h, dim) / h
    if q < 1.0:
        return s * (-3.0 * q + 2.25 * q * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * s * t * t
    return 0.0


@njit(cache=True, inline="always")
def cubic_fac(r, h, dim):
    """(dW/dr)/r of the cubic spline, finite at r = 0: σ/h² (−3 + 9/4 q) for q < 1."""
    q = r / h
    s = cubic_sigma(h, dim) / h
    if q < 1.0:
        return s * (-3.0 + 2.25 * q) / h
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * s * t * t / r
    return 0.0


# --------------------------------------------------------------------------------------------
# Wendland C2 (Wendland 1995; the form used by DualSPHysics), q = r/h, support 2h:
#   W = α_d (1 − q/2)⁴ (2q + 1),   α_2 = 7 / (4 π h²),  α_3 = 21 / (16 π h³)
#   dW/dq = −5 α_d q (1 − q/2)³
# --------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def wendland_alpha(h, dim):
    """Normalisation α_d of Wendland C2: 7/(4πh²) in 2D, 21/(16πh³) in 3D."""
    if dim == 2:
        return 7.0 / (4.0 * math.pi * h * h)
    return 21.0 / (16.0 * math.pi * h * h * h)


@njit(cache=True, inline="always")
def wendland_w(r, h, dim):
    """Wendland C2 W(r, h) = α (1 − q/2)⁴ (2q + 1) for q < 2."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return wendland_alpha(h, dim) * t * t * t * t * (2.0 * q + 1.0)


@njit(cache=True, inline="always")
def wendland_dwdr(r, h, dim):
    """dW/dr of Wendland C2: −5 α q (1 − q/2)³ / h."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * wendland_alpha(h, dim) * q * t * t * t / h


@njit(cache=True, inline="always")
def wendland_fac(r, h, dim):
    """(dW/dr)/r of Wendland C2: −5 α (1 − q/2)³ / h², finite at r = 0."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * wendland_alpha(h, dim) * t * t * t / (h * h)


# --------------------------------------------------------------------------------------------
# Dispatch by id (used inside the particle loops) and the registry (used by the solver).
# --------------------------------------------------------------------------------------------

CUBIC = 0
WENDLAND = 1


@njit(cache=True, inline="always")
def kernel_w(kid, r, h, dim):
    """W(r, h) of the kernel with registry id ``kid``."""
    if kid == WENDLAND:
        return wendland_w(r, h, dim)
    return cubic_w(r, h, dim)


@njit(cache=True, inline="always")
def kernel_fac(kid, r, h, dim):
    """(dW/dr)/r of the kernel with registry id ``kid`` (∇_a W_ab = fac · r_ab)."""
    if kid == WENDLAND:
        return wendland_fac(r, h, dim)
    return cubic_fac(r, h, dim)


@njit(cache=True)
def kernel_w_array(kid, r, h, dim):
    """W(r, h) for an array of distances (set-up code, tests)."""
    out = np.empty(r.shape[0])
    for i in range(r.shape[0]):
        out[i] = kernel_w(kid, r[i], h, dim)
    return out


@dataclass(frozen=True)
class Kernel:
    """One registry entry: name, id used in the loops, and the jitted functions."""

    name: str
    id: int
    w: Callable
    dwdr: Callable
    fac: Callable
    support: float = SUPPORT  # in units of h


KERNELS: dict[str, Kernel] = {
    "cubic": Kernel("cubic", CUBIC, cubic_w, cubic_dwdr, cubic_fac),
    "wendland": Kernel("wendland", WENDLAND, wendland_w, wendland_dwdr, wendland_fac),
}


def get_kernel(name: str) -> Kernel:
    """Registry look-up with a message that lists the choices."""
    try:
        return KERNELS[name]
    except KeyError:
        raise ValueError(f"unknown SPH kernel {name!r}; choose one of {sorted(KERNELS)}") from None
