"""The HTTP/1.1 layer the servers run: uvicorn's httptools protocol, its own refusals in JSON.

A few requests never reach the app: the protocol layer refuses them. uvicorn answers those with
a ``text/plain`` 400; :class:`HttpProtocol` answers them as the app answers every error,
``{"error", "message", "detail"}``:

- a URL over :data:`~contracts.limits.MAX_URL_BYTES` (httptools cannot parse a longer one):
  414 ``uri_too_long``, with the limit and the size; the API description lists it on every
  route;
- bytes that are not an HTTP/1.1 request: 400 ``bad_request``.

Either way the connection is closed after the answer, as uvicorn closes it.
"""

from __future__ import annotations

import json

from uvicorn.protocols.http.httptools_impl import STATUS_LINE, HttpToolsProtocol

from contracts.error_body import body
from contracts.limits import MAX_URL_BYTES


class HttpProtocol(HttpToolsProtocol):
    """``uvicorn.Config(http=HttpProtocol)``: httptools, with JSON refusals (module doc)."""

    def send_400_response(self, msg: str) -> None:
        # the URL read so far (uvicorn's, reset at each request's first byte)
        url: bytes = getattr(self, "url", b"")
        if len(url) > MAX_URL_BYTES:
            status = 414
            payload = body(
                "uri_too_long",
                f"the URL ({len(url)} bytes) is over the {MAX_URL_BYTES} byte limit",
                {"limit_bytes": MAX_URL_BYTES, "size_bytes": len(url)},
            )
        else:
            status = 400
            payload = body("bad_request", f"not an HTTP/1.1 request: {msg}", {})
        content = json.dumps(payload).encode()
        head = [STATUS_LINE[status]]
        for name, value in self.server_state.default_headers:
            head.extend([name, b": ", value, b"\r\n"])
        head.extend(
            [
                b"content-type: application/json\r\n",
                b"content-length: " + str(len(content)).encode("ascii") + b"\r\n",
                b"connection: close\r\n",
                b"\r\n",
            ]
        )
        self.transport.write(b"".join(head) + content)
        self.transport.close()
