"""The method table: every wire name the ORO socket serves, mapped to its typed handler.

KnowledgeCore's names with their signatures first (``methods()`` lists those, as pykb needs),
then oro-server's names (what pyoro and liboro call; listed by ``listMethods()`` and
``listSimpleMethods()``). Where both servers have a name, the KnowledgeCore form is the one
bound, and the oro-server form is picked by its arguments (:class:`~api.oro_socket.methods.
Method`'s ``overload``): ``find(var, patterns[, filters])`` and ``find(vars, patterns,
filters, agents)``, ``lookup(id, type)``, ``clear(patterns)``, ``add(stmts, memProfile)``.
Only the names in :data:`METHODS` can be called.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Final

from api.oro_socket import files
from api.oro_socket import methods as kc
from api.oro_socket import oro_names as oro
from api.oro_socket.arguments import Arguments, Param, Signature, oro_lines
from api.oro_socket.methods import Handler, Method, Result
from api.oro_socket.session import Session


def _kc(name: str, handler: Handler, *params: Param, **extra: Any) -> Method:
    return Method(Signature(name, params), handler, **extra)


def _oro(name: str, handler: Handler, *params: Param) -> Method:
    return Method(Signature(name, params), handler, decode=oro_lines)


_STMTS = Param("stmts")
_MODELS = Param("models", None)
_ID = Param("id")
_AGENT = Param("agent")
_FILTERS = Param("filters", None)
_MEMORY = Param("memProfile", None)


def _is_variable(value: object) -> bool:
    return isinstance(value, str) and value.startswith("?") and " " not in value.strip()


# -- oro-server's forms of names both servers have ---------------------------------------------

_FIND_VAR = _oro("find", oro.find_var, Param("var"), Param("patterns"), _FILTERS)
_FIND_VARS = _oro(
    "find", oro.find_vars, Param("vars"), Param("patterns"), _FILTERS, Param("agents", None)
)
_LOOKUP_TYPE = _oro("lookup", oro.lookup_type, _ID, Param("type"))
_CLEAR_PATTERNS = _oro("clear", oro.clear_patterns, Param("patterns"))
_ADD_PROFILE = _oro("add", oro.add, _STMTS, _MEMORY)


def find_form(positional: list[Any], keywords: dict[str, Any]) -> Method | None:
    """oro-server's ``find`` when the first argument is one variable, or a list of them, or
    when there are four arguments."""
    if keywords or not positional:
        return None
    first = positional[0]
    if isinstance(first, str):
        return _FIND_VAR
    if len(positional) == 4 or (
        isinstance(first, list) and first and all(_is_variable(v) for v in first)
    ):
        return _FIND_VARS
    return None


def lookup_form(positional: list[Any], keywords: dict[str, Any]) -> Method | None:
    """oro-server's ``lookup(id, type)`` when the second argument is one of its types."""
    second = positional[1] if len(positional) == 2 else None
    return _LOOKUP_TYPE if isinstance(second, str) and second.upper() in oro.ORO_TYPES else None


def clear_form(positional: list[Any], keywords: dict[str, Any]) -> Method | None:
    """oro-server's ``clear(patterns)``; with no argument, KnowledgeCore's reset."""
    return _CLEAR_PATTERNS if positional else None


def add_form(positional: list[Any], keywords: dict[str, Any]) -> Method | None:
    """oro-server's ``add(stmts, memProfile)`` when the second argument is a memory profile."""
    second = positional[1] if len(positional) == 2 else None
    is_profile = isinstance(second, str) and second.upper() in oro.MEMORY_PROFILES
    return _ADD_PROFILE if is_profile else None


# -- introspection ------------------------------------------------------------------------------


async def list_methods(session: Session, args: Arguments) -> Result:
    """KnowledgeCore's ``methods()``: its names, with their arguments."""
    return [m.signature.text() for m in KNOWLEDGE_CORE]


async def list_simple_methods(session: Session, args: Arguments) -> Result:
    return sorted(METHODS)


async def list_oro_methods(session: Session, args: Arguments) -> Result:
    return {name: method.signature.text() for name, method in sorted(METHODS.items())}


