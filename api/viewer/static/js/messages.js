// The page's messages to the user (unknown model, lost connection, no geometry worker), one
// per topic, and the connection indicator.

const shown = new Map();

function render() {
  const box = document.getElementById("messages");
  box.replaceChildren(
    ...[...shown.entries()].map(([topic, { text, level }]) => {
      const p = document.createElement("p");
      p.className = level;
      p.dataset.topic = topic;
      p.textContent = text;
      return p;
    }),
  );
}

/** Show `text` under `topic` (replacing that topic's message); level "info" or "error". */
export function say(topic, text, level = "info") {
  shown.set(topic, { text, level });
  render();
}

/** Take the message of `topic` away. */
export function clear(topic) {
  if (shown.delete(topic)) render();
}

/** The connection indicator: "live", "lost" or "connecting". */
export function connection(state, text) {
  const indicator = document.getElementById("connection");
  indicator.className = `connection ${state}`;
  indicator.textContent = text;
}
