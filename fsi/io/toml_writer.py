"""A small TOML writer for resolved scenes (``tomllib`` reads TOML but does not write it).

Handles what :func:`fsi.scene.to_dict` produces: nested tables, arrays of tables, and values that
are strings, booleans, integers, floats, lists of those and inline tables of those.
"""

from __future__ import annotations

import json
import math


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _string(s: str) -> str:
    # A JSON string is a TOML basic string, except that TOML also forbids a raw DEL (U+007F).
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _key(k: str) -> str:
    return k if k.isascii() and k.replace("_", "").replace("-", "").isalnum() else _string(k)


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _emit(lines: list[str], table: dict, prefix: str, header: str | None) -> None:
    scalars = {k: v for k, v in table.items() if not _is_nested(v)}
    if header is not None:
        lines.append("")
        lines.append(header)
    lines.extend(f"{_key(k)} = {_value(v)}" for k, v in scalars.items())
    for k, v in table.items():
        name = f"{prefix}{_key(k)}"
        if isinstance(v, dict) and _has_nested_or_is_section(v):
            _emit(lines, v, f"{name}.", f"[{name}]")
        elif _is_table_array(v):
            for item in v:
                _emit(lines, item, f"{name}.", f"[[{name}]]")


def _is_nested(v) -> bool:
    return (isinstance(v, dict) and _has_nested_or_is_section(v)) or _is_table_array(v)


def _has_nested_or_is_section(v: dict) -> bool:
    # Large sub-tables ([fluid.numerics]) are written as sections; a small dict of plain values
    # (a material, the supports) is written inline, which keeps the file readable.
    return len(v) > 5 or any(isinstance(x, dict) or _is_table_array(x) for x in v.values())


def dumps(data: dict) -> str:
    """TOML text for ``data``: top-level entries are sections ([name] or [[name]])."""
    lines: list[str] = []
    for k, v in data.items():
        if _is_table_array(v):
            for item in v:
                _emit(lines, item, f"{k}.", f"[[{k}]]")
        elif isinstance(v, dict):
            _emit(lines, v, f"{k}.", f"[{k}]")
        else:
            lines.append(f"{_key(k)} = {_value(v)}")
    return "\n".join(lines).lstrip("\n") + "\n"
