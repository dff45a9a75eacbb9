// The 3D view: renderer, camera and controls, the layer groups, the clipping plane, drawing on demand.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { $ } from './session.js';

export const canvas = $('canvas');
export const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.localClippingEnabled = true;
renderer.setClearColor(0xf4f6f9);
export const scene = new THREE.Scene();
const perspective = new THREE.PerspectiveCamera(40, 1, 0.001, 1000);
// Orthographic: its frustum is as high as the perspective view's at the distance fitting the part
// (set on load), and zoom does the rest.
const orthographic = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.001, 1000);
orthographic.userData.height = 1;
perspective.up.set(0, 0, 1);  // CAD parts are z-up
orthographic.up.set(0, 0, 1);
export let camera = perspective;
export const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
scene.add(new THREE.AmbientLight(0xffffff, 0.55));
export const headLight = new THREE.DirectionalLight(0xffffff, 1.6);
camera.add(headLight);
headLight.position.set(0.3, 0.6, 1);
scene.add(camera);

export const layers = {};
for (const name of ['boundary', 'curves', 'singularities', 'frames', 'sheets', 'zones', 'blocks', 'hex']) {
  layers[name] = new THREE.Group();
  layers[name].name = name;
  scene.add(layers[name]);
}
export const pickGroup = new THREE.Group();
export const previewGroup = new THREE.Group();
export const sectionGroup = new THREE.Group();
pickGroup.name = 'pick'; previewGroup.name = 'preview'; sectionGroup.name = 'section';
scene.add(pickGroup, previewGroup, sectionGroup);

// Clipping planes normal to x, y and z, any of them at once: which are on, which side each keeps.
export const clipPlanes = [0, 1, 2].map(() => new THREE.Plane(new THREE.Vector3(0, 0, 1), 0));
export const clip = { on: false, axes: [false, false, false], flip: [false, false, false] };
export const clipping = () => clipPlanes.filter((_, k) => clip.axes[k]);
// Whether a point is cut away (not seen) by the planes on.
export const clippedAway = (p) => clipping().some((plane) => plane.distanceToPoint(p) < 0);
export const clippedMaterials = new Set();
export function clipped(material) {
  material.clippingPlanes = clipping();
  clippedMaterials.add(material);
  return material;
}
// The pick glyph is cut by the planes moved one arrow length away: a pick on a section keeps its
// arrows whole, one in the part cut away is hidden.
const glyphPlanes = [0, 1, 2].map(() => new THREE.Plane(new THREE.Vector3(0, 0, 1), 0));
const glyphClipping = () => glyphPlanes.filter((_, k) => clip.axes[k]);
export const glyphMaterials = new Set();
export function glyphClipped(material) {
  material.clippingPlanes = glyphClipping();
  glyphMaterials.add(material);
  return material;
}
// After the planes or the glyph changed: every clipped material takes the planes on.
export function applyClipping(glyphLength) {
  glyphPlanes.forEach((g, k) => { g.copy(clipPlanes[k]); g.constant += glyphLength; });
  for (const m of clippedMaterials) { m.clippingPlanes = clipping(); m.needsUpdate = true; }
  for (const m of glyphMaterials) { m.clippingPlanes = glyphClipping(); m.needsUpdate = true; }
}

