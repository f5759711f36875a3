"""The TOML writer against the standard library's reader (tomllib): write then read is identity."""

from __future__ import annotations

import math
import tomllib

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fsi.io import toml_writer

keys = st.text(alphabet="abcdefghij_", min_size=1, max_size=8)
scalars = (
    st.booleans() | st.integers(-(2**62), 2**62) | st.floats(allow_nan=False) | st.text(max_size=20)
)
values = scalars | st.lists(scalars, max_size=4) | st.dictionaries(keys, scalars, max_size=3)
sections = st.dictionaries(keys, values, max_size=7)
documents = st.dictionaries(
    keys, sections | st.lists(sections, min_size=1, max_size=2), min_size=1, max_size=3
)


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isinf(a) and a == b)
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b and type(a) is type(b)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents)
def test_dumps_then_tomllib_is_identity(doc):
    text = toml_writer.dumps(doc)
    assert _same(tomllib.loads(text), doc), text
