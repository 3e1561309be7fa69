// The paper's marks in an agent's view: a false belief as an opaque sphere where the agent
// believes the object is, with a line to where it really is; a lack of belief as a
// translucent sphere where the agent last believed it was. The object's real place is drawn
// as a wire box. The marks are drawn over the rest (a believed place is often hidden: that is
// why it is believed). Each mark is also listed in the page (`#beliefs`).

import * as THREE from "three";
import { FALSE_BELIEF, NO_BELIEF } from "./colours.js";

const SPHERE_RADIUS_M = 0.11;

function describe(point) {
  return `(${point.map((v) => v.toFixed(2)).join(", ")})`;
}

export class BeliefMarks {
  constructor(parent) {
    this.group = new THREE.Group();
    this.group.name = "beliefs";
    parent.add(this.group);
    this.sphere = new THREE.SphereGeometry(SPHERE_RADIUS_M, 24, 16);
    this.list = document.getElementById("beliefs");
  }

  clear() {
    for (const child of [...this.group.children]) {
      this.group.remove(child);
      child.traverse((part) => {
        if (part.geometry !== this.sphere) part.geometry.dispose();
        part.material.dispose();
      });
    }
  }

  /** Mark `beliefs` (object -> belief of `GET /geometry/world`); `real`: the robot's poses. */
  show(beliefs, real, entities) {
    this.clear();
    const items = [];
    for (const [id, belief] of Object.entries(beliefs).sort()) {
      const actual = real[id]?.position ?? null;
      if (belief.kind === "distinct") {
        this.mark(id, "distinct", belief.position, 1.0, FALSE_BELIEF);
        if (actual) this.line(id, belief.position, actual);
        items.push([id, "distinct", `${id}: false belief, believed at ${describe(belief.position)}`
          + (actual ? `, really at ${describe(actual)}` : "")]);
      } else if (belief.kind === "unknown" && belief.last_position) {
        this.mark(id, "unknown", belief.last_position, 0.45, NO_BELIEF);
        items.push([id, "unknown", `${id}: does not know where it is`
          + ` (last believed at ${describe(belief.last_position)})`]);
      } else {
        continue;
      }
      if (actual && entities.has(id)) this.ghost(id, entities.get(id), real[id]);
    }
    this.list.replaceChildren(...items.map(([id, kind, text]) => {
      const li = document.createElement("li");
      li.dataset.object = id;
      li.dataset.kind = kind;
      li.textContent = text;
      return li;
    }));
  }

  mark(id, kind, position, opacity, colour) {
    const material = new THREE.MeshLambertMaterial({
      color: colour, transparent: opacity < 1, opacity, depthWrite: opacity >= 1,
      depthTest: false,
    });
    const sphere = new THREE.Mesh(this.sphere, material);
    sphere.renderOrder = 10;
    sphere.position.set(...position);
    sphere.name = `belief:${id}`;
    sphere.userData = { object: id, kind };
    if (opacity < 1) { // a wire over the translucent sphere, to see it through the rest
      sphere.add(new THREE.Mesh(this.sphere, new THREE.MeshBasicMaterial({
        color: colour, wireframe: true, transparent: true, opacity: 0.5, depthTest: false,
      })));
    }
    this.group.add(sphere);
  }

  line(id, from, to) {
    const geometry = new THREE.BufferGeometry().setFromPoints([
      new THREE.Vector3(...from), new THREE.Vector3(...to),
    ]);
    const line = new THREE.Line(
      geometry, new THREE.LineBasicMaterial({ color: FALSE_BELIEF, depthTest: false }),
    );
    line.renderOrder = 10;
    line.name = `belief-line:${id}`;
    this.group.add(line);
  }

  ghost(id, entity, pose) {
    const wire = new THREE.LineSegments(
      new THREE.EdgesGeometry(entity.userData.geometry),
      new THREE.LineBasicMaterial({ color: 0x333333, transparent: true, opacity: 0.6 }),
    );
    wire.position.set(...pose.position);
    wire.quaternion.set(...pose.orientation);
    wire.name = `real:${id}`;
    this.group.add(wire);
  }
}
