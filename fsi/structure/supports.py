"""Supports: which displacement and rotation components an edge (or a node) holds at zero.

The unknowns of the shell (:mod:`~fsi.structure.kinematics`) are the mid-surface displacement
u and the rotation vector θ, both in global components (x, y, z), so any subset of either can be
held by a Dirichlet condition on its own global component. A support is written as a named
kind or as a table:

    "clamped"                 u = 0, θ = 0
    "pinned"                  u = 0, θ free (the same as "soft_simply_supported")
    "simply_supported"        u = 0 and the rotation about the in-plane edge normal, θ·n_e = 0
                              (the hard simple support: the edge does not twist; a Dirichlet
                              condition on an axis-aligned edge, the twist penalty of
                              ShellModel.twist_form on any other boundary edge)
    "free"                    nothing held
    "diaphragm"               a rigid diaphragm in the plane with normal n: the two in-plane
                              displacement components held, u·n and θ free (the diaphragm is
                              rigid in its plane and offers no resistance out of it)
    "symmetry"                a plane of mirror symmetry with normal n: u·n = 0 and θ × n = 0
    { u = ["x", "z"], rotation = "free" }       any subset: "fixed" | "free" | [axes]
    { kind = "symmetry", normal = "y" }          a diaphragm or symmetry plane, normal given

Why a symmetry plane fixes θ's in-plane components and not its normal one: the mirror
S = I − 2 n nᵀ maps a displacement (a polar vector) to S u but a rotation vector (an axial
vector) to −S θ, because det S = −1 (a fibre's motion θ × e3 is mirrored when θ → −S θ).
A field equal to its mirror image on the plane therefore has S u = u, i.e. u·n = 0, and
−S θ = θ, i.e. the in-plane part of θ is zero while θ·n is free. For a fibre crossing the
plane this is the familiar statement that the section stays in the plane: it may not turn about
an axis lying in it, only about the plane's normal (the drilling direction there, which the
drilling penalty of the shell ties to the in-plane displacement anyway). The same holds for the
finite rotation Λ(θ) of the nonlinear kinematics, since Λ(−S θ) = S Λ(θ) S.

The diaphragm or symmetry normal must be a global axis (x, y or z): a Dirichlet condition holds
one global component, and an oblique normal would need a multi-point constraint, which is not
implemented. When the table gives no normal, it is found from the edge: the coordinate axes
along which the edge's nodes do not spread, less the shell's own normal there (a straight edge
of a flat plate lies in two coordinate planes, one of which is the plate itself); an edge that
leaves no single axis is refused with a request for ``normal``.

The 2D beam (x–z plane) holds U = (u_x, u_z) and the rotation β about y: a condition on u_y or
on a rotation about x or z is satisfied identically there (those components are zero in the
model), so it is honoured by construction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

AXES = ("x", "y", "z")
#: the named kinds, in the order the messages list them
KINDS = (
    "clamped",
    "pinned",
    "simply_supported",
    "soft_simply_supported",
    "free",
    "diaphragm",
    "symmetry",
)
PLANE_KINDS = ("diaphragm", "symmetry")
#: the keys a support table takes
TABLE_KEYS = ("kind", "normal", "u", "rotation")
POINT_KEYS = ("position", *TABLE_KEYS)


class SupportError(ValueError):
    """A support that cannot be honoured: ``key`` the sub-field (None: the value itself)."""

    def __init__(self, key: str | None, value, allowed: str):
        self.key, self.value, self.allowed = key, value, allowed
        where = f"{key} = {value!r}: " if key else f"{value!r}: "
        super().__init__(f"support condition {where}{allowed}")


@dataclass(frozen=True)
class Support:
    """Held components (global axis indices) of u and θ; ``hard``: also θ about the in-plane
    edge normal (the hard simple support); ``plane``: a diaphragm or symmetry kind whose
    normal is still to be found from the edge."""

    u: tuple[int, ...] = ()
    rotation: tuple[int, ...] = ()
    hard: bool = False
    plane: str | None = None

    @property
    def holds_anything(self) -> bool:
        return bool(self.u or self.rotation or self.hard or self.plane)


ALL = (0, 1, 2)
NAMED = {
    "clamped": Support(ALL, ALL),
    "pinned": Support(ALL, ()),
    "soft_simply_supported": Support(ALL, ()),
    "simply_supported": Support(ALL, (), hard=True),
    "free": Support(),
}


def plane_support(kind: str, normal: int) -> Support:
    """The diaphragm (in-plane u held) or symmetry (u·n and in-plane θ held) of normal axis."""
    others = tuple(i for i in ALL if i != normal)
    if kind == "diaphragm":
        return Support(others, ())
    return Support((normal,), others)


def _components(key: str, value) -> tuple[int, ...]:
    if value == "fixed":
        return ALL
    if value == "free":
        return ()
    if (
        isinstance(value, list | tuple)
        and value
        and all(isinstance(v, str) and v in AXES for v in value)
        and len(set(value)) == len(value)
    ):
        return tuple(sorted(AXES.index(v) for v in value))
    raise SupportError(key, value, 'must be "fixed", "free" or a list of distinct axes of x, y, z')


def _axis(key: str, value) -> int:
    if value not in AXES:
        raise SupportError(
            key,
            value,
            "must be a global axis 'x', 'y' or 'z' (an oblique plane would need a multi-point "
            "constraint, which is not implemented)",
        )
    return AXES.index(value)


def parse(cond, point: bool = False) -> Support:
    """The :class:`Support` of a named kind or a table (module docstring); SupportError for
    anything else. ``point``: a node's support (its table also has ``position``; a plane kind
    needs its normal, since a node has no plane of its own)."""
    if isinstance(cond, str):
        if cond not in KINDS:
            raise SupportError(None, cond, f"the condition must be one of {list(KINDS)}")
        if cond in PLANE_KINDS:
            if point:
                raise SupportError(None, cond, f"a node's {cond} needs its normal: a table")
            return Support(plane=cond)
        return _named(cond, point, None)
    if not isinstance(cond, dict):
        raise SupportError(None, cond, f"the condition must be one of {list(KINDS)} or a table")
    allowed = POINT_KEYS if point else TABLE_KEYS
    for key in cond:
        if key not in allowed:
            raise SupportError(key, cond[key], f"unknown key; allowed: {list(allowed)}")
    kind = cond.get("kind")
    if kind is not None:
        if kind not in KINDS:
            raise SupportError("kind", kind, f"must be one of {list(KINDS)}")
        extra = [k for k in ("u", "rotation") if k in cond]
        if extra:
            raise SupportError(extra[0], cond[extra[0]], "give either kind or u/rotation")
        if kind in PLANE_KINDS:
            if "normal" in cond:
                return plane_support(kind, _axis("normal", cond["normal"]))
            if point:
                raise SupportError("normal", None, f"a node's {kind} needs its normal")
            return Support(plane=kind)
        if "normal" in cond:
            raise SupportError("normal", cond["normal"], "only a diaphragm or symmetry has one")
        return _named(kind, point, "kind")
    if "normal" in cond:
        raise SupportError("normal", cond["normal"], "only a diaphragm or symmetry has one")
    if "u" not in cond and "rotation" not in cond:
        raise SupportError(None, cond, "a support table needs kind, or u and/or rotation")
    u = _components("u", cond.get("u", "free"))
    rot = _components("rotation", cond.get("rotation", "free"))
    return Support(u, rot)


def _named(kind: str, point: bool, key: str | None) -> Support:
    """A named kind; at a node not the hard simple support, whose held rotation is about an
    edge's in-plane normal, which a node does not have."""
    spec = NAMED[kind]
    if point and spec.hard:
        raise SupportError(
            key, kind, "a node has no edge normal to hold the rotation about: give u and rotation"
        )
    return spec


def edge_normal(points: np.ndarray, shell_normal: np.ndarray, name: str) -> int:
    """The global axis normal to the coordinate plane an edge lies in (module docstring):
    ``points`` the edge's nodes, ``shell_normal`` the shell's unit normal there."""
    spread = np.ptp(points, axis=0)
    scale = max(float(np.max(spread)), 1e-300)
    flat = [i for i in ALL if spread[i] <= 1e-9 * scale and abs(shell_normal[i]) < 0.5]
    if len(flat) != 1:
        raise SupportError(
            "normal",
            None,
            f"edge {name!r} does not lie in one coordinate plane transverse to the shell: "
            'give the plane\'s normal, e.g. { kind = "symmetry", normal = "y" }',
        )
    return flat[0]
