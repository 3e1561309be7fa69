"""The knowledge core's latency benchmark: in-process, through the public KnowledgeBase API.

Run ``python -m bench.core [--quick] [--store memory|disk|both] [--sizes 1000,10000,100000]
[--owlrl-100k]``. It prints one table: p50, p99 and mean per row, the target, and whether the
median meets it. Progress goes to stderr, the table to stdout.

The scene every model holds: 20 tables, exactly 5 boxes (the only containers), and objects that
are chairs, shelves, furniture or plain physical objects, each on a table, next to two other
objects, with a colour and ``hasKnownLocation true`` (about 14 triples per object, asserted and
inferred). A model of size N holds as many objects as make about N triples; the table reports
the actual count. The 5-fact change adds a new box on a table, next to an object, with a new
object in it that is next to the same object, and its removal is another sample.

Rows:

1. add 2 statements (``X_i rdf:type Box``, ``X_i isOn TABLE_0``) to a model of ~1k triples;
2. find ``?x rdf:type Container`` (inferred: boxes are asserted) at ~10k triples, 5 results:
   (a) on a freshly populated store, (b) again after rows 1, 4 and 6b have added and removed
   Container instances (in other models too) many times: deleted quads slow oxigraph's lookups;
3. update of a functional property (``OBJ_0 hasKnownLocation`` false and true in turn), ~1k;
4. remove ``X_i isOn TABLE_0`` (its inference ``X_i isAt TABLE_0`` must go), ~1k;
5. create_model of a new agent, a new name each time;
6. the 5-fact change at each size: (a) the reasoner alone (``IncrementalReasoner.apply``),
   (b) the whole revision (parse, plan, reasoner, store write, history), (c) the reasoner
   alone again, in the same run, with an ontology that uses the whole OWL 2 RL profile
   (:data:`PROFILE_AXIOMS` beside the common-sense ontology: an intersection with a
   ``someValuesFrom``, ``someValuesFrom owl:Thing``, ``hasValue``, ``allValuesFrom``, a max
   cardinality, a union, a ``oneOf``, a property chain, a key, asymmetric and irreflexive
   properties); its target is twice 6a's p50 at the same size. The change derives by the
   intersection (``BoxOnTable``), both ``someValuesFrom`` (``Neighbour``), the
   ``allValuesFrom`` (``Support``) and the chain; the scene, by the ``hasValue``
   (``RedThing``), the union (``Seat``), the ``oneOf`` (``Posture``) and, at 10k and up, the
   key (the scene's last objects share a colour and a neighbour with its first ones); the
   run checks each of these. The change's triples also go through the max cardinality (one
   ``isOn`` value: nothing to identify) and the key (no colour: no one to identify);
   asymmetry and irreflexivity are consistency checks, which ``apply`` does not run;
7. the same change as a full owlrl closure (T-box + asserted facts in an rdflib graph), not run
   above 10k unless ``--owlrl-100k``; its ratio to row 6a.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Final, TextIO

import owlrl
import pyoxigraph
import rdflib

from bench._table import Summary, Table, format_duration, machine_line, reference, time_steps
from oro_server.grammar import parse_statements
from oro_server.kb import KnowledgeBase
from oro_server.ontology import load_ontology, term_to_rdflib
from oro_server.reasoner import IncrementalReasoner
from oro_server.settings import CoreSettings
from oro_server.tbox import CompiledTBox
from oro_server.types import Triple

STORES: Final = ("memory", "disk")
DEFAULT_SIZES: Final = (1_000, 10_000, 100_000)
#: The model size of rows 1, 3 and 4, and of row 2.
SMALL_SIZE: Final = 1_000
FIND_SIZE: Final = 10_000
#: Above this size owlrl runs only when asked (``--owlrl-100k``).
OWLRL_DEFAULT_MAX: Final = 10_000
BATCH: Final = 5_000

# Targets, in seconds.
FIND_TARGET: Final = 0.2e-3
CREATE_TARGET: Final = 5e-3
CHANGE_TARGET: Final = 1e-3
CHANGE_TARGET_SIZE: Final = 100_000

TABLES: Final = 20
CONTAINERS: Final = 5
_CLASSES: Final = ("Chair", "Shelf", "Furniture", "PhysicalObject")  # none is a Container
_COLOURS: Final = ("red", "green", "blue", "black", "white")

#: Row 6c's axioms, beside the common-sense ontology: every family of the profile, on the
#: scene's vocabulary, so that each fires on the scene and on the 5-fact change.
PROFILE_AXIOMS: Final = """
@prefix : <http://kb.openrobots.org#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
:BoxOnTable owl:equivalentClass [ owl:intersectionOf ( :Box
    [ owl:onProperty :isOn ; owl:someValuesFrom :Table ] ) ] .
