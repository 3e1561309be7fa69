"""A request's arguments bound to a method's signature, and read back as typed values.

KnowledgeCore's arguments are one JSON value per line; a last line that is an object with a
``"kwargs"`` key holds the keyword arguments. They bind as Python binds a call: positional ones
in order, then keywords; a missing optional argument takes its default; a missing required one,
one too many, a keyword the method does not take, or one given twice is an
:class:`ArgumentError` whose message names the method and its signature.

:class:`Arguments` reads each bound value as the type the method needs (a list of statements,
the models, a flag, a number), and an argument of the wrong shape is an :class:`ArgumentError`
naming it.
"""

from __future__ import annotations

import enum
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final


class Required(enum.Enum):
    """The default of an argument that has none."""

    REQUIRED = "required"


REQUIRED: Final = Required.REQUIRED


class ArgumentError(Exception):
    """The arguments do not fit the method's signature, or one has the wrong shape."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


@dataclass(frozen=True, slots=True)
class Param:
    name: str
    default: Any = REQUIRED

    def text(self) -> str:
        if self.default is REQUIRED:
            return self.name
        return f"{self.name}={_python_literal(self.default)}"


@dataclass(frozen=True, slots=True)
class Signature:
    """A method's name and parameters, as ``methods`` lists them: ``find(patterns, vars=None)``."""

    name: str
    params: tuple[Param, ...] = ()

    def text(self) -> str:
        return f"{self.name}({', '.join(p.text() for p in self.params)})"

    def bind(self, positional: Sequence[Any], keywords: Mapping[str, Any]) -> Arguments:
        if len(positional) > len(self.params):
            raise ArgumentError(
                f"{self.text()} takes {len(self.params)} argument"
                f"{'' if len(self.params) == 1 else 's'}, {len(positional)} given"
            )
        names = [p.name for p in self.params]
        values: dict[str, Any] = dict(zip(names, positional, strict=False))
        for key, value in keywords.items():
            if key not in names:
                raise ArgumentError(f"{self.text()} has no argument {key!r}")
            if key in values:
                raise ArgumentError(f"{self.text()}: argument {key!r} given twice")
            values[key] = value
        for param in self.params:
            if param.name not in values:
                if param.default is REQUIRED:
                    raise ArgumentError(f"{self.text()}: argument {param.name!r} is missing")
                values[param.name] = param.default
        return Arguments(self, values)


#: A request's argument values: the positional ones and the keywords.
Values = tuple[list[Any], dict[str, Any]]


def json_lines(signature: Signature, lines: Sequence[str]) -> Values:
    """KnowledgeCore's arguments: each line one JSON value, the last maybe ``{"kwargs": ...}``."""
    values: list[Any] = []
    for i, line in enumerate(lines, start=1):
        try:
            values.append(json.loads(line))
        except json.JSONDecodeError as error:
            shown = line if len(line) <= 60 else line[:60] + "…"
            raise ArgumentError(
                f"{signature.text()}: argument line {i} is not JSON ({error.msg} at column"
                f" {error.colno}): {shown!r}"
            ) from None
    return _keywords(signature, values)


def _keywords(signature: Signature, values: list[Any]) -> Values:
    keywords: dict[str, Any] = {}
    if values and isinstance(values[-1], dict) and "kwargs" in values[-1]:
        given = values.pop()["kwargs"]
        if given is not None:
            if not isinstance(given, dict):
                raise ArgumentError(f"{signature.text()}: 'kwargs' must be an object")
            keywords = given
    return values, keywords


def oro_lines(signature: Signature, lines: Sequence[str]) -> Values:
    """oro-server's arguments, for its names and for the names both servers have: each line
    JSON if it parses, else oro-server's own text form (:func:`oro_value`); a last JSON line
    ``{"kwargs": ...}`` holds keywords, as in KnowledgeCore."""
    values: list[Any] = []
    for line in lines:
        try:
            values.append(json.loads(line))
        except json.JSONDecodeError:
            values.append(oro_value(line))
    return _keywords(signature, values)


