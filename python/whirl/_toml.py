"""A Python dict with the structure of a whirl model file, written as TOML text.

The model reader is the library's (toml++): a dict becomes the TOML text it would
have been read from, so a dict-built model is exactly the model of that file.
Tables become [sections], lists of tables [[arrays of tables]], and anything below
them inline tables and arrays. Floats are written with repr(), which round-trips
every double exactly.
"""
import json
import math
import numbers
import re

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k):
    if not isinstance(k, str):
        raise TypeError(f"model dict keys must be str, got {type(k).__name__} {k!r}")
    return k if _BARE_KEY.match(k) else json.dumps(k, ensure_ascii=False)


def _value(v, where):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # JSON string escapes are valid TOML basic-string escapes
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x, f'{where}.{k}')}" for k, x in v.items()) + " }"
    if hasattr(v, "tolist"):  # numpy arrays and scalars
        return _value(v.tolist(), where)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, f"{where}[{i}]") for i, x in enumerate(v)) + "]"
    raise TypeError(f"model dict: {where} has a value of type {type(v).__name__}, not a TOML value")


def _is_table_list(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def dumps(definition):
    """The TOML text of `definition` (a dict with the structure of a model file)."""
    if not isinstance(definition, dict):
        raise TypeError(f"a model definition is a dict, got {type(definition).__name__}")
    lines = []
    tables = []
    for k, v in definition.items():
        if isinstance(v, dict) or _is_table_list(v):
            tables.append((k, v))
        else:
            lines.append(f"{_key(k)} = {_value(v, k)}")
    for k, v in tables:
        entries = [v] if isinstance(v, dict) else v
        header = f"[{_key(k)}]" if isinstance(v, dict) else f"[[{_key(k)}]]"
        for i, entry in enumerate(entries):
            lines.append("")
            lines.append(header)
            where = k if isinstance(v, dict) else f"{k}[{i}]"
            for kk, vv in entry.items():
                lines.append(f"{_key(kk)} = {_value(vv, f'{where}.{kk}')}")
    return "\n".join(lines) + "\n"
