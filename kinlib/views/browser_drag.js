// browser_drag.js: the browser side of kinlib.views.browser_drag.BrowserDrag (read its
// docstring first). Plain maths on three.js's objects, no THREE import: the objects are
// pythreejs's (each widget model's `.obj`), reached through the widget references.
//
// Mouse: pointerdown/move/up listeners on `window` in the capture phase, so they run
// before the orbit controls' (which listen on the canvas); a press on a target is
// taken (stopImmediatePropagation + preventDefault: no mousedown reaches the orbit
// controls or pythreejs's Pickers), other presses pass through untouched.

const PREFIX = "IPY_MODEL_";

async function modelOf(model, ref) {
  if (!ref) return null;
  const id = String(ref).startsWith(PREFIX) ? String(ref).slice(PREFIX.length) : String(ref);
  const found = await model.widget_manager.get_model(id);
  if (found.initPromise) await found.initPromise;
  return found;
}

// 4x4 matrices as three.js keeps them: 16 numbers, column by column.
function multiply(a, b) {
  const c = new Array(16);
  for (let col = 0; col < 4; col++)
    for (let row = 0; row < 4; row++) {
      let sum = 0;
      for (let k = 0; k < 4; k++) sum += a[k * 4 + row] * b[col * 4 + k];
      c[col * 4 + row] = sum;
    }
  return c;
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.sqrt(dot(a, a));
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];

// kinlib.views.geometry.link_matrix: the unit cylinder along y onto the segment start-end.
function linkMatrix(start, end) {
  const axis = sub(end, start);
  const length = norm(axis);
  const direction = length > 0 ? scale(axis, 1 / length) : [0, 1, 0];
  const helper = Math.abs(direction[0]) < 0.9 ? [1, 0, 0] : [0, 0, 1];
  let x = cross(direction, helper);
  x = scale(x, 1 / norm(x));
  const z = cross(x, direction);
  const mid = scale([start[0] + end[0], start[1] + end[1], start[2] + end[2]], 0.5);
  return [...x, 0, ...axis, 0, ...z, 0, ...mid, 1];
}

class Drag {
  constructor(model) {
    this.model = model;
    this.targets = model.get("targets").map((p) => p.slice());
    this.held = -1;
    this.redraws = 0;
    this.poses = 0;
    this.sends = 0;
    this.moves = 0;                          // mouse moves taken while a target was held
    this.presses = 0;                        // presses that grabbed a target
    this.fromKernel = 0;                     // targets changed by the kernel (sliders, Reset)
    this.unknownCanvas = 0;                  // presses on a canvas not (yet) known as ours
    this.lastPose = null;
    this.effectors = null;
    this.views = [];
    this.sendQueued = false;
    this.listeners = [];
    this.ready = false;
  }