def oro_value(text: str) -> Any:
    """oro-server's text form: ``[a, b, "c d"]`` a list, ``{k: v}`` a map (values strings), a
    bare string trimmed, one pair of surrounding quotes removed and Java escapes decoded."""
    text = text.strip()
    if text in ("", "null"):
        return None
    if text.startswith("[") and text.endswith("]"):
        return [_bare(item) for item in _split(text[1:-1])]
    if text.startswith("{") and text.endswith("}"):
        pairs = (item.partition(":") for item in _split(text[1:-1]))
        return {_bare(k): _bare(v) for k, _, v in pairs}
    return _bare(text)


def _split(text: str) -> list[str]:
    """Items separated by commas outside quotes, brackets and braces."""
    items: list[str] = []
    depth = 0
    quote: str | None = None
    start = 0
    escaped = False
    for i, char in enumerate(text):
        if escaped:
            escaped = False
        elif char == "\\":
            escaped = True
        elif quote is not None:
            if char == quote:
                quote = None
        elif char in "\"'":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    items.append(text[start:])
    return [item.strip() for item in items if item.strip()]


def _bare(text: str) -> str:
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "\"'":
        text = text[1:-1]
    if "\\" in text:
        text = _JAVA_ESCAPE.sub(_unescape, text)
    return text


_JAVA_ESCAPE: Final = re.compile(r"\\(u[0-9a-fA-F]{4}|.)")
_ESCAPES: Final = {"n": "\n", "t": "\t", "r": "\r", '"': '"', "'": "'", "\\": "\\"}


def _unescape(match: re.Match[str]) -> str:
    code = match.group(1)
    if code.startswith("u") and len(code) == 5:
        return chr(int(code[1:], 16))
    return _ESCAPES.get(code, match.group(0))


@dataclass(frozen=True, slots=True)
class Arguments:
    """The bound arguments of one call, read as typed values."""

    signature: Signature
    values: Mapping[str, Any]

    def _wrong(self, name: str, wanted: str) -> ArgumentError:
        got = type(self.values[name]).__name__
        return ArgumentError(f"{self.signature.text()}: {name!r} must be {wanted}, not {got}")

    def raw(self, name: str) -> Any:
        return self.values[name]

    def text(self, name: str) -> str:
        value = self.values[name]
        if not isinstance(value, str):
            raise self._wrong(name, "a string")
        return value

    def optional_text(self, name: str) -> str | None:
        return None if self.values[name] is None else self.text(name)

    def texts(self, name: str) -> list[str]:
        """A list of strings (statements, patterns, names); one string is refused."""
        value = self.values[name]
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self._wrong(name, "a list of strings")
        return list(value)

    def texts_or_one(self, name: str) -> list[str]:
        """A list of strings, or one string taken as a list of one."""
        value = self.values[name]
        if isinstance(value, str):
            return [value]
        return self.texts(name)

    def flag(self, name: str) -> bool:
        value = self.values[name]
        if not isinstance(value, bool):
            raise self._wrong(name, "true or false")
        return value

    def seconds(self, name: str) -> float:
        value = self.values[name]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self._wrong(name, "a number of seconds")
        if not math.isfinite(value) or value < 0:
            raise ArgumentError(
                f"{self.signature.text()}: {name!r} must be a finite number of seconds ≥ 0"
            )
        return float(value)

    def model_names(self, name: str) -> list[str] | None:
        """Models as KnowledgeCore takes them: ``None``, ``[]`` or ``""`` (the robot's model,
        ``None`` here), one name, or a list of names."""
        value = self.values[name]
        if value is None or value in ("", []):
            return None
        if isinstance(value, str):
            return [value]
        return self.texts(name)

    def mapping(self, name: str) -> dict[str, Any]:
        value = self.values[name]
        if not isinstance(value, dict):
            raise self._wrong(name, "an object")
        return value


def _python_literal(value: Any) -> str:
    if value is None or isinstance(value, bool | int | float):
        return repr(value)
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_python_literal(v) for v in value) + "]"
    return repr(value)
