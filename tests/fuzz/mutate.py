"""Mutations of YAML documents, CSV tables and raw files (hypothesis strategies).

YAML documents are mutated as trees (``yaml.safe_load`` of a bundled file) and written
back by a small emitter (:func:`emit_yaml`): top-level keys one per line, values in flow
style, so that raw fragments (:class:`Raw`: huge integers, deep nesting, non-string keys,
duplicate keys) can be placed exactly. Raw-file mutations (truncation, binary garbage,
empty file, BOM) act on the original text.
"""

from __future__ import annotations

import base64
import copy
import json
import math
import random
from dataclasses import dataclass
from typing import Any

import yaml

# ----------------------------------------------------------------------------- YAML emitter


@dataclass(frozen=True)
class Raw:
    """YAML text inserted verbatim."""

    text: str


@dataclass(frozen=True)
class DupMap:
    """A mapping written with its pairs as given (duplicate or non-string keys allowed)."""

    pairs: tuple[tuple[Any, Any], ...]


def _scalar(x: Any) -> str:
    if isinstance(x, Raw):
        return x.text
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if math.isnan(x):
            return ".nan"
        if math.isinf(x):
            return ".inf" if x > 0 else "-.inf"
        s = repr(x)
        if "e" in s and "." not in s.split("e")[0]:
            mant, exp = s.split("e")
            s = f"{mant}.0e{exp if exp[0] in '+-' else '+' + exp}"
        elif "e" in s:
            mant, exp = s.split("e")
            s = f"{mant}e{exp if exp[0] in '+-' else '+' + exp}"
        return s
    if isinstance(x, str):
        return json.dumps(x)
    raise TypeError(type(x))


def emit_flow(x: Any) -> str:
    if isinstance(x, DupMap):
        return "{" + ", ".join(f"{emit_flow(k)}: {emit_flow(v)}" for k, v in x.pairs) + "}"
    if isinstance(x, dict):
        return "{" + ", ".join(f"{emit_flow(k)}: {emit_flow(v)}" for k, v in x.items()) + "}"
    if isinstance(x, list):
        return "[" + ", ".join(emit_flow(v) for v in x) + "]"
    return _scalar(x)


def emit_yaml(doc: Any) -> str:
    """YAML text of a (mutated) document: top-level pairs on their own lines."""
    if isinstance(doc, DupMap):
        pairs = list(doc.pairs)
    elif isinstance(doc, dict):
        pairs = list(doc.items())
    else:
        return emit_flow(doc) + "\n"
    return "".join(f"{emit_flow(k)}: {emit_flow(v)}\n" for k, v in pairs)


# ----------------------------------------------------------------------------- tree paths

Path_ = tuple[Any, ...]


def paths(doc: Any, prefix: Path_ = ()) -> list[Path_]:
    """Every key/index path in a plain YAML tree (depth first)."""
    out: list[Path_] = []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out.append(prefix + (k,))
            out.extend(paths(v, prefix + (k,)))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out.append(prefix + (i,))
            out.extend(paths(v, prefix + (i,)))
    return out


def mapping_paths(doc: Any) -> list[Path_]:
    """Paths of every mapping in the tree (``()`` = the document)."""
    out: list[Path_] = [()] if isinstance(doc, dict) else []
    for p in paths(doc):
        if isinstance(get(doc, p), dict):
            out.append(p)
    return out


def get(doc: Any, path: Path_) -> Any:
    for k in path:
        doc = doc[k]
    return doc


def path_str(path: Path_) -> str:
    s = ""
    for k in path:
        s += f"[{k}]" if isinstance(k, int) else (f".{k}" if s else str(k))
    return s or "<document>"


_UNIT_SUFFIXES = ("_s", "_deg", "_m", "_hz", "_kg", "_n", "_nm", "_kgm2")


def field_tokens(path: Path_) -> list[str]:
    """Words an error line about ``path`` may use: the last two keys (and without a unit suffix)."""
    keys = [k for k in path if isinstance(k, str)]
    toks: list[str] = []
    for k in keys[-2:]:
        toks.append(k)
        for suf in _UNIT_SUFFIXES:
            if k.lower().endswith(suf) and len(k) > len(suf):
                toks.append(k[: -len(suf)])
    return [t for t in toks if t and "\n" not in t]


# ----------------------------------------------------------------------------- value pool

HUGE_INT = Raw("1" + "0" * 400)  # 10**400: an int no float can hold
DEEP = 5000