  async start() {
    const m = this.model;
    const all = (refs) => Promise.all((refs || []).map((ref) => modelOf(m, ref)));
    this.rendererModel = await modelOf(m, m.get("renderer"));
    this.targetDots = await all(m.get("target_dots"));
    this.effectorDots = await all(m.get("effector_dots"));
    this.boneMeshes = await all(m.get("bone_meshes"));
    this.links = await all(m.get("target_links"));
    this.lines = await modelOf(m, m.get("target_lines"));
    this.mesh = await modelOf(m, m.get("mesh"));
    this.rest = m.get("rest_matrices");
    this.offset = m.get("offset");
    if (this.mesh) {
      const bytes = (name) => {       // a DataView (or buffer) of the kernel's bytes, copied
        const data = m.get(name);
        const buffer = data.buffer || data;
        const start = data.byteOffset || 0;
        return buffer.slice(start, start + (data.byteLength ?? buffer.byteLength));
      };
      this.restVertices = new Float32Array(bytes("rest_vertices"));
      this.skinWeights = new Float32Array(bytes("skin_weights"));
      this.skinBones = new Int32Array(bytes("skin_bones"));
    }
    this.sceneModel = this.rendererModel.get("scene");
    this.redrawTimes = [];                   // performance.now() of the last 2000 redraws
    this.countRedraw = () => {
      this.redraws += 1;
      this.redrawTimes.push(performance.now());
      if (this.redrawTimes.length > 2000) this.redrawTimes.splice(0, 1000);
    };
    this.sceneModel.on("afterRender", this.countRedraw);
    m.on("change:pose", () => this.applyPose(m.get("pose")));
    m.on("change:targets", () => {
      if (this.held >= 0) return;          // the mouse owns the targets while it holds one
      const targets = m.get("targets").map((p) => p.slice());
      if (JSON.stringify(targets) !== JSON.stringify(this.targets)) this.fromKernel += 1;
      this.targets = targets;
      this.drawTargets();
      this.render();
    });
    this.listen("pointerdown", (e) => this.pressed(e));
    this.listen("pointermove", (e) => this.moved(e));
    this.listen("pointerup", (e) => this.released(e));
    this.listen("pointercancel", (e) => this.released(e));
    for (const type of ["mousedown", "mousemove", "mouseup"])   // while held: nobody else's
      this.listen(type, (e) => { if (this.held >= 0) e.stopImmediatePropagation(); });
    await this.refreshViews();
    (window.kinBrowserDrags = window.kinBrowserDrags || []).push(this);
    this.ready = true;
    m.set("ready", true);
    m.save_changes();
  }

  stop() {
    for (const [type, fn] of this.listeners) window.removeEventListener(type, fn, true);
    if (this.sceneModel) this.sceneModel.off("afterRender", this.countRedraw);
    const list = window.kinBrowserDrags || [];
    if (list.includes(this)) list.splice(list.indexOf(this), 1);
  }

  listen(type, fn) {
    window.addEventListener(type, fn, true);
    this.listeners.push([type, fn]);
  }

  async refreshViews() {
    this.views = await Promise.all(Object.values(this.rendererModel.views || {}));
  }

  // The renderer view whose canvas the event is on (null: not our picture).
  viewAt(event) {
    for (const view of this.views)
      if (view.renderer && view.renderer.domElement === event.target) return view;
    return null;
  }

  // The mouse ray in world coordinates, from the camera's matrices.
  ray(view, event) {
    const camera = view.camera;
    camera.updateMatrixWorld();
    const box = event.target.getBoundingClientRect();
    const x = (2 * (event.clientX - box.left)) / box.width - 1;
    const y = 1 - (2 * (event.clientY - box.top)) / box.height;
    const e = camera.matrixWorld.elements;
    const t = Math.tan((camera.fov * Math.PI) / 360) / (camera.zoom || 1);
    const local = [x * t * camera.aspect, y * t, -1];
    const direction = [
      e[0] * local[0] + e[4] * local[1] + e[8] * local[2],
      e[1] * local[0] + e[5] * local[1] + e[9] * local[2],
      e[2] * local[0] + e[6] * local[1] + e[10] * local[2]];
    return { origin: [e[12], e[13], e[14]], direction: scale(direction, 1 / norm(direction)),
             forward: scale([-e[8], -e[9], -e[10]], 1 / norm([e[8], e[9], e[10]])) };
  }

  world(point) { return [point[0] + this.offset[0], point[1] + this.offset[1], point[2] + this.offset[2]]; }

  // The target whose handle sphere the ray passes through closest to its centre, or -1
  // (where two handles overlap on the screen, the one pressed nearer its middle wins).
  hit(ray) {
    const r = this.model.get("handle_radius");
    let best = -1, closest = Infinity;
    this.targets.forEach((point, j) => {
      const to = sub(this.world(point), ray.origin);
      const along = dot(to, ray.direction);
      const off = dot(to, to) - along * along;        // squared distance from the ray
      if (along > 0 && off <= r * r && off < closest) {
        best = j;
        closest = off;
      }
    });
    return best;
  }

