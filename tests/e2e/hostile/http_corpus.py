"""The HTTP entries of the corpus, generated per category: every route x every bad-value class
where it makes sense.

Categories (the id's first part): ``unicode`` (lone surrogates, NUL, bytes that are not UTF-8, in
every text a body, a path or a query carries), ``statements`` (statements and patterns that do
not parse or cannot be stored, each after a good one: a batch with one bad item changes nothing),
``literals`` (ill-typed XSD literals), ``json`` (bodies that are not JSON, not the request's
shape, not JSON by content type), ``numbers`` (NaN, infinities, numbers past a double), ``sizes``
(bodies, lists, statements, names and queries past their limits), ``nesting`` (JSON, SPARQL and
FILTER expressions nested deep), ``sparql`` (the protocol's refusals), ``models`` (model names
outside the grammar, on every route that takes one), ``auth`` (no token, a wrong one, on every
route, unknown paths and wrong methods included), ``geometry`` (perception frames, tells, actions,
steps the worker refuses).

Every write carries something that would change the models if it were taken (a new statement,
a valid frame), so that a refusal that is only said, not done, shows in the fingerprint.
"""

from __future__ import annotations

import itertools
import json
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from urllib.parse import quote

from tests.e2e.hostile.cases import (
    DEPTH_WORDS,
    ID_WORDS,
    SIZE_WORDS,
    UNICODE_WORDS,
    Expect,
    HttpCase,
    expect,
)
from tests.e2e.hostile.server import SEED_MODEL, TOKEN

#: a statement no model holds (each body gets its own, see :func:`js`): a batch that carries it
#: and is refused must not add it
GOOD_NEW = "CORPUS_NEW rdf:type Box"
#: a frame time after the scenario's last frame (7 s): a frame at it is refused only for what
#: the entry makes wrong
LATER = 1000.0
#: the server's limits (api/settings.py, api/schemas.py, oro_server/settings.py defaults)
MAX_BODY_BYTES = 4 * 1024 * 1024
MAX_STATEMENTS = 10_000
MAX_PATTERNS = 256
MAX_CANDIDATES = 1_000
MAX_STATEMENT_CHARS = 10_000
MAX_MODEL_NAME = 200
MAX_QUERY_PARAM = 10_000

JSON_NUMBER_WORDS = ("finite", "nan", "inf", "number", "float", "large", "big")
FIELD_MARK = "@@CORPUS@@"
#: where in a body, when an error is about the body's text before its fields are known
POSITION_WORDS = ("position", "column", "offset", "at byte")


_serials = itertools.count()


def js(value: object) -> bytes:
    """``value`` as JSON, lone surrogates written as ``\\ud800`` escapes; :data:`GOOD_NEW`
    made new to each body (``CORPUS_NEW_<n>``), so that any write wrongly taken shows."""
    data = json.dumps(value, ensure_ascii=True).encode()
    return data.replace(b"CORPUS_NEW ", f"CORPUS_NEW_{next(_serials)} ".encode())


def with_raw(value: object, raw: bytes, *, in_text: bool = False) -> bytes:
    """``value`` as JSON, its text ``FIELD_MARK`` (quotes and all; with ``in_text``, the mark
    inside a longer text) replaced by the bytes ``raw``."""
    data = js(value)
    mark = FIELD_MARK.encode() if in_text else js(FIELD_MARK)
    assert mark in data, (mark, data)
    return data.replace(mark, raw)


def post(case_id: str, path: str, body: object, wanted: Expect) -> HttpCase:
    return HttpCase(case_id, "POST", path, wanted, body=js(body))


# --- where texts go: the string fields of every JSON route --------------------------------------

Template = Callable[[str], str]


@dataclass(frozen=True)
class Slot:
    """A text field of a route's body: ``build(text)`` is the body with ``text`` in it."""

    name: str
    path: str
    build: Callable[[str], object]
    where: tuple[str, ...]
    templates: tuple[tuple[str, Template], ...]
    #: the statuses that refuse bad text here (a name no model has may also be a 404)
    statuses: tuple[int, ...] = (400, 422)
    #: what an error about bad text here may say: that it is not Unicode, or (an id) that
    #: there is no such thing
    what: tuple[str, ...] = UNICODE_WORDS


STATEMENT_TEXTS: tuple[tuple[str, Template], ...] = (
    ("in-literal", lambda f: f'CORPUS_BOX hasColor "x{f}y"'),
    ("in-name", lambda f: f"CORPUS_{f} isOn TABLE"),
)
PATTERN_TEXTS: tuple[tuple[str, Template], ...] = (
    ("in-literal", lambda f: f'?x hasColor "x{f}y"'),
    ("in-name", lambda f: f"?x isOn T{f}"),
)


def _one(label: str, template: Template) -> tuple[tuple[str, Template], ...]:
    return ((label, template),)


