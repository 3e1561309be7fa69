"""The knowledge clients: :class:`KnowledgeClient` (sync) and :class:`AsyncKnowledgeClient`.

Both speak the HTTP API of ``docs/http-api.md``: each method builds its request and parses its
answer with the pure functions of :mod:`clients._protocol`, so the twins only send. Every
non-2xx answer raises the matching :mod:`clients.errors` exception (with the server's ``kind``,
``message``, ``detail`` and ``status``); a server that cannot be reached raises
:class:`~clients.errors.TransportError`, one that does not answer in time
:class:`~clients.errors.Timeout`.

A client is bound to a *model* (``myself`` by default: the robot's own); :meth:`model` gives a
view of the same client (same connection, same events socket) bound to another one, e.g. an
agent's (``kb.model("PATRICK")``), several at once for writes (``kb.model("myself", "PATRICK")``)
or every model (``kb.model("all")``). Closing any view closes the connection they share.
"""

from __future__ import annotations

import asyncio
import queue
import threading
from collections.abc import Iterable, Mapping, Sequence
from typing import Self, TypeVar

import httpx

from clients import _protocol as P
from clients import _sugar as S
from clients._http11 import KeepAliveTransport, Origin, reaches_directly
from clients._protocol import ALL, DEFAULT_URL, MYSELF, Call, Models, Statements
from clients._sugar import Key
from clients.errors import TransportError
from clients.subscriptions import (
    AsyncCloseCallback,
    AsyncEventCallback,
    AsyncEventStream,
    AsyncSubscription,
    CloseCallback,
    EventCallback,
    EventStream,
    Subscription,
)
from clients.types import (
    JSON,
    Binding,
    Consistency,
    Difference,
    Discrimination,
    Event,
    Find,
    Found,
    Health,
    HistoryEntry,
    LookupResult,
    Revision,
    Similarity,
    Value,
)
from contracts.enums import Memory, Trigger

T = TypeVar("T")

__all__ = ["ALL", "DEFAULT_URL", "MYSELF", "AsyncKnowledgeClient", "KnowledgeClient"]


class _Endpoint:
    """Where the server is and how to authenticate: what every view of a client shares."""

    def __init__(
        self, base_url: str | None, http_base: str, token: str | None, timeout: float | None
    ) -> None:
        # with a given base URL, requests use absolute URLs; without, the http client's own
        self.prefix = base_url.rstrip("/") if base_url is not None else ""
        self.base_url = base_url if base_url is not None else http_base or DEFAULT_URL
        self.headers = P.auth_headers(token)
        self.timeout = timeout
        self.closed = False

    def url(self, call: Call[T]) -> str:
        return self.prefix + call.path

    def headers_for(self, call: Call[T]) -> dict[str, str]:
        return {**self.headers, **call.headers}

    def events_url(self) -> str:
        return P.events_url(self.base_url)

    def check_open(self) -> None:
        if self.closed:
            raise TransportError("closed", f"this client of {self.base_url} is closed", {})