  // Where the ray meets the plane through the held target facing the camera (rig coordinates).
  onPlane(ray) {
    const centre = this.world(this.targets[this.held]);
    const normal = this.plane;
    const denominator = dot(ray.direction, normal);
    if (Math.abs(denominator) < 1e-12) return null;
    const s = dot(sub(centre, ray.origin), normal) / denominator;
    const p = [0, 1, 2].map((i) => ray.origin[i] + s * ray.direction[i] - this.offset[i]);
    return p;
  }

  pressed(event) {
    const view = this.viewAt(event);
    if (!view) {
      if (event.target instanceof HTMLCanvasElement) this.unknownCanvas += 1;
      this.refreshViews();
      return;
    }
    if (event.button !== 0 || this.held >= 0) return;
    const j = this.hit(this.ray(view, event));
    if (j < 0) return;                          // not on a target: the camera turns as usual
    event.preventDefault();
    event.stopImmediatePropagation();
    this.presses += 1;
    this.held = j;
    this.heldView = view;
    this.plane = this.ray(view, event).forward;
    this.controls = (view.controls || []).map((control) => [control, control.enabled]);
    for (const [control] of this.controls) control.enabled = false;   // orbit pauses
    const ratio = this.model.get("drag_pixel_ratio");
    if (ratio > 0 && view.renderer.getPixelRatio) {
      this.pixelRatio = view.renderer.getPixelRatio();
      view.renderer.setPixelRatio(Math.min(ratio, this.pixelRatio));
      this.heldPixelRatio = view.renderer.getPixelRatio();
    }
    try { event.target.setPointerCapture(event.pointerId); } catch (error) { /* synthetic */ }
    this.model.set("held", j);
    this.model.save_changes();
    this.render();
  }

  moved(event) {
    if (this.held < 0) {
      if (!this.viewAt(event)) this.refreshViews();
      return;
    }
    event.preventDefault();
    event.stopImmediatePropagation();
    this.moves += 1;
    this.follow(event);
    if (!this.sendQueued) {                     // at most one message per animation frame
      this.sendQueued = true;
      requestAnimationFrame(() => {
        this.sendQueued = false;
        if (this.held >= 0) this.send();
      });
    }
  }

  released(event) {
    if (this.held < 0) return;
    event.preventDefault();
    event.stopImmediatePropagation();
    if (event.type === "pointerup") this.follow(event);
    const view = this.heldView;
    for (const [control, enabled] of this.controls) control.enabled = enabled;
    if (this.pixelRatio !== undefined && view.renderer) view.renderer.setPixelRatio(this.pixelRatio);
    this.pixelRatio = undefined;
    this.held = -1;
    this.send();                                // the release point, at once
    this.render();
  }

  follow(event) {
    const point = this.onPlane(this.ray(this.heldView, event));
    if (!point) return;
    this.targets[this.held] = point;
    this.drawTargets();
    this.render();
  }

  send() {
    this.sends += 1;
    this.model.set("targets", this.targets.map((p) => p.slice()));
    this.model.set("held", this.held);
    this.model.save_changes();
  }

  render() {
    for (const view of this.views) if (view.tick && view.renderer) view.tick();
    if (!this.views.length) this.refreshViews().then(() => { for (const v of this.views) v.tick(); });
  }

  drawTargets() {
    this.targetDots.forEach((dotModel, j) => {
      const p = this.targets[j];
      if (dotModel && p) dotModel.obj.position.set(p[0], p[1], p[2]);
    });
    this.drawLinks();
  }

  drawLinks() {
    const effectors = this.effectors;
    if (!effectors || !this.targets.length) return;   // no targets (the Pose tab): no links
    if (this.lines) {
      const attribute = this.lines.obj.geometry.attributes.position;
      effectors.forEach((start, j) => {
        if (!this.targets[j]) return;
        attribute.array.set(start, 6 * j);
        attribute.array.set(this.targets[j], 6 * j + 3);
      });
      attribute.needsUpdate = true;
      this.lines.obj.visible = true;
    }
    this.links.forEach((link, j) => {
      const start = effectors[j], end = this.targets[j];
      if (!start || !end) return;
      link.obj.matrix.fromArray(linkMatrix(start, end));
      link.obj.matrixWorldNeedsUpdate = true;
      link.obj.visible = norm(sub(end, start)) > 1e-9;
    });
  }

