// The page: the model selector, the 3D view of the geometry worker's scene in the selected
// model's view, and that model's facts, all kept live over `WS /revisions`; under them, what
// the robot's programs say and do (`WS /activity`).

import { ActivityPanel } from "./activity.js";
import { ApiError, getJSON } from "./api.js";
import { follow } from "./feed.js";
import { FactsPanel, ModelFacts } from "./facts.js";
import { clear, connection, say } from "./messages.js";
import { Scene3D } from "./scene3d.js";
import { Stage } from "./stage.js";
import { Timeline } from "./timeline.js";

const ROBOT = "myself";
const select = document.getElementById("model");
const panel = new FactsPanel(
  document.getElementById("fact-list"),
  document.getElementById("fact-scroll"),
  document.getElementById("filter"),
  document.getElementById("fact-count"),
);

const activity = new ActivityPanel(
  document.getElementById("activity"),
  document.getElementById("activity-list"),
);

const state = {
  model: new URLSearchParams(window.location.search).get("model") ?? ROBOT,
  models: [], // the server's, as last listed
  facts: new Map(), // model -> ModelFacts
  scene: null, // Scene3D, when the server runs a geometry worker
  world: null,
  // the frame picked on the timeline, with the world and the facts then (null: live)
  past: null,
  timeline: null,
  stop: null,
};

/** What tests and benches read of the page. */
window.oroViewer = {
  state,
  stage: null,
  /** The belief marks drawn in the 3D scene, read from the scene graph. */
  marks() {
    const group = state.scene?.marks.group;
    if (!group) return [];
    return group.children.map((child) => ({
      name: child.name,
      type: child.type,
      position: child.position.toArray(),
      opacity: child.material.opacity,
      transparent: child.material.transparent,
      points: child.type === "Line"
        ? Array.from(child.geometry.getAttribute("position").array) : null,
    }));
  },
};

function status(text) {
  document.body.dataset.status = text;
}

/** A model's name in the selector: a chain says whose beliefs it holds. */
function describeModel(name) {
  if (name === ROBOT) return `${ROBOT} (the robot)`;
  const chain = name.split("~");
  if (chain.length < 2) return name;
  return `${name} (what ${chain.join(" believes ")} believes)`;
}

/** The world's query for the beliefs the page draws: the selected model's (if the server has
 * it) and the robot's. */
function worldQuery() {
  const models = new Set([ROBOT]);
  if (state.models.includes(state.model)) models.add(state.model);
  return `models=${[...models].map(encodeURIComponent).join(",")}`;
}

async function loadModels() {
  const { models } = await getJSON("models");
  state.models = models;
  const options = models.map((name) => {
    const option = document.createElement("option");
    option.value = name;
    option.textContent = describeModel(name);
    return option;
  });
  select.replaceChildren(...options);
  if (models.includes(state.model)) {
    select.value = state.model;
    clear("model");
  } else {
    select.value = "";
    say("model", `There is no model "${state.model}" on this server (its models: `
      + `${models.join(", ")}): choose one.`, "error");
  }
  return models;
}

async function loadScene() {
  // the API description says whether the geometry worker's routes exist (asking them would
  // be a 404 in the console)
  const { paths } = await getJSON("openapi.json");
  if (!("/geometry/scene" in paths)) {
    document.getElementById("view").hidden = true;
    document.getElementById("timeline").hidden = true;
    say("geometry", "This server runs no geometry worker: facts only, no scene "
      + "(start it with `oro serve --scenario ...`).");
    return;
  }
  const description = await getJSON("geometry/scene");
  const stage = new Stage(document.getElementById("canvas"));
  window.oroViewer.stage = stage;
  state.scene = new Scene3D(stage, description);
  state.timeline = new Timeline((frame) => showTime(frame));
  document.body.dataset.timeMode = "live";
  clear("geometry");
}

/** `GET /geometry/world` (`query`: its other parameters, each followed by `&`) for the robot
 * and the selected model. A model deleted since the list was read answers 404: the list is read
 * again (which says the model is gone) and the world asked once more without it. */
async function fetchWorld(query) {
  try {
    return await getJSON(`geometry/world?${query}${worldQuery()}`);
  } catch (error) {
    if (!(error instanceof ApiError) || error.kind !== "unknown_model") throw error;
    await loadModels();
    return getJSON(`geometry/world?${query}${worldQuery()}`);
  }
}