// ---------- rendering on demand (software GL in tests: no busy loop) ----------
export const stats = { frames: 0 };
export let renderPending = false;
export const afterRender = [];
// Run before every frame: the part's opacity, the pick glyph's occlusion (sheets.js, picking.js).
export const beforeRender = [];
export function requestRender() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => {
    renderPending = false;
    for (const f of beforeRender) f();
    renderer.render(scene, camera);
    drawTriad();
    stats.frames++;
    const now = performance.now();
    for (const cb of afterRender.splice(0)) cb(now);
  });
}
export const nextFrame = () => new Promise((resolve) => { afterRender.push(resolve); requestRender(); });
controls.addEventListener('change', requestRender);
export function resize() {
  const { clientWidth: w, clientHeight: h } = canvas.parentElement;
  renderer.setSize(w, h, false);
  const aspect = w / Math.max(h, 1);
  perspective.aspect = aspect;
  perspective.updateProjectionMatrix();
  const half = orthographic.userData.height / 2;
  Object.assign(orthographic, { left: -half * aspect, right: half * aspect, top: half, bottom: -half });
  orthographic.updateProjectionMatrix();
  requestRender();
}
const tanHalfFov = () => Math.tan(THREE.MathUtils.degToRad(perspective.fov / 2));
// Near and far planes for a part of this diagonal; the orthographic frustum fits it at 1.6 diagonals.
export function setDepthRange(diag) {
  for (const c of [perspective, orthographic]) { c.near = diag / 1000; c.far = diag * 100; }
  orthographic.userData.height = 2 * 1.6 * diag * tanHalfFov();
  resize();
}
export function setOrthographic(on) {
  const to = on ? orthographic : perspective;
  if (to === camera) return;
  to.position.copy(camera.position);
  to.quaternion.copy(camera.quaternion);
  // The same size on screen at the target: zoom for the distance the perspective view was at.
  if (on) orthographic.zoom = orthographic.userData.height / (2 * camera.position.distanceTo(controls.target) * tanHalfFov());
  camera.remove(headLight);
  scene.remove(camera);
  to.add(headLight);
  scene.add(to);
  camera = to;
  controls.object = to;
  camera.updateProjectionMatrix();
  controls.update();
  requestRender();
}
// At `distance` from the target: the perspective camera moves, the orthographic one zooms too.
function zoomFor(distance) {
  if (camera === orthographic) { orthographic.zoom = orthographic.userData.height / (2 * distance * tanHalfFov()); camera.updateProjectionMatrix(); }
}
window.addEventListener('resize', resize);
resize();

// The axis triad in the lower right corner: world x, y, z as the camera sees them.
const triad = new THREE.Scene();
const triadCamera = new THREE.OrthographicCamera(-1.6, 1.6, 1.6, -1.6, 0.1, 10);
for (const [k, colour] of [0xdd3333, 0x22aa22, 0x3366dd].entries()) {
  const dir = new THREE.Vector3().setComponent(k, 1);
  triad.add(new THREE.ArrowHelper(dir, new THREE.Vector3(), 1, colour, 0.3, 0.15));
  const c = document.createElement('canvas');
  c.width = c.height = 32;
  const ctx = c.getContext('2d');
  ctx.font = 'bold 26px system-ui, sans-serif';
  ctx.fillStyle = `#${new THREE.Color(colour).getHexString()}`;
  ctx.fillText('xyz'[k], 8, 24);
  const texture = new THREE.CanvasTexture(c);
  texture.colorSpace = THREE.SRGBColorSpace;
  const label = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture }));
  label.position.copy(dir).multiplyScalar(1.35);
  label.scale.setScalar(0.5);
  triad.add(label);
}
export function drawTriad() {
  const size = 90, { width, height } = renderer.domElement;
  const px = renderer.getPixelRatio();
  triadCamera.position.set(0, 0, 4).applyQuaternion(camera.quaternion);
  triadCamera.quaternion.copy(camera.quaternion);
  renderer.setScissorTest(true);
  renderer.setViewport(width / px - size, 0, size, size);
  renderer.setScissor(width / px - size, 0, size, size);
  renderer.autoClear = false;
  renderer.clearDepth();
  renderer.render(triad, triadCamera);
  renderer.autoClear = true;
  renderer.setScissorTest(false);
  renderer.setViewport(0, 0, width / px, height / px);
}

// ---------- the model ----------
export let model = null;
export function setModel(m) { model = m; }  // { bbox, diag, center, boundaryMesh, positions, triangles }
export function disposeGroup(group) {
  for (const child of [...group.children]) {
    group.remove(child);
    child.traverse((o) => {
      o.geometry?.disposeBoundsTree?.();
      o.geometry?.dispose();
      if (o.material) { clippedMaterials.delete(o.material); glyphMaterials.delete(o.material); o.material.dispose(); }
    });
  }
}