:Neighbour owl:equivalentClass [ owl:onProperty :isNextTo ; owl:someValuesFrom owl:Thing ] .
:RedThing owl:equivalentClass [ owl:onProperty :hasColor ; owl:hasValue "red" ] .
:Box rdfs:subClassOf [ owl:onProperty :isOn ; owl:allValuesFrom :Support ] ,
    [ owl:onProperty :isOn ; owl:maxCardinality "1"^^xsd:nonNegativeInteger ] .
:Seat owl:unionOf ( :Chair :Shelf ) .
:Posture owl:oneOf ( :sitting :standing ) .
:isNextToSomethingOn owl:propertyChainAxiom ( :isNextTo :isOn ) .
:PhysicalObject owl:hasKey ( :hasColor :isNextTo ) .
:isIn a owl:AsymmetricProperty , owl:IrreflexiveProperty .
"""


# --- configuration ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Config:
    stores: tuple[str, ...] = STORES
    sizes: tuple[int, ...] = DEFAULT_SIZES
    quick: bool = False
    owlrl_100k: bool = False
    #: rows 1, 3 and 4
    small_samples: int = 1000
    small_warmup: int = 50
    find_samples: int = 2000
    find_warmup: int = 200
    create_samples: int = 500
    create_warmup: int = 20
    #: row 6a: each pair is an add and a remove, two samples
    reasoner_pairs: int = 1000
    reasoner_warmup: int = 50
    #: row 6b
    revision_pairs: int = 500
    revision_warmup: int = 20
    #: row 7: closures, no warm-up
    owlrl_samples: int = 3
    #: row 7 runs at sizes up to this one at most (``None``: no limit but --owlrl-100k's)
    owlrl_max: int | None = None

    @classmethod
    def quick_config(cls, **overrides: object) -> Config:
        quick = cls(
            sizes=(1_000, 10_000),
            quick=True,
            small_samples=30,
            small_warmup=5,
            find_samples=100,
            find_warmup=10,
            create_samples=30,
            create_warmup=5,
            reasoner_pairs=30,
            reasoner_warmup=5,
            revision_pairs=20,
            revision_warmup=5,
            owlrl_samples=1,
            owlrl_max=1_000,
        )
        return replace(quick, **overrides)  # type: ignore[arg-type]


@dataclass(slots=True)
class Row:
    number: str
    operation: str
    store: str
    #: the nominal model size, to sort by
    size: int
    #: the model's actual triples, asserted and inferred (``None``: not a model operation)
    triples: int | None
    summary: Summary | None
    target: float | None = None
    #: why the row has no measurement
    note: str = ""
    #: owlrl / incremental, medians
    ratio: float | None = None

    @property
    def status(self) -> str:
        if self.summary is None:
            return self.note or "not run"
        if self.target is None:
            return "—"
        return "ok" if self.summary.p50 <= self.target else "MISSED"


# --- the scene -------------------------------------------------------------------------------


def scene(objects: int) -> list[str]:
    """The asserted statements of a scene with ``objects`` objects (see the module doc)."""
    facts = [f"TABLE_{k} rdf:type Table" for k in range(TABLES)]
    for k in range(CONTAINERS):
        facts += [f"BOX_{k} rdf:type Box", f"BOX_{k} isOn TABLE_{k}"]
    for j in range(objects):
        o = f"OBJ_{j}"
        facts += [
            f"{o} rdf:type {_CLASSES[j % len(_CLASSES)]}",
            f"{o} isOn TABLE_{j % TABLES}",
            f"{o} isNextTo OBJ_{(j + 1) % objects}",
            f"{o} isNextTo OBJ_{(j + 3) % objects}",
            f'{o} hasColor "{_COLOURS[j % len(_COLOURS)]}"',
            f"{o} hasKnownLocation true",
        ]
    return facts


def change(i: int, objects: int) -> list[str]:
    """The 5-fact change number ``i``: new names each time, each fact with inferences."""
    box, cup, near = f"NEW_BOX_{i}", f"NEW_CUP_{i}", f"OBJ_{i % objects}"
    return [
        f"{box} rdf:type Box",
        f"{box} isOn TABLE_{i % TABLES}",
        f"{box} isNextTo {near}",
        f"{cup} isIn {box}",
        f"{cup} isNextTo {near}",
    ]


class Sizer:
    """How many objects make a scene of about N triples (asserted and inferred)."""

    def __init__(self, tbox: CompiledTBox) -> None:
        probe = 1_000
        self.base = len(IncrementalReasoner(tbox, parse_statements(scene(0))).facts)
        full = len(IncrementalReasoner(tbox, parse_statements(scene(probe))).facts)
        self.per_object = (full - self.base) / probe

    def objects(self, size: int) -> int:
        return max(4, round((size - self.base) / self.per_object))


# --- rows 1 to 6b: through the KnowledgeBase -------------------------------------------------


def _check(condition: bool, what: str) -> None:
    if not condition:
        raise RuntimeError(f"benchmark sanity check failed: {what}")


def _populate(kb: KnowledgeBase, model: str, statements: Sequence[str]) -> int:
    for start in range(0, len(statements), BATCH):
        kb.revise(add=statements[start : start + BATCH], models=model)
    return len(kb.facts(model=model))


def bench_store(
    store: str, cfg: Config, sizer: Sizer, progress: Callable[[str], None]
) -> list[Row]:
    with tempfile.TemporaryDirectory(prefix="oro-bench-") as tmp:
        data_dir = Path(tmp) / "data" if store == "disk" else None
        kb = KnowledgeBase(CoreSettings(data_dir=data_dir))
        try:
            return _bench_kb(kb, store, cfg, sizer, progress)
        finally:
            kb.close()


def _bench_kb(  # noqa: PLR0915 one block per row
    kb: KnowledgeBase, store: str, cfg: Config, sizer: Sizer, progress: Callable[[str], None]
) -> list[Row]:
    rows: list[Row] = []

    # every model first: the robot's own (~1k, rows 1, 3 and 4), then the scenes (rows 2, 6b)
    progress(f"{store}: populating myself (~{SMALL_SIZE:,} triples)")
    small = _populate(kb, "myself", scene(sizer.objects(SMALL_SIZE)))
    counts: dict[int, int] = {}
    for size in sorted({*cfg.sizes, FIND_SIZE}):
        progress(f"{store}: populating scene_{size} (~{size:,} triples)")
        kb.create_model(f"scene_{size}")
        counts[size] = _populate(kb, f"scene_{size}", scene(sizer.objects(size)))

    # row 2: an inferred type, 5 results among ~10k triples; run again once the other rows have
    # added and removed Container instances (oxigraph still walks over deleted quads)
    find_model = f"scene_{FIND_SIZE}"

    def find_row(number: str, suffix: str) -> Row:
        def find(i: int) -> None:
            kb.find(["?x rdf:type Container"], model=find_model)

        progress(f"{store}: row {number} (find)")
        (finds,) = time_steps([find], samples=cfg.find_samples, warmup=cfg.find_warmup)
        found = kb.find(["?x rdf:type Container"], model=find_model)
        _check(len(found) == CONTAINERS, f"find returns the {CONTAINERS} boxes, got {len(found)}")
        operation = f"find ?x a Container ({CONTAINERS} inferred hits){suffix}"
        return Row(
            number, operation, store, FIND_SIZE, counts[FIND_SIZE], Summary.of(finds), FIND_TARGET
        )

    rows.append(find_row("2a", ""))
    churn = 0  # Container instances added and removed since

    # rows 1 and 4: add two statements, remove one (its isAt goes), then tidy up untimed
    def add(i: int) -> None:
        kb.add([f"X_{i} rdf:type Box", f"X_{i} isOn TABLE_0"])

    def remove(i: int) -> None:
        kb.remove([f"X_{i} isOn TABLE_0"])

    def tidy(i: int) -> None:
        kb.remove([f"X_{i} rdf:type Box"])

    progress(f"{store}: rows 1 and 4 (add, remove)")
    adds, removes, _ = time_steps(
        [add, remove, tidy], samples=cfg.small_samples, warmup=cfg.small_warmup
    )
    probe = cfg.small_warmup + cfg.small_samples
    add(probe)
    _check(kb.check([f"X_{probe} isAt TABLE_0"]), "adding isOn infers isAt")
    remove(probe)
    _check(not kb.check([f"X_{probe} isAt TABLE_0"]), "removing isOn retracts isAt")
    tidy(probe)
    _check(len(kb.facts()) == small, "rows 1 and 4 leave the model as it was")
    churn += probe + 1
    rows.append(
        Row("1", "add 2 statements (type, isOn)", store, SMALL_SIZE, small, Summary.of(adds))
    )
    rows.append(
        Row("4", "remove isOn (retracts its isAt)", store, SMALL_SIZE, small, Summary.of(removes))
    )

    # row 3: a functional property, false and true in turn
    def update(i: int) -> None:
        kb.update([f"OBJ_0 hasKnownLocation {'false' if i % 2 == 0 else 'true'}"])

    progress(f"{store}: row 3 (update)")
    (updates,) = time_steps([update], samples=cfg.small_samples, warmup=cfg.small_warmup)
    _check(len(kb.find(["OBJ_0 hasKnownLocation ?v"])) == 1, "update keeps one hasKnownLocation")
    rows.append(
        Row(
            "3",
            "update functional hasKnownLocation",
            store,
            SMALL_SIZE,
            len(kb.facts()),
            Summary.of(updates),
        )
    )

    # row 5: a new agent's model, a new name each time
    def create(i: int) -> None:
        kb.create_model(f"AGENT_{i}")

    progress(f"{store}: row 5 (create_model)")
    (creations,) = time_steps([create], samples=cfg.create_samples, warmup=cfg.create_warmup)
    _check(kb.has_model(f"AGENT_{cfg.create_warmup + cfg.create_samples - 1}"), "model created")
    rows.append(
        Row("5", "create_model (a new agent)", store, 0, None, Summary.of(creations), CREATE_TARGET)
    )

    # row 6b: the whole revision, the 5-fact change added then removed
    for size in cfg.sizes:
        model, objects = f"scene_{size}", sizer.objects(size)

        def add_change(i: int, model: str = model, objects: int = objects) -> None:
            kb.revise(add=change(i, objects), models=model)

        def remove_change(i: int, model: str = model, objects: int = objects) -> None:
            kb.revise(remove=change(i, objects), models=model)

        progress(f"{store}: row 6b at {size:,}")
        added, removed = time_steps(
            [add_change, remove_change], samples=cfg.revision_pairs, warmup=cfg.revision_warmup
        )
        probe = cfg.revision_warmup + cfg.revision_pairs
        revision = kb.revise(add=change(probe, objects), models=model)
        _check(any(c.inferred.added for c in revision.changes), "the 5-fact change has inferences")
        kb.revise(remove=change(probe, objects), models=model)
        _check(len(kb.facts(model=model)) == counts[size], "6b leaves the model as it was")
        churn += probe + 1
        target = CHANGE_TARGET if size == CHANGE_TARGET_SIZE else None
        rows.append(
            Row(
                "6b",
                "5-fact change: KB revision",
                store,
                size,
                counts[size],
                Summary.of(added + removed),
                target,
            )
        )

    rows.append(find_row("2b", f", after {churn:,} came and went"))
    return rows


# --- rows 6a and 7: the reasoner alone, and owlrl ------------------------------------------------


def profile_tbox() -> CompiledTBox:
    """The common-sense ontology and :data:`PROFILE_AXIOMS`, compiled (row 6c)."""
    extra = [
        (q.subject, q.predicate, q.object)
        for q in pyoxigraph.parse(input=PROFILE_AXIOMS.encode(), format=pyoxigraph.RdfFormat.TURTLE)
    ]
    return CompiledTBox.compile([*load_ontology([]).triples, *extra])


#: a check of the reasoner with one more change applied, given that change and its inferences
Probe = Callable[[IncrementalReasoner, Sequence[Triple], set[Triple]], None]


def _time_change(
    cfg: Config,
    tbox: CompiledTBox,
    asserted: list[Triple],
    objects: int,
    what: str,
    probe: Probe | None = None,
) -> tuple[int, Summary, set[Triple]]:
    """The 5-fact change and its removal on the reasoner alone: the model's triples, the
    timings, and what the last change inferred (``probe`` checks the reasoner with that change
    applied)."""
    reasoner = IncrementalReasoner(tbox, asserted)
    triples = len(reasoner.facts)
    n = cfg.reasoner_warmup + cfg.reasoner_pairs
    changes = [parse_statements(change(i, objects)) for i in range(n + 1)]

    def add(i: int) -> None:
        reasoner.apply(changes[i], ())

    def remove(i: int) -> None:
        reasoner.apply((), changes[i])

    added, removed = time_steps(
        [add, remove], samples=cfg.reasoner_pairs, warmup=cfg.reasoner_warmup
    )
    _, inferred = reasoner.apply(changes[n], ())
    _check(bool(inferred.added), f"the 5-fact change has inferences ({what})")
    if probe is not None:
        probe(reasoner, changes[n], set(inferred.added))
    reasoner.apply((), changes[n])
    _check(len(reasoner.facts) == triples, f"the change leaves the closure as it was ({what})")
    return triples, Summary.of(added + removed), set(inferred.added)


def bench_reasoners(
    cfg: Config, tbox: CompiledTBox, sizer: Sizer, progress: Callable[[str], None]
) -> list[Row]:
    rows: list[Row] = []
    ontology = [_to_rdflib(t) for t in load_ontology([]).triples]
    profile = profile_tbox()
    for size in cfg.sizes:
        objects = sizer.objects(size)
        asserted = parse_statements(scene(objects))
        progress(f"reasoner: rows 6a and 6c at {size:,}")
        triples, incremental, _ = _time_change(cfg, tbox, asserted, objects, "6a")
        target = CHANGE_TARGET if size == CHANGE_TARGET_SIZE else None
        rows.append(
            Row("6a", "5-fact change: reasoner alone", "—", size, triples, incremental, target)
        )
        profile_triples, whole, _ = _time_change(
            cfg, profile, asserted, objects, "6c", profile_probe(size)
        )
        rows.append(
            Row(
                "6c",
                "5-fact change: reasoner alone, whole profile",
                "—",
                size,
                profile_triples,
                whole,
                2 * incremental.p50,
            )
        )

        operation = "5-fact change: owlrl full closure"
        skipped = _owlrl_skipped(size, cfg)
        if skipped:
            rows.append(Row("7", operation, "—", size, triples, None, note=skipped))
            continue
        progress(f"owlrl: row 7 at {size:,} ({cfg.owlrl_samples} closure(s))")
        changes = [parse_statements(change(i, objects)) for i in range(cfg.owlrl_samples)]
        closures = _owlrl_closures(
            ontology, [_to_rdflib(t) for t in asserted], changes, cfg.owlrl_samples
        )
        summary = Summary.of(closures)
        rows.append(
            Row("7", operation, "—", size, triples, summary, ratio=summary.p50 / incremental.p50)
        )
    return rows


_KB: Final = "http://kb.openrobots.org#"
#: classes the profile's rules type the 5-fact change's new terms with (cls-int1, cls-svf2)
_CHANGE_CLASSES: Final = tuple(
    pyoxigraph.NamedNode(_KB + name) for name in ("BoxOnTable", "Neighbour")
)
#: what cls-avf types the change's table with (new unless a box was on it already)
_SUPPORT: Final = pyoxigraph.NamedNode(_KB + "Support")
_IS_ON: Final = pyoxigraph.NamedNode(_KB + "isOn")
#: classes the profile's rules type the scene's terms with (cls-hv2, scm-uni, cls-oo)
_SCENE_CLASSES: Final = tuple(
    pyoxigraph.NamedNode(_KB + name) for name in ("RedThing", "Seat", "Posture")
)
_CHAINED: Final = pyoxigraph.NamedNode(_KB + "isNextToSomethingOn")
_TYPE: Final = pyoxigraph.NamedNode("http://www.w3.org/1999/02/22-rdf-syntax-ns#type")
_SAME_AS: Final = pyoxigraph.NamedNode("http://www.w3.org/2002/07/owl#sameAs")
#: from this size the scene's wrap-around gives two objects one key (prp-key)
_KEY_SIZE: Final = 10_000


def profile_probe(size: int) -> Probe:
    """The check that row 6c, at ``size``, exercises what the module's docstring says."""

    def probe(
        reasoner: IncrementalReasoner, applied: Sequence[Triple], inferred: set[Triple]
    ) -> None:
        facts = reasoner.facts
        typed = {t[2] for t in inferred if t[1] == _TYPE}
        for cls in _CHANGE_CLASSES:
            _check(cls in typed, f"the 5-fact change is typed {cls.value} (6c)")
        tables = [t[2] for t in applied if t[1] == _IS_ON]
        _check(
            bool(tables) and all((table, _TYPE, _SUPPORT) in facts for table in tables),
            "the 5-fact change's table is a Support (6c)",
        )
        _check(any(t[1] == _CHAINED for t in inferred), "the 5-fact change completes a chain (6c)")
        for cls in _SCENE_CLASSES:
            _check(bool(facts.subjects(_TYPE, cls)), f"the scene has a {cls.value} (6c)")
        if size >= _KEY_SIZE:
            identified = next(iter(facts.match(None, _SAME_AS, None)), None)
            _check(identified is not None, "the key identifies objects (6c)")

    return probe