  applyPose(pose) {
    if (!pose || !pose.T) return;
    const T = pose.T;
    this.lastPose = pose;
    this.poses += 1;
    this.boneMeshes.forEach((bone, b) => {
      const T_b = T.slice(16 * b, 16 * b + 16);
      bone.obj.matrix.fromArray(multiply(T_b, this.rest.slice(16 * b, 16 * b + 16)));
      bone.obj.matrixWorldNeedsUpdate = true;
    });
    this.effectors = [];
    for (let j = 0; j < pose.tips.length / 3; j++)
      this.effectors.push(pose.tips.slice(3 * j, 3 * j + 3));
    this.effectorDots.forEach((dotModel, j) => {
      const p = this.effectors[j];
      dotModel.obj.position.set(p[0], p[1], p[2]);
    });
    if (this.mesh) this.skin(T);
    this.drawLinks();
    this.render();
  }

  // Linear blend skinning of the rest mesh: u_i = sum_a w_ia T_(b_ia) [v_i; 1].
  skin(T) {
    const geometry = this.mesh.obj.geometry;
    const position = geometry.attributes.position;
    const out = position.array, V = this.restVertices, W = this.skinWeights, B = this.skinBones;
    const influences = W.length / (V.length / 3);
    for (let i = 0, n = V.length / 3; i < n; i++) {
      const x = V[3 * i], y = V[3 * i + 1], z = V[3 * i + 2];
      let u = 0, v = 0, w = 0;
      for (let a = 0; a < influences; a++) {
        const b = B[influences * i + a];
        if (b < 0) continue;
        const weight = W[influences * i + a], o = 16 * b;
        u += weight * (T[o] * x + T[o + 4] * y + T[o + 8] * z + T[o + 12]);
        v += weight * (T[o + 1] * x + T[o + 5] * y + T[o + 9] * z + T[o + 13]);
        w += weight * (T[o + 2] * x + T[o + 6] * y + T[o + 10] * z + T[o + 14]);
      }
      out[3 * i] = u; out[3 * i + 1] = v; out[3 * i + 2] = w;
    }
    position.needsUpdate = true;
    geometry.computeVertexNormals();
    geometry.computeBoundingSphere();
  }

  // For tests: where target j is on the screen (client pixels) in the first view.
  screenOf(j) {
    const view = this.views.find((v) => v.renderer);
    const camera = view.camera;
    camera.updateMatrixWorld();
    const e = camera.matrixWorld.elements;
    const d = sub(this.world(this.targets[j]), [e[12], e[13], e[14]]);
    const local = [dot(d, [e[0], e[1], e[2]]), dot(d, [e[4], e[5], e[6]]), dot(d, [e[8], e[9], e[10]])];
    const t = Math.tan((camera.fov * Math.PI) / 360) / (camera.zoom || 1);
    const box = view.renderer.domElement.getBoundingClientRect();
    const x = local[0] / (-local[2] * t * camera.aspect), y = local[1] / (-local[2] * t);
    return [box.left + ((x + 1) / 2) * box.width, box.top + ((1 - y) / 2) * box.height];
  }

  cameraState() {
    const camera = this.views.find((v) => v.renderer).camera;
    return [...camera.position.toArray(), ...camera.quaternion.toArray()];
  }

  positions() { return this.mesh ? Array.from(this.mesh.obj.geometry.attributes.position.array) : []; }
}

export default {
  initialize({ model }) {
    const drag = new Drag(model);
    drag.start().catch((error) => console.error("[kinlib browser drag]", error));
    return () => drag.stop();
  },
};
