// The server's public API, as the page uses it: JSON over HTTP and the revisions websocket,
// with the token (asked once, kept for the tab) when the server needs one.

const TOKEN_KEY = "oro-token";

/** The server's root: the page is served at <root>/viewer/. */
export const root = new URL("..", window.location.href);

/** An HTTP error with the server's error body (`error`, `message`). */
export class ApiError extends Error {
  constructor(status, body) {
    super(body?.message ?? `HTTP ${status}`);
    this.status = status;
    this.kind = body?.error ?? "http_error";
  }
}

let asking = null;

/** The token the user gave in this tab, if any. */
export function token() {
  return window.sessionStorage.getItem(TOKEN_KEY);
}

/** Ask for the token in the page's form (once at a time); resolves when it is given. */
function askToken() {
  if (asking) return asking;
  const form = document.getElementById("token-form");
  const input = document.getElementById("token");
  form.hidden = false;
  input.focus();
  asking = new Promise((resolve) => {
    form.addEventListener("submit", function given(event) {
      event.preventDefault();
      window.sessionStorage.setItem(TOKEN_KEY, input.value.trim());
      form.hidden = true;
      form.removeEventListener("submit", given);
      asking = null;
      resolve();
    });
  });
  return asking;
}

/** GET a JSON resource under the root; asks for the token on a 401 and tries again. */
export async function getJSON(path) {
  for (;;) {
    const headers = token() ? { Authorization: `Bearer ${token()}` } : {};
    const response = await fetch(new URL(path, root), { headers });
    if (response.status === 401) {
      await askToken();
      continue;
    }
    const body = await response.json().catch(() => null);
    if (!response.ok) throw new ApiError(response.status, body);
    return body;
  }
}

/** A websocket to `path` under the root, with the token as the bearer subprotocol. */
export function openSocket(path) {
  const url = new URL(path, root);
  url.protocol = url.protocol === "https:" ? "wss:" : "ws:";
  const given = token();
  if (!given) return new WebSocket(url);
  const bytes = new TextEncoder().encode(given);
  const encoded = btoa(String.fromCharCode(...bytes))
    .replaceAll("+", "-").replaceAll("/", "_").replace(/=+$/, "");
  return new WebSocket(url, [`oro.bearer.${encoded}`]);
}
