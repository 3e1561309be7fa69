"""The W3C SPARQL 1.1 Protocol over one model, for queries only (``/models/{model}/sparql``).

- The query: ``GET ?query=...``, ``POST`` an ``application/x-www-form-urlencoded`` form with a
  ``query`` field, or ``POST`` it as the ``application/sparql-query`` body. Exactly one.
- The dataset is the model's graphs (:class:`oro_server.sparql.Dataset` names them:
  ``urn:oro:tbox``, ``urn:oro:tbox/inferred``, ``urn:oro:model/{model}`` for its asserted
  facts, ``urn:oro:model/{model}/inferred`` for its inferred ones). By default the default graph
  is their union and ``GRAPH`` sees each. ``default-graph-uri`` and ``named-graph-uri`` (each
  repeatable; in the URL, or in the form of a form POST) choose among them, as the protocol
  says: the default graph is the union of the ``default-graph-uri`` graphs (none: empty),
  ``GRAPH`` sees the ``named-graph-uri`` ones only; any other graph is 400 ``unknown_graph``,
  listing the model's. ``FROM`` clauses cannot widen the dataset. The prefixes ``oro:`` (and
  ``:``), ``rdf:``, ``rdfs:``, ``owl:`` and ``xsd:`` need no declaring.
- Relative IRIs resolve against the request's URL without its query string (the endpoint's
  own IRI, ``http://host/models/{model}/sparql``), unless the query has a ``BASE``:
  ``CONSTRUCT { <s> <p> <o> } WHERE {}`` gives ``<http://host/models/{model}/s>``...
- Read-only: an update (an ``update`` field, an ``application/sparql-update`` body, or a query
  that is an update) is 400 ``read_only``; a ``SERVICE`` clause is 400 ``service_refused``
  (:mod:`oro_server.sparql` says how it is found).
- Results by ``Accept`` (:mod:`api.rdf_formats`): SPARQL JSON (the default), XML, CSV or TSV for
  SELECT and ASK; Turtle (the default), N-Triples, JSON-LD or RDF/XML for CONSTRUCT and DESCRIBE;
  406 otherwise. Terms are full IRIs, as the protocol has them.
- Before it runs, the query is measured (length, nesting, tokens, triple patterns): past the
  server's limits it is 400 ``query_too_large``, naming the limit and what was measured.
- The query runs in its own process (:mod:`api.query_process`), past the server's query time
  limit it is cut and answered 503; a syntax error is 400 ``sparql_syntax`` with the line and
  column.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Any, Final
from urllib.parse import parse_qsl

from fastapi import APIRouter, Query, Request, Response
from starlette.datastructures import FormData, QueryParams

from api import rdf_formats
from api.deps import KB, Processes, client_of
from api.responses import errors
from contracts.errors import BadRequest, UnsupportedMediaType
from oro_server.exceptions import UnknownModel
from oro_server.kb import KnowledgeBase
from oro_server.sparql import Dataset, QueryForm, ReadOnlyEndpoint, query_form

router = APIRouter(tags=["sparql"])

_PATH: Final = "/models/{model}/sparql"
_FORM: Final = "application/x-www-form-urlencoded"
_QUERY_BODY: Final = "application/sparql-query"
_UPDATE_BODY: Final = "application/sparql-update"
_DATASET_PARAMS: Final = ("default-graph-uri", "named-graph-uri")

_RESPONSES: Final[dict[int | str, dict[str, Any]]] = {
    200: {
        "description": "SELECT and ASK: SPARQL results; CONSTRUCT and DESCRIBE: RDF",
        "content": {
            f.media_type: {} for f in (*rdf_formats.RESULT_FORMATS, *rdf_formats.GRAPH_FORMATS)
        },
    },
    **errors(
        (
            400,
            "no query, a syntax error, an update, SERVICE, a graph that is not the model's, a"
            " query past the size limits",
        ),
        (404, "no such model"),
        406,
        422,
        (500, "the query's process crashed (the server goes on serving)"),
        (
            503,
            "the query ran past the server's time limit (`ORO_QUERY_TIMEOUT_S`), or waited"
            " past it for a query process",
        ),
    ),
}
#: a POST also has a body: its media type, its size
_POST_RESPONSES: Final[dict[int | str, dict[str, Any]]] = {
    **_RESPONSES,
    **errors(413, (415, "neither a form nor application/sparql-query")),
}

QueryParam = Annotated[
    str | None, Query(description="the SPARQL query (SELECT, ASK, CONSTRUCT or DESCRIBE)")
]
_GRAPHS: Final = (
    "urn:oro:tbox, urn:oro:tbox/inferred, urn:oro:model/{model} (asserted facts) or"
    " urn:oro:model/{model}/inferred"
)
DefaultGraphs = Annotated[
    list[str] | None,
    Query(
        alias="default-graph-uri",
        description=f"a graph of the default graph (repeatable): {_GRAPHS}",
    ),
]
NamedGraphs = Annotated[
    list[str] | None,
    Query(
        alias="named-graph-uri",
        description=f"a graph GRAPH clauses see (repeatable): {_GRAPHS}",
    ),
]


@router.get(
    _PATH,
    summary="A SPARQL query over the model (SPARQL 1.1 Protocol, read-only)",
    response_class=Response,
    responses=_RESPONSES,
)
async def sparql_get(
    model: str,
    request: Request,
    kb: KB,
    processes: Processes,
    query: QueryParam = None,
    default_graphs: DefaultGraphs = None,
    named_graphs: NamedGraphs = None,
) -> Response:
    _refuse_undecodable(request.scope["query_string"], "URL's query string")
    params = request.query_params
    _refuse_update(params)
    text = _one_query(params.getlist("query"), "query parameter")
    return await _answer(model, text, _dataset(params), request, kb, processes)


@router.post(
    _PATH,
    summary="A SPARQL query over the model, in a form or as the body (read-only)",
    response_class=Response,
    responses=_POST_RESPONSES,
    openapi_extra={
        "requestBody": {
            "required": True,
            "content": {
                _FORM: {
                    "schema": {
                        "type": "object",
                        "properties": {
                            "query": {"type": "string"},
                            "default-graph-uri": {"type": "array", "items": {"type": "string"}},
                            "named-graph-uri": {"type": "array", "items": {"type": "string"}},
                        },
                        "required": ["query"],
                    }
                },
                _QUERY_BODY: {"schema": {"type": "string"}},
            },
        }
    },
)
async def sparql_post(model: str, request: Request, kb: KB, processes: Processes) -> Response:
    content_type = request.headers.get("content-type", "")
    media = content_type.split(";")[0].strip().lower()
    params = request.query_params
    dataset = _dataset(params)
    if media == _UPDATE_BODY:
        raise ReadOnlyEndpoint()
    if "query" in params:
        raise BadRequest(
            "a POSTed query goes in the body (a form field or application/sparql-query),"
            " not in the URL",
        )
    if media == _FORM:
        _refuse_undecodable(await request.body(), "form")
        form = await request.form()
        _refuse_update(form)
        if dataset != Dataset():
            raise BadRequest(
                "a form POST gives default-graph-uri and named-graph-uri in the form, not in the"
                " URL",
            )
        dataset = _dataset(form)
        values = form.getlist("query")
        if not all(isinstance(v, str) for v in values):
            raise BadRequest("the query field must be text")
        query = _one_query([str(v) for v in values], "query form field")
    elif media == _QUERY_BODY:
        body = await request.body()
        try:
            query = body.decode("utf-8")
        except UnicodeDecodeError as e:
            raise BadRequest(f"the query is not UTF-8: {e}", position=e.start) from None
    else:
        raise UnsupportedMediaType(
            f"POST a query as {_FORM} (a 'query' field) or as {_QUERY_BODY},"
            f" not {content_type or 'a body without Content-Type'}",
            content_type=content_type,
            accepted=[_FORM, _QUERY_BODY],
        )
    return await _answer(model, query, dataset, request, kb, processes)


def _refuse_undecodable(encoded: bytes, where: str) -> None:
    """Refuse URL-encoded fields (a query string, a form) whose percent-escapes are not UTF-8:
    decoded leniently, as Starlette does, they would become other text than was sent."""
    try:
        parse_qsl(encoded.decode("latin-1"), keep_blank_values=True, errors="strict")
    except UnicodeDecodeError as e:
        raise BadRequest(
            f"the {where} is not UTF-8 once its %-escapes are decoded: {e}",
            field=where,
            position=e.start,
        ) from None


def _refuse_update(fields: QueryParams | FormData) -> None:
    if "update" in fields:
        raise ReadOnlyEndpoint()


def _dataset(fields: QueryParams | FormData) -> Dataset:
    chosen: list[tuple[str, ...]] = []
    for name in _DATASET_PARAMS:
        values = fields.getlist(name)
        if not all(isinstance(v, str) and v for v in values):
            raise BadRequest(f"{name} must be a graph IRI", field=name)
        chosen.append(tuple(str(v) for v in values))
    return Dataset(*chosen)


def _one_query(values: Sequence[str], where: str) -> str:
    if not values:
        raise BadRequest(f"a SPARQL query is needed (the 'query' {where})")
    if len(values) > 1:
        raise BadRequest(f"one SPARQL query at a time, got {len(values)}")
    return values[0]


async def _answer(
    model: str,
    query: str,
    dataset: Dataset,
    request: Request,
    kb: KnowledgeBase,
    processes: Processes,
) -> Response:
    if not kb.has_model(model):
        raise UnknownModel(model)
    form = query_form(query)
    if form is QueryForm.UPDATE:
        raise ReadOnlyEndpoint(query=query)
    accept = request.headers.get("accept")
    # negotiated before the query runs when its form is known; else the parser will say why
    chosen = _negotiate(accept, form) if form is not None else None

    # measured and checked here, on the loop; relative IRIs against the endpoint's own IRI
    base = str(request.url.replace(query="", fragment=""))
    prepared = kb.prepare_sparql(query, model=model, dataset=dataset, base_iri=base)

    def run() -> bytes:  # in the query's process
        result = prepared()
        fmt = chosen or _negotiate(accept, result.form)
        return fmt.media_type.encode() + b"\n" + rdf_formats.serialize_result(result, fmt)

    framed = await processes.run(run, "the SPARQL query", client_of(request))
    media_type, _, content = framed.partition(b"\n")
    return Response(content, media_type=media_type.decode(), headers={"Vary": "Accept"})


def _negotiate(accept: str | None, form: QueryForm) -> rdf_formats.Format:
    if form.is_graph:
        return rdf_formats.negotiate(
            accept, rdf_formats.GRAPH_FORMATS, f"a {form.value.upper()} query"
        )
    return rdf_formats.negotiate(
        accept, rdf_formats.RESULT_FORMATS, f"a {form.value.upper()} query"
    )
