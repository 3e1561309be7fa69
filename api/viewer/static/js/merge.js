// Many small parts drawn as one: the parts' geometries, placed where the parts stand and
// coloured each its own, baked into one geometry (one draw call however many parts).
// Lines: a `THREE.Line` part is a strip, a `THREE.LineSegments` part its segments.

import * as THREE from "three";

/**
 * One geometry of `parts` (`[object, colour]`: an object with a geometry, placed by its world
 * matrix), with a colour per vertex. Lines stay segments (`THREE.Line` parts become pairs).
 * Surfaces whose geometries all have an index keep one (their vertices shared, as in the
 * parts: fewer vertices to transform).
 */
export function bake(parts, lines = false) {
  const indexed = !lines && parts.every(([object]) => object.geometry.index);
  const positions = [];
  const normals = [];
  const colours = [];
  const indices = [];
  const point = new THREE.Vector3();
  const normal = new THREE.Vector3();
  const normalMatrix = new THREE.Matrix3();
  for (const [object, colour] of parts) {
    object.updateWorldMatrix(true, false);
    normalMatrix.getNormalMatrix(object.matrixWorld);
    const geometry = object.geometry.index && !indexed
      ? object.geometry.toNonIndexed() : object.geometry;
    const position = geometry.getAttribute("position");
    const normalAttribute = geometry.getAttribute("normal");
    if (indexed) {
      const base = positions.length / 3;
      const index = geometry.index;
      for (let i = 0; i < index.count; i += 1) indices.push(base + index.getX(i));
    }
    const strip = lines && !object.isLineSegments;
    const order = strip ? segments(position.count) : [...Array(position.count).keys()];
    for (const i of order) {
      point.fromBufferAttribute(position, i).applyMatrix4(object.matrixWorld);
      positions.push(point.x, point.y, point.z);
      colours.push(colour.r, colour.g, colour.b);
      if (normalAttribute) {
        normal.fromBufferAttribute(normalAttribute, i).applyMatrix3(normalMatrix).normalize();
        normals.push(normal.x, normal.y, normal.z);
      }
    }
    if (geometry !== object.geometry) geometry.dispose();
  }
  const baked = new THREE.BufferGeometry();
  baked.setAttribute("position", new THREE.Float32BufferAttribute(positions, 3));
  baked.setAttribute("color", new THREE.Float32BufferAttribute(colours, 3));
  if (normals.length === positions.length) {
    baked.setAttribute("normal", new THREE.Float32BufferAttribute(normals, 3));
  }
  if (indexed) baked.setIndex(indices);
  return baked;
}

/** The vertex order drawing a line strip of `count` points as segments. */
function segments(count) {
  const order = [];
  for (let i = 0; i + 1 < count; i += 1) order.push(i, i + 1);
  return order;
}

/** A drawable holding baked geometry, replaced by `update(geometry)` (the old one freed). */
export class Baked {
  constructor(object, parent) {
    this.object = object;
    object.frustumCulled = false;
    parent.add(object);
  }

  update(geometry) {
    this.object.geometry.dispose();
    this.object.geometry = geometry;
  }
}