let worldWanted = false;
let worldLoading = false;

/** Fetch the world again (once at a time; a request meanwhile fetches once more after). */
async function refreshWorld() {
  if (!state.scene) return;
  worldWanted = true;
  if (worldLoading) return;
  worldLoading = true;
  try {
    while (worldWanted) {
      worldWanted = false;
      state.world = await fetchWorld("");
      await state.timeline.load();
      drawWorld();
    }
  } finally {
    worldLoading = false;
  }
}

function drawWorld() {
  const world = state.past?.world ?? state.world;
  if (!state.scene || !world) return;
  const robot = state.facts.get(ROBOT);
  if (robot) state.scene.colour([...robot.facts.keys()]);
  state.scene.show(world, state.model);
}

function showPanel() {
  const facts = state.past?.facts ?? state.facts;
  const shown = facts.get(state.model) ?? null;
  const robot = state.model === ROBOT ? null : facts.get(ROBOT) ?? null;
  panel.show(shown, robot);
}

/** Whether a revision says anything about the scene's entities or agents (a frame does; a
 * fact about something else leaves the world as it was). */
function touchesScene(message) {
  if (!state.scene) return false;
  const { entities, agents } = state.scene;
  for (const change of Object.values(message.changes)) {
    for (const list of [change.added, change.removed]) {
      for (const statement of list) {
        const subject = statement.slice(0, statement.indexOf(" "));
        if (entities.has(subject) || agents.has(subject)) return true;
      }
    }
  }
  return false;
}

/** Show the scene and the facts at a frame of the timeline (`null`: live again). */
async function showTime(frame) {
  status("loading");
  if (frame === null) {
    state.past = null;
  } else {
    const time = frame.applied_at;
    const facts = new Map();
    for (const model of new Set([state.model, ROBOT])) {
      if (!state.facts.has(model)) continue; // no such model now: none then either
      facts.set(model, new ModelFacts(await getJSON(`models/${model}/state?time=${time}`)));
    }
    const world = await fetchWorld(`time=${time}&`);
    if (state.timeline.picked !== frame) return; // another was picked meanwhile
    state.past = { frame, world, facts };
  }
  drawWorld();
  showPanel();
  status("ready");
}

async function loadFacts(models) {
  const known = await loadModels();
  for (const model of models) {
    if (!known.includes(model)) {
      state.facts.delete(model);
      continue;
    }
    try {
      state.facts.set(model, new ModelFacts(await getJSON(`models/${model}/state`)));
    } catch (error) {
      if (!(error instanceof ApiError) || error.kind !== "unknown_model") throw error;
      state.facts.delete(model);
    }
  }
  showPanel();
}

function watch() {
  state.stop?.();
  const models = [...new Set([state.model, ROBOT])];
  state.stop = follow(models, {
    async open() {
      connection("live", "live");
      clear("connection");
      activity.start(); // (once the token, if any, is known)
      await loadFacts(models);
      await refreshWorld();
      status("ready");
    },
    revision(message) {
      if (message.created_models.length) {
        if (message.created_models.includes(state.model)) {
          loadFacts([state.model]).then(drawWorld);
        } else {
          loadModels();
        }
      }
      let changed = false;
      for (const [model, change] of Object.entries(message.changes)) {
        changed = state.facts.get(model)?.apply(message.revision, change) || changed;
      }
      if (changed && !state.past) panel.changed();
      if (touchesScene(message)) refreshWorld();
    },
    lost(waitMs) {
      status("lost");
      connection("lost", "connection lost");
      say("connection", `Lost the connection to the server: reconnecting (next try in `
        + `${(waitMs / 1000).toFixed(1)} s)…`, "error");
    },
  });
}

select.addEventListener("change", () => {
  state.model = select.value;
  const url = new URL(window.location.href);
  url.searchParams.set("model", state.model);
  window.history.replaceState(null, "", url);
  clear("model");
  status("loading");
  if (state.timeline?.picked) state.timeline.live();
  watch(); // (its world has the new model's beliefs: drawn when it comes)
});

async function start() {
  status("loading");
  await loadScene();
  watch();
}

start().catch((error) => {
  status("failed");
  say("start", `The viewer could not start: ${error.message}`, "error");
  throw error;
});
