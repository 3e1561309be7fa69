"""What every HTTP server of the project shares: the knowledge server (``oro serve``) and the
stand-alone geometry worker (``oro worker --listen``) run the same plumbing.

- :mod:`serving.errors`: the one map from errors to HTTP answers (``error.status``, the error
  body of :mod:`contracts.error_body`), 404 and 405 in the same body, ``Allow`` on a 405;
- :mod:`serving.error_schemas`: the error body's schemas, as the API description shows them;
- :mod:`serving.responses`: each route's error answers in the API description;
- :mod:`serving.auth`: the bearer token, checked before anything else
  (:class:`~serving.auth.TokenGuard`);
- :mod:`serving.body_limit`: a body's size, media type, encoding and depth, checked before any
  route reads it (:class:`~serving.body_limit.BodyLimit`);
- :mod:`serving.head`: ``HEAD`` answered wherever ``GET`` is (:class:`~serving.head.HeadAsGet`);
- :mod:`serving.http_protocol`: uvicorn's HTTP/1.1 layer, its own refusals in JSON;
- :mod:`serving.loop_calls`: calls handed to the event loop from other threads, in order, one
  wake-up for many (a geometry frame's answer and its events together, the answer first).

This package imports :mod:`contracts` and third-party packages (Starlette, FastAPI, pydantic,
uvicorn), never the core, a server, the worker or the client.
"""
