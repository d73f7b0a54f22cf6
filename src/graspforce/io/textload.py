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
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = [
    "MAX_DEPTH",
    "MAX_JSON_BYTES",
    "MAX_YAML_BYTES",
    "load_data",
    "loads_json",
    "loads_yaml",
]

#: Largest JSON input file [bytes] (a grasp file of 10 000 contacts is about 0.8 MB).
MAX_JSON_BYTES = 16 * 1024 * 1024
#: Largest YAML input file [bytes] (see the module docstring for why it is smaller).
MAX_YAML_BYTES = 2 * 1024 * 1024
#: Deepest nesting of lists/mappings accepted.
MAX_DEPTH = 32


def _depth_ok(data: Any, where: str, fmt: str) -> None:
    """Iterative depth check (a recursive one could itself overflow the stack)."""
    stack = [(data, 1)]
    while stack:
        obj, d = stack.pop()
        if d > MAX_DEPTH:
            raise InputError(f"{where}: malformed {fmt}: nesting deeper than {MAX_DEPTH} levels")
        if isinstance(obj, dict):
            stack.extend((v, d + 1) for v in obj.values())
        elif isinstance(obj, list):
            stack.extend((v, d + 1) for v in obj)


def _json_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise InputError(f"duplicate key {k!r}")
        out[k] = v
    return out


def _json_constant(name: str) -> Any:
    raise InputError(f"{name} is not a JSON number (only finite numbers are allowed)")


def loads_json(text: str, where: str = "input") -> Any:
    """Parse JSON text; duplicate keys, NaN/Infinity and deep nesting are errors."""
    try:
        data = json.loads(text, object_pairs_hook=_json_pairs, parse_constant=_json_constant)
    except (InputError, json.JSONDecodeError) as e:
        raise InputError(f"{where}: malformed JSON: {e}") from e
    except RecursionError as e:
        raise InputError(f"{where}: malformed JSON: nesting too deep") from e
    _depth_ok(data, where, "JSON")
    return data


def _yaml_loader():
    """A safe loader class (libyaml when available) refusing aliases and duplicate keys."""
    import yaml

    base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

    class _Loader(base):  # type: ignore[misc, valid-type]
        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    dup = key in seen
                except TypeError:  # an unhashable key; the base class reports it
                    break
                if dup:
                    mark = key_node.start_mark
                    raise InputError(
                        f"duplicate key {key!r} (line {mark.line + 1}, column {mark.column + 1})"
                    )
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

    return yaml, _Loader


def loads_yaml(text: str, where: str = "input") -> Any:
    """Parse YAML text safely (see the module docstring); returns plain Python data."""
    yaml, loader_cls = _yaml_loader()
    try:
        # aliases are found on the event stream, before any node is built: a bomb costs
        # nothing more than reading its text
        for event in yaml.parse(text, Loader=loader_cls):
            if isinstance(event, yaml.AliasEvent):
                mark = event.start_mark
                raise InputError(
                    f"YAML aliases (*{event.anchor}) are not allowed in input files "
                    f"(line {mark.line + 1}); write the values out"
                )
        loader = loader_cls(text)
        try:
            data = loader.get_single_data()
        finally:
            loader.dispose()
    except (InputError, yaml.YAMLError) as e:
        raise InputError(f"{where}: malformed YAML: {e}") from e
    except RecursionError as e:
        raise InputError(f"{where}: malformed YAML: nesting too deep") from e
    _depth_ok(data, where, "YAML")
    return data


def load_data(path: str | Path, what: str = "file") -> Any:
    """Read a ``.json``, ``.yaml`` or ``.yml`` file into plain data, within the size limit."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{what} not found: {path}")
    suffix = path.suffix.lower()
    if suffix not in (".json", ".yaml", ".yml"):
        raise InputError(f"{what} must end in .json, .yaml or .yml, got {path.name}")
    try:
        size = path.stat().st_size
        limit = MAX_JSON_BYTES if suffix == ".json" else MAX_YAML_BYTES
        if size > limit:
            hint = "" if suffix == ".json" else "; write large grasps as JSON (up to 16 MiB)"
            raise InputError(
                f"{path}: {size} bytes is larger than the {limit} bytes "
                f"({limit // 2**20} MiB) a {suffix[1:].upper()} input file may have{hint}"
            )
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot read {what} {path}: {e}") from e
    if suffix == ".json":
        return loads_json(text, str(path))
    return loads_yaml(text, str(path))
