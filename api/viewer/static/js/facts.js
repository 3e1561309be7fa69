// A model's facts kept live (its state, then each revision on top), and the panel that lists
// them: filterable, the inferred ones marked, those the robot's model lacks highlighted. The
// list is rendered at most once an animation frame, by moving only the items that changed.

/** One model's facts: statement -> "asserted" | "inferred". */
export class ModelFacts {
  constructor(state) {
    this.revision = state.revision;
    this.facts = new Map();
    for (const s of state.asserted) this.facts.set(s, "asserted");
    for (const s of state.inferred) this.facts.set(s, "inferred");
  }

  /** Apply one revision's changes to this model (those at or before its state are skipped). */
  apply(revision, change) {
    if (revision <= this.revision) return false;
    this.revision = revision;
    for (const s of change.removed) if (this.facts.get(s) === "asserted") this.facts.delete(s);
    for (const s of change.inferred_removed) {
      if (this.facts.get(s) === "inferred") this.facts.delete(s);
    }
    for (const s of change.inferred_added) if (!this.facts.has(s)) this.facts.set(s, "inferred");
    for (const s of change.added) this.facts.set(s, "asserted");
    return true;
  }

  has(statement) {
    return this.facts.has(statement);
  }
}

/** The panel: the shown model's facts, compared with the robot's (none when it is the robot). */
export class FactsPanel {
  constructor(list, filter, count) {
    this.list = list;
    this.filter = filter;
    this.count = count;
    this.shown = null;
    this.robot = null;
    this.pending = false;
    this.items = new Map(); // statement -> its <li> in the list
    filter.addEventListener("input", () => this.render());
  }

  show(shown, robot) {
    this.shown = shown;
    this.robot = robot;
    this.render();
  }

  /** Render at the next animation frame (many revisions in a frame render once). */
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
      this.items.clear();
      this.count.textContent = "";
      return;
    }
    const needle = this.filter.value.trim().toLowerCase();
    const statements = [...this.shown.facts.keys()].sort();
    const wanted = needle
      ? statements.filter((statement) => statement.toLowerCase().includes(needle))
      : statements;
    this.reconcile(wanted);
    this.count.textContent = `${wanted.length} of ${statements.length} facts`;
  }

  /** Make the list show `wanted` (sorted statements) in order, keeping the items already
   * there: only the facts that came or went touch the page. */
  reconcile(wanted) {
    const keep = new Set(wanted);
    for (const [statement, li] of this.items) {
      if (!keep.has(statement)) {
        li.remove();
        this.items.delete(statement);
      }
    }
    let next = this.list.firstChild;
    for (const statement of wanted) {
      let li = this.items.get(statement);
      if (!li) {
        li = document.createElement("li");
        li.textContent = statement;
        this.items.set(statement, li);
      }
      li.className = this.classOf(statement);
      if (li === next) {
        next = next.nextSibling;
      } else {
        this.list.insertBefore(li, next);
      }
    }
  }

  classOf(statement) {
    let name = "fact";
    if (this.shown.facts.get(statement) === "inferred") name += " inferred";
    if (this.robot && !this.robot.has(statement)) name += " differs";
    return name;
  }
}
