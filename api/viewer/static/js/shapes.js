// The scene's shapes as three.js geometry: boxes, meshes (vertices and faces), and the field
// of view of an agent as a cone from its eyes along its gaze (+x of the head's frame).

import * as THREE from "three";

// a field of view's cone, around (a faint surface: its outline shows no facets at that count)
const CONE_SEGMENTS = 16;

/** The geometry of a shape of `GET /geometry/scene` (`{box: [x, y, z]}` or `{mesh}`). */
export function shapeGeometry(shape) {
  if (shape.box) return new THREE.BoxGeometry(...shape.box);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute(
    "position",
    new THREE.Float32BufferAttribute(shape.mesh.vertices.flat(), 3),
  );
  geometry.setIndex(shape.mesh.faces.flat());
  geometry.computeVertexNormals();
  return geometry;
}

/**
 * A cone of `length` metres with its apex at the origin opening along +x, as wide as the
 * horizontal and vertical fields of view (full angles, degrees).
 */
export function fieldOfView(fovDeg, verticalFovDeg, length) {
  const geometry = new THREE.ConeGeometry(1, length, CONE_SEGMENTS, 1, true);
  geometry.translate(0, -length / 2, 0); // the apex at the origin, the base at y = -length
  geometry.rotateZ(Math.PI / 2); // the base at x = +length
  const half = (deg) => Math.tan(THREE.MathUtils.degToRad(Math.min(deg, 170) / 2));
  geometry.scale(1, length * half(fovDeg), length * half(verticalFovDeg));
  return geometry;
}

/**
 * The outline of `fieldOfView`'s cone, as line segments: its rim, and lines from its apex to
 * the rim (how an agent's field of view is drawn when it is not the selected model's).
 */
export function fieldOfViewOutline(fovDeg, verticalFovDeg, length, rim = 16, spokes = 8) {
  const half = (deg) => Math.tan(THREE.MathUtils.degToRad(Math.min(deg, 170) / 2));
  const width = length * half(fovDeg);
  const height = length * half(verticalFovDeg);
  const at = (k) => {
    const angle = (2 * Math.PI * k) / rim;
    return new THREE.Vector3(length, width * Math.cos(angle), height * Math.sin(angle));
  };
  const points = [];
  for (let k = 0; k < rim; k += 1) points.push(at(k), at(k + 1));
  const apex = new THREE.Vector3(0, 0, 0);
  for (let k = 0; k < spokes; k += 1) points.push(apex, at((k * rim) / spokes));
  return new THREE.BufferGeometry().setFromPoints(points);
}

/** A line from the origin along +x, `length` metres (the gaze). */
export function gazeRay(length) {
  return new THREE.BufferGeometry().setFromPoints([
    new THREE.Vector3(0, 0, 0),
    new THREE.Vector3(length, 0, 0),
  ]);
}

/** Place `object` at a pose of the API (`{position, orientation: [x, y, z, w]}`). */
export function place(object, pose) {
  object.position.set(...pose.position);
  object.quaternion.set(...pose.orientation);
}
