// The activity log (`WS /activity`): what the robot's programs say and do (`oro demo`'s
// dialogue, its plans and the steps it executed, the story's steps), listed beside the facts,
// live; the list stays hidden while the log is empty. The socket reconnects as the revisions
// feed does; each connection starts with every entry kept, which replaces the list.

import { openSocket } from "./api.js";

const FIRST_WAIT_MS = 250;
const LONGEST_WAIT_MS = 4000;

/** One entry's item: `said` as "WHO → TO: text", a plan as its lines, the others as text. */
function item(entry) {
  const li = document.createElement("li");
  li.className = `entry ${entry.kind}`;
  li.dataset.kind = entry.kind;
  li.dataset.number = String(entry.number);
  if (entry.kind === "said") {
    const who = document.createElement("span");
    who.className = "who";
    who.textContent = entry.to ? `${entry.who ?? "?"} → ${entry.to}` : entry.who ?? "?";
    li.append(who, ": ");
  } else {
    const kind = document.createElement("span");
    kind.className = "kind";
    kind.textContent = entry.kind;
    li.append(kind, " ");
  }
  const text = document.createElement(entry.kind === "plan" ? "pre" : "span");
  text.className = "text";
  text.textContent = entry.text;
  li.append(text);
  return li;
}

export class ActivityPanel {
  constructor(section, list) {
    this.section = section;
    this.list = list;
    this.started = false;
  }

  /** Follow the log (once; later calls do nothing). */
  start() {
    if (this.started) return;
    this.started = true;
    let wait = FIRST_WAIT_MS;
    const connect = () => {
      const socket = openSocket("activity");
      let first = true;
      socket.addEventListener("message", (event) => {
        const message = JSON.parse(event.data);
        if (!message.entries) return; // (an error: this page sends nothing)
        wait = FIRST_WAIT_MS;
        this.show(message.entries, first);
        first = false;
      });
      socket.addEventListener("close", () => {
        window.setTimeout(connect, wait);
        wait = Math.min(wait * 2, LONGEST_WAIT_MS);
      });
    };
    connect();
  }

  /** Add `entries` to the list (`replace`: they are all there is); the list keeps to its end
   * while it is scrolled there. */
  show(entries, replace) {
    const atEnd = this.list.scrollTop + this.list.clientHeight >= this.list.scrollHeight - 4;
    const items = entries.map(item);
    if (replace) this.list.replaceChildren(...items);
    else this.list.append(...items);
    this.section.hidden = this.list.childElementCount === 0;
    if (atEnd || replace) this.list.scrollTop = this.list.scrollHeight;
  }
}
