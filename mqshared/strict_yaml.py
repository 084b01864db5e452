"""Strict YAML loading into frozen dataclasses, shared by the three programs.

Owns: turning a YAML file (or an already-parsed mapping) into an instance of a
frozen dataclass, checking every key and type on the way. Unknown keys, missing
keys, wrong types and non-finite numbers are errors that name the file and the
dotted key, so a person can fix the file from one line.

Supported field types: bool, int, float, str, tuple[float, ...] (any length or a
fixed length tuple[float, float, float]), nested dataclasses, tuple[Dataclass, ...],
``X | None`` (key may be null or absent when a default exists) and Literal[...].
Field metadata may carry ``min``/``max`` bounds that are checked here too.

Hostile files stay cheap (well under a second and a few MB): a file is read only
up to MAX_FILE_BYTES and YAML parsed up to MAX_YAML_CHARS and MAX_NODES; anchors
and aliases (``&a``, ``*a``: what an alias bomb is made of) and duplicate keys
are refused; nesting deeper than MAX_DEPTH is refused before the parser's
recursion; and an error message quotes at most QUOTE_CHARS characters of a value.

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from pathlib import Path
from typing import Any, Literal, Mapping, TypeVar

import yaml

T = TypeVar("T")

MAX_FILE_BYTES = 1 << 20      # the largest file read (a WPL mission of ~15000 items)
MAX_YAML_CHARS = 1 << 16      # the largest YAML text parsed (ours are under 6 kB)
MAX_NODES = 4_000             # scalars + mappings + lists in one document (ours: under 130)
MAX_DEPTH = 32                # nested mappings/lists (ours nest 4 deep)
QUOTE_CHARS = 40              # the most of a value an error message quotes
INT_LIMIT = 1 << 63           # integers are 64-bit signed


class ConfigError(ValueError):
    """A configuration file is unreadable or does not match its schema.

    str(err) is one line: ``<file>: <key>: <problem>``.
    """


class _Refused(yaml.YAMLError):
    """A well-formed document this loader will not build (alias, anchor, depth, duplicate key)."""

    def __init__(self, problem: str, mark):
        super().__init__(problem)
        self.problem, self.problem_mark = problem, mark


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads ``1e-3`` as a float (YAML 1.2), not a string, and refuses
    anchors, aliases, duplicate keys and deep nesting."""

    _depth = 0
    _nodes = 0

    def fetch_flow_collection_start(self, TokenClass):
        # The scanner looks ahead over every open '[' / '{' (quadratic): stop it early.
        if self.flow_level >= MAX_DEPTH:
            raise _Refused(f"nested deeper than {MAX_DEPTH} levels", self.get_mark())
        super().fetch_flow_collection_start(TokenClass)

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise _Refused("anchors and aliases (&name, *name) are not allowed in a config file",
                           event.start_mark)
        if self._depth >= MAX_DEPTH:
            raise _Refused(f"nested deeper than {MAX_DEPTH} levels", event.start_mark)
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise _Refused(f"more than {MAX_NODES} values: not a config file", event.start_mark)
        self._depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:        # unhashable: the base class says so with its mark
                    break
                if duplicate:
                    raise _Refused(f"duplicate key {quote(key)}", key_node.start_mark)
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def quote(value: Any) -> str:
    """``repr(value)`` cut to QUOTE_CHARS characters (a hostile value can be megabytes)."""
    if isinstance(value, (list, tuple, dict)) and len(value) > QUOTE_CHARS:
        return f"a {type(value).__name__} of {len(value)} items"
    try:
        text = repr(value)
    except ValueError:               # an int beyond Python's digit limit for str()
        return "a number too long to print"
    return text if len(text) <= QUOTE_CHARS else text[:QUOTE_CHARS - 3] + "..."


