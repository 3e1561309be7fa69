"""What the input checks cost: the JSON depth bound on request bodies, and the grammar's checks
of a literal's text and of lone surrogates (on a statement-cache miss only).

Run ``taskset -c 1 python -m bench.inputs``. It prints the machine, a speed reference (a 2M-step
Python loop: compare figures from one run only, the machine's load moves them), then one table:
the best of five runs per row, beside ``json.loads`` of the same body for scale.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from functools import partial

from bench._table import Table, format_duration, machine_line
from contracts.limits import json_too_deep
from oro_server.grammar import lone_surrogate
from oro_server.literals import lexical_problem
from oro_server.namespaces import XSD

_RUNS = 5


def _best(call: Callable[[], object], number: int) -> float:
    """The best mean time of ``call`` over :data:`_RUNS` runs of ``number`` calls, seconds."""
    best = float("inf")
    for _ in range(_RUNS):
        start = time.perf_counter()
        for _ in range(number):
            call()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def _reference() -> float:
    start = time.perf_counter()
    total = 0
    for i in range(2_000_000):
        total += i
    return time.perf_counter() - start


def _bodies() -> list[tuple[str, bytes, int]]:
    small = {"add": ["W_BOX isOn TABLE", "PATRICK looksAt W_BOX"]}
    many = {"add": [f'OBJ_{i} hasColor "c{i}"' for i in range(100_000)]}
    models = {
        "changes": {
            f"A{i}": {"add": [f"X{i} isOn T"], "remove": [], "update": []} for i in range(1000)
        }
    }
    brackets = {"add": ['W_BOX hasColor "' + "[" * 200 + '"' for _ in range(10_000)]}
    deep = "[" * 100_000 + "]" * 100_000
    return [
        ("small add body", json.dumps(small).encode(), 20_000),
        ("100k statements", json.dumps(many).encode(), 20),
        ("/revisions, 1000 models", json.dumps(models).encode(), 50),
        ("10k strings of 200 '['", json.dumps(brackets).encode(), 5),
        ("arrays 100,000 deep (refused)", deep.encode(), 20),
    ]


def main() -> None:
    print(machine_line(["pydantic", "pyoxigraph"]))
    print(f"reference: a 2M-step Python loop takes {format_duration(_reference())}")
    table = Table(["check", "input", "size", "time", "json.loads (scale)"], "llrrr")
    for name, body, number in _bodies():
        took = _best(partial(json_too_deep, body, 64), number)
        try:
            parse = format_duration(_best(partial(json.loads, body), max(1, number // 4)))
        except RecursionError:
            parse = "RecursionError"
        table.add_row("json_too_deep", name, f"{len(body):,} B", format_duration(took), parse)
    for lexical, datatype in [
        ("true", "boolean"),
        ("42", "integer"),
        ("255", "unsignedByte"),
        ("1.5e3", "double"),
        ("2012-09-10T14:30:00Z", "dateTime"),
        ("colour 12", "string"),
    ]:
        took = _best(partial(lexical_problem, lexical, XSD + datatype), 100_000)
        table.add_row(
            "lexical_problem", f"{lexical!r} xsd:{datatype}", "", format_duration(took), ""
        )
    for text in ["OBJ_12 isOn TABLE_3", 'OBJ_12 rdfs:label "objet été"@fr']:
        took = _best(partial(lone_surrogate, text), 100_000)
        table.add_row("lone_surrogate", repr(text), "", format_duration(took), "")
    print(table.render())


if __name__ == "__main__":
    main()
