"""What matching one change costs a subscription: the compiled join against the streaming one.

Run ``python -m bench.event_matching [--quick]`` (pinned: ``taskset -c 1 ...``). A model holds a
scene like the pipeline's target size (200 objects on 20 pieces of furniture, each with its
type, ``isOn``, ``isAt`` and a few ``isNextTo``), beside a small T-box view; each sample is one
frame's change to it: some objects moved (their ``isOn`` / ``isAt`` / ``isNextTo`` facts
removed, new ones added). For each subscription pattern the event bus's two questions are asked
(:class:`~oro_server.matching.ModelMatcher`): the new solutions that use an added triple, and
the candidates lost with a removed one. Both ways run in the same process, in turn, sample by
sample, on the same change: the model's view as triple indexes (compiled:
:func:`~oro_server.compiled_join.compile_seeded`) and the same view behind a wrapper that is not
an index (the streaming join of :mod:`oro_server.matching`). The answers are checked equal. The
table gives each one's p50 per change and the ratio.
"""

from __future__ import annotations

import argparse
import random
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Final, TextIO

from bench._table import Summary, Table, format_duration, machine_line, reference, time_steps
from oro_server.facts import FactView
from oro_server.grammar import parse_patterns
from oro_server.index import TripleIndex, UnionFacts
from oro_server.matching import ModelMatcher
from oro_server.namespaces import RDF, oro
from oro_server.types import Binding, NamedNode, Pattern, Term, Triple

#: the subscriptions' patterns: the pipeline bench's, one predicate, a join over the T-box's type
PATTERNS: Final = (
    "?s ?p ?o",
    "?x isAt ?y",
    "?x isOn ?y, ?y rdf:type Table",
    "?x isNextTo ?y, ?y isOn ?z",
)
TYPE: Final = NamedNode(RDF + "type")


@dataclass(frozen=True)
class Config:
    objects: int = 200
    furniture: int = 20
    #: objects moved per frame
    moved: int = 10
    samples: int = 300
    warmup: int = 20


@dataclass(frozen=True)
class Row:
    pattern: str
    question: str
    triples: int
    streamed: Summary
    compiled: Summary


class Streamed:
    """The same facts behind a view that is not a triple index: the streaming join."""

    def __init__(self, facts: FactView) -> None:
        self._facts = facts

    def match(
        self, s: Term | None = None, p: Term | None = None, o: Term | None = None
    ) -> Iterator[Triple]:
        return self._facts.match(s, p, o)

    def __contains__(self, triple: object) -> bool:
        return triple in self._facts

    def __len__(self) -> int:
        return len(self._facts)


def _placement(obj: int, on: int, rng: random.Random) -> list[Triple]:
    thing, support = oro(f"OBJ_{obj}"), oro(f"FURNITURE_{on}")
    facts: list[Triple] = [(thing, oro("isOn"), support), (thing, oro("isAt"), support)]
    for _ in range(2):
        facts.append((thing, oro("isNextTo"), oro(f"OBJ_{rng.randrange(200)}")))
    return facts


def scene(cfg: Config, rng: random.Random) -> tuple[TripleIndex, TripleIndex, dict[int, int]]:
    """The model's facts, the T-box's, and where each object is."""
    tbox = TripleIndex((oro(f"FURNITURE_{f}"), TYPE, oro("Table")) for f in range(cfg.furniture))
    model = TripleIndex()
    where = {}
    for obj in range(cfg.objects):
        where[obj] = rng.randrange(cfg.furniture)
        model.add((oro(f"OBJ_{obj}"), TYPE, oro("Box")))
        for fact in _placement(obj, where[obj], rng):
            model.add(fact)
    return model, tbox, where


def run(cfg: Config) -> list[Row]:
    rng = random.Random(1)
    model, tbox, where = scene(cfg, rng)
    view = UnionFacts(model, tbox)
    compiled, streamed = ModelMatcher(lambda _: view), ModelMatcher(lambda _: Streamed(view))
    # each frame: the moved objects' facts removed, new ones added (the change applied)
    changes: list[tuple[frozenset[Triple], frozenset[Triple]]] = []
    for _ in range(cfg.warmup + cfg.samples):
        moved = rng.sample(range(cfg.objects), cfg.moved)
        removed = frozenset(
            t for obj in moved for t in model.match(oro(f"OBJ_{obj}")) if t[1] != TYPE
        )
        added: set[Triple] = set()
        for obj in moved:
            where[obj] = rng.randrange(cfg.furniture)
            added.update(_placement(obj, where[obj], rng))
        changes.append((removed, frozenset(added - removed)))
    rows: list[Row] = []
    for text in PATTERNS:
        patterns: list[Pattern] = parse_patterns(text.split(", "))
        for question in ("new solutions", "lost candidates"):
            times = _time(cfg, model, changes, patterns, question, compiled, streamed)
            size = sum(len(c[0 if question == "lost candidates" else 1]) for c in changes)
            rows.append(Row(text, question, size // len(changes), *times))
    return rows


def _time(
    cfg: Config,
    model: TripleIndex,
    changes: Sequence[tuple[frozenset[Triple], frozenset[Triple]]],
    patterns: list[Pattern],
    question: str,
    compiled: ModelMatcher,
    streamed: ModelMatcher,
) -> tuple[Summary, Summary]:
    """Each change applied to the model (untimed), asked both ways (timed), then undone."""
    answers: list[list[Binding]] = []

    def ask(matcher: ModelMatcher, i: int) -> None:
        removed, added = changes[i]
        if question == "new solutions":
            answers.append(matcher.new_solutions("m", patterns, added))
        else:
            answers.append(matcher.lost_candidates("m", patterns, removed))

    def apply(i: int) -> None:
        removed, added = changes[i]
        for t in removed:
            model.remove(t)
        for t in added:
            model.add(t)

    def undo(i: int) -> None:
        removed, added = changes[i]
        for t in added:
            if t not in removed:
                model.remove(t)
        for t in removed:
            model.add(t)
        streamed_answer, compiled_answer = answers[-2:]
        same = (
            streamed_answer == compiled_answer
            if question == "new solutions"  # in the same order
            else sorted(map(str, streamed_answer)) == sorted(map(str, compiled_answer))
        )
        if not same:
            raise AssertionError(f"{patterns}: {question} differ at change {i}")

    streamed_t, compiled_t = time_steps(
        [apply, lambda i: ask(streamed, i), lambda i: ask(compiled, i), undo],
        samples=cfg.samples,
        warmup=cfg.warmup,
    )[1:3]
    return Summary.of(streamed_t), Summary.of(compiled_t)


def render(rows: Sequence[Row], cfg: Config) -> str:
    table = Table(
        ["pattern", "question", "triples", "streaming p50", "compiled p50", "ratio"],
        align="llrrrr",
    )
    for row in rows:
        table.add_row(
            row.pattern,
            row.question,
            row.triples,
            format_duration(row.streamed.p50),
            format_duration(row.compiled.p50),
            f"×{row.streamed.p50 / row.compiled.p50:.1f}",
        )
    return "\n".join(
        [
            f"# one change matched for one subscription ({cfg.objects} objects, {cfg.moved} "
            f"moved a frame; {cfg.samples} samples after {cfg.warmup})",
            machine_line(["pyoxigraph"]),
            reference(),
            "caveat: timings on a shared machine are noisy; compare rows of one run",
            table.render(),
        ]
    )


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.event_matching", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a few samples")
    args = parser.parse_args(argv)
    cfg = Config(samples=20, warmup=2) if args.quick else Config()
    print(render(run(cfg), cfg), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
