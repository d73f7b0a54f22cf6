"""Reading JSON and YAML input files safely: bounded in size, time and memory.

A grasp file is small (a few kB). What a hostile or broken file can do to a naive loader,
and what this module does instead:

- size: JSON files larger than :data:`MAX_JSON_BYTES` (16 MiB) and YAML files larger than
  :data:`MAX_YAML_BYTES` (2 MiB) are refused before reading. YAML is parsed by libyaml
  (``CSafeLoader``) when PyYAML was built with it, but PyYAML still builds every node in
  Python: a 15 MiB YAML grasp file (210 000 contacts) took 65 s and 1.4 GB here, the same
  data as JSON 1 s. A 2 MiB YAML file (about 28 000 contacts) loads in a few seconds; larger
  grasps belong in JSON.
- aliases: YAML anchors/aliases (``&a`` / ``*a``) let a 1 kB file expand to gigabytes
  ("billion laughs"); a grasp file has no use for them, so any alias is refused.
- duplicate keys (JSON or YAML) are refused: the last one silently winning hides typos.
- nesting deeper than :data:`MAX_DEPTH` is refused (no RecursionError).
- JSON's non-standard ``NaN`` / ``Infinity`` constants are refused.

Every failure is an :class:`graspforce.errors.InputError` whose message says which format
failed (JSON or YAML), where, and what is allowed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = [
    "MAX_DEPTH",
    "MAX_INT_DIGITS",
    "MAX_JSON_BYTES",
    "MAX_YAML_BYTES",
    "load_data",
    "loads_json",
    "loads_yaml",
    "not_regular_kind",
]

#: Largest JSON input file [bytes] (a grasp file of 10 000 contacts is about 0.8 MB).
MAX_JSON_BYTES = 16 * 1024 * 1024
#: Largest YAML input file [bytes] (see the module docstring for why it is smaller).
MAX_YAML_BYTES = 2 * 1024 * 1024
#: Deepest nesting of lists/mappings accepted.
MAX_DEPTH = 32


def _depth_ok(data: Any, where: str, fmt: str) -> None:
    """Iterative depth check (a recursive one could itself overflow the stack).  Only
    containers are pushed, a list at a time by its set of types: O(containers), so a
    150 000-contact file is checked in a fraction of a second."""
    if not isinstance(data, (dict, list)):
        return
    stack = [(data, 1)]
    while stack:
        obj, d = stack.pop()
        values = obj.values() if isinstance(obj, dict) else obj
        if values and d + 1 > MAX_DEPTH:  # its entries are one level deeper
            raise InputError(f"{where}: malformed {fmt}: nesting deeper than {MAX_DEPTH} levels")
        if set(map(type, values)) & _CONTAINERS:
            stack.extend((v, d + 1) for v in values if isinstance(v, (dict, list)))


_CONTAINERS = {dict, list}


def _json_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out = dict(pairs)
    if len(out) != len(pairs):  # a key given twice: find which, for the message
        seen: set[str] = set()
        for k, _ in pairs:
            if k in seen:
                raise InputError(f"duplicate key {k!r}")
            seen.add(k)
    return out


#: Longest integer literal read [characters]: 400 digits is already beyond the float range
#: (~1.8e308), and Python refuses to convert more than 4300 digits at all.
MAX_INT_DIGITS = 400


def _integer_too_long(digits: int, where: str = "") -> InputError:
    return InputError(f"an integer of {digits} digits{where} is beyond the float range (~1.8e308)")


def _json_int(text: str) -> int:
    if len(text) > MAX_INT_DIGITS:
        raise _integer_too_long(len(text.lstrip("-")))
    return int(text)


def _json_constant(name: str) -> Any:
    raise InputError(f"{name} is not a JSON number (only finite numbers are allowed)")


def loads_json(text: str, where: str = "input") -> Any:
    """Parse JSON text; duplicate keys, NaN/Infinity and deep nesting are errors."""
    try:
        data = json.loads(
            text,
            object_pairs_hook=_json_pairs,
            parse_constant=_json_constant,
            parse_int=_json_int,
        )
    except (InputError, json.JSONDecodeError) as e:
        raise InputError(f"{where}: malformed JSON: {e}") from e
    except RecursionError as e:
        raise InputError(f"{where}: malformed JSON: nesting too deep") from e
    _depth_ok(data, where, "JSON")
    return data


#: The tags a grasp file may spell out (e.g. ``!!float 1e-3``): YAML's plain data types.
_PLAIN_TAGS = frozenset(
    f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq", "map")
)


def _at(mark: Any) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""


def _yaml_loader():
    """A safe loader class (libyaml when available) refusing aliases, merge keys, duplicate
    keys and integers too long to be numbers."""
    import yaml

    base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

    class _Loader(base):  # type: ignore[misc, valid-type]
        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    raise InputError(
                        f"YAML merge keys (<<) are not allowed in input files "
                        f"({_at(key_node.start_mark)}); write the keys out"
                    )
                key = self.construct_object(key_node, deep=True)
                try:
                    dup = key in seen
                except TypeError:
                    raise InputError(
                        f"a mapping key must be a plain value (text or a number), not a "
                        f"{type(key).__name__} ({_at(key_node.start_mark)})"
                    ) from None
                if dup:
                    raise InputError(f"duplicate key {key!r} ({_at(key_node.start_mark)})"[:300])
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

        def construct_yaml_int(self, node):
            if len(node.value) > MAX_INT_DIGITS:
                raise _integer_too_long(len(node.value), f" ({_at(node.start_mark)})")
            return super().construct_yaml_int(node)

    _Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)
    return yaml, _Loader


def _yaml_message(e: Exception, source: str) -> str:
    """One line saying what is wrong and where, from PyYAML's 2-4 line messages."""
    problem = getattr(e, "problem", None)
    if problem is None:  # e.g. a ReaderError (a control character in the text)
        reason = getattr(e, "reason", None)
        if reason is not None:
            return f"{reason} (character {getattr(e, 'position', 0) + 1} of the text)"
        return " ".join(str(e).split())
    context = getattr(e, "context", None)
    mark = getattr(e, "problem_mark", None)
    text = f"{context}: {problem}" if context else str(problem)
    where = _at(mark)
    if mark is not None and _char_at(source, mark.line, mark.column) == "\t":
        text += " (a tab: YAML indents with spaces)"
    return f"{text} ({where})" if where else text


