"""The knowledge core's tunable values, with their units, in one typed object.

Code takes these from a :class:`CoreSettings` instance; no threshold is a literal elsewhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import platformdirs

from contracts.chains import DEFAULT_DEPTH
from contracts.enums import Memory


@dataclass(frozen=True, slots=True)
class QueryLimits:
    """How large a query may be before it reaches the store's parser and engine.

    pyoxigraph parses and evaluates recursively: a query nested thousands of brackets deep, or a
    chain of thousands of operators, overflows the native stack and ends the process. Every
    user query (SPARQL, and the SPARQL a find is written as) is measured first
    (:func:`oro_server.sparql.measure`) and refused past these, with a 400 naming the limit.
    """

    #: The longest SPARQL query, in characters.
    sparql_max_chars: int = 65_536
    #: The deepest nesting of brackets (``{`` and ``(`` together), in brackets.
    sparql_max_depth: int = 128
    #: The most tokens (variables, names, IRIs, literals, brackets, operators and separators).
    sparql_max_tokens: int = 4_000
    #: The most triple patterns (counted from the separators and groups in graph patterns).
    sparql_max_triple_patterns: int = 256
    #: The most patterns in one find or check, in patterns.
    find_max_patterns: int = 64
    #: The most FILTER constraints in one find, in filters.
    find_max_filters: int = 32


@dataclass(frozen=True, slots=True)
class CoreSettings:
    #: Where the durable store keeps its files; ``None`` keeps everything in memory.
    data_dir: Path | None = None
    #: The robot's own id; its model is ``myself`` and this id is an alias of it.
    robot_id: str = "ROBOT"
    #: How many agents deep a chain's model may be (``PATRICK~BOB``: 2; :mod:`contracts.chains`).
    belief_depth: int = DEFAULT_DEPTH
    #: Extra ontology files loaded after the bundled common-sense ontology.
    ontology_files: tuple[Path, ...] = ()
    #: Whether the bundled common-sense ontology is loaded.
    load_commonsense: bool = True
    #: Lifespan of each memory profile, in seconds (``None``: forever). ORO's values.
    memory_lifespans_s: dict[Memory, float | None] = field(
        default_factory=lambda: {
            Memory.LONGTERM: None,
            Memory.EPISODIC: 300.0,
            Memory.SHORTTERM: 10.0,
        }
    )
    #: Lookup by label: the lowest similarity ratio (0 to 1) an approximate match must reach.
    lookup_min_similarity: float = 0.6
    #: How many approximate lookup matches are returned at most.
    lookup_max_results: int = 10
    #: History older than this many seconds is forgotten (``None``: keep it all). Only past
    #: changes go: the statements held now, and what held at any time within the retention,
    #: are kept.
    history_retention_s: float | None = None
    #: History is pruned once its oldest change is older than the retention by this much, in
    #: seconds: each prune forgets about this many seconds of changes, so it is short, and it
    #: is not done at every revision.
    history_prune_margin_s: float = 1.0
    #: The durable store flushes its write buffers to disk after this many commits (RocksDB
    #: otherwise holds every change since its last flush in memory, up to tens of megabytes per
    #: index); ``None`` leaves it to RocksDB.
    store_flush_every_commits: int | None = 1_000
    #: ... and as soon as the commits since the last flush have written this many quads (a
    #: perception frame at the target size writes several hundred): RocksDB's write buffers
    #: keep every version of a key, so statements that come and go at each frame make each
    #: write slower until they are flushed; ``None``: by commits only.
    store_flush_every_quads: int | None = 10_000
    #: ... on a thread of its own: the commit that makes a flush due does not wait for it (it
    #: is durable already, in the write-ahead log); ``False``: within that commit.
    store_flush_in_background: bool = True
    #: The durable store acknowledges a commit once its record is in the store's journal, and
    #: writes it into the graphs on a thread of its own (every read first waits for what is
    #: pending; see :mod:`oro_server.store_journal`); ``False``: within the commit.
    store_write_behind: bool = True
    #: The longest a statement, pattern or filter may be, in characters.
    max_statement_chars: int = 10_000
    #: How large a user query may be (see :class:`QueryLimits`).
    query_limits: QueryLimits = field(default_factory=QueryLimits)


def default_data_dir() -> Path:
    """Where the embedded default keeps its data: the user's data directory."""
    return Path(platformdirs.user_data_dir("oro-shoes")) / "kb"
