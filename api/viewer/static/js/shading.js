// The scene's lighting, and the material that draws lit surfaces: diffuse, lit per vertex.
// The lights are fixed (a sky over a grey ground, and a sun), so a vertex's colour is computed
// once in the vertex shader and the fragment shader only writes it: in a software WebGL
// (SwiftShader, llvmpipe), whose cost goes with the pixels, that is the cheapest a lit surface
// gets. Boxes are flat, so their faces are shaded as per pixel; curved meshes (bodies, heads)
// smoothly between their vertices. Colours are mixed in linear light and written as sRGB.

import * as THREE from "three";

/** Light from above (+z), light from below, and the sun's light and direction. */
const SKY = new THREE.Color(0.5, 0.5, 0.5);
const GROUND = new THREE.Color(0.2, 0.2, 0.2);
const SUN = new THREE.Color(0.62, 0.62, 0.62);
const SUN_DIRECTION = new THREE.Vector3(2, -3, 5).normalize();

const VERTEX = /* glsl */ `
uniform vec3 diffuse;
uniform vec3 sky;
uniform vec3 ground;
uniform vec3 sun;
uniform vec3 sunDirection;
varying vec3 vShade;
void main() {
  vec3 albedo = diffuse;
  #ifdef USE_COLOR
    albedo *= color;
  #endif
  mat4 placed = modelMatrix;
  #ifdef USE_INSTANCING
    placed = modelMatrix * instanceMatrix;
  #endif
  #ifdef USE_INSTANCING_COLOR
    albedo *= instanceColor;
  #endif
  vec3 n = normalize(mat3(placed) * normal);
  vec3 light = mix(ground, sky, 0.5 * n.z + 0.5) + sun * max(dot(n, sunDirection), 0.0);
  vShade = sqrt(albedo * light); // linear to (nearly) sRGB
  gl_Position = projectionMatrix * viewMatrix * placed * vec4(position, 1.0);
}`;

const FRAGMENT = /* glsl */ `
uniform float alpha;
varying vec3 vShade;
void main() {
  gl_FragColor = vec4(vShade, alpha);
}`;

/**
 * A lit diffuse material: `colour` (times the vertices' or instances' colours, if any),
 * `opacity` below 1 for a translucent one (which then writes no depth).
 */
export function litMaterial({ colour = 0xffffff, opacity = 1, vertexColors = false } = {}) {
  const translucent = opacity < 1;
  return new THREE.ShaderMaterial({
    uniforms: {
      diffuse: { value: new THREE.Color(colour) },
      sky: { value: SKY },
      ground: { value: GROUND },
      sun: { value: SUN },
      sunDirection: { value: SUN_DIRECTION },
      alpha: { value: opacity },
    },
    vertexShader: VERTEX,
    fragmentShader: FRAGMENT,
    vertexColors,
    transparent: translucent,
    opacity,
    depthWrite: !translucent,
  });
}