#: KnowledgeCore 2.10.1's methods, as ``methods()`` lists them (``debugger`` left out)
KNOWLEDGE_CORE: Final = (
    _kc("about", kc.about, Param("raw_term"), _MODELS),
    _kc(
        "add", kc.update, _STMTS, _MODELS, Param("lifespan", 0), decode=oro_lines, overload=add_form
    ),
    _kc("classesof", kc.classesof, Param("term"), Param("direct", False), Param("models", [])),
    _kc("clear", kc.clear, decode=oro_lines, overload=clear_form),
    _kc("close", kc.close),
    _kc("details", kc.details, Param("raw_term"), Param("model", None)),
    _kc("exist", kc.exist, Param("raw_stmts"), _MODELS),
    _kc(
        "find",
        kc.find,
        Param("patterns"),
        Param("vars", None),
        _MODELS,
        decode=oro_lines,
        overload=find_form,
    ),
    _kc("hello", kc.hello),
    _kc("label", kc.label, Param("term"), Param("models", [])),
    _kc(
        "load",
        files.load,
        Param("filename"),
        _MODELS,
        Param("skip_normalisation", False),
    ),
    _kc("lookup", kc.lookup, Param("term"), _MODELS, decode=oro_lines, overload=lookup_form),
    _kc("methods", list_methods),
    _kc("remove", kc.remove, _STMTS, _MODELS),
    _kc("revise", kc.revise, _STMTS, Param("policy")),
    _kc("save", files.save, Param("path", None), Param("basename", "kb"), _MODELS),
    _kc("sparql", kc.sparql, Param("query"), Param("model", None)),
    _kc("subscribe", kc.subscribe, Param("patterns"), Param("one_shot", False), _MODELS),
    _kc("update", kc.update, _STMTS, _MODELS, Param("lifespan", 0)),
    _kc("version", kc.version),
)

_EVENT = (Param("type"), Param("trigger"), Param("var_or_patterns"), Param("patterns", None))

#: oro-server 0.8.2's names that KnowledgeCore does not have
ORO_SERVER: Final = (
    _oro("addForAgent", oro.add_for_agent, _AGENT, _STMTS, _MEMORY),
    _oro("check", oro.check, _STMTS),
    _oro("checkConsistency", oro.check_consistency),
    _oro("checkConsistencyForAgent", oro.check_consistency_for_agent, _AGENT),
    _oro("clearEvent", oro.clear_event, Param("agent_or_id"), Param("id", None)),
    _oro("clearEvents", oro.clear_events),
    _oro("clearEventsForAgent", oro.clear_events_for_agent, _AGENT),
    _oro("clearForAgent", oro.clear_for_agent, _AGENT, Param("patterns")),
    _oro("discriminate", oro.discriminate, Param("concepts")),
    _oro("discriminateForAgent", oro.discriminate_for_agent, _AGENT, Param("concepts")),
    _oro("findForAgent", oro.find_for_agent, _AGENT, Param("var"), Param("patterns"), _FILTERS),
    _oro("getClassesOf", oro._taxonomy(oro.Taxonomy.CLASSES, direct=False), _ID),
    _oro("getDifferences", oro.get_differences, Param("a"), Param("b")),
    _oro("getDirectClassesOf", oro._taxonomy(oro.Taxonomy.CLASSES, direct=True), _ID),
    _oro("getDirectInstancesOf", oro._taxonomy(oro.Taxonomy.INSTANCES, direct=True), _ID),
    _oro("getDirectSubclassesOf", oro._taxonomy(oro.Taxonomy.SUBCLASSES, direct=True), _ID),
    _oro("getDirectSuperclassesOf", oro._taxonomy(oro.Taxonomy.SUPERCLASSES, direct=True), _ID),
    _oro("getInfos", oro.get_infos, _ID),
    _oro("getInfosForAgent", oro.get_infos_for_agent, _AGENT, _ID),
    _oro("getInstancesOf", oro._taxonomy(oro.Taxonomy.INSTANCES, direct=False), _ID),
    _oro("getLabel", oro.get_label, _ID),
    _oro("getResourceDetails", oro.get_resource_details, _ID, Param("lang", None)),
    _oro("getSimilarities", oro.get_similarities, Param("a"), Param("b")),
    _oro("getSubclassesOf", oro._taxonomy(oro.Taxonomy.SUBCLASSES, direct=False), _ID),
    _oro("getSuperclassesOf", oro._taxonomy(oro.Taxonomy.SUPERCLASSES, direct=False), _ID),
    _oro("listAgents", oro.list_agents),
    _oro("listMethods", list_oro_methods),
    _oro("listSimpleMethods", list_simple_methods),
    _oro("lookupForAgent", oro.lookup_for_agent, _AGENT, _ID),
    _oro("registerEvent", oro.register_event, *_EVENT),
    _oro("registerEventForAgent", oro.register_event_for_agent, _AGENT, *_EVENT),
    _oro("removeForAgent", oro.remove_for_agent, _AGENT, _STMTS),
    _oro("reset", kc.clear),
    _oro("retract", oro.retract, _STMTS),
    _oro("safeAdd", oro.safe_add, _STMTS, _MEMORY),
    _oro("safeAddForAgent", oro.safe_add_for_agent, _AGENT, _STMTS, _MEMORY),
    _oro("stats", oro.stats),
    _oro("updateForAgent", oro.update_for_agent, _AGENT, _STMTS),
)

#: every wire name the socket serves
METHODS: Final[Mapping[str, Method]] = {m.signature.name: m for m in KNOWLEDGE_CORE + ORO_SERVER}
