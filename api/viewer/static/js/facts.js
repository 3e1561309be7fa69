// A model's facts kept live (its state, then each revision on top), and the panel that lists
// them: filterable, the inferred ones marked, those the robot's model lacks highlighted.
//
// The panel is a window over the sorted facts: only the rows that fit its height (and a few
// more) are in the page, each of one fixed height, so a model of thousands of facts costs a
// few dozen rows; the sorted order is patched by each revision's changes, not sorted again.
// It renders at most once an animation frame however many revisions came in it, and reads
// no layout while it does (the scroll position and the height are kept as the scroll events
// and the resize observer give them): a read there would make the browser recompute the
// page's style in the middle of the frame, after the scene's labels moved.

const ROW_PX = 16; // a row's height: style.css's `#fact-list li` has the same
const OVERSCAN = 8; // rows above and below the window, so that a small scroll shows no gap
// past this share of the facts changed at once, sorting them again is the cheaper
const RESORT_SHARE = 0.125;

/** The index of the first of `sorted` not below `value` (binary search). */
function lowerBound(sorted, value) {
  let lo = 0;
  let hi = sorted.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (sorted[mid] < value) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

/** One model's facts: statement -> "asserted" | "inferred", and their sorted order. */
export class ModelFacts {
  constructor(state) {
    this.revision = state.revision;
    this.facts = new Map();
    for (const s of state.asserted) this.facts.set(s, "asserted");
    for (const s of state.inferred) this.facts.set(s, "inferred");
    this.order = null; // the statements sorted, once asked (sorted())
    this.came = new Set(); // since the order was last patched
    this.went = new Set();
  }

  /** Apply one revision's changes to this model (those at or before its state are skipped). */
  apply(revision, change) {
    if (revision <= this.revision) return false;
    this.revision = revision;
    for (const s of change.removed) if (this.facts.get(s) === "asserted") this.drop(s);
    for (const s of change.inferred_removed) if (this.facts.get(s) === "inferred") this.drop(s);
    for (const s of change.inferred_added) if (!this.facts.has(s)) this.put(s, "inferred");
    for (const s of change.added) this.put(s, "asserted");
    return true;
  }

  put(statement, how) {
    if (!this.facts.has(statement)) {
      if (!this.went.delete(statement)) this.came.add(statement);
    }
    this.facts.set(statement, how);
  }

  drop(statement) {
    this.facts.delete(statement);
    if (!this.came.delete(statement)) this.went.add(statement);
  }

  has(statement) {
    return this.facts.has(statement);
  }

  /** The statements in sorted order (the array is the model's own: do not change it). */
  sorted() {
    const changed = this.came.size + this.went.size;
    if (this.order === null || changed > this.facts.size * RESORT_SHARE) {
      this.order = [...this.facts.keys()].sort();
    } else if (changed) {
      for (const s of this.went) this.order.splice(lowerBound(this.order, s), 1);
      for (const s of this.came) this.order.splice(lowerBound(this.order, s), 0, s);
    }
    this.came.clear();
    this.went.clear();
    return this.order;
  }
}

/** The panel: the shown model's facts, compared with the robot's (none when it is the robot).
 * `list` is the rows' <ul>, inside `scroller`, the element that scrolls. */
export class FactsPanel {
  constructor(list, scroller, filter, count) {
    this.list = list;
    this.scroller = scroller;
    this.filter = filter;
    this.count = count;
    this.shown = null;
    this.robot = null;
    this.pending = false;
    this.height = scroller.clientHeight;
    this.top = scroller.scrollTop;
    filter.addEventListener("input", () => this.changed());
    scroller.addEventListener("scroll", () => {
      this.top = scroller.scrollTop; // (read as the scroll is dispatched: the layout is fresh)
      this.changed();
    }, { passive: true });
    new ResizeObserver(([entry]) => {
      this.height = entry.contentRect.height;
      this.changed();
    }).observe(scroller);
  }

  show(shown, robot) {
    this.shown = shown;
    this.robot = robot;
    this.render();
  }

  /** Render at the next animation frame (many changes in a frame render once). */
  changed() {
    if (this.pending) return;
    this.pending = true;
    window.requestAnimationFrame(() => {
      this.pending = false;
      this.render();
    });
  }

  render() {
    if (!this.shown) {
      this.list.replaceChildren();
      this.list.style.height = "0";
      this.count.textContent = "";
      delete this.list.dataset.revision;
      return;
    }
    const needle = this.filter.value.trim().toLowerCase();
    const statements = this.shown.sorted();
    const wanted = needle
      ? statements.filter((statement) => statement.toLowerCase().includes(needle))
      : statements;
    const first = Math.max(Math.floor(this.top / ROW_PX) - OVERSCAN, 0);
    const end = Math.min(first + Math.ceil(this.height / ROW_PX) + 2 * OVERSCAN, wanted.length);
    this.write(this.list.style, "height", `${wanted.length * ROW_PX}px`);
    this.write(this.list.style, "paddingTop", `${first * ROW_PX}px`);
    this.rows(wanted, first, Math.max(end, first));
    this.write(this.count, "textContent", `${wanted.length} of ${statements.length} facts`);
    this.list.dataset.revision = String(this.shown.revision);
  }

  /** Set `target[key]` to `value` unless it holds it already: a revision that changes nothing
   * in sight (a fact added and one removed beyond the rows shown) changes nothing on the page,
   * so the browser has no layout to do and nothing to paint again for it. */
  write(target, key, value) {
    if (target[key] !== value) target[key] = value;
  }

  /** Make the list's rows show `wanted[first..end)`, reusing the rows there: a row's text
   * and class are written only when they change. */
  rows(wanted, first, end) {
    const rows = this.list.children;
    const needed = end - first;
    while (rows.length > needed) rows[rows.length - 1].remove();
    while (rows.length < needed) this.list.appendChild(document.createElement("li"));
    for (let i = 0; i < needed; i += 1) {
      const statement = wanted[first + i];
      const row = rows[i];
      if (row.textContent !== statement) {
        row.textContent = statement;
        row.title = statement;
      }
      const name = this.classOf(statement);
      if (row.className !== name) row.className = name;
    }
  }

  classOf(statement) {
    let name = "fact";
    if (this.shown.facts.get(statement) === "inferred") name += " inferred";
    if (this.robot && !this.robot.has(statement)) name += " differs";
    return name;
  }
}
