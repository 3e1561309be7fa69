"""KnowledgeCore's ``load`` and ``save``, confined to one directory of the server's.

They read and write files on the server, so they are refused unless the operator names a
directory (``oro_files_dir``, ``ORO_ORO_FILES_DIR``); a path is taken relative to it and may not
leave it (``..``, an absolute path, a symbolic link out: refused).

- ``load(filename, models=None, skip_normalisation=False)``: the file's triples (Turtle,
  N-Triples, N3, RDF/XML, OWL, JSON-LD; told by the extension) added to each model, in one
  revision. ``skip_normalisation`` is accepted and means nothing here.
- ``save(path=None, basename='kb', models=None)``: each model's asserted facts written as
  RDF/XML to ``<path>/<basename>-<model>.rdf``.
"""

from __future__ import annotations

from pathlib import Path

from api import terms
from api.oro_socket import framing, targets
from api.oro_socket.arguments import ArgumentError, Arguments
from api.oro_socket.methods import Result
from api.oro_socket.session import Session
from api.rdf_formats import GRAPH_FORMATS, serialize_triples
from oro_server.ontology import parse_rdf_file

_RDF_XML = next(f for f in GRAPH_FORMATS if f.media_type == "application/rdf+xml")


def _inside(session: Session, args: Arguments, relative: str) -> Path:
    root = session.services.settings.oro_files_dir
    if root is None:
        raise ArgumentError(
            f"{args.signature.text()}: this server reads and writes no files for ORO clients"
            " (its operator may name a directory: ORO_ORO_FILES_DIR)"
        )
    base = root.resolve()
    path = (base / relative).resolve()
    if not path.is_relative_to(base):
        raise ArgumentError(
            f"{args.signature.text()}: {relative!r} is outside the server's files directory"
        )
    return path


async def load(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    args.flag("skip_normalisation")
    path = _inside(session, args, args.text("filename"))
    if not path.is_file():
        raise ArgumentError(f"{args.signature.text()}: no file {args.text('filename')!r}")
    statements = [terms.statement(t) for t in parse_rdf_file(path)]
    models = targets.resolve(kb, args.model_names("models"))
    if statements:
        kb.revise(add=statements, models=models)
    return framing.NO_VALUE


async def save(session: Session, args: Arguments) -> Result:
    kb = session.services.kb
    folder = _inside(session, args, args.optional_text("path") or ".")
    basename = args.text("basename")
    if not basename or "/" in basename or basename.startswith("."):
        raise ArgumentError(f"{args.signature.text()}: 'basename' must be a plain file name")
    folder.mkdir(parents=True, exist_ok=True)
    for model in targets.resolve(kb, args.model_names("models")):
        target = folder / f"{basename}-{model}.rdf"
        target.write_bytes(serialize_triples(kb.graph(model=model), _RDF_XML))
    return framing.NO_VALUE