class _SyncConnection(_Endpoint):
    def __init__(
        self,
        base_url: str | None,
        token: str | None,
        timeout: float | None,
        http: httpx.Client | None,
        transport: httpx.BaseTransport | None = None,
    ) -> None:
        if http is not None and transport is not None:
            raise ValueError("give a transport or an http client, not both")
        self.owned = http is None
        #: the direct way past httpx.Client, with the default transport (:mod:`clients._http11`)
        self.direct: Origin | None = None
        keep_alive: KeepAliveTransport | None = None
        if http is None:
            base_url = base_url or DEFAULT_URL
            if transport is None and reaches_directly(base_url):
                transport = keep_alive = KeepAliveTransport()  # httpx's own costs more CPU
            http = httpx.Client(transport=transport, timeout=timeout)
        super().__init__(base_url, str(http.base_url).rstrip("/"), token, timeout)
        self.http = http
        if keep_alive is not None:
            self.direct = Origin(keep_alive, self.base_url, self.headers, timeout)
        self.stream: EventStream | None = None
        self._opening = threading.Lock()  # two threads subscribing at once open one socket
        #: the events of subscriptions made without a callback
        self.polled: queue.Queue[Event] = queue.Queue()

    def send(self, call: Call[T]) -> T:
        self.check_open()
        if self.direct is not None:
            try:
                response = self.direct.request(
                    call.method,
                    call.path,
                    params=call.params,
                    json_body=call.json,
                    content=call.content,
                    headers=call.headers,
                )
            except httpx.TransportError as error:
                raise P.transport_error(error, self.url(call), self.timeout) from error
            return P.finish(call, response)
        url = self.url(call)
        try:
            response = self.http.request(
                call.method,
                url,
                params=call.params or None,
                json=call.json,
                content=call.content,
                headers=self.headers_for(call),
            )
        except httpx.TransportError as error:
            raise P.transport_error(error, url, self.timeout) from error
        return P.finish(call, response)

    def open_events(self) -> EventStream:
        self.check_open()
        with self._opening:
            if self.stream is None or self.stream.closed:
                self.stream = EventStream(self.events_url(), self.headers, self.timeout)
            return self.stream

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self.stream is not None:
            self.stream.close()
        if self.owned:
            self.http.close()


class _AsyncConnection(_Endpoint):
    def __init__(
        self,
        base_url: str | None,
        token: str | None,
        timeout: float | None,
        http: httpx.AsyncClient | None,
    ) -> None:
        self.owned = http is None
        if http is None:
            http = httpx.AsyncClient(timeout=timeout)
            base_url = base_url or DEFAULT_URL
        super().__init__(base_url, str(http.base_url).rstrip("/"), token, timeout)
        self.http = http
        self.stream: AsyncEventStream | None = None
        self._opening = asyncio.Lock()
        #: the events of subscriptions made without a callback
        self.polled: asyncio.Queue[Event] = asyncio.Queue()

    async def send(self, call: Call[T]) -> T:
        self.check_open()
        url = self.url(call)
        try:
            response = await self.http.request(
                call.method,
                url,
                params=call.params or None,
                json=call.json,
                content=call.content,
                headers=self.headers_for(call),
            )
        except httpx.TransportError as error:
            raise P.transport_error(error, url, self.timeout) from error
        return P.finish(call, response)

    async def open_events(self) -> AsyncEventStream:
        self.check_open()
        async with self._opening:
            if self.stream is None or self.stream.closed:
                self.stream = await AsyncEventStream.open(
                    self.events_url(), self.headers, self.timeout
                )
            return self.stream

    async def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self.stream is not None:
            await self.stream.close()
        if self.owned:
            await self.http.aclose()