export function fit() {
  if (!model) return;
  const dir = new THREE.Vector3(0.55, -0.8, 0.6).normalize();
  controls.target.copy(model.center);
  camera.position.copy(model.center).addScaledVector(dir, model.diag * 1.6);
  zoomFor(model.diag * 1.6);
  camera.updateProjectionMatrix();
  controls.update();
  requestRender();
}

// The share of the screen the projection of `box` covers (clipped to the screen), 0 when it is off
// screen or reaches behind the camera (the camera is in it or next to it: no overview).
const corner = new THREE.Vector3();
export function boxOnScreen(box) {
  if (box.isEmpty()) return 0;
  camera.updateMatrixWorld();
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let k = 0; k < 8; ++k) {
    corner.set(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z);
    if (corner.clone().applyMatrix4(camera.matrixWorldInverse).z > -camera.near) return 0;
    corner.project(camera);
    x0 = Math.min(x0, corner.x); x1 = Math.max(x1, corner.x); y0 = Math.min(y0, corner.y); y1 = Math.max(y1, corner.y);
  }
  const w = Math.min(x1, 1) - Math.max(x0, -1), h = Math.min(y1, 1) - Math.max(y0, -1);
  return w > 0 && h > 0 ? (w * h) / 4 : 0;
}
// A new result (the hex mesh) is shown whole when the view would show little or none of it: the
// camera keeps its direction and frames the box. True when it moved.
export function keepInView(box) {
  if (box.isEmpty() || boxOnScreen(box) >= 0.02) return false;
  const centre = box.getCenter(new THREE.Vector3()), diag = box.getSize(new THREE.Vector3()).length();
  const dir = camera.position.clone().sub(controls.target);
  if (!(dir.lengthSq() > 0)) dir.set(0.55, -0.8, 0.6);
  dir.normalize();
  controls.target.copy(centre);
  camera.position.copy(centre).addScaledVector(dir, diag * 1.6);
  zoomFor(diag * 1.6);
  camera.updateProjectionMatrix();
  controls.update();
  requestRender();
  return true;
}

// The camera on the line from the part's centre along `dir`, at the fitting distance. z stays up
// (the orbit controls keep their up): a view along z is nudged off the pole, +y at the top.
export function viewFrom(dir) {
  if (!model) return;
  dir.normalize();
  if (Math.abs(dir.z) > 0.999) dir.set(0, -1e-3, Math.sign(dir.z)).normalize();
  controls.target.copy(model.center);
  camera.position.copy(model.center).addScaledVector(dir, model.diag * 1.6);
  zoomFor(model.diag * 1.6);
  camera.lookAt(model.center);
  controls.update();
  requestRender();
}

export function flyTo(point, distance = model ? model.diag * 0.45 : 1) {
  const fromTarget = controls.target.clone(), fromPos = camera.position.clone();
  const dir = fromPos.clone().sub(fromTarget).normalize();
  const toTarget = new THREE.Vector3(...point);
  const toPos = toTarget.clone().addScaledVector(dir, distance);
  const fromZoom = camera.zoom;
  zoomFor(distance);
  const toZoom = camera.zoom;
  const start = performance.now();
  const step = (now) => {
    const t = Math.min(1, (now - start) / 400);
    const s = t * t * (3 - 2 * t);
    controls.target.lerpVectors(fromTarget, toTarget, s);
    camera.position.lerpVectors(fromPos, toPos, s);
    camera.zoom = fromZoom + (toZoom - fromZoom) * s;
    camera.updateProjectionMatrix();
    controls.update();
    for (const f of beforeRender) f();
    renderer.render(scene, camera);
    drawTriad();
    stats.frames++;
    if (t < 1) requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
}

// A violation in focus: its zones in colour (the rest grey), the sheets bounding them see-through and
// the others hidden so the zone shows, a marker where it is and on each CAD vertex it names.
export const markerGroup = new THREE.Group();
scene.add(markerGroup);
