// The scene of the geometry worker in 3D: its entities and agents (body, eyes, field of view
// as a cone, gaze as a ray), and, in one model's view, its objects where that model believes
// them, with the paper's marks for a false belief and a lack of belief (markers.js). Surfaces
// are diffuse, lit per vertex (shading.js): in software WebGL the cost goes with the pixels.

import * as THREE from "three";
import { CSS2DObject } from "../vendor/three/CSS2DRenderer.js";
import * as colours from "./colours.js";
import { fieldOfView, fieldOfViewOutline, gazeRay, place, shapeGeometry } from "./shapes.js";
import { BeliefMarks } from "./markers.js";
import { Baked, bake } from "./merge.js";
import { litMaterial } from "./shading.js";

const FOV_LENGTH_M = 0.3;
const SELECTED_FOV_OPACITY = 0.12;
const FOV_COLOUR = new THREE.Color(0xf2b13d);
const GAZE_COLOUR = new THREE.Color(0xd9453b);

/** A text label above `object`, `height` metres over its centre. */
function label(text, height, kind) {
  const div = document.createElement("div");
  div.className = `label ${kind}`;
  div.textContent = text;
  const object = new CSS2DObject(div);
  object.position.set(0, 0, height);
  return object;
}
const GAZE_LENGTH_M = 2.0;
// beyond this many movable objects their labels are left out (they would cover one another,
// and each costs the page a moved element a frame): the furniture and the agents keep theirs
const LABELLED_MOVABLE_MAX = 40;

/**
 * The entities of one shape drawn together, in two draw calls whatever their number: their
 * surfaces baked into one geometry where they stand, each in its colour, and their edges; both
 * indexed, each vertex transformed once (a software WebGL's cost goes with the vertices and
 * the primitives as much as with the pixels).
 * (Not an instanced mesh: a software WebGL sets up each instance as a draw of its own.)
 */
class Batch {
  constructor(geometry, parent) {
    this.geometry = geometry;
    this.parent = parent;
    this.slots = [];
    this.capacity = 0;
    this.mesh = null;
    this.edges = null;
    // indexed, as the shape is (a box's corners shared by its faces' triangles: fewer vertices
    // to transform and light)
    this.surface = geometry;
    // the edges indexed, each corner once (a box's 8, not its 12 edges' 24 ends)
    [this.outline, this.outlineIndex] = corners(new THREE.EdgesGeometry(geometry));
  }

  /** Make the meshes, once every entity of the batch is known. */
  build() {
    const vertices = this.surface.getAttribute("position").count * this.capacity;
    const surfaces = new THREE.BufferGeometry();
    for (const name of ["position", "normal", "color"]) {
      surfaces.setAttribute(name, new THREE.BufferAttribute(new Float32Array(vertices * 3), 3));
    }
    const index = this.surface.index;
    if (index) {
      const stride = this.surface.getAttribute("position").count;
      surfaces.setIndex(new THREE.BufferAttribute(repeated(index.array, stride, this.capacity), 1));
    }
    surfaces.setDrawRange(0, 0);
    this.mesh = new THREE.Mesh(surfaces, litMaterial({ vertexColors: true }));
    this.mesh.frustumCulled = false; // (its bounds would be those of its first state)
    const points = new Float32Array(this.outline.count * 3 * this.capacity);
    const edges = new THREE.BufferGeometry();
    edges.setAttribute("position", new THREE.BufferAttribute(points, 3));
    edges.setIndex(new THREE.BufferAttribute(repeated(this.outlineIndex, this.outline.count, this.capacity), 1));
    edges.setDrawRange(0, 0);
    this.edges = new THREE.LineSegments(edges, new THREE.LineBasicMaterial({ color: 0x555555 }));
    this.edges.frustumCulled = false;
    this.parent.add(this.mesh, this.edges);
  }

  /** Draw the shown entities where they stand now, in their colours. */
  update() {
    const point = new THREE.Vector3();
    const normalMatrix = new THREE.Matrix3();
    const shape = this.surface.getAttribute("position");
    const shapeNormals = this.surface.getAttribute("normal");
    const surfaces = this.mesh.geometry;
    const positions = surfaces.getAttribute("position");
    const normals = surfaces.getAttribute("normal");
    const colours = surfaces.getAttribute("color");
    const points = this.edges.geometry.getAttribute("position");
    let shown = 0;
    for (const slot of this.slots) {
      if (!slot.visible) continue;
      slot.updateMatrix();
      normalMatrix.getNormalMatrix(slot.matrix);
      const { colour } = slot.userData;
      const first = shown * shape.count;
      for (let i = 0; i < shape.count; i += 1) {
        point.fromBufferAttribute(shape, i).applyMatrix4(slot.matrix);
        positions.setXYZ(first + i, point.x, point.y, point.z);
        point.fromBufferAttribute(shapeNormals, i).applyMatrix3(normalMatrix).normalize();
        normals.setXYZ(first + i, point.x, point.y, point.z);
        colours.setXYZ(first + i, colour.r, colour.g, colour.b);
      }
      const offset = shown * this.outline.count;
      for (let i = 0; i < this.outline.count; i += 1) {
        point.fromBufferAttribute(this.outline, i).applyMatrix4(slot.matrix);
        points.setXYZ(offset + i, point.x, point.y, point.z);
      }
      shown += 1;
    }
    for (const attribute of [positions, normals, colours, points]) attribute.needsUpdate = true;
    const index = this.surface.index;
    surfaces.setDrawRange(0, shown * (index ? index.count : shape.count));
    this.edges.geometry.setDrawRange(0, shown * this.outlineIndex.length);
  }
}

