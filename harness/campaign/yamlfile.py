"""YAML with line numbers, and pydantic errors turned into ``file:line: key: message``.

Files are loaded with bounds, so that a hostile or broken file is refused with one line
in well under a second: at most ``MAX_FILE_BYTES`` of UTF-8 text (a binary, UTF-16 or
otherwise undecodable file is refused), mappings and lists nested at most ``MAX_DEPTH``
deep, at most ``MAX_ALIASES`` aliases (``*name``) and at most ``MAX_NODES`` values once
aliases are expanded (a "billion laughs" file expands to 10**9), and no key twice in one
mapping (YAML would keep the last one silently).
"""

from __future__ import annotations

import copy
import difflib
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from harness.core.errors import UserError, location

if TYPE_CHECKING:
    from pydantic import BaseModel, ValidationError

Path_ = tuple[Any, ...]
MAX_FILE_BYTES = 4 * 1024 * 1024  # a campaign file is a few kB
MAX_DEPTH = 64  # mappings and lists inside each other; campaign files need about 6
MAX_ALIASES = 1000  # ``*name`` references in one file
MAX_NODES = 200_000  # values in the file once every alias is expanded
_BOMS = {b"\xff\xfe": "UTF-16", b"\xfe\xff": "UTF-16", b"\x00\x00\xfe\xff": "UTF-32"}


class _Refused(yaml.YAMLError):
    """A bound of ``_BoundedLoader`` was crossed at ``mark``."""

    def __init__(self, message: str, mark: yaml.Mark | None) -> None:
        super().__init__(message)
        self.problem, self.problem_mark = message, mark


