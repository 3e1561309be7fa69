// The revisions websocket, kept open: on a close it says so and reconnects (waiting longer
// each time, up to a few seconds); each (re)connection starts with the server's revision.

import { openSocket } from "./api.js";

const FIRST_WAIT_MS = 250;
const LONGEST_WAIT_MS = 4000;

/**
 * Follow `WS /revisions?models=...`; `handlers.open(revision)` on each connection,
 * `handlers.revision(message)` for each revision, `handlers.lost(waitMs)` when it closes.
 * Returns a function that stops following.
 */
export function follow(models, handlers) {
  let socket = null;
  let wait = FIRST_WAIT_MS;
  let stopped = false;
  let timer = null;

  function connect() {
    const query = models.length ? `?models=${models.map(encodeURIComponent).join(",")}` : "";
    socket = openSocket(`revisions${query}`);
    let opened = false;
    socket.addEventListener("message", (event) => {
      const message = JSON.parse(event.data);
      if (!opened) {
        opened = true;
        wait = FIRST_WAIT_MS;
        handlers.open(message.revision);
      } else if (message.changes) {
        handlers.revision(message);
      }
    });
    socket.addEventListener("close", () => {
      if (stopped) return;
      handlers.lost(wait);
      timer = window.setTimeout(connect, wait);
      wait = Math.min(wait * 2, LONGEST_WAIT_MS);
    });
  }

  connect();
  return () => {
    stopped = true;
    window.clearTimeout(timer);
    socket?.close();
  };
}