def _owlrl_skipped(size: int, cfg: Config) -> str:
    """Why row 7 is not run at this size ("" when it is)."""
    if size > OWLRL_DEFAULT_MAX and not cfg.owlrl_100k:
        return "not run (needs --owlrl-100k)"
    if cfg.owlrl_max is not None and size > cfg.owlrl_max:
        return "not run (--quick)" if cfg.quick else "not run"
    return ""


_RdflibTriple = tuple[rdflib.term.Node, rdflib.term.Node, rdflib.term.Node]


def _to_rdflib(t: Triple) -> _RdflibTriple:
    s, p, o = t
    return (term_to_rdflib(s), term_to_rdflib(p), term_to_rdflib(o))


def _owlrl_closures(
    ontology: list[_RdflibTriple],
    asserted: list[_RdflibTriple],
    changes: list[list[Triple]],
    samples: int,
) -> list[float]:
    """Full closures of T-box + asserted facts, with the change (even samples) or without it.

    The rdflib graph is built outside the timing; each closure is one sample, no warm-up.
    """
    durations: list[float] = []
    for i in range(samples):
        graph = rdflib.Graph()
        for t in ontology:
            graph.add(t)
        for t in asserted:
            graph.add(t)
        if i % 2 == 0:
            for fact in changes[i]:
                graph.add(_to_rdflib(fact))
        gc.collect()
        start = time.perf_counter_ns()
        owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
        durations.append((time.perf_counter_ns() - start) / 1e9)
    return durations