/** `index` (of a geometry of `stride` vertices) for `copies` copies of it, one after another. */
function repeated(index, stride, copies) {
  const all = new Uint32Array(index.length * copies);
  for (let k = 0; k < copies; k += 1) {
    for (let i = 0; i < index.length; i += 1) all[k * index.length + i] = k * stride + index[i];
  }
  return all;
}

/** A non-indexed geometry's points, each once, and the index drawing it with them. */
function corners(geometry) {
  const position = geometry.getAttribute("position");
  const seen = new Map();
  const points = [];
  const index = [];
  for (let i = 0; i < position.count; i += 1) {
    const key = `${position.getX(i)},${position.getY(i)},${position.getZ(i)}`;
    if (!seen.has(key)) {
      seen.set(key, points.length / 3);
      points.push(position.getX(i), position.getY(i), position.getZ(i));
    }
    index.push(seen.get(key));
  }
  return [new THREE.Float32BufferAttribute(points, 3), index];
}

export class Scene3D {
  constructor(stage, scene) {
    this.stage = stage;
    this.description = scene;
    this.entities = new Map();
    this.agents = new Map();
    this.root = new THREE.Group();
    stage.scene.add(this.root);
    this.batches = new Map(); // shape key -> Batch
    const movable = scene.entities.filter((entity) => entity.movable).length;
    this.labelMovable = movable <= LABELLED_MOVABLE_MAX;
    for (const entity of scene.entities) this.addEntity(entity);
    for (const batch of this.batches.values()) batch.build();
    // (80 faces, round at the size they are seen at: a software WebGL sets up each face)
    this.eyes = new THREE.IcosahedronGeometry(0.08, 1);
    this.gaze = gazeRay(GAZE_LENGTH_M);
    for (const agent of scene.agents) this.addAgent(agent);
    this.drawn = this.agentDrawables();
    for (const area of scene.areas) this.addArea(area);
    this.marks = new BeliefMarks(this.root);
  }

  addEntity(entity) {
    const fallback = entity.movable ? colours.MOVABLE
      : entity.cls === "Table" ? colours.TABLE : colours.FURNITURE;
    // the entity itself draws nothing: it holds the pose and the label; its batch draws it
    const slot = new THREE.Object3D();
    slot.name = `entity:${entity.id}`;
    slot.visible = false;
    const batch = this.batchOf(entity);
    slot.userData = {
      id: entity.id, fallback, colour: new THREE.Color(fallback), batch,
      geometry: batch.geometry,
    };
    batch.slots.push(slot);
    const height = entity.shape.box ? entity.shape.box[2] : 0.2;
    if (!entity.movable || this.labelMovable) {
      slot.add(label(entity.id, height / 2 + 0.05, "entity"));
    }
    this.root.add(slot);
    this.entities.set(entity.id, slot);
  }

  /** The batch drawing the entities of `entity`'s shape (a box's size; a mesh is its own). */
  batchOf(entity) {
    const key = entity.shape.box ? `box:${entity.shape.box.join(",")}` : `mesh:${entity.id}`;
    let batch = this.batches.get(key);
    if (!batch) {
      batch = new Batch(shapeGeometry(entity.shape), this.root);
      this.batches.set(key, batch);
    }
    batch.capacity += 1;
    return batch;
  }

