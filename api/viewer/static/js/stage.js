// The three.js stage: renderer (and one for the text labels), camera (z up) with orbit
// controls, lights, the floor grid, and drawing on demand: a frame is drawn at the next
// animation frame after something changed (`request()`: the scene, the camera, the size),
// never while nothing did. `frames` counts the frames drawn (the bench reads it). With a
// software WebGL (SwiftShader, llvmpipe), whose cost is per pixel, a view that keeps changing
// (a change asked for within MOVING_MS of the last frame drawn, however long frames take) is
// drawn at half the resolution, and drawn again at the full one once it stands still for
// MOVING_MS.

import * as THREE from "three";
import { CSS2DRenderer } from "../vendor/three/CSS2DRenderer.js";
import { OrbitControls } from "../vendor/three/OrbitControls.js";

const MOVING_MS = 250;
const MOVING_PIXEL_RATIO = 0.5;

/** The WebGL implementation's name (`UNMASKED_RENDERER_WEBGL` where the browser tells it). */
function rendererName(renderer) {
  const gl = renderer.getContext();
  const info = gl.getExtension("WEBGL_debug_renderer_info");
  return String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
}

export class Stage {
  constructor(container) {
    this.container = container;
    // no multisampling: in software WebGL (headless, no GPU) it costs most of a frame
    this.renderer = new THREE.WebGLRenderer({ antialias: false });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.rendererName = rendererName(this.renderer);
    this.software = /swiftshader|llvmpipe|software/i.test(this.rendererName);
    this.lastDrawn = -Infinity; // when the last frame was drawn
    this.changedAt = -Infinity; // when the first change since then was asked for
    this.settling = false; // the next frame is the still one, at full resolution
    this.settle = null;
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    this.labels.domElement.className = "labels";
    container.appendChild(this.labels.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f4);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 100);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(0.5, -2.3, 3.9);
    this.controls = new OrbitControls(this.camera, this.labels.domElement);
    this.controls.target.set(0.15, 0.15, 0.6);
    this.controls.update();
    this.controls.addEventListener("change", () => this.request());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(6, 24, 0xb8bec6, 0xd5d9de);
    grid.rotateX(Math.PI / 2); // the floor is z = 0
    this.scene.add(grid);
    this.frames = 0;
    this.pending = false;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const { clientWidth: width, clientHeight: height } = this.container;
    if (!width || !height) return;
    this.renderer.setSize(width, height);
    this.labels.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.request(); // a resized canvas is blank until drawn again
  }

  /** Draw a frame at the next animation frame (many requests before it draw once). */
  request() {
    if (this.pending) return;
    this.pending = true;
    this.changedAt = performance.now();
    window.requestAnimationFrame(() => {
      this.pending = false;
      this.draw();
    });
  }

  draw() {
    const moving = this.software && !this.settling && this.changedAt - this.lastDrawn < MOVING_MS;
    this.settling = false;
    const ratio = window.devicePixelRatio * (moving ? MOVING_PIXEL_RATIO : 1);
    if (this.renderer.getPixelRatio() !== ratio) this.renderer.setPixelRatio(ratio);
    if (moving) {
      window.clearTimeout(this.settle);
      this.settle = window.setTimeout(() => {
        if (this.pending) return; // still changing: that frame moves on, and waits again
        this.settling = true;
        this.request();
      }, MOVING_MS);
    }
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
    this.frames += 1;
    this.lastDrawn = performance.now();
  }
}