SLOTS: tuple[Slot, ...] = (
    Slot(
        "statements.add",
        "/models/myself/statements",
        lambda t: {"add": [GOOD_NEW, t]},
        ("add",),
        STATEMENT_TEXTS,
    ),
    Slot(
        "statements.remove",
        "/models/myself/statements",
        lambda t: {"add": [GOOD_NEW], "remove": [t]},
        ("remove",),
        STATEMENT_TEXTS,
    ),
    Slot(
        "statements.update",
        "/models/myself/statements",
        lambda t: {"add": [GOOD_NEW], "update": [t]},
        ("update",),
        STATEMENT_TEXTS,
    ),
    Slot(
        "statements.two-models",
        f"/models/myself,{SEED_MODEL}/statements",
        lambda t: {"add": [GOOD_NEW, t]},
        ("add",),
        STATEMENT_TEXTS,
    ),
    Slot(
        "revisions.add",
        "/revisions",
        lambda t: {"changes": {"myself": {"add": [GOOD_NEW]}, SEED_MODEL: {"add": [t]}}},
        ("add",),
        STATEMENT_TEXTS,
    ),
    Slot(
        "revisions.model",
        "/revisions",
        lambda t: {"changes": {"myself": {"add": [GOOD_NEW]}, t: {"add": [GOOD_NEW]}}},
        ("model",),
        _one("in-name", lambda f: f"CORPUS_{f}"),
        what=ID_WORDS,
        statuses=(400, 404, 422),
    ),
    Slot(
        "find.patterns",
        "/models/myself/find",
        lambda t: {"patterns": [t]},
        ("pattern",),
        PATTERN_TEXTS,
    ),
    Slot(
        "find.vars",
        "/models/myself/find",
        lambda t: {"patterns": ["?x isOn ?y"], "vars": [t]},
        ("vars", "variable"),
        _one("in-name", lambda f: f"x{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "find.filters",
        "/models/myself/find",
        lambda t: {"patterns": ["?x isOn ?y"], "filters": [t]},
        ("filter",),
        _one("in-literal", lambda f: f'?x != "x{f}y"'),
    ),
    Slot(
        "check.statements",
        "/models/myself/check",
        lambda t: {"statements": [t]},
        ("statements",),
        STATEMENT_TEXTS,
    ),
    Slot(
        "discriminate.candidates",
        "/models/myself/discriminate",
        lambda t: {"candidates": ["W_BOX", t]},
        ("candidate",),
        _one("in-name", lambda f: f"B_BOX{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "history-find.patterns",
        "/models/myself/history/find",
        lambda t: {"time": 0, "patterns": [t]},
        ("pattern",),
        PATTERN_TEXTS,
    ),
    Slot(
        "frames.objects",
        "/geometry/frames",
        lambda t: {"time": LATER, "objects": {t: {"position": [0.0, 0.0, 0.81]}}},
        ("objects",),
        _one("in-id", lambda f: f"W_BOX{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "frames.agents",
        "/geometry/frames",
        lambda t: {"time": LATER, "agents": {t: {"present": False}}},
        ("agents",),
        _one("in-id", lambda f: f"PATRICK{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "frames.removed",
        "/geometry/frames",
        lambda t: {"time": LATER, "removed": [t]},
        ("removed",),
        _one("in-id", lambda f: f"W_BOX{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "tell.agent",
        "/geometry/tell",
        lambda t: {"agent": t, "object": "W_BOX"},
        ("agent",),
        _one("in-id", lambda f: f"PATRICK{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "tell.object",
        "/geometry/tell",
        lambda t: {"agent": "PATRICK", "object": t},
        ("object",),
        _one("in-id", lambda f: f"W_BOX{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "actions.agent",
        "/geometry/actions",
        lambda t: {"agent": t, "action": "go_to", "object": "W_BOX"},
        ("agent",),
        _one("in-id", lambda f: f"PATRICK{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "actions.object",
        "/geometry/actions",
        lambda t: {"agent": "PATRICK", "action": "go_to", "object": t},
        ("object",),
        _one("in-id", lambda f: f"W_BOX{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "play.step",
        "/geometry/play",
        lambda t: {"step": t},
        ("step",),
        _one("in-name", lambda f: f"a_all_present{f}"),
        what=ID_WORDS,
    ),
    Slot(
        "replay.until",
        "/geometry/replay",
        lambda t: {"until": t},
        ("until",),
        _one("in-name", lambda f: f"a_all_present{f}"),
        what=ID_WORDS,
    ),
)
#: one slot per route, for what is the same on every field of a route (bytes, nesting)
ROUTE_SLOTS: tuple[Slot, ...] = tuple(
    {slot.path: slot for slot in reversed(SLOTS)}[path]
    for path in dict.fromkeys(slot.path for slot in SLOTS)
)

SURROGATES = (
    ("high-surrogate", "\ud800"),
    ("low-surrogate", "\udfff"),
    ("reversed-pair", "\udc00\ud800"),
)
#: byte sequences that are not UTF-8
NOT_UTF8 = (
    ("byte-ff", b"\xff"),
    ("utf8-encoded-surrogate", b"\xed\xa0\x80"),
    ("overlong-slash", b"\xc0\xaf"),
    ("truncated-sequence", b"\xe2\x82"),
    ("past-u10ffff", b"\xf4\x90\x80\x80"),
)


def unicode_cases() -> Iterator[HttpCase]:
    for slot in SLOTS:
        for label, template in slot.templates:
            for name, fragment in SURROGATES:
                yield post(
                    f"unicode/{slot.name}/{label}/{name}",
                    slot.path,
                    slot.build(template(fragment)),
                    expect(*slot.statuses, where=(*slot.where, *POSITION_WORDS), what=slot.what),
                )
        # NUL in a name (in a literal it is a character like any other)
        label, template = slot.templates[-1]
        if label != "in-literal":
            text = template("\x00")
            yield post(
                f"unicode/{slot.name}/{label}/nul",
                slot.path,
                slot.build(text),
                expect(*slot.statuses, where=(*slot.where, text)),
            )
    for slot in ROUTE_SLOTS:
        label, template = slot.templates[0]
        for name, raw in NOT_UTF8:
            body = with_raw(slot.build(template(FIELD_MARK)), raw, in_text=True)
            yield HttpCase(
                f"unicode/{slot.name}/raw-bytes/{name}",
                "POST",
                slot.path,
                expect(what=(*UNICODE_WORDS, "byte")),
                body=body,
            )
    # in the path and the query: percent-encoded bytes that are not UTF-8
    for name, encoded in (("utf8-encoded-surrogate", "%ED%A0%80"), ("byte-ff", "%FF")):
        for route in ("about", "classes", "label", "instances", "superclasses"):
            yield HttpCase(
                f"unicode/path.{route}/{name}",
                "GET",
                f"/models/myself/{route}/W_BOX{encoded}",
                expect(400, 404, what=(*UNICODE_WORDS, "byte")),
            )
        for query in (f"history?about=W_BOX{encoded}", f"similarities?a=W_BOX&b=B_BOX{encoded}"):
            yield HttpCase(
                f"unicode/query.{query.split('?')[0]}/{name}",
                "GET",
                f"/models/myself/{query}",
                expect(400, 404, 422, what=(*UNICODE_WORDS, "byte")),
            )
    # SPARQL: bytes that are not UTF-8, and \u escapes of a surrogate (SPARQL's UCHAR)
    sparql = "/models/myself/sparql"
    for name, raw in NOT_UTF8:
        yield HttpCase(
            f"unicode/sparql.body/raw-bytes/{name}",
            "POST",
            sparql,
            expect(400, what=(*UNICODE_WORDS, "byte")),
            body=b'SELECT * WHERE { ?s ?p "' + raw + b'" }',
            content_type="application/sparql-query",
        )
    yield HttpCase(
        "unicode/sparql.form/raw-bytes/byte-ff",
        "POST",
        sparql,
        expect(400, what=(*UNICODE_WORDS, "byte")),
        body=b"query=SELECT%20*%20WHERE%20%7B%3Fs%20%3Fp%20%22%FF%22%7D",
        content_type="application/x-www-form-urlencoded",
    )
    yield HttpCase(
        "unicode/sparql.get/percent-byte-ff",
        "GET",
        f"{sparql}?query=SELECT%20*%20WHERE%20%7B%3Fs%20%3Fp%20%22%FF%22%7D",
        expect(400, what=(*UNICODE_WORDS, "byte")),
    )
    for name, escape in (
        ("uchar-surrogate-literal", '"\\uD800"'),
        ("uchar-surrogate-iri", "<urn:x\\uD800>"),
    ):
        yield HttpCase(
            f"unicode/sparql.body/{name}",
            "POST",
            sparql,
            expect(400, what=(*UNICODE_WORDS, "escape")),
            body=f"SELECT * WHERE {{ ?s ?p {escape} }}".encode(),
            content_type="application/sparql-query",
        )


# --- statements: what does not parse, or cannot be stored ---------------------------------------

#: (label, text, also a bad pattern: refused by find and check too)
BAD_STATEMENTS: tuple[tuple[str, str, bool], ...] = (
    ("two-terms", "CORPUS_BOX isOn", True),
    ("four-terms", "CORPUS_BOX isOn TABLE TABLE", True),
    ("empty", "", True),
    ("blank", "   ", True),
    ("unterminated-literal", 'CORPUS_BOX hasColor "red', True),
    ("unknown-prefix", "CORPUS_BOX nope:isOn TABLE", True),
    ("literal-predicate", 'CORPUS_BOX "isOn" TABLE', True),
    ("iri-with-space", "CORPUS_BOX isOn <http://example.org/a b>", True),
    ("relative-iri", "CORPUS_BOX isOn <>", True),
    ("bad-language-tag", 'CORPUS_BOX hasColor "red"@!!', True),
    ("bad-datatype-iri", 'CORPUS_BOX hasColor "red"^^<not an iri>', True),
    ("control-character", "CORPUS_BOX isOn TA\x07BLE", True),
    ("variable", "?x isOn TABLE", False),
    ("literal-subject", '"red" isOn TABLE', False),
)
#: the slots that take statements to store (a variable is wrong there), then patterns
STATEMENT_SLOTS = ("statements.add", "statements.update", "statements.two-models", "revisions.add")
PATTERN_SLOTS = ("statements.remove", "find.patterns", "check.statements", "history-find.patterns")


def statement_cases() -> Iterator[HttpCase]:
    slots = {slot.name: slot for slot in SLOTS}
    for label, text, as_pattern in BAD_STATEMENTS:
        for name in STATEMENT_SLOTS + (PATTERN_SLOTS if as_pattern else ()):
            slot = slots[name]
            # the statement itself, or (for a blank one) the field it is in
            where = (text,) if text.strip() else slot.where
            yield post(
                f"statements/{name}/{label}", slot.path, slot.build(text), expect(where=where)
            )


# --- literals: ill-typed XSD values --------------------------------------------------------------

ILL_TYPED = (
    ("boolean-maybe", 'CORPUS_BOX hasKnownLocation "maybe"^^xsd:boolean'),
    ("boolean-yes", 'CORPUS_BOX hasKnownLocation "yes"^^xsd:boolean'),
    ("boolean-2", 'CORPUS_BOX hasKnownLocation "2"^^xsd:boolean'),
    ("boolean-empty", 'CORPUS_BOX hasKnownLocation ""^^xsd:boolean'),
    ("boolean-upper-case", 'CORPUS_BOX hasKnownLocation "TRUE"^^xsd:boolean'),
    ("integer-abc", 'CORPUS_BOX corpusCount "abc"^^xsd:integer'),
    ("integer-fraction", 'CORPUS_BOX corpusCount "1.5"^^xsd:integer'),
    ("decimal-two-points", 'CORPUS_BOX corpusWeight "1.5.5"^^xsd:decimal'),
    ("double-word", 'CORPUS_BOX corpusWeight "fast"^^xsd:double'),
    ("datetime-word", 'CORPUS_BOX corpusSeen "yesterday"^^xsd:dateTime'),
)
ILL_TYPED_WORDS = (
    "ill-typed",
    "lexical",
    "not a valid",
    "invalid",
    "datatype",
    "not a ",
    "expected",
)


def literal_cases() -> Iterator[HttpCase]:
    slots = {slot.name: slot for slot in SLOTS}
    for label, text in ILL_TYPED:
        for name in STATEMENT_SLOTS:
            slot = slots[name]
            yield post(
                f"literals/{name}/{label}",
                slot.path,
                slot.build(text),
                expect(400, where=(text,), what=ILL_TYPED_WORDS),
            )


# --- json: bodies that are not JSON, not the shape, not JSON by their content type -------------

#: each JSON route with a body it would take (a write: one that would change something)
ROUTES: tuple[tuple[str, str, dict[str, object]], ...] = (
    ("statements", "/models/myself/statements", {"add": [GOOD_NEW]}),
    ("revisions", "/revisions", {"changes": {"myself": {"add": [GOOD_NEW]}}}),
    ("find", "/models/myself/find", {"patterns": ["?x isOn ?y"]}),
    ("check", "/models/myself/check", {"statements": ["W_BOX isOn TABLE"]}),
    ("discriminate", "/models/myself/discriminate", {"candidates": ["W_BOX", "B_BOX"]}),
    ("history-find", "/models/myself/history/find", {"time": 0, "patterns": ["?x isOn ?y"]}),
    ("frames", "/geometry/frames", {"time": LATER, "objects": {}}),
    ("tell", "/geometry/tell", {"agent": "PATRICK", "object": "W_BOX"}),
    ("actions", "/geometry/actions", {"agent": "PATRICK", "action": "go_to", "object": "W_BOX"}),
    ("play", "/geometry/play", {"step": "a_all_present"}),
    ("replay", "/geometry/replay", {"until": "a_all_present"}),
)
CONTENT_TYPE_WORDS = ("content-type", "content type", "media type", "application/json")

#: per route: (field, a value of the wrong type or shape)
WRONG_FIELDS: dict[str, tuple[tuple[str, object], ...]] = {
    "statements": (
        ("add", GOOD_NEW),
        ("add", [1]),
        ("add", [None]),
        ("remove", {}),
        ("update", True),
        ("lifespan", "10"),
        ("lifespan", True),
        ("lifespan", []),
        ("memory", "forever"),
        ("memory", 1),
        ("refuse_inconsistent", "yes"),
        ("refuse_inconsistent", 1),
    ),
    "revisions": (
        ("changes", []),
        ("changes", {"myself": []}),
        ("changes", {"myself": {"add": GOOD_NEW}}),
        ("changes", {"myself": {"add": [GOOD_NEW], "lifespan": 1}}),
        ("refuse_inconsistent", "no"),
    ),
    "find": (
        ("patterns", "?x isOn ?y"),
        ("patterns", [1]),
        ("vars", "x"),
        ("filters", "?x != ?y"),
        ("filters", [True]),
    ),
    "check": (("statements", "W_BOX isOn TABLE"), ("statements", [{}])),
    "discriminate": (("candidates", "W_BOX"), ("candidates", [1, 2])),
    "history-find": (("time", "0"), ("time", None), ("patterns", "?x isOn ?y")),
    "frames": (
        ("time", "soon"),
        ("time", True),
        ("time", None),
        ("objects", []),
        ("objects", {"W_BOX": [0.0, 0.0, 0.81]}),
        ("objects", {"W_BOX": {"position": [0.0, 0.0]}}),
        ("objects", {"W_BOX": {"position": ["0", 0.0, 0.81]}}),
        ("objects", {"W_BOX": {"position": [0.0, 0.0, 0.81, 1.0]}}),
        ("objects", {"W_BOX": {"position": [0.0, 0.0, 0.81], "orientation": [0.0, 0.0, 1.0]}}),
        ("objects", {"W_BOX": {"position": [0.0, 0.0, 0.81], "colour": "white"}}),
        ("agents", {"PATRICK": {"present": "yes"}}),
        ("agents", {"PATRICK": {"body": {}}}),
        ("removed", "W_BOX"),
        ("removed", [1]),
    ),
    "tell": (("agent", 1), ("object", None)),
    "actions": (("action", "fly"), ("action", 1), ("agent", None), ("target", 5)),
    "play": (("step", 1), ("step", None)),
    "replay": (("until", 1), ("until", [])),
}


def json_cases() -> Iterator[HttpCase]:
    for route, path, good in ROUTES:
        body = js(good)
        # an empty body, or null, is no body: for /replay that is a valid replay of everything
        takes_no_body = route == "replay"
        shapes: list[tuple[str, bytes, tuple[str, ...], tuple[str, ...]]] = [
            ("not-json", b"{", (), ("json",)),
            ("truncated", body[:-1], (), ("json",)),
            ("trailing-garbage", body + b" x", (), ("json",)),
            ("list", b"[]", ("body",), ()),
            ("text", b'"text"', ("body",), ()),
            ("number", b"42", ("body",), ()),
            ("unknown-field", js({**good, "corpus_field": 1}), ("corpus_field",), ()),
        ]
        if not takes_no_body:
            shapes += [
                ("empty", b"", ("body",), ("required", "missing", "empty")),
                ("null", b"null", ("body",), ()),
            ]
        for label, data, where, what in shapes:
            yield HttpCase(
                f"json/{route}/{label}", "POST", path, expect(where=where, what=what), body=data
            )
        for label, content_type in (
            ("text-plain", "text/plain"),
            ("no-content-type", None),
            ("form", "application/x-www-form-urlencoded"),
            ("xml", "application/xml"),
        ):
            yield HttpCase(
                f"json/{route}/content-type-{label}",
                "POST",
                path,
                expect(415, 422, what=CONTENT_TYPE_WORDS),
                body=body,
                content_type=content_type,
            )
        for index, (field, value) in enumerate(WRONG_FIELDS[route]):
            yield post(
                f"json/{route}/wrong-{field}-{index}",
                path,
                {**good, field: value},
                expect(422, 400, where=(field,)),
            )


# --- numbers: NaN, infinities, numbers past a double --------------------------------------------

NUMBER_TOKENS = (
    ("nan", b"NaN"),
    ("infinity", b"Infinity"),
    ("minus-infinity", b"-Infinity"),
    ("1e400", b"1e400"),
    ("minus-1e400", b"-1e400"),
    ("integer-past-double", b"1" + b"0" * 400),
)
NUMBER_FIELDS: tuple[tuple[str, str, object, str], ...] = (
    (
        "statements.lifespan",
        "/models/myself/statements",
        {"add": [GOOD_NEW], "lifespan": FIELD_MARK},
        "lifespan",
    ),
    (
        "history-find.time",
        "/models/myself/history/find",
        {"time": FIELD_MARK, "patterns": ["?x isOn ?y"]},
        "time",
    ),
    ("frames.time", "/geometry/frames", {"time": FIELD_MARK, "objects": {}}, "time"),
    (
        "frames.position",
        "/geometry/frames",
        {"time": LATER, "objects": {"W_BOX": {"position": [FIELD_MARK, 0.0, 0.81]}}},
        "position",
    ),
    (
        "frames.orientation",
        "/geometry/frames",
        {
            "time": LATER,
            "objects": {
                "W_BOX": {"position": [0.0, 0.0, 0.81], "orientation": [0, 0, 0, FIELD_MARK]}
            },
        },
        "orientation",
    ),
)


def number_cases() -> Iterator[HttpCase]:
    for name, path, body, field in NUMBER_FIELDS:
        for label, token in NUMBER_TOKENS:
            yield HttpCase(
                f"numbers/{name}/{label}",
                "POST",
                path,
                expect(where=(field,), what=JSON_NUMBER_WORDS),
                body=with_raw(body, token),
            )


# --- sizes ---------------------------------------------------------------------------------------


def size_cases() -> Iterator[HttpCase]:
    over = MAX_BODY_BYTES + 1024
    too_large = expect(413, where=("limit",), what=("bytes",), kind="too_large")
    big_statement = 'CORPUS_BOX hasColor "' + "a" * over + '"'
    for route, path, data in (
        ("statements", "/models/myself/statements", js({"add": [big_statement]})),
        ("revisions", "/revisions", js({"changes": {"myself": {"add": [big_statement]}}})),
        ("find", "/models/myself/find", js({"patterns": [big_statement]})),
        ("check", "/models/myself/check", js({"statements": [big_statement]})),
        ("frames", "/geometry/frames", js({"time": LATER, "removed": ["X" * over]})),
    ):
        yield HttpCase(f"sizes/body/{route}/declared", "POST", path, too_large, body=data)
        yield HttpCase(
            f"sizes/body/{route}/chunked", "POST", path, too_large, body=data, chunked=True
        )
    for label, content_type, data in (
        ("form", "application/x-www-form-urlencoded", b"query=" + b"a" * over),
        ("query-body", "application/sparql-query", b"#" + b"a" * over),
    ):
        for chunked in (False, True):
            yield HttpCase(
                f"sizes/body/sparql-{label}/{'chunked' if chunked else 'declared'}",
                "POST",
                "/models/myself/sparql",
                too_large,
                body=data,
                content_type=content_type,
                chunked=chunked,
            )
    # lists past their caps: the error names the list
    many = [f"CORPUS_MANY_{i} rdf:type Box" for i in range(MAX_STATEMENTS + 1)]
    lists: tuple[tuple[str, str, object, str], ...] = (
        ("statements.add", "/models/myself/statements", {"add": many}, "add"),
        (
            "statements.remove",
            "/models/myself/statements",
            {"add": [GOOD_NEW], "remove": many},
            "remove",
        ),
        (
            "statements.update",
            "/models/myself/statements",
            {"add": [GOOD_NEW], "update": many},
            "update",
        ),
        ("revisions.add", "/revisions", {"changes": {"myself": {"add": many}}}, "add"),
        (
            "revisions.models",
            "/revisions",
            {"changes": {f"CORPUS_M{i}": {"add": [GOOD_NEW]} for i in range(1_001)}},
            "changes",
        ),
        ("check.statements", "/models/myself/check", {"statements": many}, "statements"),
        (
            "find.patterns",
            "/models/myself/find",
            {"patterns": [f"?x{i} isOn ?y" for i in range(MAX_PATTERNS + 1)]},
            "patterns",
        ),
        (
            "find.vars",
            "/models/myself/find",
            {"patterns": ["?x isOn ?y"], "vars": ["x"] * (MAX_PATTERNS + 1)},
            "vars",
        ),
        (
            "find.filters",
            "/models/myself/find",
            {"patterns": ["?x isOn ?y"], "filters": ["?x != ?y"] * (MAX_PATTERNS + 1)},
            "filters",
        ),
        (
            "discriminate.candidates",
            "/models/myself/discriminate",
            {"candidates": [f"C_{i}" for i in range(MAX_CANDIDATES + 1)]},
            "candidates",
        ),
    )
    for name, path, body, field in lists:
        yield post(f"sizes/list/{name}", path, body, expect(where=(field,), what=SIZE_WORDS))
    # one statement past the length limit
    long_name = "CORPUS_" + "L" * (MAX_STATEMENT_CHARS + 1)
    long_texts: tuple[tuple[str, str, object, str], ...] = (
        (
            "statements.add",
            "/models/myself/statements",
            {"add": [GOOD_NEW, f"{long_name} isOn TABLE"]},
            "add",
        ),
        ("find.patterns", "/models/myself/find", {"patterns": [f"?x isOn {long_name}"]}, "pattern"),
        (
            "check.statements",
            "/models/myself/check",
            {"statements": [f"{long_name} isOn TABLE"]},
            "statements",
        ),
        (
            "discriminate.candidates",
            "/models/myself/discriminate",
            {"candidates": ["W_BOX", long_name]},
            "candidate",
        ),
    )
    for name, path, body, field in long_texts:
        yield post(
            f"sizes/long-text/{name}",
            path,
            body,
            expect(where=(field, long_name[:20]), what=(*SIZE_WORDS, "characters")),
        )
    yield post(
        "sizes/long-text/revisions.model",
        "/revisions",
        {"changes": {long_name: {"add": [GOOD_NEW]}}},
        expect(400, 404, 422, where=("model",)),
    )
    long_term = "W" * (MAX_QUERY_PARAM + 1)
    for name, path in (
        ("about", f"/models/myself/about/{long_term}"),
        ("classes", f"/models/myself/classes/{long_term}"),
        ("lookup", f"/models/myself/lookup?q={long_term}"),
        ("history.about", f"/models/myself/history?about={long_term}"),
        ("similarities", f"/models/myself/similarities?a=W_BOX&b={long_term}"),
    ):
        yield HttpCase(
            f"sizes/long-text/{name}",
            "GET",
            path,
            expect(400, 404, 414, 422, what=(*SIZE_WORDS, "characters")),
        )
    yield HttpCase(
        "sizes/long-text/model-name",
        "PUT",
        "/models/" + "M" * (MAX_MODEL_NAME + 1),
        expect(400, where=("model",), what=(*SIZE_WORDS, "characters")),
    )
    # SPARQL: very long, many patterns, many branches, many variables
    sparql_sizes = (
        ("long-literal-3mb", 'SELECT * WHERE { ?s ?p "' + "a" * 3_000_000 + '" }'),
        (
            "20000-patterns",
            "SELECT * WHERE { " + " ".join(f"?s{i} ?p ?o ." for i in range(20_000)) + " }",
        ),
        (
            "10000-unions",
            "SELECT * WHERE { " + " UNION ".join("{ ?s ?p ?o }" for _ in range(10_000)) + " }",
        ),
        (
            "100000-variables",
            "SELECT " + " ".join(f"?v{i}" for i in range(100_000)) + " WHERE { ?s ?p ?o }",
        ),
        ("10000-step-path", "SELECT * WHERE { ?s " + "/".join(["oro:isOn"] * 10_000) + " ?o }"),
    )
    for label, query in sparql_sizes:
        yield HttpCase(
            f"sizes/sparql/{label}",
            "POST",
            "/models/myself/sparql",
            expect(400, 413, what=(*SIZE_WORDS, "pattern", "variable", "union", "path", "value")),
            body=query.encode(),
            content_type="application/sparql-query",
        )


# --- nesting -------------------------------------------------------------------------------------


def nested_array(depth: int) -> bytes:
    return b"[" * depth + b"]" * depth


def nested_object(depth: int) -> bytes:
    return b'{"a":' * depth + b"1" + b"}" * depth


#: what an error about a JSON body nested deep may say: that it is too deep, or (as deep as
#: it is) that it is not the shape the route takes, at the place it is not
JSON_DEPTH_WORDS = (*DEPTH_WORDS, "valid dictionary", "valid list", "valid string", "object")


#: a query (or filter) nested deep may be refused by its depth, or by a limit it meets first
#: (its length, its tokens): the error names the limit
QUERY_LIMIT_WORDS = (*DEPTH_WORDS, *SIZE_WORDS, "token")


def nesting_cases() -> Iterator[HttpCase]:
    deep = expect(400, 413, 422, what=JSON_DEPTH_WORDS)
    for route, path, _good in ROUTES:
        for depth in (1_000, 10_000, 100_000):
            yield HttpCase(
                f"nesting/json/{route}/array-{depth}", "POST", path, deep, body=nested_array(depth)
            )
        yield HttpCase(
            f"nesting/json/{route}/object-10000", "POST", path, deep, body=nested_object(10_000)
        )
    for name, path, body in (
        ("statements.add", "/models/myself/statements", {"add": FIELD_MARK}),
        ("revisions.changes", "/revisions", {"changes": {"myself": FIELD_MARK}}),
        ("find.patterns", "/models/myself/find", {"patterns": FIELD_MARK}),
        ("check.statements", "/models/myself/check", {"statements": FIELD_MARK}),
        (
            "frames.position",
            "/geometry/frames",
            {"time": LATER, "objects": {"W_BOX": {"position": FIELD_MARK}}},
        ),
    ):
        for depth in (1_000, 100_000):
            yield HttpCase(
                f"nesting/json/{name}/array-{depth}",
                "POST",
                path,
                deep,
                body=with_raw(body, nested_array(depth)),
            )
    # FILTER expressions of a find: reach the store's native parser
    for label, text in (
        ("parentheses-5000", "(" * 5_000 + "?x = ?x" + ")" * 5_000),
        ("calls-5000", "STR(" * 5_000 + "?x" + ")" * 5_000),
        ("negations-20000", "!" * 20_000 + "BOUND(?x)"),
    ):
        yield post(
            f"nesting/find.filters/{label}",
            "/models/myself/find",
            {"patterns": ["?x isOn ?y"], "filters": [text]},
            expect(400, where=("filter",), what=QUERY_LIMIT_WORDS),
        )
    # SPARQL: groups 5,000 deep (the issue's SIGSEGV) by each of the protocol's three ways
    groups = "SELECT * WHERE {" + "{" * 5_000 + "}" * 5_000 + "}"
    sparql_deep = expect(400, what=QUERY_LIMIT_WORDS)
    sparql = "/models/myself/sparql"
    yield HttpCase(
        "nesting/sparql/groups-5000/get", "GET", f"{sparql}?query={quote(groups)}", sparql_deep
    )
    yield HttpCase(
        "nesting/sparql/groups-5000/form",
        "POST",
        sparql,
        sparql_deep,
        body=b"query=" + quote(groups).encode(),
        content_type="application/x-www-form-urlencoded",
    )
    queries = (
        ("groups-5000/body", groups),
        ("groups-50000/body", "SELECT * WHERE {" + "{" * 50_000 + "}" * 50_000 + "}"),
        (
            "optional-5000",
            "SELECT * WHERE { ?s ?p ?o " + "OPTIONAL { ?s ?p ?o " * 5_000 + "}" * 5_000 + " }",
        ),
        (
            "subselect-5000",
            "SELECT * WHERE " + "{ SELECT * WHERE " * 5_000 + "{ ?s ?p ?o }" + " }" * 5_000,
        ),
        (
            "filter-parentheses-5000",
            "SELECT * WHERE { ?s ?p ?o FILTER(" + "(" * 5_000 + "?o" + ")" * 5_000 + ") }",
        ),
        (
            "calls-5000",
            "SELECT * WHERE { ?s ?p ?o FILTER(" + "STR(" * 5_000 + "?o" + ")" * 5_000 + ") }",
        ),
        (
            "blank-node-lists-5000",
            "SELECT * WHERE { ?s oro:isOn " + "[ oro:isOn " * 5_000 + "?o" + " ]" * 5_000 + " }",
        ),
        (
            "path-parentheses-5000",
            "SELECT * WHERE { ?s " + "(" * 5_000 + "oro:isOn" + ")" * 5_000 + " ?o }",
        ),
        (
            "collection-5000",
            "SELECT * WHERE { ?s oro:isOn " + "( " * 5_000 + "?o" + " )" * 5_000 + " }",
        ),
    )
    for label, query in queries:
        yield HttpCase(
            f"nesting/sparql/{label}",
            "POST",
            sparql,
            sparql_deep,
            body=query.encode(),
            content_type="application/sparql-query",
        )


# --- sparql: the protocol's refusals -------------------------------------------------------------


def sparql_cases() -> Iterator[HttpCase]:
    path = "/models/myself/sparql"
    ask = quote("ASK { ?s ?p ?o }")
    form = "application/x-www-form-urlencoded"
    body = "application/sparql-query"
    yield HttpCase(
        "sparql/get/syntax-error",
        "GET",
        f"{path}?query={quote('SELECT * WHERE {')}",
        expect(400, where=("line", "column"), kind="sparql_syntax"),
    )
    yield HttpCase(
        "sparql/get/unknown-prefix",
        "GET",
        f"{path}?query={quote('SELECT * WHERE { ?s nope:p ?o }')}",
        expect(400, where=("nope",)),
    )
    yield HttpCase(
        "sparql/get/update",
        "GET",
        f"{path}?query={quote('INSERT DATA { <urn:a> <urn:b> <urn:c> }')}",
        expect(400, kind="read_only"),
    )
    yield HttpCase(
        "sparql/get/update-parameter",
        "GET",
        f"{path}?update={quote('CLEAR ALL')}",
        expect(400, kind="read_only"),
    )
    yield HttpCase(
        "sparql/get/load",
        "GET",
        f"{path}?query={quote('LOAD <http://example.org/x>')}",
        expect(400, kind="read_only"),
    )
    yield HttpCase(
        "sparql/get/service",
        "GET",
        f"{path}?query={quote('SELECT * WHERE { SERVICE <http://example.org/> { ?s ?p ?o } }')}",
        expect(400, kind="service_refused"),
    )
    yield HttpCase(
        "sparql/get/default-graph-uri",
        "GET",
        f"{path}?query={ask}&default-graph-uri=urn:g",
        expect(400, where=("default-graph-uri",), kind="unknown_graph"),
    )
    yield HttpCase(
        "sparql/get/named-graph-uri",
        "GET",
        f"{path}?query={ask}&named-graph-uri=urn:g",
        expect(400, where=("named-graph-uri",), kind="unknown_graph"),
    )
    yield HttpCase(
        "sparql/get/two-queries",
        "GET",
        f"{path}?query={ask}&query={ask}",
        expect(400, where=("one",)),
    )
    yield HttpCase("sparql/get/no-query", "GET", path, expect(400, where=("query",)))
    yield HttpCase(
        "sparql/get/empty-query",
        "GET",
        f"{path}?query=",
        expect(400, where=("query",), what=("empty", "query")),
    )
    yield HttpCase(
        "sparql/get/unacceptable",
        "GET",
        f"{path}?query={ask}",
        expect(406, where=("image/png", "accept")),
        headers={"Accept": "image/png"},
    )
    yield HttpCase(
        "sparql/post/query-in-url",
        "POST",
        f"{path}?query={ask}",
        expect(400, where=("body", "url")),
        body=b"",
        content_type=form,
    )
    yield HttpCase(
        "sparql/post/update-field",
        "POST",
        path,
        expect(400, kind="read_only"),
        body=b"update=CLEAR%20ALL",
        content_type=form,
    )
    yield HttpCase(
        "sparql/post/update-body",
        "POST",
        path,
        expect(400, kind="read_only"),
        body=b"CLEAR ALL",
        content_type="application/sparql-update",
    )
    yield HttpCase(
        "sparql/post/update-as-query",
        "POST",
        path,
        expect(400, kind="read_only"),
        body=b"DELETE WHERE { ?s ?p ?o }",
        content_type=body,
    )
    yield HttpCase(
        "sparql/post/form-no-query",
        "POST",
        path,
        expect(400, where=("query",)),
        body=b"x=1",
        content_type=form,
    )
    yield HttpCase(
        "sparql/post/form-two-queries",
        "POST",
        path,
        expect(400, where=("one",)),
        body=f"query={ask}&query={ask}".encode(),
        content_type=form,
    )
    yield HttpCase(
        "sparql/post/form-default-graph-uri",
        "POST",
        path,
        expect(400, kind="unknown_graph"),
        body=f"query={ask}&default-graph-uri=urn:g".encode(),
        content_type=form,
    )
    yield HttpCase(
        "sparql/post/empty-body",
        "POST",
        path,
        expect(400, where=("query",)),
        body=b"",
        content_type=body,
    )
    for label, content_type in (
        ("text-plain", "text/plain"),
        ("json", "application/json"),
        ("none", None),
        ("multipart", "multipart/form-data; boundary=x"),
    ):
        yield HttpCase(
            f"sparql/post/content-type-{label}",
            "POST",
            path,
            expect(415, where=("application/sparql-query",), kind="unsupported_media_type"),
            body=b"ASK { ?s ?p ?o }",
            content_type=content_type,
        )


# --- models: names outside the grammar, on every route that takes one ---------------------------

#: (label, the name as it goes in the path, the name decoded, or None where it is not text)
BAD_NAMES: tuple[tuple[str, str, str | None], ...] = (
    ("nul", "%00", "\x00"),
    ("invalid-utf8", "%C3%28", None),
    ("utf8-encoded-surrogate", "%ED%A0%80", None),
    ("byte-ff", "%FF", None),
    ("dot-dot", "%2E%2E", ".."),
    ("dot", "%2E", "."),
    ("star", "*", "*"),
    ("blank-node", "_:b0", "_:b0"),
    ("owl-thing", "owl:Thing", "owl:Thing"),
    ("rdf-type", "rdf:type", "rdf:type"),
    ("iri", "%3Curn:corpus%3E", "<urn:corpus>"),
    ("question-mark", "%3Fx", "?x"),
    ("hash", "a%23b", "a#b"),
    ("newline", "a%0Ab", "a\nb"),
    ("tab", "a%09b", "a\tb"),
    ("space", "a%20b", "a b"),
    ("quote", "a%22b", 'a"b'),
    ("too-long", "M" * (MAX_MODEL_NAME + 1), "M" * (MAX_MODEL_NAME + 1)),
)


def model_cases() -> Iterator[HttpCase]:
    """Reads and writes for each bad name; the ``PUT`` of each comes last, by
    :func:`model_put_cases` (a name wrongly taken makes a model, which later entries would find)."""
    for label, encoded, decoded in BAD_NAMES:
        named = expect(400, 404, where=("model",))
        base = f"/models/{encoded}"
        gets = (
            ("facts", f"{base}/facts"),
            ("consistency", f"{base}/consistency"),
            ("about", f"{base}/about/W_BOX"),
            ("history", f"{base}/history"),
            ("lookup", f"{base}/lookup?q=box"),
            ("sparql", f"{base}/sparql?query={quote('ASK { ?s ?p ?o }')}"),
            ("graph", f"{base}/graph"),
        )
        for route, path in gets:
            yield HttpCase(f"models/{label}/get-{route}", "GET", path, named)
        for route, path, body in (
            ("find", f"{base}/find", {"patterns": ["?x isOn ?y"]}),
            ("check", f"{base}/check", {"statements": ["W_BOX isOn TABLE"]}),
            ("discriminate", f"{base}/discriminate", {"candidates": ["W_BOX", "B_BOX"]}),
            ("statements", f"{base}/statements", {"add": [GOOD_NEW]}),
            ("statements-with-myself", f"/models/myself,{encoded}/statements", {"add": [GOOD_NEW]}),
        ):
            yield post(f"models/{label}/post-{route}", path, body, named)
        yield HttpCase(f"models/{label}/delete", "DELETE", base, named)
        if decoded is not None:
            yield post(
                f"models/{label}/revisions",
                "/revisions",
                {"changes": {"myself": {"add": [GOOD_NEW]}, decoded: {"add": [GOOD_NEW]}}},
                named,
            )


def model_put_cases() -> Iterator[HttpCase]:
    for label, encoded, _decoded in (
        *BAD_NAMES,
        ("all", "all", "all"),
        ("myself-and-more", "myself,X", None),
    ):
        yield HttpCase(
            f"models/{label}/put", "PUT", f"/models/{encoded}", expect(400, where=("model",))
        )


# --- auth ----------------------------------------------------------------------------------------

#: every route, with a body it would take: (method, path, body)
EVERY_ROUTE: tuple[tuple[str, str, object], ...] = (
    ("GET", "/health", None),
    ("GET", "/models", None),
    ("PUT", "/models/CORPUS_UNAUTHORISED", None),
    ("DELETE", f"/models/{SEED_MODEL}", None),
    ("POST", "/models/myself/statements", {"add": [GOOD_NEW]}),
    ("POST", "/revisions", {"changes": {"myself": {"add": [GOOD_NEW]}}}),
    ("POST", "/models/myself/find", {"patterns": ["?x isOn ?y"]}),
    ("POST", "/models/myself/check", {"statements": ["W_BOX isOn TABLE"]}),
    ("GET", "/models/myself/about/W_BOX", None),
    ("GET", "/models/myself/lookup?q=box", None),
    ("GET", "/models/myself/label/W_BOX", None),
    ("GET", "/models/myself/classes/W_BOX", None),
    ("GET", "/models/myself/instances/Box", None),
    ("GET", "/models/myself/superclasses/Box", None),
    ("GET", "/models/myself/subclasses/Box", None),
    ("GET", "/models/myself/similarities?a=W_BOX&b=B_BOX", None),
    ("GET", "/models/myself/differences?a=W_BOX&b=B_BOX", None),
    ("POST", "/models/myself/discriminate", {"candidates": ["W_BOX", "B_BOX"]}),
    ("GET", "/models/myself/consistency", None),
    ("GET", "/models/myself/facts", None),
    ("GET", "/models/myself/history", None),
    ("POST", "/models/myself/history/find", {"time": 0, "patterns": ["?x isOn ?y"]}),
    ("GET", f"/models/myself/sparql?query={quote('ASK { ?s ?p ?o }')}", None),
    ("GET", "/models/myself/graph", None),
    ("GET", "/openapi.json", None),
    ("GET", "/docs", None),
    ("POST", "/geometry/frames", {"time": LATER, "objects": {}}),
    ("POST", "/geometry/tell", {"agent": "PATRICK", "object": "W_BOX"}),
    ("POST", "/geometry/actions", {"agent": "PATRICK", "action": "go_to", "object": "W_BOX"}),
    ("POST", "/geometry/play", {"step": "a_all_present"}),
    ("POST", "/geometry/replay", {"until": "a_all_present"}),
    ("GET", "/geometry/state", None),
)
UNKNOWN_PATHS: tuple[tuple[str, str], ...] = (
    ("GET", "/nope"),
    ("GET", "/models/myself/nope"),
    ("GET", "/models/myself/facts/extra"),
    ("POST", "/admin"),
    ("GET", "/.env"),
    ("GET", "/geometry/nope"),
    ("GET", "/%00"),
    ("GET", "/redoc"),
)
WRONG_METHODS: tuple[tuple[str, str], ...] = (
    ("DELETE", "/health"),
    ("PATCH", "/models"),
    ("PUT", "/revisions"),
    ("GET", "/revisions"),
    ("GET", "/models/myself/statements"),
    ("PUT", "/models/myself/find"),
    ("DELETE", "/geometry/state"),
    ("POST", "/geometry/state"),
    ("OPTIONS", "/health"),
    ("OPTIONS", "/models/myself/find"),
    ("HEAD", "/health"),
    ("HEAD", "/models/myself/facts"),
)
BAD_CREDENTIALS: tuple[tuple[str, str | bytes], ...] = (
    ("wrong-token", "Bearer not-the-token"),
    ("scheme-only", "Bearer"),
    ("token-only", TOKEN),
    ("basic", "Basic Y29ycHVzOmNvcnB1cy10b2tlbg=="),
    ("other-scheme", f"Token {TOKEN}"),
    ("token-and-more", f"Bearer {TOKEN} extra"),
    ("token-upper-case", f"Bearer {TOKEN.upper()}"),
    ("token-prefix", f"Bearer {TOKEN[:-1]}"),
    ("not-ascii", b"Bearer \xff\xfe"),
    ("long-token", "Bearer " + "x" * 10_000),
)
UNAUTHORIZED_WORDS = ("authorization", "token", "bearer")


def _body_of(body: object) -> bytes | None:
    return None if body is None else js(body)


def auth_cases() -> Iterator[HttpCase]:
    refused = expect(401, what=UNAUTHORIZED_WORDS, kind="unauthorized")
    for method, path, body in EVERY_ROUTE:
        yield HttpCase(
            f"auth/no-token/{method} {path.split('?')[0]}",
            method,
            path,
            refused,
            body=_body_of(body),
            token=False,
        )
    for method, path in UNKNOWN_PATHS:
        yield HttpCase(
            f"auth/no-token/unknown-path/{method} {path}", method, path, refused, token=False
        )
    for method, path in WRONG_METHODS:
        yield HttpCase(
            f"auth/no-token/wrong-method/{method} {path}", method, path, refused, token=False
        )
    for method, path, body in (
        ("GET", "/health", None),
        ("POST", "/models/myself/statements", {"add": [GOOD_NEW]}),
        ("DELETE", f"/models/{SEED_MODEL}", None),
        ("POST", "/geometry/frames", {"time": LATER, "objects": {}}),
        ("GET", "/nope", None),
        ("DELETE", "/health", None),
    ):
        for label, credentials in BAD_CREDENTIALS:
            yield HttpCase(
                f"auth/{label}/{method} {path}",
                method,
                path,
                refused,
                body=_body_of(body),
                token=False,
                headers={"Authorization": credentials},
            )
    # with the token: an unknown path, a wrong method, are JSON errors naming them
    for method, path in UNKNOWN_PATHS[:3]:
        yield HttpCase(
            f"auth/with-token/unknown-path/{method} {path}",
            method,
            path,
            expect(404, where=(path,)),
        )
    for method, path in WRONG_METHODS[:6]:
        yield HttpCase(
            f"auth/with-token/wrong-method/{method} {path}",
            method,
            path,
            expect(405, where=(path, method), what=("method",)),
        )


# --- geometry: what the worker refuses ------------------------------------------------------------


def geometry_cases() -> Iterator[HttpCase]:
    def frame_case(label: str, body: object, where: tuple[str, ...]) -> HttpCase:
        return post(
            f"geometry/frames/{label}", "/geometry/frames", body, expect(400, 422, where=where)
        )

    place = {"position": [0.0, 0.0, 0.81]}
    yield frame_case(
        "unknown-entity", {"time": LATER, "objects": {"NOPE_OBJ": place}}, ("NOPE_OBJ",)
    )
    yield frame_case(
        "unknown-agent",
        {"time": LATER, "agents": {"NOPE_AGENT": {"present": True}}},
        ("NOPE_AGENT",),
    )
    yield frame_case("time-goes-back", {"time": 1.0, "objects": {}}, ("time",))
    yield frame_case("time-negative", {"time": -1.0, "objects": {}}, ("time",))
    yield frame_case("empty-id", {"time": LATER, "objects": {"": place}}, ("objects",))
    yield frame_case(
        "zero-quaternion",
        {
            "time": LATER,
            "objects": {"W_BOX": {"position": [0.0, 0.0, 0.81], "orientation": [0, 0, 0, 0]}},
        },
        ("orientation",),
    )
    yield frame_case(
        "non-unit-quaternion",
        {
            "time": LATER,
            "objects": {"W_BOX": {"position": [0.0, 0.0, 0.81], "orientation": [0, 0, 0, 2]}},
        },
        ("orientation",),
    )
    yield frame_case(
        "ten-thousand-unknown-objects",
        {"time": LATER, "objects": {f"NOPE_{i}": place for i in range(10_000)}},
        ("NOPE_",),
    )
    yield frame_case("removed-unknown", {"time": LATER, "removed": ["NOPE_OBJ"]}, ("NOPE_OBJ",))
    yield frame_case(
        "removed-agent", {"time": LATER, "removed": ["PATRICK"]}, ("PATRICK", "removed")
    )
    yield frame_case("removed-robot", {"time": LATER, "removed": ["ROBOT"]}, ("ROBOT", "removed"))
    yield frame_case(
        "agent-as-object", {"time": LATER, "objects": {"PATRICK": place}}, ("PATRICK", "objects")
    )
    yield frame_case(
        "object-as-agent",
        {"time": LATER, "agents": {"W_BOX": {"present": True}}},
        ("W_BOX", "agents"),
    )
    yield frame_case(
        "unknown-then-good",
        {"time": LATER, "objects": {"W_BOX": place, "NOPE_OBJ": place}},
        ("NOPE_OBJ",),
    )
    yield frame_case(
        "head-nan",
        {
            "time": LATER,
            "agents": {
                "PATRICK": {
                    "head": {"position": [0, 0, 1.6], "orientation": [0, 0, 0, float("nan")]}
                }
            },
        },
        ("orientation", "head"),
    )
    tells: tuple[tuple[str, object, tuple[str, ...]], ...] = (
        ("unknown-agent", {"agent": "NOPE_AGENT", "object": "W_BOX"}, ("NOPE_AGENT",)),
        ("unknown-object", {"agent": "PATRICK", "object": "NOPE_OBJ"}, ("NOPE_OBJ",)),
        ("object-as-agent", {"agent": "W_BOX", "object": "B_BOX"}, ("W_BOX",)),
        ("agent-as-object", {"agent": "PATRICK", "object": "BOB"}, ("BOB",)),
        ("missing-object", {"agent": "PATRICK"}, ("object",)),
        ("extra-field", {"agent": "PATRICK", "object": "W_BOX", "when": "now"}, ("when",)),
    )
    for label, body, where in tells:
        yield post(f"geometry/tell/{label}", "/geometry/tell", body, expect(400, 422, where=where))
    actions: tuple[tuple[str, object, tuple[str, ...]], ...] = (
        (
            "unknown-agent",
            {"agent": "NOPE_AGENT", "action": "go_to", "object": "W_BOX"},
            ("NOPE_AGENT", "agent"),
        ),
        (
            "unknown-object",
            {"agent": "PATRICK", "action": "go_to", "object": "NOPE_OBJ"},
            ("NOPE_OBJ", "object"),
        ),
        ("unknown-action", {"agent": "PATRICK", "action": "fly", "object": "W_BOX"}, ("action",)),
        (
            "object-as-agent",
            {"agent": "W_BOX", "action": "go_to", "object": "B_BOX"},
            ("W_BOX", "agent"),
        ),
        (
            "throw-not-held",
            {"agent": "PATRICK", "action": "throw", "object": "W_BOX", "target": "PINK_TRASHBIN"},
            ("W_BOX", "object", "hold"),
        ),
        (
            "throw-into-unknown",
            {"agent": "PATRICK", "action": "throw", "object": "W_BOX", "target": "NOPE_BIN"},
            ("NOPE_BIN", "target", "W_BOX", "hold"),
        ),
        (
            "pick-immovable",
            {"agent": "PATRICK", "action": "pick", "object": "TABLE"},
            ("TABLE", "object"),
        ),
        (
            "extra-field",
            {"agent": "PATRICK", "action": "go_to", "object": "W_BOX", "speed": 9},
            ("speed",),
        ),
    )
    for label, body, where in actions:
        yield post(
            f"geometry/actions/{label}", "/geometry/actions", body, expect(400, 422, where=where)
        )
    steps: tuple[tuple[str, str, object, tuple[str, ...]], ...] = (
        ("play-unknown-step", "/geometry/play", {"step": "nope"}, ("nope", "step")),
        ("play-empty-step", "/geometry/play", {"step": ""}, ("step",)),
        ("play-extra-field", "/geometry/play", {"step": "a_all_present", "at": 3}, ("at",)),
        ("replay-unknown-step", "/geometry/replay", {"until": "nope"}, ("nope", "until")),
        (
            "replay-extra-field",
            "/geometry/replay",
            {"until": "a_all_present", "from": "x"},
            ("from",),
        ),
    )
    for label, path, body, where in steps:
        yield post(f"geometry/{label}", path, body, expect(400, 422, where=where))


def http_cases() -> list[HttpCase]:
    """Every HTTP entry, in the order they are sent (the model-name PUTs last)."""
    cases = [
        *unicode_cases(),
        *statement_cases(),
        *literal_cases(),
        *json_cases(),
        *number_cases(),
        *size_cases(),
        *nesting_cases(),
        *sparql_cases(),
        *auth_cases(),
        *geometry_cases(),
        *model_cases(),
        *model_put_cases(),
    ]
    duplicated = sorted(i for i, n in Counter(case.id for case in cases).items() if n > 1)
    assert not duplicated, f"corpus ids given twice: {duplicated}"
    return cases