def special_values(orig: Any) -> dict[str, Any]:
    """The replacement values of the brief, keyed by a short label."""
    neg: Any = -1
    if isinstance(orig, (int, float)) and not isinstance(orig, bool) and orig:
        neg = -abs(orig)
    return {
        "10**400": HUGE_INT,
        "-10**400": Raw("-1" + "0" * 400),
        "1e308": 1e308,
        "-1e308": -1e308,
        "1e9": 1e9,
        "nan": float("nan"),
        ".inf": float("inf"),
        "-.inf": float("-inf"),
        "0": 0,
        "negative": neg,
        "1e-300": 1e-300,
        "string": "abc",
        "list": [1, 2, 3],
        "empty list": [],
        "mapping": {"a": 1},
        "null": None,
        "bool": True,
        "newline string": "line1\nline2",
        "control chars": "\x07\x1b[31mred\x00",
        "deeply nested": Raw("[" * DEEP + "]" * DEEP),
        "nested 50": Raw("[" * 50 + "1" + "]" * 50),
        "non-string key mapping": Raw("{1: 2, null: 3, [4]: 5}"),
    }


def _set(doc: Any, path: Path_, value: Any) -> None:
    get(doc, path[:-1])[path[-1]] = value


def _delete(doc: Any, path: Path_) -> None:
    parent = get(doc, path[:-1])
    del parent[path[-1]]


@dataclass
class Mutation:
    """A mutated document and what an error about it must name."""

    doc: Any
    label: str
    fields: list[str]
    newline: bool = False


UNKNOWN_KEYS = ["zz_unknown_key", "bad\nkey", "k\u00e9y-\u2603", "x" * 300]
NONSTRING_KEYS = ["1", "null", "true", "2.5", "[1, 2]", "{a: 1}"]


def tree_mutation(rnd: random.Random, doc: Any) -> Mutation:
    """One mutation of a YAML tree (delete, unknown key, replace, non-string key, duplicate key, wrong shape)."""
    all_paths = paths(doc)
    kind = rnd.choice(["replace"] * 6 + ["delete", "unknown", "nonstring", "duplicate", "shape"])
    d = copy.deepcopy(doc)
    if kind in ("replace", "delete", "shape") and all_paths:
        p = rnd.choice(all_paths)
        if kind == "delete":
            _delete(d, p)
            return Mutation(d, f"delete {path_str(p)}", field_tokens(p))
        orig = get(doc, p)
        if kind == "shape" and isinstance(orig, list):
            new = orig + [orig[-1] if orig else 0] if (rnd.random() < 0.5) else orig[:-1]
            _set(d, p, new)
            return Mutation(d, f"{path_str(p)} := list of length {len(new)}", field_tokens(p))
        pool = special_values(orig)
        label = rnd.choice(sorted(pool))
        _set(d, p, pool[label])
        return Mutation(d, f"{path_str(p)} := {label}", field_tokens(p), newline="newline" in label)
    mp = rnd.choice(mapping_paths(doc))
    target = get(d, mp)
    if kind == "unknown":
        key = rnd.choice(UNKNOWN_KEYS)
        target[key] = 1
        toks = [key] if "\n" not in key else []
        return Mutation(d, f"add unknown key {key!r} to {path_str(mp)}", toks, newline="\n" in key)
    if kind == "nonstring":
        key = rnd.choice(NONSTRING_KEYS)
        pairs = tuple(target.items()) + ((Raw(key), 1),)
        _replace_mapping(d, mp, DupMap(pairs))
        as_python = str(yaml.safe_load(key)) if key[0] not in "[{" else ""
        toks = field_tokens(mp) + [key, as_python, "top level" if mp == () else ""]
        return Mutation(d, f"add non-string key {key} to {path_str(mp)}", [t for t in toks if t])
    # duplicate key
    if not target:
        target["zz"] = 1
    key = rnd.choice(sorted(target, key=str))
    pairs = tuple(target.items()) + ((key, copy.deepcopy(target[key])),)
    _replace_mapping(d, mp, DupMap(pairs))
    return Mutation(d, f"duplicate key {path_str(mp + (key,))}", field_tokens(mp + (key,)))


def _replace_mapping(doc: Any, mp: Path_, new: Any) -> Any:
    if mp == ():
        doc.clear()
        doc["__dupmap__"] = new
        return doc
    _set(doc, mp, new)
    return doc


def render(m: Mutation) -> str:
    doc = m.doc
    if isinstance(doc, dict) and "__dupmap__" in doc:
        doc = doc["__dupmap__"]
    return emit_yaml(doc)


# ----------------------------------------------------------------------------- raw-file mutations


