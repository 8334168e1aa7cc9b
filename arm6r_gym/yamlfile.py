"""Reading YAML files that people write by hand, safely and with errors that name the file.

:func:`load_yaml` is ``yaml.safe_load`` with the limits a hand-written config never reaches:
a file size cap, no duplicate keys (YAML's last-wins would hide a typo), a nesting depth
cap, and aliases either refused (robot configs need none) or bounded in what they expand to
(training configs share defaults with ``<<: *defaults``), so a "billion laughs" file is
refused in milliseconds instead of filling the memory. Every failure is one ``ValueError``
(or ``FileNotFoundError``) line that starts with the file's path.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

__all__ = ["MAX_BYTES", "MAX_DEPTH", "MAX_NODES", "load_yaml", "parse_yaml", "short"]

#: Largest YAML file read, bytes.
MAX_BYTES = 1_000_000
#: Deepest nesting of mappings and lists.
MAX_DEPTH = 32
#: Most values (scalars, lists, mappings) a file may expand to, aliases counted each time used.
MAX_NODES = 100_000


def short(value: Any, limit: int = 80) -> str:
    """``repr(value)`` cut to ``limit`` characters, for error messages (never formats more
    than it shows: a huge list is summarised by type and length)."""
    if isinstance(value, (list, tuple, dict, set)) and len(value) > 20:
        return f"<{type(value).__name__} of {len(value)} items>"
    try:
        text = repr(value)
    except RecursionError:
        return f"<deeply nested {type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


class _Loader(yaml.SafeLoader):
    allow_aliases = False

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent) and not self.allow_aliases:
            event = self.peek_event()
            raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed here",
                                              event.start_mark)
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:
                continue                                   # unhashable: SafeLoader reports it
            if duplicate:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {short(key)}",
                                                        key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


class _AliasLoader(_Loader):
    allow_aliases = True


def _count_nodes(data: Any, limit: int) -> int:
    """Values in ``data`` with shared sub-trees counted each time they occur; stops at limit."""
    count, stack = 0, [data]
    while stack:
        item = stack.pop()
        count += 1
        if count > limit:
            break
        if isinstance(item, dict):
            stack.extend(item.keys())
            stack.extend(item.values())
        elif isinstance(item, (list, tuple)):
            stack.extend(item)
    return count



# YAML 1.1 (PyYAML) reads "1e30" or "3e-4" as strings: a float needs a dot there. People write
# them as numbers, so this loader also reads exponent forms without a dot as floats (YAML 1.2).
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))

def parse_yaml(text: str) -> Any:
    """A YAML value given as text (a command-line option), read as :func:`load_yaml` reads a
    file (``1e-3`` is a number, as in the files and in ``--hp``; no aliases, the same depth
    cap); ``yaml.YAMLError`` where it is not YAML.

    >>> parse_yaml("{ik_penalty: 1e-3, image_size: [64, 64]}")
    {'ik_penalty': 0.001, 'image_size': [64, 64]}
    """
    loader = _Loader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def load_yaml(path: str | Path, what: str = "YAML file", allow_aliases: bool = False) -> Any:
    """Parse one YAML file within the limits above; ``what`` names the file in errors
    (e.g. "robot config"). Raises FileNotFoundError or ValueError, one line, path first."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: {what} not found")
    if path.is_dir():
        raise ValueError(f"{path}: is a folder, not a {what}")
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise ValueError(f"{path}: {size:,} bytes, larger than the {MAX_BYTES:,} a {what} may have")
        raw = path.read_bytes()
    except OSError as err:
        raise ValueError(f"{path}: cannot read the {what} ({err.strerror or err})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: not UTF-8 text (byte 0x{raw[err.start]:02x} at offset {err.start})") from None
    loader = (_AliasLoader if allow_aliases else _Loader)(text)
    try:
        data = loader.get_single_data()
    except yaml.YAMLError as err:
        message = " ".join(str(err).split())
        raise ValueError(f"{path}: not a valid {what}: {message[:300]}") from None
    except RecursionError:
        raise ValueError(f"{path}: nested too deeply to be a {what}") from None
    finally:
        loader.dispose()
    if _count_nodes(data, MAX_NODES) > MAX_NODES:
        raise ValueError(f"{path}: expands to more than {MAX_NODES:,} values (aliases included); "
                         f"not a {what}")
    return data