class KnowledgeClient:
    """A sync client of the knowledge server, bound to one model (``myself`` by default).

    ::

        with KnowledgeClient("http://127.0.0.1:6970") as kb:
            kb += ["W_BOX isOn TABLE", "W_BOX rdf:type Box"]   # update this view's model
            kb["?x isOn TABLE"]                # -> [{"x": "W_BOX"}]
            kb["* isOn TABLE"]                 # -> [{"var1": "W_BOX"}]
            kb["white box"]                    # -> ["W_BOX"] (by id or label)
            "W_BOX isOn TABLE" in kb           # -> True
            "white box" in kb                  # -> True
            kb -= ["W_BOX isOn *"]             # remove (wildcards allowed)
            patrick = kb.model("PATRICK")      # the same connection, PATRICK's model
            patrick.add(["W_BOX isOn TABLE"], memory="shortterm")

    The sugar (``kb[...]``, ``+=``, ``-=``, ``in``) exists on this sync client only, and means
    what pykb's (KnowledgeCore's client) means (:mod:`clients._sugar` has the details):

    * ``kb += statements`` is :meth:`update`: a functional property's old value is replaced,
      other statements are added. ``kb -= patterns`` is :meth:`remove`.
    * ``kb["s p o"]`` (a text of three terms, ``*`` an anonymous variable) and ``kb[[patterns]]``
      are a find: the rows, keyed by variable name without ``?`` (``var1``, ``var2``, ... when
      every variable is a ``*``); without variables, the patterns if they hold, else ``[]``.
    * ``kb["white box"]`` (any other text) is a lookup by id or label: the ids found.
    * ``kb["?x isOn ?y", ["PATRICK"]]``: a last item that is a list names the models
      (``"default"`` the robot's, ``"all"`` every model); their answers, one after the other.
    * ``"s p o" in kb``: whether it holds (inferences included); ``"W_BOX" in kb``: whether
      something has that id or label. A list of statements holds as a whole.

    The answer of ``kb[...]`` depends on the key's text, so its type is a union: for typed rows,
    call :meth:`find`. Statements and patterns may be given as one string or an iterable of
    strings.

    ``base_url`` is the server's address. ``transport=`` an ``httpx.BaseTransport`` sends the
    requests through it (a mock, or the app in-process: the tests adapt a Starlette
    ``TestClient``, whose own client is httpx2's, into one). ``http=`` an ``httpx.Client`` of
    your own (proxies, certificates, a shared pool) sends through it instead: requests then go
    to its ``base_url`` (unless ``base_url`` is given) and it is not closed with this client.
    Subscriptions need a real socket: they are opened at ``base_url`` (or the http client's).

    A client and its views may be used from several threads at once (the executive's streams
    do): a request holds no state of the client's but its pool's, which httpx shares between
    threads, and the events socket is opened once.
    """

    def __init__(
        self,
        base_url: str | None = None,
        *,
        token: str | None = None,
        timeout: float | None = 5.0,
        http: httpx.Client | None = None,
        transport: httpx.BaseTransport | None = None,
        model: Models = MYSELF,
    ) -> None:
        self._conn = _SyncConnection(base_url, token, timeout, http, transport)
        self._model = P.model_id(model)

    @classmethod
    def _view(cls, conn: _SyncConnection, model: str) -> KnowledgeClient:
        view = cls.__new__(cls)
        view._conn = conn
        view._model = model
        return view

    # -- views ---------------------------------------------------------------------------------

    @property
    def model_id(self) -> str:
        """This view's model target (``myself``, ``PATRICK``, ``myself,PATRICK``, ``all``)."""
        return self._model

    @property
    def base_url(self) -> str:
        return self._conn.base_url

    def model(self, *models: str) -> KnowledgeClient:
        """A view of this client bound to other model(s): ``kb.model("PATRICK")``,
        ``kb.model("myself", "PATRICK")`` (writes to both, atomically), ``kb.model("all")``."""
        return self._view(self._conn, P.model_id(models))

    # -- changes -------------------------------------------------------------------------------

    def revise(
        self,
        add: Statements = (),
        remove: Statements = (),
        update: Statements = (),
        *,
        lifespan: float | None = None,
        memory: Memory | str | None = None,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        """Add, remove (patterns with ``*`` / variables) and update (replace the value of a
        functional property) statements, as one atomic revision over this view's model(s).

        ``lifespan`` (seconds) or ``memory`` (``"shortterm"``, ``"episodic"``) make the added
        statements expire. With ``refuse_inconsistent``, a change that makes a model
        inconsistent is refused (:class:`~clients.errors.Inconsistent`) and nothing changes.
        """
        return self._conn.send(
            P.revise(
                self._model,
                add=add,
                remove=remove,
                update=update,
                lifespan=lifespan,
                memory=memory,
                refuse_inconsistent=refuse_inconsistent,
            )
        )

    def revise_each(
        self,
        edits: Mapping[str, Mapping[str, Statements]],
        *,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        """A different edit for each model (``{"PATRICK": {"add": [...], "remove": [...]}}``),
        as one atomic revision: what the geometry worker sends after a frame."""
        return self._conn.send(P.revise_each(edits, refuse_inconsistent=refuse_inconsistent))

    def add(
        self,
        statements: Statements,
        *,
        lifespan: float | None = None,
        memory: Memory | str | None = None,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        """Add statements (see :meth:`revise`)."""
        return self.revise(
            add=statements,
            lifespan=lifespan,
            memory=memory,
            refuse_inconsistent=refuse_inconsistent,
        )

    def remove(self, patterns: Statements) -> Revision:
        """Remove statements; ``*`` and variables match anything (see :meth:`revise`)."""
        return self.revise(remove=patterns)

    def update(
        self,
        statements: Statements,
        *,
        lifespan: float | None = None,
        memory: Memory | str | None = None,
    ) -> Revision:
        """Set the value of functional properties, replacing the old one (see :meth:`revise`)."""
        return self.revise(update=statements, lifespan=lifespan, memory=memory)

    def __iadd__(self, statements: Statements) -> Self:
        """``kb += statements``: :meth:`update`, as pykb's ``+=``."""
        self.update(statements)
        return self

    def __isub__(self, patterns: Statements) -> Self:
        self.remove(patterns)
        return self

    # -- queries -------------------------------------------------------------------------------

    def find(
        self,
        patterns: Statements,
        vars: Sequence[str] | None = None,
        filters: Statements | None = None,
    ) -> list[Binding]:
        """Every solution of the patterns (a conjunction), inferences included: one dict per
        solution, variable name (without ``?``) to value. ``vars`` keeps only those variables;
        ``filters`` are SPARQL FILTER constraints (``"?x != :W_BOX"``)."""
        return self._conn.send(P.find(self._model, patterns, vars, filters))

    def find_each(self, finds: Iterable[Find]) -> Found:
        """Several finds, each in its model (a :class:`~clients.types.Find` naming none: this
        view's), answered in one request at one revision: nothing written between them.
        ``Found.results[i]`` is the i-th find's solutions, as :meth:`find` gives them. One bad
        find answers nothing: its error names it (``body.finds.3.model``)."""
        return self._conn.send(P.find_each(self._model, finds))

    def __getitem__(self, key: Key) -> list[Binding] | list[Value]:
        """``kb[key]``: a find, or a lookup by id or label, as pykb's (see the class)."""
        question = S.query(key)
        every = self.models() if question.models and ALL in question.models else None
        views = [self._view(self._conn, m) for m in S.model_names(question, self._model, every)]
        if question.ask is S.Ask.LOOKUP:
            return [found.id for view in views for found in view.lookup(question.term)]
        if question.ask is S.Ask.HOLDS:
            holds = all(view.check(question.patterns) for view in views)
            return list[Value](question.patterns) if holds else []
        return [
            row
            for view in views
            for row in S.rows(question, view.find(question.patterns, vars=question.variables))
        ]

    def check(self, statements: Statements) -> bool:
        """Whether the statements hold (patterns allowed), inferences included."""
        return self._conn.send(P.check(self._model, statements))

    def __contains__(self, item: object) -> bool:
        """``"s p o" in kb``: whether it holds; ``"W_BOX" in kb``: whether something has that
        id or label (as pykb's ``in``); a list of statements: whether they all hold."""
        question = S.contains(item)
        if question is None:
            return False
        if question.ask is S.Ask.LOOKUP:
            return bool(self.lookup(question.term))
        return self.check(question.patterns)

    def about(self, term: str) -> list[str]:
        """Every statement that mentions the term."""
        return self._conn.send(P.about(self._model, term))

    def lookup(self, query: str) -> list[LookupResult]:
        """The things whose id or label matches the query."""
        return self._conn.send(P.lookup(self._model, query))

    def label(self, term: str, lang: str = "en") -> str:
        """The term's label in ``lang`` (else any label, else its name)."""
        return self._conn.send(P.label(self._model, term, lang))

    def classes_of(self, term: str, direct: bool = False) -> list[str]:
        """The classes of an instance (only the most specific ones with ``direct``)."""
        return self._conn.send(P.classes_of(self._model, term, direct))

    def instances_of(self, cls: str, direct: bool = False) -> list[Value]:
        """The instances of a class (only those not in a subclass with ``direct``)."""
        return self._conn.send(P.instances_of(self._model, cls, direct))

    def superclasses_of(self, cls: str, direct: bool = False) -> list[str]:
        return self._conn.send(P.superclasses_of(self._model, cls, direct))

    def subclasses_of(self, cls: str, direct: bool = False) -> list[str]:
        return self._conn.send(P.subclasses_of(self._model, cls, direct))

    def similarities(self, a: str, b: str) -> list[Similarity]:
        """The (property, value) pairs both have."""
        return self._conn.send(P.similarities(self._model, a, b))

    def differences(self, a: str, b: str) -> list[Difference]:
        """The properties both have, with different values."""
        return self._conn.send(P.differences(self._model, a, b))

    def discriminate(self, candidates: Iterable[str]) -> Discrimination:
        """Which properties tell the candidates apart."""
        return self._conn.send(P.discriminate(self._model, candidates))

    def consistency(self) -> Consistency:
        """Whether the model is consistent, and the inconsistencies if not."""
        return self._conn.send(P.consistency(self._model))

    def facts(self, inferred: bool = True) -> list[str]:
        """The model's statements (asserted, and inferred unless ``inferred=False``)."""
        return self._conn.send(P.facts(self._model, inferred))

    def history(
        self, since: float | None = None, until: float | None = None, about: str | None = None
    ) -> list[HistoryEntry]:
        """The model's asserted changes, oldest first (epoch seconds; ``about`` a term)."""
        return self._conn.send(P.history(self._model, since, until, about))

    def find_at(
        self,
        time: float,
        patterns: Statements,
        vars: Sequence[str] | None = None,
        filters: Statements | None = None,
    ) -> list[Binding]:
        """:meth:`find` over what the model held at ``time`` (epoch seconds)."""
        return self._conn.send(P.find_at(self._model, time, patterns, vars, filters))

    def sparql(self, query: str) -> dict[str, JSON]:
        """A read-only SPARQL SELECT or ASK query over the model: the SPARQL 1.1 JSON results
        document (terms as full IRIs). CONSTRUCT and DESCRIBE are refused (406)."""
        return self._conn.send(P.sparql(self._model, query))

    def graph(
        self, inferred: bool = False, media_type: str = "text/turtle", tbox: bool = False
    ) -> str:
        """The model's asserted facts (and inferred ones with ``inferred``, the shared ontology
        with ``tbox``) as RDF text: ``text/turtle``, ``application/n-triples``,
        ``application/ld+json`` or ``application/rdf+xml``."""
        return self._conn.send(P.graph(self._model, inferred, media_type, tbox))

    # -- models and the server -----------------------------------------------------------------

    def models(self) -> list[str]:
        """Every model's id (``myself`` first)."""
        return self._conn.send(P.models())

    def create_model(self, name: str) -> bool:
        """Create an empty model; ``False`` if it already existed."""
        return self._conn.send(P.create_model(name))

    def delete_model(self, name: str) -> None:
        """Delete a model (:class:`~clients.errors.UnknownModel` if there is none)."""
        self._conn.send(P.delete_model(name))

    def health(self) -> Health:
        return self._conn.send(P.health())

    # -- events --------------------------------------------------------------------------------

    @property
    def events(self) -> queue.Queue[Event]:
        """The events of the subscriptions made without a callback, in the order they came
        (pykb's polled ``kb.events``): ``kb.events.get(timeout=5.0)``. All views share it."""
        return self._conn.polled

    def subscribe(
        self,
        patterns: Statements,
        callback: EventCallback | None = None,
        one_shot: bool = False,
        models: Models | None = None,
        *,
        trigger: Trigger | str = Trigger.NEW_MATCHES,
        on_close: CloseCallback | None = None,
    ) -> Subscription:
        """Call ``callback(event)`` (on a background thread) after each change that fires the
        patterns in this view's model(s) (or ``models``); without a callback, put the event
        on :attr:`events`, to be polled (as pykb does). ``one_shot``: only the first time.
        ``on_close(error)`` is called if the server closes the socket under the subscription.
        See :mod:`clients.subscriptions`."""
        target = P.model_list(P.model_id(models) if models is not None else self._model)
        return self._conn.open_events().subscribe(
            P.statements(patterns, "patterns"),
            callback if callback is not None else self._conn.polled.put,
            models=target,
            trigger=trigger,
            one_shot=one_shot,
            on_close=on_close,
        )

    # -- closing -------------------------------------------------------------------------------

    def close(self) -> None:
        """Close the events socket and (unless it was given) the HTTP client; idempotent."""
        self._conn.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.base_url!r}, model={self._model!r})"


class AsyncKnowledgeClient:
    """The async twin of :class:`KnowledgeClient`: the same methods, awaited, and
    ``async with``. There is no sugar (``[]``, ``+=``, ``-=``, ``in``): call :meth:`update`
    (what the sync ``+=`` does), :meth:`remove`, :meth:`find`, :meth:`lookup`, :meth:`check`.

    For tests in-process, pass ``http=httpx.AsyncClient(transport=httpx.ASGITransport(app),
    base_url="http://test")`` (the app's lifespan must be running).
    """

    def __init__(
        self,
        base_url: str | None = None,
        *,
        token: str | None = None,
        timeout: float | None = 5.0,
        http: httpx.AsyncClient | None = None,
        model: Models = MYSELF,
    ) -> None:
        self._conn = _AsyncConnection(base_url, token, timeout, http)
        self._model = P.model_id(model)

    @classmethod
    def _view(cls, conn: _AsyncConnection, model: str) -> AsyncKnowledgeClient:
        view = cls.__new__(cls)
        view._conn = conn
        view._model = model
        return view

    @property
    def model_id(self) -> str:
        """This view's model target (``myself``, ``PATRICK``, ``myself,PATRICK``, ``all``)."""
        return self._model

    @property
    def base_url(self) -> str:
        return self._conn.base_url

    def model(self, *models: str) -> AsyncKnowledgeClient:
        """A view of this client bound to other model(s) (see :meth:`KnowledgeClient.model`)."""
        return self._view(self._conn, P.model_id(models))

    async def revise(
        self,
        add: Statements = (),
        remove: Statements = (),
        update: Statements = (),
        *,
        lifespan: float | None = None,
        memory: Memory | str | None = None,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        """See :meth:`KnowledgeClient.revise`."""
        return await self._conn.send(
            P.revise(
                self._model,
                add=add,
                remove=remove,
                update=update,
                lifespan=lifespan,
                memory=memory,
                refuse_inconsistent=refuse_inconsistent,
            )
        )

    async def revise_each(
        self,
        edits: Mapping[str, Mapping[str, Statements]],
        *,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        """A different edit for each model, as one atomic revision (see the sync twin)."""
        return await self._conn.send(P.revise_each(edits, refuse_inconsistent=refuse_inconsistent))

    async def add(
        self,
        statements: Statements,
        *,
        lifespan: float | None = None,
        memory: Memory | str | None = None,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        return await self.revise(
            add=statements,
            lifespan=lifespan,
            memory=memory,
            refuse_inconsistent=refuse_inconsistent,
        )

    async def remove(self, patterns: Statements) -> Revision:
        return await self.revise(remove=patterns)

    async def update(
        self,
        statements: Statements,
        *,
        lifespan: float | None = None,
        memory: Memory | str | None = None,
    ) -> Revision:
        return await self.revise(update=statements, lifespan=lifespan, memory=memory)

    async def find(
        self,
        patterns: Statements,
        vars: Sequence[str] | None = None,
        filters: Statements | None = None,
    ) -> list[Binding]:
        """See :meth:`KnowledgeClient.find`."""
        return await self._conn.send(P.find(self._model, patterns, vars, filters))

    async def find_each(self, finds: Iterable[Find]) -> Found:
        """See :meth:`KnowledgeClient.find_each`."""
        return await self._conn.send(P.find_each(self._model, finds))

    async def check(self, statements: Statements) -> bool:
        return await self._conn.send(P.check(self._model, statements))

    async def about(self, term: str) -> list[str]:
        return await self._conn.send(P.about(self._model, term))

    async def lookup(self, query: str) -> list[LookupResult]:
        return await self._conn.send(P.lookup(self._model, query))

    async def label(self, term: str, lang: str = "en") -> str:
        return await self._conn.send(P.label(self._model, term, lang))

    async def classes_of(self, term: str, direct: bool = False) -> list[str]:
        return await self._conn.send(P.classes_of(self._model, term, direct))

    async def instances_of(self, cls: str, direct: bool = False) -> list[Value]:
        return await self._conn.send(P.instances_of(self._model, cls, direct))

    async def superclasses_of(self, cls: str, direct: bool = False) -> list[str]:
        return await self._conn.send(P.superclasses_of(self._model, cls, direct))

    async def subclasses_of(self, cls: str, direct: bool = False) -> list[str]:
        return await self._conn.send(P.subclasses_of(self._model, cls, direct))

    async def similarities(self, a: str, b: str) -> list[Similarity]:
        return await self._conn.send(P.similarities(self._model, a, b))

    async def differences(self, a: str, b: str) -> list[Difference]:
        return await self._conn.send(P.differences(self._model, a, b))

    async def discriminate(self, candidates: Iterable[str]) -> Discrimination:
        return await self._conn.send(P.discriminate(self._model, candidates))

    async def consistency(self) -> Consistency:
        return await self._conn.send(P.consistency(self._model))

    async def facts(self, inferred: bool = True) -> list[str]:
        return await self._conn.send(P.facts(self._model, inferred))

    async def history(
        self, since: float | None = None, until: float | None = None, about: str | None = None
    ) -> list[HistoryEntry]:
        return await self._conn.send(P.history(self._model, since, until, about))

    async def find_at(
        self,
        time: float,
        patterns: Statements,
        vars: Sequence[str] | None = None,
        filters: Statements | None = None,
    ) -> list[Binding]:
        return await self._conn.send(P.find_at(self._model, time, patterns, vars, filters))

    async def sparql(self, query: str) -> dict[str, JSON]:
        return await self._conn.send(P.sparql(self._model, query))

    async def graph(
        self, inferred: bool = False, media_type: str = "text/turtle", tbox: bool = False
    ) -> str:
        return await self._conn.send(P.graph(self._model, inferred, media_type, tbox))

    async def models(self) -> list[str]:
        return await self._conn.send(P.models())

    async def create_model(self, name: str) -> bool:
        return await self._conn.send(P.create_model(name))

    async def delete_model(self, name: str) -> None:
        await self._conn.send(P.delete_model(name))

    async def health(self) -> Health:
        return await self._conn.send(P.health())

    @property
    def events(self) -> asyncio.Queue[Event]:
        """The events of the subscriptions made without a callback, in the order they came:
        ``await kb.events.get()``. All views share it."""
        return self._conn.polled

    async def subscribe(
        self,
        patterns: Statements,
        callback: AsyncEventCallback | None = None,
        one_shot: bool = False,
        models: Models | None = None,
        *,
        trigger: Trigger | str = Trigger.NEW_MATCHES,
        on_close: AsyncCloseCallback | None = None,
    ) -> AsyncSubscription:
        """See :meth:`KnowledgeClient.subscribe`; ``callback`` may be a coroutine function
        (run on the client's dispatcher task); without one, the event goes on :attr:`events`."""
        target = P.model_list(P.model_id(models) if models is not None else self._model)
        stream = await self._conn.open_events()
        return await stream.subscribe(
            P.statements(patterns, "patterns"),
            callback if callback is not None else self._conn.polled.put_nowait,
            models=target,
            trigger=trigger,
            one_shot=one_shot,
            on_close=on_close,
        )

    async def close(self) -> None:
        """Close the events socket and (unless it was given) the HTTP client; idempotent."""
        await self._conn.close()

    async def __aenter__(self) -> Self:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.base_url!r}, model={self._model!r})"