def _char_at(text: str, line: int, column: int) -> str:
    lines = text.split("\n", line + 1)
    return lines[line][column : column + 1] if line < len(lines) else ""


def _refuse_aliases_and_tags(yaml: Any, text: str, loader_cls: Any) -> None:
    """Aliases and tags are found on the event stream, before any node is built: a
    "billion laughs" bomb costs nothing more than reading its text."""
    for event in yaml.parse(text, Loader=loader_cls):
        if isinstance(event, yaml.AliasEvent):
            raise InputError(
                f"YAML aliases (*{event.anchor}) are not allowed in input files "
                f"({_at(event.start_mark)}); write the values out"
            )
        tag = getattr(event, "tag", None)
        if tag is not None and tag not in _PLAIN_TAGS and tag != "!":
            raise InputError(
                f"YAML tags such as {tag!r} are not allowed in input files "
                f"({_at(event.start_mark)}); only plain data (text, numbers, lists, mappings)"
            )


def loads_yaml(text: str, where: str = "input") -> Any:
    """Parse YAML text safely (see the module docstring); returns plain Python data."""
    yaml, loader_cls = _yaml_loader()
    try:
        _refuse_aliases_and_tags(yaml, text, loader_cls)
        loader = loader_cls(text)
        try:
            data = loader.get_single_data()
        finally:
            loader.dispose()
    except InputError as e:
        raise InputError(f"{where}: malformed YAML: {e}") from e
    except yaml.YAMLError as e:
        raise InputError(f"{where}: malformed YAML: {_yaml_message(e, text)}") from e
    except RecursionError as e:
        raise InputError(f"{where}: malformed YAML: nesting too deep") from e
    _depth_ok(data, where, "YAML")
    return data


def not_regular_kind(path: Path) -> str:
    """What ``path`` is when it is not a regular file ("a directory", "a FIFO", ...)."""
    import stat

    mode = path.stat().st_mode
    kinds = [(stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)")]
    kinds += [(stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device")]
    kinds += [(stat.S_ISSOCK, "a socket")]
    kind = next((name for test, name in kinds if test(mode)), "not a regular file")
    via = f" (a symbolic link to {os.path.realpath(path)})" if path.is_symlink() else ""
    return f"{kind}{via}"


def load_data(path: str | Path, what: str = "file") -> Any:
    """Read a ``.json``, ``.yaml`` or ``.yml`` file into plain data, within the size limit.

    Only regular files are read (a directory, FIFO or device such as /dev/zero is refused
    by name, before it is opened), and never more than the limit plus one byte.
    """
    path = Path(path)
    try:
        if not path.exists():
            broken = " (a broken symbolic link)" if path.is_symlink() else ""
            raise InputError(f"{what} not found: {path}{broken}")
        if not path.is_file():
            raise InputError(
                f"{what} {path} is {not_regular_kind(path)}, not a regular file: "
                "give a .json or .yaml file"
            )
    except OSError as e:
        raise InputError(f"cannot read {what} {path}: {e.strerror or e}") from e
    suffix = path.suffix.lower()
    if suffix not in (".json", ".yaml", ".yml"):
        raise InputError(f"{what} must end in .json, .yaml or .yml, got {path.name}")
    limit = MAX_JSON_BYTES if suffix == ".json" else MAX_YAML_BYTES
    hint = "" if suffix == ".json" else "; write large grasps as JSON (up to 16 MiB)"
    allowed = f"larger than the {limit} bytes ({limit // 2**20} MiB) a {suffix[1:].upper()} "
    allowed += f"input file may have{hint}"
    try:
        size = path.stat().st_size
        if size > limit:
            raise InputError(f"{path}: {size} bytes is {allowed}")
        with path.open("rb") as f:
            raw = f.read(limit + 1)  # the size on disk may lie (/proc) or change
        if len(raw) > limit:
            raise InputError(f"{path}: the text is {allowed}")
        text = raw.decode("utf-8")
    except OSError as e:
        raise InputError(f"cannot read {what} {path}: {e.strerror or e}") from e
    except UnicodeDecodeError as e:
        raise InputError(
            f"cannot read {what} {path}: not UTF-8 text ({e.reason} at byte {e.start})"
        ) from e
    if suffix == ".json":
        return loads_json(text, str(path))
    return loads_yaml(text, str(path))