def raw_mutation(rnd: random.Random, text: str) -> tuple[bytes, str]:
    """Truncation, binary garbage, empty file, BOM, NUL bytes, tabs, non-UTF-8 bytes."""
    data = text.encode("utf-8")
    kind = rnd.choice(["truncate", "garbage", "insert garbage", "empty", "bom", "nul", "latin1", "tab",
                                 "only comment", "scalar", "list", "multi doc"])  # fmt: skip
    if kind == "truncate":
        k = rnd.randint(0, max(0, len(data) - 1))
        return data[:k], f"truncated at byte {k}"
    if kind == "garbage":
        return rnd.randbytes(rnd.randint(1, 200)), "binary garbage"
    if kind == "insert garbage":
        k = rnd.randint(0, len(data))
        g = rnd.randbytes(rnd.randint(1, 40))
        return data[:k] + g + data[k:], f"binary garbage inserted at byte {k}"
    if kind == "empty":
        return b"", "empty file"
    if kind == "bom":
        return b"\xef\xbb\xbf" + data, "UTF-8 BOM"
    if kind == "nul":
        k = rnd.randint(0, len(data))
        return data[:k] + b"\x00" + data[k:], f"NUL byte at {k}"
    if kind == "latin1":
        return data + b"\n# caf\xe9\n", "non-UTF-8 byte"
    if kind == "tab":
        return data.replace(b"\n  ", b"\n\t", 1), "tab indentation"
    if kind == "only comment":
        return b"# nothing here\n", "only a comment"
    if kind == "scalar":
        return b"42\n", "a scalar document"
    if kind == "list":
        return b"- 1\n- 2\n", "a list document"
    return data + b"\n---\n" + data, "two YAML documents"


def b64(data: bytes) -> dict[str, str]:
    return {"b64": base64.b64encode(data).decode()}


# ----------------------------------------------------------------------------- CSV mutations


def parse_csv(text: str) -> tuple[list[str], list[list[str]]]:
    """(comment/header lines kept verbatim, data rows as cell lists)."""
    head, rows = [], []
    for ln in text.splitlines():
        if not rows and (ln.startswith("#") or not ln.strip() or any(c.isalpha() for c in ln.split(",")[0])):
            head.append(ln)
        elif ln.strip():
            rows.append(ln.split(","))
    return head, rows


CELL_VALUES = ["nan", "NaN", "inf", "-inf", "", "abc", "1e400", "1e308", "-1e308", "1e12", "1" + "0" * 400,
               "1e-300", "0x10", "1,5", " 1 ", "\x00", "1\n2", "true"]  # fmt: skip


def csv_mutation(rnd: random.Random, text: str) -> tuple[bytes, str, bool]:
    """A mutation of a numeric CSV; returns (bytes, label, newline_in_input)."""
    head, rows = parse_csv(text)
    rows = [list(r) for r in rows]
    kind = rnd.choice(["cell"] * 4 + ["swap times", "duplicate time", "drop cell", "add cell",
                                 "drop row", "no header", "header only", "one row", "column huge",
                                 "times huge", "raw"])  # fmt: skip
    nl = False
    if kind == "raw":
        data, label = raw_mutation(rnd, text)
        return data, label, False
    if kind == "cell":
        i = rnd.randint(0, len(rows) - 1)
        j = rnd.randint(0, len(rows[i]) - 1)
        val = rnd.choice(CELL_VALUES)
        rows[i][j] = val
        label = f"row {i} column {j} := {val!r}"
        nl = "\n" in val
    elif kind == "swap times":
        i = rnd.randint(0, len(rows) - 2)
        rows[i][0], rows[i + 1][0] = rows[i + 1][0], rows[i][0]
        label = f"times of rows {i} and {i + 1} swapped"
    elif kind == "duplicate time":
        i = rnd.randint(1, len(rows) - 1)
        rows[i][0] = rows[i - 1][0]
        label = f"row {i} repeats the previous time"
    elif kind == "drop cell":
        i = rnd.randint(0, len(rows) - 1)
        rows[i] = rows[i][:-1]
        label = f"row {i} has one column too few"
    elif kind == "add cell":
        i = rnd.randint(0, len(rows) - 1)
        rows[i] = rows[i] + ["0"]
        label = f"row {i} has one column too many"
    elif kind == "drop row":
        rows = rows[:1]
        label = "a single data row"
    elif kind == "no header":
        head = []
        label = "no header"
    elif kind == "header only":
        rows = []
        label = "header only"
    elif kind == "one row":
        rows = rows[:1]
        label = "one row"
    elif kind == "column huge":
        j = rnd.randint(1, len(rows[0]) - 1)
        val = rnd.choice(["1e12", "1e150", "1e300"])
        for r in rows:
            r[j] = val
        label = f"column {j} all {val}"
    else:
        scale = rnd.choice([1e9, 1e200, 1e-12])
        for r in rows:
            try:
                r[0] = repr(float(r[0]) * scale)
            except ValueError:
                pass
        label = f"times scaled by {scale:g}"
    body = "\n".join(head + [",".join(r) for r in rows]) + "\n"
    return body.encode("utf-8"), label, nl