def read_text(path: str | Path) -> str:
    """The text of a config file; ConfigError (one line) when missing, unreadable, binary or too big."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or type(exc).__name__})") from None
    except ValueError:               # e.g. an embedded NUL byte in the name
        raise ConfigError(f"{quote(str(path))}: cannot read (not a valid file name)") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(f"{path}: larger than {MAX_FILE_BYTES >> 20} MiB: not a config file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file (it is not UTF-8)") from None


def load_file(path: str | Path, cls: type[T]) -> T:
    """Read ``path`` and build ``cls`` from it, strictly."""
    return build(cls, parse_text(read_text(path), str(path)), source=str(path))


def parse_text(text: str, source: str) -> Any:
    """Parse YAML text with the same number rules (and refusals) as ``load_file``."""
    if len(text) > MAX_YAML_CHARS:
        raise ConfigError(f"{source}: larger than {MAX_YAML_CHARS >> 10} kB: not a config file")
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None)
        why = f": {problem[:80]}" if isinstance(problem, str) and problem else ""
        raise ConfigError(f"{source}: not valid YAML{where}{why}") from None
    except ValueError:               # an integer beyond Python's 4300-digit conversion limit
        raise ConfigError(f"{source}: not valid YAML: a number too long to read") from None
    except (RecursionError, MemoryError):    # a last line of defence: the depth bound comes first
        raise ConfigError(f"{source}: not valid YAML: too deeply nested or too large") from None


def build(cls: type[T], data: Any, source: str = "<config>", prefix: str = "") -> T:
    """Build dataclass ``cls`` from the parsed mapping ``data``."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    where = prefix or "(top level)"
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: {where}: expected a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            name = key if isinstance(key, str) and len(key) <= QUOTE_CHARS else quote(key)
            raise ConfigError(f"{source}: {_join(prefix, name)}: unknown key")
    values: dict[str, Any] = {}
    for name, field in fields.items():
        key = _join(prefix, name)
        if name not in data:
            if field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
                raise ConfigError(f"{source}: {key}: missing key")
            continue
        value = _convert(hints[name], data[name], source, key)
        _check_bounds(field, value, source, key)
        values[name] = value
    return cls(**values)


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _check_bounds(field: dataclasses.Field, value: Any, source: str, key: str) -> None:
    lo = field.metadata.get("min")
    hi = field.metadata.get("max")
    if lo is None and hi is None:
        return
    items = value if isinstance(value, tuple) else (value,)
    for item in items:
        if not isinstance(item, (int, float)) or isinstance(item, bool):
            continue
        if lo is not None and item < lo:
            raise ConfigError(f"{source}: {key}: {item} is below the minimum {lo}")
        if hi is not None and item > hi:
            raise ConfigError(f"{source}: {key}: {item} is above the maximum {hi}")


def _convert(tp: Any, value: Any, source: str, key: str) -> Any:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        others = [a for a in args if a is not type(None)]
        if len(others) == 1:
            return _convert(others[0], value, source, key)
        raise TypeError(f"unsupported union {tp!r} at {key}")
    if origin is Literal:
        if value not in args:
            allowed = ", ".join(repr(a) for a in args)
            raise ConfigError(f"{source}: {key}: {quote(value)} is not one of {allowed}")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{source}: {key}: expected a list, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, source, f"{key}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(f"{source}: {key}: expected {len(args)} values, got {len(value)}")
        return tuple(_convert(a, v, source, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if dataclasses.is_dataclass(tp):
        return build(tp, value, source, key)
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{source}: {key}: expected true or false, got {quote(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{source}: {key}: expected an integer, got {quote(value)}")
        if not -INT_LIMIT <= value < INT_LIMIT:
            raise ConfigError(f"{source}: {key}: {quote(value)} is outside the 64-bit integers")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{source}: {key}: expected a number, got {quote(value)}")
        try:
            number = float(value)
        except OverflowError:        # an integer beyond the largest float
            raise ConfigError(f"{source}: {key}: {quote(value)} is too large for a number") from None
        if not math.isfinite(number):
            raise ConfigError(f"{source}: {key}: {quote(value)} is not a finite number")
        return number
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{source}: {key}: expected a string, got {quote(value)}")
        return value
    if tp is Any:
        return value
    raise TypeError(f"unsupported field type {tp!r} at {key}")