  addAgent(agent) {
    // the agent's parts draw nothing themselves: they hold where each part stands, and the
    // agents' parts are baked together when shown (drawAgents)
    const group = new THREE.Group();
    group.name = `agent:${agent.id}`;
    const part = (geometry, name) => {
      const object = new THREE.Mesh(geometry);
      object.visible = false;
      object.name = name;
      return object;
    };
    const body = part(shapeGeometry(agent.shape), `body:${agent.id}`);
    const head = new THREE.Group();
    const eyes = part(this.eyes, `eyes:${agent.id}`);
    const cone = part(
      fieldOfView(agent.fov_deg, agent.vertical_fov_deg, FOV_LENGTH_M), `fov:${agent.id}`,
    );
    const outline = new THREE.LineSegments(
      fieldOfViewOutline(agent.fov_deg, agent.vertical_fov_deg, FOV_LENGTH_M),
    );
    outline.visible = false;
    outline.name = `fov-outline:${agent.id}`;
    const gaze = part(this.gaze, `gaze:${agent.id}`);
    head.add(eyes, cone, outline, gaze, label(agent.id, 0.18, "agent"));
    group.add(body, head);
    const colour = new THREE.Color(agent.model === "myself" ? colours.ROBOT : colours.HUMAN);
    group.userData = { body, head, eyes, cone, outline, gaze, colour, spec: agent };
    group.visible = false;
    this.root.add(group);
    this.agents.set(agent.id, group);
  }

  /**
   * The drawables of every agent's parts, each one draw call (baked in drawAgents): the
   * selected model's field of view is a translucent cone, the others' its outline, drawn with
   * the gazes (a translucent surface costs a software WebGL each pixel it covers, blended).
   */
  agentDrawables() {
    const surface = (material) => new Baked(new THREE.Mesh(new THREE.BufferGeometry(), material), this.root);
    // both faces in one pass (three.js draws a translucent double-sided surface twice, back
    // faces first: for a faint cone the order shows not, the second pass's cost would)
    const translucent = (opacity) => new THREE.MeshBasicMaterial({
      vertexColors: true, transparent: true, opacity, side: THREE.DoubleSide, depthWrite: false,
      forceSinglePass: true,
    });
    return {
      bodies: surface(litMaterial({ vertexColors: true, opacity: 0.3 })),
      eyes: surface(litMaterial({ vertexColors: true })),
      selectedCones: surface(translucent(SELECTED_FOV_OPACITY)),
      lines: new Baked(new THREE.LineSegments(
        new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ vertexColors: true }),
      ), this.root),
    };
  }

  /** Bake the parts of the agents shown, `model`'s field of view the more opaque. */
  drawAgents(model) {
    const shown = [...this.agents.values()].filter((group) => group.visible);
    const parts = (name, filter = () => true) => shown.filter(filter)
      .map((group) => [group.userData[name], name === "cone" || name === "outline" ? FOV_COLOUR
        : name === "gaze" ? GAZE_COLOUR : group.userData.colour]);
    // a chain's (PATRICK~BOB) is its last agent's: whose beliefs it holds, as the robot has it
    const selected = (group) => group.userData.spec.model === model.split("~").at(-1);
    this.drawn.bodies.update(bake(parts("body")));
    this.drawn.eyes.update(bake(parts("eyes")));
    this.drawn.selectedCones.update(bake(parts("cone", selected)));
    const outlines = parts("outline", (group) => !selected(group));
    this.drawn.lines.update(bake([...outlines, ...parts("gaze")], true));
  }

  addArea(area) {
    const size = area.max_corner.map((hi, i) => hi - area.min_corner[i]);
    const centre = area.max_corner.map((hi, i) => (hi + area.min_corner[i]) / 2);
    const outline = new THREE.LineSegments(
      new THREE.EdgesGeometry(new THREE.BoxGeometry(...size)),
      new THREE.LineBasicMaterial({ color: 0x3f6fd8 }),
    );
    outline.position.set(...centre);
    outline.name = `area:${area.id}`;
    this.root.add(outline);
  }

  /** Colour the entities by the robot's `hasColor` facts (statements). */
  colour(robotFacts) {
    for (const [id, slot] of this.entities) {
      slot.userData.colour = colours.colourOf(id, robotFacts, slot.userData.fallback);
    }
    for (const batch of this.batches.values()) batch.update();
    this.stage.request();
  }

  /**
   * Show `world` (`GET /geometry/world`) in the view of `model`: the robot's (`myself`) as
   * perceived; another's with each movable object where that model believes it.
   */
  show(world, model) {
    const beliefs = world.beliefs[model] ?? {};
    const robotView = model === "myself";
    for (const [id, mesh] of this.entities) {
      const belief = beliefs[id];
      const real = world.objects[id];
      let pose = real;
      if (belief && !robotView) {
        pose = belief.position ? { position: belief.position, orientation: belief.orientation } : null;
      }
      mesh.visible = Boolean(pose);
      if (pose) place(mesh, pose);
    }
    for (const [id, group] of this.agents) {
      const state = world.agents[id];
      group.visible = Boolean(state?.present);
      if (!state) continue;
      place(group.userData.body, state.body);
      place(group.userData.head, state.head);
    }
    this.drawAgents(model);
    for (const batch of this.batches.values()) batch.update();
    this.marks.show(robotView ? {} : beliefs, world.objects, this.entities);
    this.stage.request();
  }
}
