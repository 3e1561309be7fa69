"""The server's settings: command-line flags, or ``ORO_*`` environment variables."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from api.query_process import ProcessLimits
from contracts.chains import DEFAULT_DEPTH
from contracts.limits import (
    DEFAULT_MAX_BODY_BYTES,
    DEFAULT_MAX_JSON_DEPTH,
    DEFAULT_MAX_WAITING_FRAMES,
)
from oro_server.settings import CoreSettings, QueryLimits, default_data_dir

_LIMITS = QueryLimits()
LOOPBACK = ("127.0.0.1", "localhost", "::1")


class ServerSettings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="ORO_", frozen=True)

    host: str = "127.0.0.1"
    port: int = Field(default=6970, ge=0, le=65535)
    #: where the durable store lives; ``None`` with ``memory=False`` means the user data dir
    data_dir: Path | None = None
    #: keep everything in memory (nothing survives a restart)
    memory: bool = False
    #: ontology files loaded after the common-sense one
    ontology: tuple[Path, ...] = ()
    robot_id: str = "ROBOT"
    #: how many agents deep a chain of beliefs goes (``PATRICK~BOB``: 2), the models the
    #: server accepts and the embedded geometry worker writes (:mod:`contracts.chains`)
    belief_depth: int = Field(default=DEFAULT_DEPTH, ge=1, le=8)
    #: when set, every endpoint and the websocket require ``Authorization: Bearer <token>``
    token: str | None = None
    #: a SPARQL query or find running longer than this is answered 503, in seconds
    query_timeout_s: float = Field(default=5.0, gt=0)
    #: a find or check is first tried in memory on the event loop for at most this long (s);
    #: past it, the store's SPARQL engine answers it on a worker thread
    inline_query_budget_s: float = Field(default=0.005, gt=0)
    #: at most this many history finds and graph exports run at once (each on a worker thread)
    query_workers: int = Field(default=4, ge=1)
    #: at most this many user queries (SPARQL, and finds or checks past the inline budget) are
    #: evaluated at once, each in its own forked process
    query_processes: int = Field(default=32, ge=1)
    #: at most this many of them for one client address
    query_processes_per_client: int = Field(default=24, ge=1)
    #: a query process that has used this much CPU time is given a lower priority, in seconds
    query_demote_after_s: float = Field(default=0.05, ge=0)
    #: the niceness it then gets (19: the lowest priority)
    query_demote_nice: int = Field(default=19, ge=0, le=19)
    #: a query process may allocate this much beyond the server's own memory, in bytes
    query_max_memory_bytes: int = Field(default=512 * 1024 * 1024, gt=0)
    #: the longest user SPARQL query, in characters
    sparql_max_chars: int = Field(default=_LIMITS.sparql_max_chars, gt=0)
    #: the deepest nesting of ``{`` and ``(`` in a SPARQL query, in brackets
    sparql_max_depth: int = Field(default=_LIMITS.sparql_max_depth, gt=0)
    #: the most tokens in a SPARQL query (names, variables, literals, brackets, operators)
    sparql_max_tokens: int = Field(default=_LIMITS.sparql_max_tokens, gt=0)
    #: the most triple patterns in a SPARQL query
    sparql_max_triple_patterns: int = Field(default=_LIMITS.sparql_max_triple_patterns, gt=0)
    #: the most patterns in a find or check
    find_max_patterns: int = Field(default=_LIMITS.find_max_patterns, gt=0)
    #: the most FILTER constraints in a find
    find_max_filters: int = Field(default=_LIMITS.find_max_filters, gt=0)
    #: the largest request body accepted, in bytes
    max_body_bytes: int = Field(DEFAULT_MAX_BODY_BYTES, gt=0)
    #: the garbage collector's generation thresholds for a served process: larger than
    #: Python's (700, 10, 10) so that a KB of many facts is not re-scanned every few
    #: revisions (a full collection scans every object, and the event loop waits for it)
    gc_thresholds: tuple[int, int, int] = (20_000, 20, 50)
    #: the largest websocket message accepted, in bytes
    max_ws_message_bytes: int = Field(256 * 1024, gt=0)
    #: the deepest a JSON body or websocket message may nest (objects and arrays, in levels);
    #: deeper is 400 ``json_too_deep`` before it is parsed (at most 500: Python's JSON parser
    #: recurses once per level, within its recursion limit of 1,000 frames)
    max_json_depth: int = Field(DEFAULT_MAX_JSON_DEPTH, ge=1, le=500)
    #: the most subscriptions one events socket may hold at once
    max_ws_subscriptions_per_socket: int = Field(1_000, ge=1)
    #: the most subscriptions all events sockets together may hold at once
    max_ws_subscriptions: int = Field(10_000, ge=1)
    #: the most messages (events and replies) waiting to be written to one events socket; an
    #: event that finds them all taken closes that socket (1008, ``send queue over N messages``)
    max_ws_queued_messages: int = Field(1_000, ge=1)
    #: the most frames one ``/geometry/frames`` socket may have sent and not had answered; past
    #: them the socket is no longer read from until its answers are read (``worker.live``)
    max_ws_waiting_frames: int = Field(DEFAULT_MAX_WAITING_FRAMES, ge=1)
    #: whether websocket messages are compressed (permessage-deflate) for a client that asks;
    #: off: a frame, its answer and its events are small, and on a robot's loopback or LAN
    #: compressing them costs more CPU per frame than it saves on the wire
    ws_compression: bool = False
    #: a scenario (a file, or a shipped one's name): its story is replayed into the models at
    #: start-up by an embedded geometry worker, which takes live frames under ``/geometry``
    scenario: Path | None = None
    #: the embedded worker's belief algorithm: Algorithm 2 (each human's own beliefs) when true,
    #: Algorithm 1 (every present agent shares the robot's beliefs: ``--no-beliefs``) when false
    geometry_beliefs: bool = True

    #: the ORO / KnowledgeCore socket protocol's port (pykb, pyoro, liboro); 0 turns it off
    oro_port: int = Field(default=6969, ge=0, le=65535)
    #: the address the ORO socket binds: loopback unless ``oro_insecure`` (it has no
    #: authentication)
    oro_host: str = "127.0.0.1"
    #: serve the unauthenticated ORO socket where it is unsafe: on a host other than loopback,
    #: or beside a ``token`` it cannot check (``--oro-insecure``)
    oro_insecure: bool = False
    #: the most ORO socket connections served at once; one more is told so and closed
    oro_max_connections: int = Field(default=128, ge=1)
    #: the ORO socket's listen backlog: connections waiting to be accepted, in connections
    oro_backlog: int = Field(default=256, ge=1)
    #: the largest ORO request, ``#end#`` excluded, in bytes; past it the request is answered
    #: ``request too large`` and discarded up to its ``#end#``
    oro_max_request_bytes: int = Field(default=1024 * 1024, gt=0)
    #: the longest line of an ORO request, in bytes (as ``oro_max_request_bytes``)
    oro_max_line_bytes: int = Field(default=256 * 1024, gt=0)
    #: the most requests one ORO connection may have read and not yet answered; past it the
    #: server stops reading from that connection until it has answered one
    oro_max_pending_requests: int = Field(default=64, ge=1)
    #: a request begun and not ended (no ``#end#``) within this long is answered with an
    #: error and discarded, in seconds
    oro_partial_request_timeout_s: float = Field(default=60.0, gt=0, allow_inf_nan=False)
    #: the most subscriptions one ORO connection may hold at once
    oro_max_subscriptions_per_connection: int = Field(default=1_000, ge=1)
    #: the directory the ORO socket's ``load`` and ``save`` read and write (paths relative to
    #: it, never out of it); ``None`` refuses them
    oro_files_dir: Path | None = None
    #: an ORO connection whose client leaves this much output unread (events, replies) is
    #: closed, in bytes
    oro_max_output_bytes: int = Field(default=64 * 1024 * 1024, gt=0)

    #: each model's history keeps the changes of the last this many seconds (older ones are
    #: forgotten, never the facts held now); ``None`` keeps every change
    history_retention_s: float | None = Field(default=None, gt=0, allow_inf_nan=False)

    def core(self) -> CoreSettings:
        data_dir = None if self.memory else (self.data_dir or default_data_dir())
        return CoreSettings(
            data_dir=data_dir,
            robot_id=self.robot_id,
            belief_depth=self.belief_depth,
            ontology_files=tuple(self.ontology),
            query_limits=self.query_limits(),
            history_retention_s=self.history_retention_s,
        )

    def query_limits(self) -> QueryLimits:
        return QueryLimits(
            sparql_max_chars=self.sparql_max_chars,
            sparql_max_depth=self.sparql_max_depth,
            sparql_max_tokens=self.sparql_max_tokens,
            sparql_max_triple_patterns=self.sparql_max_triple_patterns,
            find_max_patterns=self.find_max_patterns,
            find_max_filters=self.find_max_filters,
        )

    def process_limits(self) -> ProcessLimits:
        return ProcessLimits(
            timeout_s=self.query_timeout_s,
            processes=self.query_processes,
            per_client=self.query_processes_per_client,
            demote_after_s=self.query_demote_after_s,
            demote_nice=self.query_demote_nice,
            max_memory_bytes=self.query_max_memory_bytes,
        )

    @property
    def exposed_without_token(self) -> bool:
        return self.host not in LOOPBACK and not self.token
