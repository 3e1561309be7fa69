"""Typed access to a composed YAML tree, where every error names the file, the line and the field.

A :class:`NodeReader` reads one file's nodes (composed, not constructed: the nodes keep their
lines) and turns them into Python values, or raises
:class:`~geometry.exceptions.InvalidScenario` as ``FILE:LINE: FIELD: REASON``, e.g.
``fig1.yaml:42: steps[3].time: expected a number, got 'soon'``. A field is written as a path
from the root: ``entities[2].pose.at``.

What no field of a scenario can hold is refused while the file is composed, so that no reader
meets it: bytes that are not UTF-8, a file larger than
:attr:`~geometry.settings.GeometrySettings.scenario_max_bytes`, lists and mappings nested
deeper than :attr:`~geometry.settings.GeometrySettings.scenario_max_depth` (before Python's
stack runs out), and texts or keys holding a character that YAML does not allow in a file,
which only an escape can write: a lone surrogate (``"\\ud800"``: no Unicode character, which
no statement, name or output can carry) or a control character (``"\\0"``).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, NoReturn, TypeAlias

import yaml
from yaml.constructor import SafeConstructor

from geometry.exceptions import InvalidScenario
from geometry.settings import GeometrySettings
from geometry.types import Vec3

__all__ = ["IDENTIFIER", "INT_TAG", "Fields", "NodeReader", "shown", "subfield"]

#: an id: letters, digits, ``_`` and ``-``, not starting with a digit or ``-``
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")

#: a mapping's fields: key -> (key node, value node)
Fields: TypeAlias = dict[str, tuple[yaml.Node, yaml.Node]]

INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_STR_TAG = "tag:yaml.org,2002:str"
_BOOL_TAG = "tag:yaml.org,2002:bool"
_NULL_TAG = "tag:yaml.org,2002:null"

#: a character YAML does not allow in a file (only an escape, ``"\\0"``, can write one): the
#: C0 and C1 controls but tab, line feed, carriage return and next line, U+FFFE, U+FFFF, and
#: the lone surrogates
_NOT_PRINTABLE: re.Pattern[str] = yaml.reader.Reader.NON_PRINTABLE
#: an integer's digits (which Python refuses to convert past 4300 of them)
_DIGITS = re.compile(r"[-+]?[0-9][0-9_]*")
#: how much of a text from the file an error quotes, characters
_SHOWN_CHARS = 60
#: how many levels of a field's path an error about a nesting writes
_SHOWN_LEVELS = 4


def shown(text: str) -> str:
    """``text`` quoted for an error: its ``repr`` (lone surrogates and control characters
    escaped), cut to its first characters when it is long."""
    if len(text) > _SHOWN_CHARS:
        return repr(text[:_SHOWN_CHARS]) + f"... ({len(text)} characters)"
    return repr(text)


def _unprintable(character: str) -> str:
    """Why ``character`` (one :data:`_NOT_PRINTABLE` finds) is refused."""
    code = ord(character)
    if 0xD800 <= code <= 0xDFFF:
        return f"a lone surrogate (U+{code:04X}), which is no Unicode character"
    return f"the character U+{code:04X}, which YAML does not allow in a text (a control character)"


def subfield(field_name: str, key: str) -> str:
    """The path of the field ``key`` of the mapping at ``field_name`` (a long key cut short,
    as :func:`shown` cuts a text)."""
    short = key if len(key) <= _SHOWN_CHARS else key[:_SHOWN_CHARS] + "..."
    return f"{field_name}.{short}" if field_name else short


class _Refused(Exception):
    """What the composer refuses: where (a mark, a field) and why."""

    def __init__(self, mark: Any, field_name: str, reason: str) -> None:
        super().__init__(reason)
        #: the line where the problem is (1-based), if the mark gives one
        self.line: int | None = None if mark is None else int(mark.line) + 1
        self.field_name = field_name
        self.reason = reason


class _Composer(yaml.SafeLoader):
    """The safe loader's composer, which keeps the path of the node it composes, refuses a
    node nested deeper than ``max_depth`` levels before composing it, and a scalar holding a
    character YAML does not allow in a file (:data:`_NOT_PRINTABLE`) once composed."""

    def __init__(self, text: str, max_depth: int) -> None:
        self._max_depth = max_depth
        self._path: list[str] = []
        super().__init__(text)

    def _field(self, levels: int | None = None) -> str:
        parts = self._path if levels is None else self._path[:levels]
        text = "".join(parts).lstrip(".")
        return text + ("..." if levels is not None and len(self._path) > levels else "")

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        if parent is None:
            segment = ""
        elif isinstance(index, int):
            segment = f"[{index}]"
        elif isinstance(index, yaml.ScalarNode):
            segment = f".{index.value}"
        else:  # a mapping's key
            segment = ".(a key)"
        self._path.append(segment)
        try:
            if len(self._path) - 1 > self._max_depth:
                event: yaml.Event = self.peek_event()  # type: ignore[no-untyped-call]
                raise _Refused(
                    event.start_mark,
                    self._field(_SHOWN_LEVELS),
                    f"nested too deep: lists and mappings more than {self._max_depth} levels "
                    "inside one another",
                )
            node = super().compose_node(parent, index)
            if isinstance(node, yaml.ScalarNode):
                found = _NOT_PRINTABLE.search(node.value)
                if found is not None:
                    is_key = segment == ".(a key)"
                    if is_key:  # the field is the mapping's
                        self._path[-1] = ""
                    raise _Refused(
                        node.start_mark,
                        self._field(),
                        f"{'a key' if is_key else 'the text'} {shown(node.value)} holds "
                        + _unprintable(found.group()),
                    )
            return node
        finally:
            self._path.pop()


class NodeReader:
    """Typed access to the composed YAML tree of the file ``path``, within ``settings``'
    limits (:attr:`~GeometrySettings.scenario_max_depth`,
    :attr:`~GeometrySettings.scenario_max_bytes`)."""

    def __init__(self, path: Path, settings: GeometrySettings | None = None) -> None:
        settings = settings or GeometrySettings()
        self.path = path
        self.max_depth = settings.scenario_max_depth
        self.max_bytes = settings.scenario_max_bytes
        self._constructor = yaml.SafeLoader("")

    def compose(self) -> yaml.Node:
        """The file's root node; refuses a file that cannot be read, is too large, is not
        UTF-8, is not YAML, nests too deep, holds a character YAML does not allow, or is empty."""
        try:
            with self.path.open("rb") as file:
                data = file.read(self.max_bytes + 1)
        except OSError as error:
            self.fail(None, "", f"cannot read the file: {error.strerror or error}")
        except ValueError as error:  # a path with a NUL in it
            self.fail(None, "", f"cannot read the file: {error}")
        if len(data) > self.max_bytes:
            self.fail(None, "", f"too large: more than {self.max_bytes} bytes (the limit)")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as error:
            line = data.count(b"\n", 0, error.start) + 1
            column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
            self._raise(
                line,
                "",
                f"not UTF-8 text: the byte {data[error.start]:#04x} at column {column} cannot "
                f"be decoded ({error.reason}); a scenario file is UTF-8",
            )
        root = self._compose_text(text)
        if root is None:
            self.fail(None, "", "the file is empty")
        return root

    def _compose_text(self, text: str) -> yaml.Node | None:
        """``text``'s root node (None: no node), or the error at the line where it is wrong."""
        loader: _Composer | None = None
        try:
            loader = _Composer(text, self.max_depth)
            root: yaml.Node | None = loader.get_single_node()
        except _Refused as refused:
            self._raise(refused.line, refused.field_name, refused.reason)
        except yaml.reader.ReaderError as error:
            line = text.count("\n", 0, error.position) + 1
            self._raise(
                line,
                "",
                f"not valid YAML: the character #x{error.character:04x} is not allowed "
                f"({error.reason})",
            )
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            problem = getattr(error, "problem", None) or str(error)
            self._raise(None if mark is None else mark.line + 1, "", f"not valid YAML: {problem}")
        finally:
            if loader is not None:
                loader.dispose()
        return root

    def fail(self, node: yaml.Node | None, field_name: str, reason: str) -> NoReturn:
        """Raise the error ``FILE:LINE: FIELD: REASON``, at ``node``'s line (none without it)."""
        self._raise(None if node is None else node.start_mark.line + 1, field_name, reason)

    def _raise(self, line: int | None, field_name: str, reason: str) -> NoReturn:
        where = f"{self.path}:{line}" if line is not None else f"{self.path}"
        raise InvalidScenario(
            f"{where}: {field_name}: {reason}" if field_name else f"{where}: {reason}",
            file=str(self.path),
            line=line,
            field=field_name,
        )

    def mapping(
        self,
        node: yaml.Node,
        field_name: str,
        required: tuple[str, ...] = (),
        optional: tuple[str, ...] = (),
    ) -> Fields:
        """key -> (key node, value node); refuses unknown, duplicated and missing keys (with
        neither ``required`` nor ``optional``, any key is allowed)."""
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, field_name, f"expected a mapping, got {self.kind(node)}")
        out: Fields = {}
        allowed = set(required) | set(optional)
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                self.fail(key_node, field_name, "a key must be a plain name")
            key = str(key_node.value)
            sub = subfield(field_name, key)
            if key in out:
                self.fail(key_node, sub, "given twice")
            if allowed and key not in allowed:
                expected = ", ".join(sorted(allowed))
                self.fail(
                    key_node, sub, f"unknown field {shown(key)} (expected one of: {expected})"
                )
            out[key] = (key_node, value_node)
        for key in required:
            if key not in out:
                self.fail(node, field_name, f"missing field {key!r}")
        return out

    def sequence(self, node: yaml.Node, field_name: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            self.fail(node, field_name, f"expected a list, got {self.kind(node)}")
        return list(node.value)

    @staticmethod
    def kind(node: yaml.Node) -> str:
        """What a node is, for an error: ``a mapping``, ``a list``, ``nothing`` or its text."""
        if isinstance(node, yaml.MappingNode):
            return "a mapping"
        if isinstance(node, yaml.SequenceNode):
            return "a list"
        if node.tag == _NULL_TAG:
            return "nothing"
        if not node.tag.startswith("tag:yaml.org,2002:"):
            return f"{shown(str(node.value))} tagged {shown(node.tag)}"
        return shown(str(node.value))

    def scalar(self, node: yaml.Node) -> Any:
        return self._constructor.construct_object(node, deep=True)

    def string(self, node: yaml.Node, field_name: str) -> str:
        if not isinstance(node, yaml.ScalarNode) or node.tag == _NULL_TAG:
            self.fail(node, field_name, f"expected a text, got {self.kind(node)}")
        return str(node.value)

    def identifier(self, node: yaml.Node, field_name: str) -> str:
        text = self.string(node, field_name)
        if not IDENTIFIER.fullmatch(text):
            self.fail(node, field_name, f"not a valid id: {shown(text)} (letters, digits, _ and -)")
        return text

    def _number_value(self, node: yaml.Node) -> float | None:
        """The number an unquoted scalar writes (an unquoted ``1e3`` too, which YAML 1.1 reads
        as a text), infinite past a double's range; None when it writes none."""
        if not isinstance(node, yaml.ScalarNode) or node.style is not None:
            return None
        text = str(node.value)
        value: Any = None
        if node.tag in (INT_TAG, _FLOAT_TAG):
            try:
                value = self.scalar(node)
            except ValueError:  # an explicit ``!!int abc``, or more digits than Python converts
                if not _DIGITS.fullmatch(text):
                    return None
                return -math.inf if text.startswith("-") else math.inf
        elif node.tag == _STR_TAG:
            try:
                value = float(text)
            except ValueError:
                return None
        if value is None or isinstance(value, bool):
            return None
        try:
            return float(value)
        except OverflowError:  # an integer past a double
            return -math.inf if value < 0 else math.inf

    def number(self, node: yaml.Node, field_name: str, positive: bool = False) -> float:
        """A finite number (a double): NaN, infinities and numbers past a double are refused."""
        number = self._number_value(node)
        if number is None:
            self.fail(node, field_name, f"expected a number, got {self.kind(node)}")
        if math.isnan(number):
            self.fail(node, field_name, f"not a finite number: {shown(str(node.value))}")
        if math.isinf(number):
            self.fail(
                node,
                field_name,
                f"not a finite number: {shown(str(node.value))} is infinite or too large "
                "(a number is at most about 1.8e308)",
            )
        if positive and number <= 0.0:
            self.fail(node, field_name, f"must be positive, got {shown(str(node.value))}")
        return number

    def boolean(self, node: yaml.Node, field_name: str) -> bool:
        if isinstance(node, yaml.ScalarNode) and node.tag == _BOOL_TAG:
            value = SafeConstructor.bool_values.get(str(node.value).lower())
            if value is not None:
                return bool(value)
        self.fail(node, field_name, f"expected true or false, got {self.kind(node)}")

    def numbers(self, node: yaml.Node, field_name: str, count: int) -> tuple[float, ...]:
        items = self.sequence(node, field_name)
        if len(items) != count:
            self.fail(node, field_name, f"expected {count} numbers, got {len(items)}")
        return tuple(self.number(item, f"{field_name}[{i}]") for i, item in enumerate(items))

    def vec3(self, node: yaml.Node, field_name: str) -> Vec3:
        x, y, z = self.numbers(node, field_name, 3)
        return (x, y, z)

    def inline_vec3(self, text: str, node: yaml.Node, field_name: str) -> Vec3:
        """``[x, y, z]`` written inside a text (an event's ``to [x, y, z]``), read as YAML with
        the file's limits; its errors are at ``node``, the text's."""
        try:
            inner = self._compose_text(text)
        except InvalidScenario:
            inner = None
        values: list[float | None] = []
        if isinstance(inner, yaml.SequenceNode) and len(inner.value) == 3:
            values = [self._number_value(item) for item in inner.value]
        if len(values) != 3 or any(v is None or not math.isfinite(v) for v in values):
            self.fail(
                node, field_name, f"expected [x, y, z], three finite numbers, got {shown(text)}"
            )
        x, y, z = (float(v) for v in values if v is not None)
        return (x, y, z)