class _BoundedLoader(yaml.SafeLoader):
    """``SafeLoader`` that counts aliases and nesting depth while it composes."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise _Refused(f"more than {MAX_ALIASES} aliases (*name)", mark)
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise _Refused(f"nested more than {MAX_DEPTH} levels deep", mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def read_text(path: str | Path) -> str:
    """The text of ``path``: UTF-8, at most ``MAX_FILE_BYTES``; a ``UserError`` otherwise."""
    return decode(read_bytes(path), path)


def read_bytes(path: str | Path) -> bytes:
    """The bytes of ``path``, at most ``MAX_FILE_BYTES + 1`` (``decode`` refuses more);
    a ``UserError`` if it cannot be read."""
    path = Path(path)
    try:
        with path.open("rb") as f:
            return f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise UserError(f"{path}: cannot read: {exc.strerror or exc}") from None


def decode(raw: bytes, path: str | Path) -> str:
    """``raw`` as UTF-8 text (a leading byte-order mark is dropped); a ``UserError`` naming
    the line of the first undecodable byte, or saying the file is binary or UTF-16."""
    if len(raw) > MAX_FILE_BYTES:
        raise UserError(f"{path}: larger than {MAX_FILE_BYTES // 1024**2} MiB: not a campaign file")
    for bom, name in _BOMS.items():
        if raw.startswith(bom):
            raise UserError(f"{path}: a {name} file; save it as UTF-8")
    if b"\x00" in raw:
        line = raw.count(b"\n", 0, raw.index(b"\x00")) + 1
        raise UserError(f"{location(path, line, None)}: a binary file (NUL byte), not YAML text")
    try:
        return raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise UserError(
            f"{location(path, line, None)}: not UTF-8 text (byte 0x{raw[exc.start]:02x}); "
            "save the file as UTF-8"
        ) from None


def load(path: str | Path) -> tuple[Any, dict[Path_, int]]:
    """Parse ``path``; return the data and a map from key path to 1-based line."""
    path = Path(path)
    return parse(read_text(path), path)


def parse(text: str, path: str | Path = "<text>") -> tuple[Any, dict[Path_, int]]:
    """Parse YAML ``text`` within the bounds above; the data and the line of each key."""
    loader = _BoundedLoader(text)
    try:
        try:
            node = loader.get_single_node()
            lines: dict[Path_, int] = {}
            if node is None:
                return None, lines
            _check_size(node)
            _walk(node, (), lines, path)
            return loader.construct_document(node), lines
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        context = getattr(exc, "context", None)
        what = f"{context}: {problem}" if context else problem
        raise UserError(f"{location(path, line, None)}: not valid YAML: {what}") from None
    except UserError:  # a duplicate key, a key that is a list: located already
        raise
    except (ValueError, RecursionError) as exc:  # e.g. an integer of 5,000 digits
        text_ = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise UserError(f"{location(path, None, None)}: not a usable YAML value: {text_}") from None


def parse_bounded(text: str) -> Any:
    """The data of YAML ``text`` (bounded as ``parse``); a ``UserError`` otherwise."""
    return parse(text)[0]


def _check_size(root: yaml.Node) -> None:
    """Refuse a graph of nodes that expands to more than ``MAX_NODES`` values."""
    sizes: dict[int, int] = {}
    order: list[yaml.Node] = []
    stack = [root]
    while stack:  # children before parents, each node once (aliases share nodes)
        node = stack.pop()
        if id(node) in sizes:
            continue
        sizes[id(node)] = 0
        order.append(node)
        stack.extend(_children(node))
    for node in reversed(order):
        size = 1 + sum(sizes[id(c)] for c in _children(node))
        if size > MAX_NODES:
            raise _Refused(
                f"more than {MAX_NODES} values once aliases are expanded", node.start_mark
            )
        sizes[id(node)] = size


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _walk(node: yaml.Node, prefix: Path_, lines: dict[Path_, int], path: str | Path) -> None:
    lines.setdefault(prefix, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key, value in node.value:
            line = key.start_mark.line + 1
            if not isinstance(key, yaml.ScalarNode):
                where = location(path, line, dotted(prefix) or None)
                raise UserError(f"{where}: a key must be a plain name, not a list or mapping")
            if key.tag == "tag:yaml.org,2002:merge":  # ``<<: *base`` merges, then overrides
                _walk(value, prefix, lines, path)
                continue
            if key.value in seen:
                where = location(path, line, dotted((*prefix, key.value)))
                raise UserError(
                    f"{where}: duplicate key {key.value!r} (also on line {seen[key.value]}); "
                    "a key may appear once in a mapping"
                )
            seen[key.value] = line
            child = (*prefix, key.value)
            lines[child] = line
            _walk(value, child, lines, path)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, (*prefix, i), lines, path)


def line_of(lines: dict[Path_, int], path: Path_) -> int | None:
    """Line of the longest prefix of ``path`` that is in the file."""
    for cut in range(len(path), -1, -1):
        if path[:cut] in lines:
            return lines[path[:cut]]
    return None


def allowed_keys(model: type[BaseModel], path: Path_) -> list[str]:
    """Field names of the model found by following ``path`` from ``model``."""
    current: Any = model
    for part in path:
        current = _child(current, part)
        if current is None:
            return []
    return list(current.model_fields) if _is_model(current) else []


def _is_model(tp: Any) -> bool:
    from pydantic import BaseModel

    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _child(tp: Any, part: Any) -> Any:
    if _is_model(tp):
        field = tp.model_fields.get(part) if isinstance(part, str) else None
        return _unwrap(field.annotation) if field else None
    if isinstance(tp, list):  # a union: pick the member whose tag is ``part``
        for member in tp:
            tag = member.model_fields.get("kind") if _is_model(member) else None
            if tag is not None and part in typing.get_args(tag.annotation):
                return member
        return None
    args = typing.get_args(tp)
    return _unwrap(args[-1]) if args else None


def _unwrap(tp: Any) -> Any:
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(tp)[0])
    args = typing.get_args(tp)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        members = [_unwrap(a) for a in args if a is not type(None)]
        return members[0] if len(members) == 1 else members
    return tp


def format_error(
    exc: ValidationError,
    file: str | Path,
    lines: dict[Path_, int],
    model: type[BaseModel],
    prefix: Path_ = (),
) -> str:
    """One line per error: file, line, dotted key, what is wrong and what is allowed."""
    out = []
    for err in exc.errors():
        loc, msg = describe_error(err, model)
        key = dotted(loc)
        out.append(f"{location(file, line_of(lines, (*prefix, *loc)), key)}: {msg}")
    return "\n".join(out)


def dotted(loc: Path_) -> str:
    """``("expect", 0, "check")`` as ``expect[0].check``."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def describe_error(err: Mapping[str, Any], model: type[BaseModel]) -> tuple[Path_, str]:
    """The key path (union tags dropped) and a message with the allowed keys or values."""
    raw = tuple(err["loc"])
    loc = tuple(p for i, p in enumerate(raw) if not _is_tag(model, raw[:i], p))
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        allowed = allowed_keys(model, raw[:-1])
        near = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        msg = f"unknown key {loc[-1]!r}"
        if near:
            msg += f" (did you mean {near[0]!r}?)"
        if allowed:
            msg += f"; allowed: {', '.join(allowed)}"
    elif err["type"] == "missing":
        msg = "required key is missing"
    elif isinstance(err.get("input"), bool) and err["type"] == "literal_error":
        got = str(err["input"]).lower()
        msg += (f" (got {got}: YAML reads an unquoted on, off, yes or no as {got}; quote the "
                "word, e.g. saturation: 'off')")  # fmt: skip
    elif "input" in err and err["type"] not in ("value_error", "assertion_error"):
        msg += f" (got {err['input']!r})"
    return loc, msg


def _is_tag(model: type[BaseModel], parent_loc: tuple[Any, ...], part: Any) -> bool:
    """Unions add the member's tag (a name) to the error location: drop it (an index
    into a list the union member holds is kept)."""
    parent: Any = model
    for p in parent_loc:
        parent = _child(parent, p)
    return isinstance(parent, list) and isinstance(part, str)


def merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """Deep merge: mappings merge key by key, anything else replaces."""
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            merge(base[key], value)
        else:
            base[key] = copy.deepcopy(value)
    return base


def overlay(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``merge(copy.deepcopy(base), override)`` without the copy: new mappings along the
    overridden paths, the rest shared with ``base`` (validation only reads it)."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            out[key] = overlay(base[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out