# --- the report ------------------------------------------------------------------------------


def render(rows: Sequence[Row], cfg: Config, elapsed: float) -> str:
    store_rank = {name: i for i, name in enumerate((*STORES, "—"))}
    ordered = sorted(rows, key=lambda r: (r.number, r.size, store_rank.get(r.store, 99)))
    table = Table(
        [
            "#",
            "operation",
            "store",
            "triples",
            "n",
            "p50",
            "p99",
            "mean",
            "target",
            "status",
            "owlrl/incr",
        ],
        align="lllrrrrrlll",
    )
    for r in ordered:
        s = r.summary
        table.add_row(
            r.number,
            r.operation,
            r.store,
            "—" if r.triples is None else f"{r.triples:,}",
            "—" if s is None else s.n,
            format_duration(None if s is None else s.p50),
            format_duration(None if s is None else s.p99),
            format_duration(None if s is None else s.mean),
            "—" if r.target is None else f"≤ {r.target * 1e3:.3g} ms",
            r.status,
            "" if r.ratio is None else f"×{r.ratio:,.0f}",
        )
    mode = "quick" if cfg.quick else "full"
    lines = [
        f"oro-shoes core benchmark ({mode} run, stores: {', '.join(cfg.stores)}, "
        f"sizes: {', '.join(f'{s:,}' for s in cfg.sizes)}; took {elapsed:.0f} s)",
        machine_line(["pyoxigraph", "rdflib", "owlrl"]),
        reference(),
        f"caveat: wall-clock timings on a shared {os.cpu_count() or '?'}-core machine are "
        "noisy; compare medians across runs, not single numbers. status: ok when p50 ≤ target. "
        "GC paused in timed loops.",
        "",
        table.render(),
        "",
        "notes: triples = the model's asserted + inferred triples (T-box excluded).",
        "  2b: the same find once that many ?x rdf:type Container facts were added and removed",
        "      (rows 1, 4, 6b, in several models).",
        "  6a/6b/7: the 5-fact add and its removal, pooled as samples;",
        "      6b = parse + plan + reasoner + store write + history.",
        "  6c: 6a with the whole-profile ontology (bench.core.PROFILE_AXIOMS), same run;",
        "      target = 2 × p50(6a) at the same size.",
        "  7: owlrl.DeductiveClosure(OWLRL_Semantics).expand; the rdflib graph is built outside",
        "      the timing; no warm-up; owlrl/incr = p50(7) / p50(6a).",
    ]
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> Config:
    parser = argparse.ArgumentParser(
        prog="python -m bench.core", description="Latency of the knowledge core's operations."
    )
    parser.add_argument("--quick", action="store_true", help="a tiny configuration (seconds)")
    parser.add_argument("--store", choices=["memory", "disk", "both"], default="both")
    parser.add_argument(
        "--sizes",
        type=_sizes,
        default=None,
        help="model sizes (triples) of rows 6 and 7, comma-separated; default 1000,10000,100000"
        " (quick: 1000,10000)",
    )
    parser.add_argument(
        "--owlrl-100k",
        action="store_true",
        help=f"run the owlrl closure above {OWLRL_DEFAULT_MAX:,} triples too (slow)",
    )
    args = parser.parse_args(argv)
    stores = STORES if args.store == "both" else (args.store,)
    overrides: dict[str, object] = {"stores": stores, "owlrl_100k": args.owlrl_100k}
    if args.sizes is not None:
        overrides["sizes"] = args.sizes
    if args.quick:
        return Config.quick_config(**overrides)
    return replace(Config(), **overrides)  # type: ignore[arg-type]


def _sizes(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(sorted({int(part.replace("_", "")) for part in text.split(",") if part}))
    except ValueError:
        raise argparse.ArgumentTypeError(f"sizes are integers, got {text!r}") from None
    if not sizes or min(sizes) < 100:
        raise argparse.ArgumentTypeError(f"sizes are integers of at least 100, got {text!r}")
    return sizes


def run(cfg: Config, progress: Callable[[str], None]) -> list[Row]:
    tbox = CompiledTBox.compile(load_ontology([]).triples)
    sizer = Sizer(tbox)
    rows = bench_reasoners(cfg, tbox, sizer, progress)
    for store in cfg.stores:
        rows += bench_store(store, cfg, sizer, progress)
    return rows


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    cfg = parse_args(argv)
    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    rows = run(cfg, progress)
    print(render(rows, cfg, time.perf_counter() - started), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
