// The three.js stage: renderer (and one for the text labels), camera (z up) with orbit
// controls, lights, the floor grid, and the render loop, which counts the frames it draws (`frames`: the bench reads it).

import * as THREE from "three";
import { CSS2DRenderer } from "../vendor/three/CSS2DRenderer.js";
import { OrbitControls } from "../vendor/three/OrbitControls.js";

export class Stage {
  constructor(container) {
    this.container = container;
    // no multisampling: in software WebGL (headless, no GPU) it costs most of a frame
    this.renderer = new THREE.WebGLRenderer({ antialias: false });
    this.renderer.setPixelRatio(window.devicePixelRatio);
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
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(6, 24, 0xb8bec6, 0xd5d9de);
    grid.rotateX(Math.PI / 2); // the floor is z = 0
    this.scene.add(grid);
    this.frames = 0;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    this.renderer.setAnimationLoop(() => this.draw());
  }

  resize() {
    const { clientWidth: width, clientHeight: height } = this.container;
    if (!width || !height) return;
    this.renderer.setSize(width, height);
    this.labels.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.draw(); // a resized canvas is blank until drawn again
  }

  draw() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
    this.frames += 1;
  }
}
