"""The coupling's contract with each partner (`fsi.coupling.interface`).

1. Every attribute the coupling reads on a partner (the fluid, the structure, a bound point
   set) in `fsi.coupling.scheme` and `fsi.coupling.transfer` is a member of that partner's
   Protocol: the contract lists every call, read from the source with `ast`.
2. The solvers (and any test double of a partner) have every member of their Protocol, each
   method with a compatible signature: the Protocol's parameters, by name and kind, defaults
   where the Protocol has them; extra parameters only with defaults.
"""

from __future__ import annotations

import ast
import inspect
import textwrap
from pathlib import Path

import pytest

import fsi.coupling as coupling
from fsi.coupling.interface import Bound, Fluid, Structure
from fsi.fluid.solver import FluidSolver
from fsi.structure.binding import Binding

#: the names the coupling's modules give each partner
NAMES = {
    Fluid: {"fluid", "fl", "f"},
    Structure: {"structure", "s"},
    Bound: {"particles", "pressure_points"},
}


def _members(proto) -> set[str]:
    return {n for n in vars(proto) if not n.startswith("_")} | set(
        getattr(proto, "__annotations__", {})
    )


def _partner(node) -> str | None:
    """'fluid' for ``fluid``, ``self.fluid`` or ``w.fluid`` alike: the name of the object."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return node.attr
    return None


@pytest.mark.parametrize("module", ["scheme", "transfer"])
def test_the_protocols_list_every_call_the_coupling_makes(module):
    path = Path(coupling.__file__).parent / f"{module}.py"
    used = {proto: set() for proto in NAMES}
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Attribute):
            for proto, names in NAMES.items():
                if _partner(node.value) in names:
                    used[proto].add(node.attr)
    for proto, attrs in used.items():
        missing = attrs - _members(proto)
        assert not missing, f"{module}.py calls {sorted(missing)} not in {proto.__name__}"
    assert used[Fluid] and used[Structure], "the scan found no calls: names changed?"


def _assigned_in_init(cls) -> set[str]:
    """The attributes a class's methods assign on ``self`` (its data members)."""
    names = set()
    for node in ast.walk(ast.parse(textwrap.dedent(inspect.getsource(cls)))):
        if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            if isinstance(node.value, ast.Name) and node.value.id == "self":
                names.add(node.attr)
    return names


def _compatible(proto_fn, impl_fn) -> str:
    """'' if ``impl_fn`` accepts every call ``proto_fn`` allows, else what differs."""
    want = list(inspect.signature(proto_fn).parameters.values())[1:]
    have = inspect.signature(impl_fn).parameters
    have_list = list(have.values())[1:]
    for i, p in enumerate(want):
        q = have.get(p.name)
        if q is None:
            return f"has no parameter {p.name!r}"
        if have_list.index(q) != i:
            return f"parameter {p.name!r} at position {have_list.index(q)}, not {i}"
        if p.default is not inspect.Parameter.empty and q.default is inspect.Parameter.empty:
            return f"parameter {p.name!r} needs a default"
    for q in have_list[len(want) :]:
        if q.default is inspect.Parameter.empty and q.kind not in (q.VAR_POSITIONAL, q.VAR_KEYWORD):
            return f"extra parameter {q.name!r} without a default"
    return ""


def _implementations():
    from fsi.structure.solver import ShellSolver

    return [(Fluid, FluidSolver), (Structure, ShellSolver), (Bound, Binding)]


@pytest.mark.parametrize("proto, cls", _implementations(), ids=lambda x: x.__name__)
def test_each_partner_implements_its_protocol(proto, cls):
    assigned = _assigned_in_init(cls)
    dataclass_fields = set(getattr(cls, "__dataclass_fields__", {}))
    for name in sorted(_members(proto)):
        spec = inspect.getattr_static(proto, name, None)
        impl = inspect.getattr_static(cls, name, None)
        if spec is None or isinstance(spec, property):  # a data member or a property
            assert impl is not None or name in assigned | dataclass_fields, (
                f"{cls.__name__} has no {name!r} ({proto.__name__})"
            )
            continue
        assert callable(impl), f"{cls.__name__}.{name} is missing or not a method"
        problem = _compatible(spec, impl)
        assert not problem, f"{cls.__name__}.{name} {problem} ({proto.__name__}.{name})"
