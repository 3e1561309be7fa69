"""Typed access to a composed YAML tree, where every error names the file, the line and the field.

A :class:`NodeReader` reads one file's nodes (``yaml.compose``, not ``yaml.safe_load``: the nodes
keep their lines) and turns them into Python values, or raises
:class:`~geometry.exceptions.InvalidScenario` as ``FILE:LINE: FIELD: REASON``, e.g.
``fig1.yaml:42: steps[3].time: expected a number, got 'soon'``. A field is written as a path
from the root: ``entities[2].pose.at``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, NoReturn, TypeAlias

import yaml

from geometry.exceptions import InvalidScenario
from geometry.types import Vec3

__all__ = ["IDENTIFIER", "Fields", "NodeReader"]

#: an id: letters, digits, ``_`` and ``-``, not starting with a digit or ``-``
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")

#: a mapping's fields: key -> (key node, value node)
Fields: TypeAlias = dict[str, tuple[yaml.Node, yaml.Node]]


class NodeReader:
    """Typed access to the composed YAML tree of the file ``path``."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._constructor = yaml.SafeLoader("")

    def compose(self) -> yaml.Node:
        """The file's root node; refuses a file that cannot be read, is not YAML, or is empty."""
        try:
            text = self.path.read_text(encoding="utf-8")
        except OSError as error:
            self.fail(None, "", f"cannot read the file: {error.strerror or error}")
        try:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            line = None if mark is None else mark.line + 1
            problem = getattr(error, "problem", None) or str(error)
            raise InvalidScenario(
                f"{self.path}:{line}: not valid YAML: {problem}",
                file=str(self.path),
                line=line,
                field="",
            ) from None
        if root is None:
            self.fail(None, "", "the file is empty")
        return root

    def fail(self, node: yaml.Node | None, field_name: str, reason: str) -> NoReturn:
        """Raise the error ``FILE:LINE: FIELD: REASON``, at ``node``'s line (none without it)."""
        line = None if node is None else node.start_mark.line + 1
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
            sub = f"{field_name}.{key}" if field_name else key
            if key in out:
                self.fail(key_node, sub, "given twice")
            if allowed and key not in allowed:
                expected = ", ".join(sorted(allowed))
                self.fail(key_node, sub, f"unknown field {key!r} (expected one of: {expected})")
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
        if node.tag.endswith(":null"):
            return "nothing"
        return repr(node.value)

    def scalar(self, node: yaml.Node) -> Any:
        return self._constructor.construct_object(node, deep=True)

    def string(self, node: yaml.Node, field_name: str) -> str:
        if not isinstance(node, yaml.ScalarNode) or node.tag.endswith(":null"):
            self.fail(node, field_name, f"expected a text, got {self.kind(node)}")
        return str(node.value)

    def identifier(self, node: yaml.Node, field_name: str) -> str:
        text = self.string(node, field_name)
        if not IDENTIFIER.fullmatch(text):
            self.fail(node, field_name, f"not a valid id: {text!r} (letters, digits, _ and -)")
        return text

    def number(self, node: yaml.Node, field_name: str, positive: bool = False) -> float:
        """A finite number (an unquoted ``1e3`` too, which YAML 1.1 reads as a text)."""
        value: Any = None
        if isinstance(node, yaml.ScalarNode) and node.style is None:
            if node.tag.endswith((":int", ":float")):
                value = self.scalar(node)
            elif node.tag.endswith(":str"):
                try:
                    value = float(node.value)
                except ValueError:
                    value = None
        if value is None or isinstance(value, bool):
            self.fail(node, field_name, f"expected a number, got {self.kind(node)}")
        number = float(value)
        if not math.isfinite(number):
            self.fail(node, field_name, f"not a finite number: {node.value}")
        if positive and number <= 0.0:
            self.fail(node, field_name, f"must be positive, got {node.value}")
        return number

    def boolean(self, node: yaml.Node, field_name: str) -> bool:
        if isinstance(node, yaml.ScalarNode) and node.tag.endswith(":bool"):
            return bool(self.scalar(node))
        self.fail(node, field_name, f"expected true or false, got {self.kind(node)}")

    def numbers(self, node: yaml.Node, field_name: str, count: int) -> tuple[float, ...]:
        items = self.sequence(node, field_name)
        if len(items) != count:
            self.fail(node, field_name, f"expected {count} numbers, got {len(items)}")
        return tuple(self.number(item, f"{field_name}[{i}]") for i, item in enumerate(items))

    def vec3(self, node: yaml.Node, field_name: str) -> Vec3:
        x, y, z = self.numbers(node, field_name, 3)
        return (x, y, z)
