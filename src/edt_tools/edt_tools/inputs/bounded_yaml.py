"""YAML from users' files, read with bounds: one clear error instead of a hang, a traceback or a
silent surprise.

- the file: a regular file (not ``/dev/zero``, a FIFO or a directory), at most
  :data:`MAX_FILE_BYTES`, UTF-8 text without NUL bytes;
- the document: nested at most :data:`MAX_DEPTH` deep, at most :data:`MAX_ALIASES` aliases and
  :data:`MAX_NODES` nodes once every alias is expanded (a "billion laughs" is refused while it is
  read, before anything walks it), no key twice in a mapping (YAML would keep the last silently),
  integers within 64 bits;
- numbers: ``7e3`` and ``1e-3`` are floats (YAML 1.1 reads an exponent without a dot and a sign as
  a string; YAML 1.2 and JSON read it as a number).

Every error is a :class:`YamlInputError` whose one-line message starts with the dotted path of the
field at fault when there is one (``change: duplicate key ...``), else with the ``where`` given
(``config: ...``).
"""

import os
import re
import stat
from typing import Any

import yaml
from edt_core.bounded_text import bounded_repr
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

MAX_FILE_BYTES = 256 * 1024
MAX_DEPTH = 32
MAX_ALIASES = 100
MAX_NODES = 10_000
INT64 = 2**63 - 1
MERGE_TAG = "tag:yaml.org,2002:merge"
FILE_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
              (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"))


class YamlInputError(ValueError):
    """A file or document outside the bounds; the message names the field or ``where``."""


def read_text(path: str | os.PathLike, where: str = "config", max_bytes: int = MAX_FILE_BYTES) -> str:
    """The text of a regular UTF-8 file of at most ``max_bytes`` (never blocks on a FIFO)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except OSError as err:
        raise YamlInputError(f"{where}: cannot read {path}: {err.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = next((name for test, name in FILE_KINDS if test(mode)), "not a regular file")
            raise YamlInputError(f"{where}: {path} is {kind}, not a regular file")
        with os.fdopen(os.dup(fd), "rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as err:
        raise YamlInputError(f"{where}: cannot read {path}: {err.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:
        raise YamlInputError(f"{where}: {path} is larger than {max_bytes // 1024} KiB")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise YamlInputError(f"{where}: {path} is not UTF-8 text (byte 0x{data[err.start]:02x} at "
                             f"offset {err.start})") from None
    if "\0" in text:
        raise YamlInputError(f"{where}: {path} is not text (a NUL byte at offset {text.index(chr(0))})")
    return text


def _line(mark: Any) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "?"


class BoundedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with the bounds of this module; one loader per document."""

    def __init__(self, stream: str, where: str, prefix_fields: bool = False) -> None:
        super().__init__(stream)
        self.where = where
        self.field_prefix = f"{where}: " if prefix_fields else ""
        self.depth = 0
        self.aliases = 0
        self.expanded = 0
        self.sizes: dict[int, int] = {}
        self.paths: dict[int, str] = {}
        self.path = [""]

    def fail(self, path: str | None, reason: str, mark: Any) -> None:
        raise YamlInputError(f"{self.field_prefix}{path}: {reason} ({_line(mark)})" if path else
                             f"{self.where}: {reason} ({_line(mark)})")

    def _child_path(self, parent: Node | None, index: Any) -> str:
        here = self.path[-1]
        if isinstance(parent, SequenceNode):
            return f"{here}[{index}]"
        if isinstance(parent, MappingNode) and isinstance(index, ScalarNode):
            return f"{here}.{index.value}" if here else str(index.value)
        return here

    def _count(self, nodes: int, path: str, mark: Any) -> None:
        self.expanded += nodes
        if self.expanded > MAX_NODES:
            self.fail(path, f"more than {MAX_NODES} values once its aliases are expanded", mark)

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        event = self.peek_event()
        path = self._child_path(parent, index)
        if isinstance(event, yaml.AliasEvent):
            self.aliases += 1
            if self.aliases > MAX_ALIASES:
                self.fail(path, f"more than {MAX_ALIASES} aliases", event.start_mark)
            node = super().compose_node(parent, index)
            self._count(self.sizes.get(id(node), 1), path, event.start_mark)
            return node
        self.depth += 1
        if self.depth > MAX_DEPTH:
            self.fail(None, f"nested more than {MAX_DEPTH} levels deep", event.start_mark)
        before = self.expanded
        self._count(1, path, event.start_mark)
        self.path.append(path)
        node = super().compose_node(parent, index)
        self.path.pop()
        self.depth -= 1
        self.sizes[id(node)] = self.expanded - before
        self.paths[id(node)] = path
        return node

    def construct_mapping(self, node: Node, deep: bool = False) -> dict:
        if isinstance(node, MappingNode):
            seen: dict[Any, Any] = {}
            for key_node, _value in node.value:
                if key_node.tag == MERGE_TAG:
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.setdefault(key, key_node.start_mark)
                except TypeError:
                    continue  # an unhashable key: SafeLoader's own error
                if first is not key_node.start_mark:
                    where = self.paths.get(id(node)) or ""
                    dotted = f"{where}.{key}" if where else str(key)
                    self.fail(bounded_repr(dotted) if not isinstance(key, str) else dotted,
                              f"duplicate key, first at line {first.line + 1}", key_node.start_mark)
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node: ScalarNode) -> int:
        digits = node.value.replace("_", "").lstrip("+-")
        if len(digits) > 24:
            self.fail(self.paths.get(id(node)), f"integer of {len(digits)} digits is out of the "
                      "64-bit range", node.start_mark)
        value = super().construct_yaml_int(node)
        if abs(value) > INT64:
            self.fail(self.paths.get(id(node)), f"integer {value} is out of the 64-bit range",
                      node.start_mark)
        return value


BoundedLoader.add_constructor("tag:yaml.org,2002:int", BoundedLoader.construct_yaml_int)
BoundedLoader.add_implicit_resolver(  # 7e3, 1e-3, 2.5E4: floats (YAML 1.2), as 7.0e+3 already is
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"))


def load(text: str, where: str = "config", prefix_fields: bool = False) -> Any:
    """The document in ``text``, within the bounds; YamlInputError otherwise. An error in a field
    starts with the field's path (``change: duplicate key ...``), after ``where`` if
    ``prefix_fields``; any other with ``where``."""
    loader = BoundedLoader(text, where, prefix_fields)
    try:
        return loader.get_single_data()
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" ({_line(mark)})" if mark is not None else ""
        reason = getattr(err, "problem", None) or " ".join(str(err).split())
        raise YamlInputError(f"{where}: not valid YAML{at}: {reason}") from None
    finally:
        loader.dispose()


def load_file(path: str | os.PathLike, where: str = "config", max_bytes: int = MAX_FILE_BYTES,
              prefix_fields: bool = False) -> Any:
    """The document in the file at ``path`` (:func:`read_text`, :func:`load`)."""
    return load(read_text(path, where, max_bytes), where, prefix_fields)
