// The timeline: a slider over the frames the server keeps (`GET /geometry/timeline`); a frame
// picked shows the scene and the facts as they were then (`/geometry/world?time=`,
// `/models/{model}/state?time=`), "live" returns to now.

import { getJSON } from "./api.js";

export class Timeline {
  /** `onPick(frame | null)`: a frame picked (`{frames, applied_at, time}`), or live again. */
  constructor(onPick) {
    this.slider = document.getElementById("time");
    this.button = document.getElementById("live");
    this.label = document.getElementById("time-label");
    this.frames = [];
    this.picked = null;
    this.onPick = onPick;
    this.slider.addEventListener("input", () => this.pick(Number(this.slider.value)));
    this.button.addEventListener("click", () => this.live());
  }

  /** Fetch the frames kept again (the slider follows the last one while live). */
  async load() {
    this.frames = (await getJSON("geometry/timeline")).frames;
    this.slider.max = String(Math.max(this.frames.length - 1, 0));
    if (this.picked === null) this.slider.value = this.slider.max;
  }

  pick(index) {
    const frame = this.frames[index];
    if (!frame) return;
    this.picked = frame;
    this.button.disabled = false;
    document.body.dataset.timeMode = "past";
    this.label.textContent = `frame ${frame.frames} of ${this.frames.at(-1).frames}`
      + ` (t = ${frame.time.toFixed(1)} s), as it was`;
    this.onPick(frame);
  }

  live() {
    this.picked = null;
    this.button.disabled = true;
    document.body.dataset.timeMode = "live";
    this.slider.value = this.slider.max;
    this.label.textContent = "live";
    this.onPick(null);
  }
}
