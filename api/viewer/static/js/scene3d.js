// The scene of the geometry worker in 3D: its entities and agents (body, eyes, field of view
// as a cone, gaze as a ray), and, in one model's view, its objects where that model believes
// them, with the paper's marks for a false belief and a lack of belief (markers.js).

import * as THREE from "three";
import { CSS2DObject } from "../vendor/three/CSS2DRenderer.js";
import * as colours from "./colours.js";
import { fieldOfView, gazeRay, place, shapeGeometry } from "./shapes.js";
import { BeliefMarks } from "./markers.js";

const FOV_LENGTH_M = 0.3;
const FOV_OPACITY = 0.05;
const SELECTED_FOV_OPACITY = 0.12;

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

export class Scene3D {
  constructor(stage, scene) {
    this.stage = stage;
    this.description = scene;
    this.entities = new Map();
    this.agents = new Map();
    this.root = new THREE.Group();
    stage.scene.add(this.root);
    for (const entity of scene.entities) this.addEntity(entity);
    for (const agent of scene.agents) this.addAgent(agent);
    for (const area of scene.areas) this.addArea(area);
    this.marks = new BeliefMarks(this.root);
  }

  addEntity(entity) {
    const fallback = entity.movable ? colours.MOVABLE
      : entity.cls === "Table" ? colours.TABLE : colours.FURNITURE;
    const material = new THREE.MeshStandardMaterial({ color: fallback, roughness: 0.8 });
    const mesh = new THREE.Mesh(shapeGeometry(entity.shape), material);
    mesh.name = `entity:${entity.id}`;
    mesh.userData = { id: entity.id, fallback };
    mesh.visible = false;
    const edges = new THREE.LineSegments(
      new THREE.EdgesGeometry(mesh.geometry),
      new THREE.LineBasicMaterial({ color: 0x555555 }),
    );
    mesh.add(edges);
    const height = entity.shape.box ? entity.shape.box[2] : 0.2;
    mesh.add(label(entity.id, height / 2 + 0.05, "entity"));
    this.root.add(mesh);
    this.entities.set(entity.id, mesh);
  }

  addAgent(agent) {
    const group = new THREE.Group();
    group.name = `agent:${agent.id}`;
    const colour = agent.model === "myself" ? colours.ROBOT : colours.HUMAN;
    const body = new THREE.Mesh(
      shapeGeometry(agent.shape),
      new THREE.MeshStandardMaterial({
        color: colour, transparent: true, opacity: 0.3, depthWrite: false,
      }),
    );
    const head = new THREE.Group();
    const eyes = new THREE.Mesh(
      new THREE.SphereGeometry(0.08, 16, 12),
      new THREE.MeshStandardMaterial({ color: colour }),
    );
    const cone = new THREE.Mesh(
      fieldOfView(agent.fov_deg, agent.vertical_fov_deg, FOV_LENGTH_M),
      new THREE.MeshBasicMaterial({
        color: 0xf2b13d, transparent: true, opacity: FOV_OPACITY, side: THREE.DoubleSide,
        depthWrite: false,
      }),
    );
    cone.name = `fov:${agent.id}`;
    const gaze = new THREE.Line(gazeRay(GAZE_LENGTH_M), new THREE.LineBasicMaterial({ color: 0xd9453b }));
    gaze.name = `gaze:${agent.id}`;
    head.add(eyes, cone, gaze, label(agent.id, 0.18, "agent"));
    group.add(body, head);
    group.userData = { body, head, cone, spec: agent };
    group.visible = false;
    this.root.add(group);
    this.agents.set(agent.id, group);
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
    for (const [id, mesh] of this.entities) {
      mesh.material.color = colours.colourOf(id, robotFacts, mesh.userData.fallback);
    }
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
      const selected = group.userData.spec.model === model;
      group.userData.cone.material.opacity = selected ? SELECTED_FOV_OPACITY : FOV_OPACITY;
    }
    this.marks.show(robotView ? {} : beliefs, world.objects, this.entities);
  }
}
