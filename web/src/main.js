// dualblock's browser UI: one page over one server session. Every action is a session command,
// so what the engineer does here is the journal that `dualblock run` replays.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { computeBoundsTree, disposeBoundsTree, acceleratedRaycast } from 'three-mesh-bvh';
import { getBuffer, getJson, getText, postBuffer, postJson } from './api.js';
import './style.css';

THREE.BufferGeometry.prototype.computeBoundsTree = computeBoundsTree;
THREE.BufferGeometry.prototype.disposeBoundsTree = disposeBoundsTree;
THREE.Mesh.prototype.raycast = acceleratedRaycast;

const $ = (id) => document.getElementById(id);
const canvas = $('canvas');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.localClippingEnabled = true;
renderer.setClearColor(0xf4f6f9);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(40, 1, 0.001, 1000);
camera.up.set(0, 0, 1);  // CAD parts are z-up
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
scene.add(new THREE.AmbientLight(0xffffff, 0.55));
const headLight = new THREE.DirectionalLight(0xffffff, 1.6);
camera.add(headLight);
headLight.position.set(0.3, 0.6, 1);
scene.add(camera);

const layers = {};
for (const name of ['boundary', 'curves', 'singularities', 'frames', 'sheets', 'zones', 'blocks', 'hex']) {
  layers[name] = new THREE.Group();
  layers[name].name = name;
  scene.add(layers[name]);
}
const pickGroup = new THREE.Group();
const previewGroup = new THREE.Group();
const sectionGroup = new THREE.Group();
pickGroup.name = 'pick'; previewGroup.name = 'preview'; sectionGroup.name = 'section';
scene.add(pickGroup, previewGroup, sectionGroup);

const clipPlane = new THREE.Plane(new THREE.Vector3(0, 0, 1), 0);
let clipOn = false;
const clipping = () => (clipOn ? [clipPlane] : []);
const clippedMaterials = new Set();
function clipped(material) {
  material.clippingPlanes = clipping();
  clippedMaterials.add(material);
  return material;
}
// The pick glyph is cut by the plane moved one arrow length away: a pick on the section keeps its
// arrows whole, one in the part cut away is hidden.
const glyphPlane = new THREE.Plane(new THREE.Vector3(0, 0, 1), 0);
const glyphMaterials = new Set();
function glyphClipped(material) {
  material.clippingPlanes = clipOn ? [glyphPlane] : [];
  glyphMaterials.add(material);
  return material;
}

// ---------- rendering on demand (software GL in tests: no busy loop) ----------
const stats = { frames: 0 };
let renderPending = false;
const afterRender = [];
// Sheets lie inside the part: it turns translucent while any is shown.
function updatePartOpacity() {
  // A violation in focus hides the sheets in front of its zone: the part stays opaque to show it.
  const seeThrough = !app.focus && (previewGroup.children.length > 0 || (layerVisible('sheets') && sheetMeshes.size > 0));
  for (const group of [layers.boundary, layers.zones])
    for (const mesh of group.children)
      if (mesh.isMesh) { mesh.material.transparent = seeThrough; mesh.material.opacity = seeThrough ? 0.45 : 1; mesh.material.depthWrite = !seeThrough; }
}
function requestRender() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => {
    renderPending = false;
    updatePartOpacity();
    updatePickOcclusion();
    renderer.render(scene, camera);
    stats.frames++;
    const now = performance.now();
    for (const cb of afterRender.splice(0)) cb(now);
  });
}
const nextFrame = () => new Promise((resolve) => { afterRender.push(resolve); requestRender(); });
controls.addEventListener('change', requestRender);
function resize() {
  const { clientWidth: w, clientHeight: h } = canvas.parentElement;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);
resize();

// ---------- status, progress, messages ----------
let busy = false;
let messageTimer = null;
let busyMessage = false;  // the message up is "a command is running": it goes when the command ends
function showMessage(text, ok = false) {
  const m = $('message');
  m.textContent = text;
  m.className = 'show' + (ok ? ' ok' : '');
  busyMessage = false;
  clearTimeout(messageTimer);
  messageTimer = setTimeout(() => { m.className = ''; }, ok ? 3000 : 8000);
  if (!ok) app.lastError = text;
}
function showBusyMessage(text) { showMessage(text); busyMessage = true; }
// "hex: smoothing 40%": the step names its command already (the session's steps are "hex: ...").
function progressText(p) {
  const step = p.step && p.step.startsWith(p.command) ? p.step : p.step ? `${p.command}: ${p.step}` : p.command;
  return `${step}${p.fraction >= 0 ? ` ${Math.round(100 * p.fraction)}%` : ''}`;
}
function setStatus(text) { $('status-text').textContent = text; }
let progressTimer = null;
function startProgress(label) {
  busy = true;
  document.body.classList.add('busy');
  const bar = $('progress');
  bar.className = 'on indeterminate';
  setStatus(label + '…');
  $('cancel').hidden = false;
  // Sub-steps count their own fractions (smoothing 20%, 40% after blocks 80%): the bar never goes back.
  let shown = 0;
  app.progressShown = [];
  progressTimer = setInterval(async () => {
    try {
      const p = await getJson('/api/progress');
      if (!p.busy || !busy) return;
      setStatus(`${progressText(p)}  ${p.elapsed_s.toFixed(1)} s`);
      bar.className = p.fraction >= 0 ? 'on' : 'on indeterminate';
      shown = Math.max(shown, p.fraction);
      $('progress-bar').style.width = `${Math.max(0, 100 * shown)}%`;
      app.progressShown.push(shown);
    } catch { /* the next poll tells */ }
  }, 200);
}
function stopProgress() {
  busy = false;
  document.body.classList.remove('busy');
  clearInterval(progressTimer);
  $('progress').className = '';
  $('progress-bar').style.width = '0';
  $('cancel').hidden = true;
  if (busyMessage) { $('message').className = ''; busyMessage = false; }
  setStatus('ready');
  updateButtons();
}

let state = null;
// A state-changing command; the page stays live while it runs (progress polled on the side).
async function command(path, body = {}, label = path.replace('/api/', '')) {
  if (busy) { showBusyMessage('a command is running: wait for it to finish (or Cancel it)'); return null; }
  startProgress(label);
  try {
    const r = await postJson(path, body);
    await applyState(r.state);
    return r;
  } catch (e) {
    showMessage(e.message);
    if (e.body?.state) await applyState(e.body.state);
    return null;
  } finally {
    stopProgress();
  }
}

// ---------- the model ----------
let model = null;  // { bbox, diag, center, boundaryMesh, positions, triangles }
function keyOf(value) { return JSON.stringify(value ?? null); }
const loadedKeys = {};

function disposeGroup(group) {
  for (const child of [...group.children]) {
    group.remove(child);
    child.traverse((o) => {
      o.geometry?.disposeBoundsTree?.();
      o.geometry?.dispose();
      if (o.material) { clippedMaterials.delete(o.material); glyphMaterials.delete(o.material); o.material.dispose(); }
    });
  }
}

async function loadBoundary() {
  const b = await getBuffer('/api/boundary');
  disposeGroup(layers.boundary);
  disposeGroup(layers.curves);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(b.arrays.positions, 3));
  g.setIndex(new THREE.BufferAttribute(b.arrays.triangles, 1));
  g.computeVertexNormals();
  g.computeBoundsTree({ indirect: true });  // keeps triangle order: face index = boundary face
  const mesh = new THREE.Mesh(g, clipped(new THREE.MeshStandardMaterial({
    color: 0xb9c3d0, roughness: 0.8, metalness: 0.0, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  })));
  mesh.name = 'boundary';
  layers.boundary.add(mesh);
  const seg = new THREE.BufferGeometry();
  seg.setAttribute('position', new THREE.BufferAttribute(b.arrays.positions, 3));
  seg.setIndex(new THREE.BufferAttribute(b.arrays.segments, 1));
  layers.curves.add(new THREE.LineSegments(seg, clipped(new THREE.LineBasicMaterial({ color: 0x1d2330 }))));
  const [x0, y0, z0, x1, y1, z1] = b.meta.bbox;
  const min = new THREE.Vector3(x0, y0, z0), max = new THREE.Vector3(x1, y1, z1);
  model = { min, max, center: min.clone().add(max).multiplyScalar(0.5), diag: max.distanceTo(min), mesh, meta: b.meta,
            positions: b.arrays.positions, triangles: b.arrays.triangles, surfaceOf: b.arrays.surface,
            geomVertices: b.arrays.geom_vertices };
  camera.near = model.diag / 1000;
  camera.far = model.diag * 100;
  const file = (state?.report?.model?.path ?? '').split(/[\\/]/).pop();
  const asked = [...(state?.history?.undo ?? [])].reverse().find((h) => h.command.cmd === 'load')?.command.tets;
  $('model-name').textContent = file ? `${file}` : '';
  $('model-name').title = state?.report?.model?.path ?? '';
  document.title = file ? `${file} — dualblock` : 'dualblock';
  $('model-info').textContent = `${b.meta.tets.toLocaleString('en')} tets${asked ? ` (aimed at ${Number(asked).toLocaleString('en')})` : ''}, ` +
    `${b.meta.triangles.toLocaleString('en')} boundary triangles, ${b.meta.surfaces} surfaces`;
  updateClip();
  fit();
}

function fit() {
  if (!model) return;
  const dir = new THREE.Vector3(0.55, -0.8, 0.6).normalize();
  controls.target.copy(model.center);
  camera.position.copy(model.center).addScaledVector(dir, model.diag * 1.6);
  camera.updateProjectionMatrix();
  controls.update();
  requestRender();
}

// The camera on the line from the part's centre along `dir`, at the fitting distance. z stays up
// (the orbit controls keep their up): a view along z is nudged off the pole, +y at the top.
function viewFrom(dir) {
  if (!model) return;
  dir.normalize();
  if (Math.abs(dir.z) > 0.999) dir.set(0, -1e-3, Math.sign(dir.z)).normalize();
  controls.target.copy(model.center);
  camera.position.copy(model.center).addScaledVector(dir, model.diag * 1.6);
  camera.lookAt(model.center);
  controls.update();
  requestRender();
}

function flyTo(point, distance = model ? model.diag * 0.45 : 1) {
  const fromTarget = controls.target.clone(), fromPos = camera.position.clone();
  const dir = fromPos.clone().sub(fromTarget).normalize();
  const toTarget = new THREE.Vector3(...point);
  const toPos = toTarget.clone().addScaledVector(dir, distance);
  const start = performance.now();
  const step = (now) => {
    const t = Math.min(1, (now - start) / 400);
    const s = t * t * (3 - 2 * t);
    controls.target.lerpVectors(fromTarget, toTarget, s);
    camera.position.lerpVectors(fromPos, toPos, s);
    controls.update();
    updatePickOcclusion();
    renderer.render(scene, camera);
    stats.frames++;
    if (t < 1) requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
}

// ---------- singularity graph ----------
const valenceColour = (v, mixed) => (mixed ? 0x9b59b6 : v === 3 ? 0x1f6fe0 : v === 5 ? 0xe0331f : 0xe0a800);
async function loadSingularities() {
  disposeGroup(layers.singularities);
  const s = await getBuffer('/api/singularities');
  const { positions, line_offsets: offsets, valence, mixed, point_positions: points } = s.arrays;
  const seg = [], col = [];
  for (let l = 0; l + 1 < offsets.length; ++l) {
    const c = new THREE.Color(valenceColour(valence[l], mixed[l]));
    for (let i = offsets[l]; i + 1 < offsets[l + 1]; ++i) {
      seg.push(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], positions[3 * i + 3], positions[3 * i + 4], positions[3 * i + 5]);
      col.push(c.r, c.g, c.b, c.r, c.g, c.b);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(seg, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  const lines = new THREE.LineSegments(g, clipped(new THREE.LineBasicMaterial({ vertexColors: true, depthTest: false, transparent: true })));
  lines.renderOrder = 5;
  layers.singularities.add(lines);
  if (points.length) {
    const pg = new THREE.BufferGeometry();
    pg.setAttribute('position', new THREE.BufferAttribute(points, 3));
    const pm = clipped(new THREE.PointsMaterial({ color: 0x111111, size: 7, sizeAttenuation: false, depthTest: false, transparent: true }));
    const pts = new THREE.Points(pg, pm);
    pts.renderOrder = 6;
    layers.singularities.add(pts);
  }
  app.singularLines = s.meta.lines;
}

// ---------- clipping plane and section ----------
let clipFlip = false;
let sectionTimer = null;
function updateClip() {
  if (!model) return;
  const axis = Number($('clip-axis').value);
  const t = Number($('clip-offset').value);
  const lo = model.min.getComponent(axis), hi = model.max.getComponent(axis);
  const v = lo + t * (hi - lo);
  // Keeps the side where n . p + constant >= 0: by default the part below the plane, which the
  // default view (from above) then shows cut open.
  const n = new THREE.Vector3().setComponent(axis, clipFlip ? 1 : -1);
  clipPlane.set(n, clipFlip ? -v : v);
  clipOn = $('clip').checked;
  for (const m of clippedMaterials) { m.clippingPlanes = clipping(); m.needsUpdate = true; }
  glyphPlane.copy(clipPlane);
  glyphPlane.constant += pick ? glyphLength() : 0;
  for (const m of glyphMaterials) { m.clippingPlanes = clipOn ? [glyphPlane] : []; m.needsUpdate = true; }
  clearTimeout(sectionTimer);
  if (!clipOn) { disposeGroup(sectionGroup); requestRender(); return; }
  sectionTimer = setTimeout(loadSection, 120);
  requestRender();
}
async function loadSection() {
  if (!clipOn || !model) return;
  const origin = clipPlane.normal.clone().multiplyScalar(-clipPlane.constant);
  try {
    const s = await postBuffer('/api/section', { origin: origin.toArray(), normal: clipPlane.normal.toArray() });
    disposeGroup(sectionGroup);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(s.arrays.positions, 3));
    g.setIndex(new THREE.BufferAttribute(s.arrays.triangles, 1));
    // Per-vertex colours from the zone of each triangle's tet (the vertices are not shared).
    const colours = new Float32Array(s.arrays.positions.length);
    const tri = s.arrays.triangles, zone = s.arrays.zone;
    const c = new THREE.Color();
    for (let t = 0; t < zone.length; ++t) {
      zoneColour(zone[t], c, 0xe6dcc0);  // a cut face: warm grey, unlike the part's
      for (let k = 0; k < 3; ++k) colours.set([c.r, c.g, c.b], 3 * tri[3 * t + k]);
    }
    g.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    g.computeBoundsTree({ indirect: true });
    const mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide }));
    mesh.name = 'section';
    mesh.userData.tet = s.arrays.tet;
    sectionGroup.add(mesh);
    requestRender();
  } catch (e) { showMessage(e.message); }
}

// ---------- zones ----------
let zoneData = null;
let highlightedZones = null;
function zoneColour(z, out, none = 0x999999) {
  if (z === 0xffffffff) return out.setHex(none);
  if (highlightedZones && !highlightedZones.has(z)) return out.setRGB(0.82, 0.84, 0.87);
  const hue = ((z * 0.618033988749895) % 1 + 1) % 1;
  return out.setHSL(hue, 0.55, highlightedZones ? 0.5 : 0.62);
}
function buildZones() {
  disposeGroup(layers.zones);
  if (!zoneData || !model) { layers.boundary.visible = layerVisible('boundary'); return; }
  const { positions, triangles } = model;
  const zone = zoneData.arrays.zone;
  const n = zone.length;
  const pos = new Float32Array(9 * n), col = new Float32Array(9 * n);
  const c = new THREE.Color();
  for (let t = 0; t < n; ++t) {
    zoneColour(zone[t], c);
    for (let k = 0; k < 3; ++k) {
      const v = triangles[3 * t + k];
      pos.set(positions.subarray(3 * v, 3 * v + 3), 9 * t + 3 * k);
      col.set([c.r, c.g, c.b], 9 * t + 3 * k);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.computeVertexNormals();
  layers.zones.add(new THREE.Mesh(g, clipped(new THREE.MeshStandardMaterial({
    vertexColors: true, roughness: 0.85, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  }))));
  // The zones replace the plain part while they are shown.
  layers.boundary.visible = false;
  requestRender();
}
async function loadZones() {
  zoneData = await getBuffer('/api/zones');
  clearFocus(false);
  highlightedZones = null;
  buildZones();
  if (clipOn) loadSection();
}
function showValidity(validity) {
  const list = $('violations');
  list.innerHTML = '';
  if (!validity) { $('check-info').textContent = ''; $('check-warnings').innerHTML = ''; return; }
  $('check-info').className = 'info ' + (validity.valid ? 'good' : 'bad');
  $('check-info').textContent = validity.valid
    ? `valid: ${validity.dual_zones} zones, ${validity.dual_nodes} dual nodes`
    : `invalid: ${validity.violations.length} violation(s), ${validity.dual_zones} zones, ${validity.dual_nodes} dual nodes`;
  validity.violations.forEach((v, i) => {
    const li = document.createElement('li');
    li.dataset.index = i;
    li.textContent = `rule ${v.rule}: ${v.message}`;
    li.title = 'Fly to it and highlight its zone';
    li.addEventListener('click', () => {
      if (app.focus?.index === i) { clearFocus(); return; }  // a second click lets go
      focusOn(v, validity, i);
      for (const x of list.children) x.classList.toggle('sel', x === li);
      flyTo(v.at, model ? model.diag * 1.2 : 1);  // far enough to see the zone round it
      app.flewTo = v.at;
    });
    list.appendChild(li);
  });
  const warnings = $('check-warnings');
  warnings.innerHTML = '';
  (validity.warnings ?? []).forEach((w) => {
    const li = document.createElement('li');
    li.textContent = `warning: ${w.message}`;
    li.title = 'Fly to it';
    li.addEventListener('click', () => { flyTo(w.at); app.flewTo = w.at; });
    warnings.appendChild(li);
  });
}

// A violation in focus: its zones in colour (the rest grey), the sheets bounding them see-through and
// the others hidden so the zone shows, a marker where it is and on each CAD vertex it names.
const markerGroup = new THREE.Group();
scene.add(markerGroup);
function marker(points, colour, size) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
  const m = new THREE.Points(g, new THREE.PointsMaterial({ color: colour, size, sizeAttenuation: false, depthTest: false, transparent: true }));
  m.renderOrder = 12;
  return m;
}
function focusOn(v, validity, index) {
  clearFocus(false);
  const sheets = new Set(v.entities.filter((e) => e.kind === 'sheet').map((e) => e.id));
  for (const z of v.zones) for (const id of validity.zone_list?.[z]?.sheets ?? []) sheets.add(id);
  const vertices = v.entities.filter((e) => e.kind === 'vertex').map((e) => e.id);
  highlightedZones = new Set(v.zones);
  for (const [id, entry] of sheetMeshes) {
    entry.group.visible = entry.visible && sheets.has(id);
    entry.group.traverse((o) => { if (o.material) { o.material.opacity = 0.3; o.material.transparent = true; o.material.depthWrite = false; } });
  }
  markerGroup.add(marker(v.at, 0xd0021b, 16));
  const gv = model?.geomVertices;
  const at = vertices.filter((id) => gv && 3 * id + 2 < gv.length).flatMap((id) => [gv[3 * id], gv[3 * id + 1], gv[3 * id + 2]]);
  if (at.length) markerGroup.add(marker(at, 0xff8c00, 12));
  app.focus = { index, zones: [...v.zones], sheets: [...sheets], vertices, markers: 1 + at.length / 3 };
  buildZones();
  if (clipOn) loadSection();
  requestRender();
}
function clearFocus(rebuild = true) {
  disposeGroup(markerGroup);
  if (!app.focus) return;
  app.focus = null;
  highlightedZones = null;
  for (const x of $('violations').children) x.classList.remove('sel');
  for (const entry of sheetMeshes.values()) {
    entry.group.visible = entry.visible;
    entry.group.traverse((o) => { if (o.material) { o.material.opacity = 0.85; o.material.depthWrite = false; } });
  }
  if (rebuild) { buildZones(); if (clipOn) loadSection(); requestRender(); }
}

// ---------- sheets ----------
const sheetMeshes = new Map();  // id -> { group, colour, visible }
const hiddenSheets = {};  // id -> true: hidden by the user (kept when the sheet is traced again)
// Golden-angle hues (137.5° apart), with the lightness cycling over three levels: ids 8 or 13 apart,
// whose hues come within 20°, differ in lightness (#9 was nearly #1's colour).
const sheetColour = (id) => new THREE.Color().setHSL(((id * 0.381966) % 1 + 0.08) % 1, 0.7, [0.42, 0.56, 0.7][id % 3]);
const seenSheets = new Set();  // ids this page has listed: a new one was just accepted
function sheetObject(buffer, colour, opacity) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(buffer.arrays.positions, 3));
  g.setIndex(new THREE.BufferAttribute(buffer.arrays.triangles, 1));
  g.computeVertexNormals();
  const group = new THREE.Group();
  group.add(new THREE.Mesh(g, clipped(new THREE.MeshStandardMaterial({
    color: colour, roughness: 0.6, side: THREE.DoubleSide, transparent: opacity < 1, opacity, depthWrite: opacity >= 1,
  }))));
  return group;
}
async function syncSheets(list) {
  const ids = new Set(list.map((s) => s.id));
  for (const [id, s] of sheetMeshes) if (!ids.has(id)) { disposeGroup(s.group); layers.sheets.remove(s.group); sheetMeshes.delete(id); }
  // A sheet accepted while Blocks or Hex had switched the sheets off is shown: it was just made.
  const fresh = list.filter((s) => !seenSheets.has(s.id));
  for (const s of fresh) seenSheets.add(s.id);
  if (fresh.length && !layerVisible('sheets')) restoreLayers(['sheets'], true);
  for (const s of list) {
    if (sheetMeshes.has(s.id)) continue;
    const b = await getBuffer(`/api/sheets/${s.id}`);
    const colour = sheetColour(s.id);
    const group = sheetObject(b, colour, 0.85);
    layers.sheets.add(group);
    const visible = !hiddenSheets[s.id];
    group.visible = visible;
    sheetMeshes.set(s.id, { group, colour, visible });
  }
  const ul = $('sheet-list');
  ul.innerHTML = '';
  for (const s of list) {
    const entry = sheetMeshes.get(s.id);
    const li = document.createElement('li');
    li.dataset.id = s.id;
    li.innerHTML = `<span class="swatch" style="background:#${entry.colour.getHexString()}"></span>
      <input type="checkbox" ${entry.visible ? 'checked' : ''} title="visible">
      <span class="name">#${s.id} ${s.kind}, ${s.tets} tets${s.status === 'stopped' ? ' <b class="bad">stopped</b>' : ''}${s.warnings?.length ? ' <b class="bad">⚠</b>' : ''}</span>
      <button title="Remove the sheet">✕</button>`;
    const notes = [...(s.stops ?? []).map((x) => x.message), ...(s.warnings ?? [])];
    if (notes.length) li.title = notes.join('\n');
    li.querySelector('input').addEventListener('change', (e) => {
      entry.visible = e.target.checked;
      hiddenSheets[s.id] = !entry.visible;
      entry.group.visible = entry.visible;
      requestRender();
    });
    li.querySelector('button').addEventListener('click', () => command('/api/remove', { id: s.id }, `remove sheet ${s.id}`));
    ul.appendChild(li);
  }
}

// ---------- pick, preview, accept ----------
const pickHint = 'Click the part (or the clipping plane) to pick a tet.';
let pick = null;     // server's pick answer + the clicked surface point
let preview = null;  // { command, meta }
const axisColours = [0xdd3333, 0x22aa22, 0x3366dd];
const raycaster = new THREE.Raycaster();

function screenRay(clientX, clientY) {
  const r = canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  raycaster.firstHitOnly = false;
}

function surfaceHit() {
  const hits = [];
  if (model) {
    for (const h of raycaster.intersectObject(model.mesh, false)) {
      if (clipOn && clipPlane.distanceToPoint(h.point) < 0) continue;  // cut away: not visible
      hits.push({ point: h.point, normal: h.face.normal.clone(), face: h.faceIndex, kind: 'boundary', distance: h.distance });
      break;
    }
  }
  for (const s of sectionGroup.children) {
    const h = raycaster.intersectObject(s, false)[0];
    if (h) hits.push({ point: h.point, normal: null, face: h.faceIndex, kind: 'section', distance: h.distance, tet: s.userData.tet[h.faceIndex] });
  }
  hits.sort((a, b) => a.distance - b.distance);
  return hits[0] ?? null;
}

async function pickAt(point, hit = {}) {
  if (!state?.frames) { showMessage('no frame field yet: run "Frame field" first'); return null; }
  // A click on the boundary lies on a face: step a little inside so the point is in its tet.
  const at = new THREE.Vector3(...point);
  if (hit.normal) at.addScaledVector(hit.normal, -1e-4 * model.diag);
  try {
    const p = await postJson('/api/pick', { at: at.toArray() });
    pick = { ...p, surfacePoint: point, hit };
    drawPick();
    app.picks++;
    const surface = hit.kind === 'boundary' && hit.face !== undefined ? model?.surfaceOf?.[hit.face] : undefined;
    const lines = [`tet ${p.tet}${p.singular ? ' (singular: pick elsewhere)' : ''}${hit.face !== undefined ? `, ${hit.kind} triangle ${hit.face}` : ''}` +
                   `${surface !== undefined ? `, surface ${surface}` : ''}`,
                   `at (${p.at.map((x) => x.toFixed(3)).join(', ')})`, `axes: ${axisLabels(p.axes)}`,
                   'choose an axis: click an arrow or press 1, 2, 3; B: boundary sheet; S: scan the axis'];
    $('pick-info').textContent = lines.join('\n');
    $('pick-info').className = 'info' + (p.singular ? ' bad' : '');
    const f = await postBuffer('/api/frames', { at: p.at, radius: 3.5 * p.edge_length, max: 400 });
    drawFrames(f, p.edge_length);
    updateButtons();
    return p;
  } catch (e) { showMessage(e.message); return null; }
}

// "1 ~ +x (2.1 deg), ...": each arrow's nearest world axis, as the report's start.axes names it.
function axisLabels(axes) {
  return (axes ?? []).map((a, k) => {
    let j = 0;
    for (let i = 1; i < 3; ++i) if (Math.abs(a[i]) > Math.abs(a[j])) j = i;
    const deg = (Math.acos(Math.min(1, Math.abs(a[j]) / Math.hypot(...a))) * 180) / Math.PI;
    return `${k + 1} ~ ${a[j] < 0 ? '-' : '+'}${'xyz'[j]} (${deg.toFixed(1)}°)`;
  }).join(', ');
}

// scan: the pick traced at offsets along the chosen axis; a tick per offset (green closed, red stopped).
async function scanAxis() {
  if (!pick?.axes) { showMessage('pick a point on the part first'); return; }
  const k = app.chosenAxis ?? 0;
  const h = pick.edge_length;
  const r = await command('/api/scan', { at: pick.at, dir: pick.axes[k], range: 8 * h, step: h / 2 }, 'scan');
  if (!r) return;
  const scan = (await getJson('/api/report')).scans?.at(-1);
  if (!scan) return;
  const positions = [], colours = [];
  const palette = { closed: new THREE.Color(0x22aa22), stopped: new THREE.Color(0xdd3333), none: new THREE.Color(0x888888) };
  for (const e of scan.offsets) {
    positions.push(...e.at);
    const c = palette[e.status] ?? palette.none;
    colours.push(c.r, c.g, c.b);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(colours, 3));
  const ticks = new THREE.Points(g, glyphClipped(new THREE.PointsMaterial({ size: 7, sizeAttenuation: false, vertexColors: true, depthTest: false, transparent: true })));
  ticks.renderOrder = 11;
  pickGroup.add(ticks);
  requestRender();
  $('pick-info').textContent += `\nscan of axis ${k + 1}: ${scan.closed} of ${scan.offsets.length} offsets close` +
    (scan.nearest_closed === null ? '' : `, the nearest at ${scan.nearest_closed.toFixed(3)}`) +
    ` [${scan.offsets.map((e) => (e.status === 'closed' ? '+' : e.status === 'stopped' ? 'x' : '.')).join('')}]`;
}

const glyphLength = () => (pick && model ? Math.max(4 * pick.edge_length, 0.06 * model.diag) : 0);
// Drawn over everything while the pick can be seen; behind the part (the view turned to its far
// side, part opaque) it is depth-tested, so the part hides it.
const occlusionRay = new THREE.Raycaster();
function updatePickOcclusion() {
  if (!pick || !model || !pickGroup.children.length) return;
  const at = new THREE.Vector3(...pick.at);
  const eye = camera.position.clone();
  const dist = eye.distanceTo(at);
  occlusionRay.set(eye, at.clone().sub(eye).normalize());
  occlusionRay.far = dist;
  occlusionRay.firstHitOnly = false;
  const seeThrough = model.mesh.material.transparent;
  const slack = 2 * pick.edge_length;
  const hit = occlusionRay.intersectObject(model.mesh, false)
    .find((h) => !(clipOn && clipPlane.distanceToPoint(h.point) < 0));
  const occluded = !seeThrough && layerVisible('boundary') && hit !== undefined && hit.distance < dist - slack;
  if (occluded === app.pickOccluded) return;
  app.pickOccluded = occluded;
  pickGroup.traverse((o) => { if (o.material) o.material.depthTest = occluded; });
}
function drawPick() {
  disposeGroup(pickGroup);
  app.pickOccluded = undefined;
  glyphPlane.copy(clipPlane);
  glyphPlane.constant += glyphLength();
  if (!pick) { requestRender(); return; }
  const at = new THREE.Vector3(...pick.at);
  const length = glyphLength();
  (pick.axes ?? []).forEach((a, k) => {
    // Both directions of an axis: a frame axis has no sign.
    for (const sign of [1, -1]) {
      const dir = new THREE.Vector3(...a).multiplyScalar(sign);
      const arrow = new THREE.ArrowHelper(dir, at, length, axisColours[k], length * 0.25, length * 0.12);
      // Only the cones are clickable: a line's pick threshold is in world units, too coarse here.
      arrow.cone.userData.axis = k;
      arrow.traverse((o) => { if (o.material) { o.material.depthTest = false; o.material.transparent = true; glyphClipped(o.material); } o.renderOrder = 10; });
      if (sign < 0) arrow.traverse((o) => { if (o.material) o.material.opacity = 0.45; });
      pickGroup.add(arrow);
    }
  });
  const v = pick.tet_vertices;
  const edges = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]].flatMap(([i, j]) => [...v[i], ...v[j]]);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(edges, 3));
  const tet = new THREE.LineSegments(g, glyphClipped(new THREE.LineBasicMaterial({ color: 0x000000, depthTest: false, transparent: true })));
  tet.renderOrder = 9;
  pickGroup.add(tet);
  requestRender();
}

function drawFrames(f, edge) {
  disposeGroup(layers.frames);
  const { positions, axes } = f.arrays;
  const n = positions.length / 3, h = 0.35 * edge;
  const seg = new Float32Array(18 * n), col = new Float32Array(18 * n);
  for (let i = 0; i < n; ++i)
    for (let k = 0; k < 3; ++k) {
      const c = new THREE.Color(axisColours[k]);
      for (let s = 0; s < 2; ++s) {
        const sign = s ? 1 : -1;
        for (let d = 0; d < 3; ++d) seg[18 * i + 6 * k + 3 * s + d] = positions[3 * i + d] + sign * h * axes[9 * i + 3 * k + d];
        col.set([c.r, c.g, c.b], 18 * i + 6 * k + 3 * s);
      }
    }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(seg, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  layers.frames.add(new THREE.LineSegments(g, clipped(new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.8 }))));
  requestRender();
}

let previewInFlight = null, previewQueued = null;
async function previewSheet(cmd) {
  if (busy) { showBusyMessage('a command is running: wait for it to finish (or Cancel it)'); return; }
  if (previewInFlight) { previewQueued = cmd; return previewInFlight; }  // keep only the latest choice
  const run = async () => {
    const t0 = performance.now();
    try {
      const b = await postBuffer('/api/preview', cmd);
      const t1 = performance.now();
      disposeGroup(previewGroup);
      previewGroup.add(sheetObject(b, new THREE.Color(0xffc000), 0.8));
      const t2 = performance.now();
      const t3 = await nextFrame();
      preview = { command: cmd, meta: b.meta };
      const timing = { server_ms: b.meta.trace_ms, fetch_ms: t1 - t0, build_ms: t2 - t1, render_ms: t3 - t2, total_ms: t3 - t0,
                       bytes: b.bytes, triangles: b.meta.triangles, tets: b.meta.tets };
      app.timings.push(timing);
      const stops = b.meta.stops.map((s) => `  ${s.reason}: ${s.message}`).join('\n');
      $('preview-info').className = 'info' + (b.meta.status === 'stopped' ? ' bad' : '');
      $('preview-info').textContent = `preview: ${b.meta.kind} sheet, ${b.meta.tets} tets, ${b.meta.status}` +
        `${b.meta.offset !== undefined ? `, offset ${b.meta.offset.toPrecision(3)}` : ''}` +
        `${stops ? '\n' + stops : ''}\n${timing.total_ms.toFixed(0)} ms (trace ${timing.server_ms.toFixed(0)} ms)  Enter: accept, Esc: discard`;
    } catch (e) {
      disposeGroup(previewGroup);
      preview = null;
      $('preview-info').className = 'info bad';
      $('preview-info').textContent = e.message;
      requestRender();
    }
    updateButtons();
  };
  previewInFlight = run();
  await previewInFlight;
  previewInFlight = null;
  if (previewQueued) { const next = previewQueued; previewQueued = null; await previewSheet(next); }
}
function chooseAxis(k) {
  if (!pick?.axes) { showMessage('pick a point on the part first'); return; }
  app.chosenAxis = k;
  return previewSheet({ cmd: 'sheet', at: pick.at, dir: pick.axes[k] });
}
// The boundary sheet command with the user's choices; null (and a message) when one is malformed.
function boundaryCommand(at) {
  const cmd = { cmd: 'boundary_sheet', at };
  const offset = $('boundary-offset').value.trim();
  if (offset !== '') {
    const d = Number(offset);
    if (!(d > 0) || !Number.isFinite(d)) { showMessage(`offset: '${offset}' is not a positive distance`); return null; }
    cmd.offset = d;
  }
  const surfaces = $('boundary-surfaces').value.trim();
  if (surfaces !== '') {
    const ids = surfaces.split(/[\s,]+/).filter((x) => x !== '');
    if (!ids.every((x) => /^\d+$/.test(x))) { showMessage(`surfaces: '${surfaces}' is not a list of surface ids`); return null; }
    cmd.surfaces = ids.map(Number);
  }
  if (!$('boundary-smooth').checked) cmd.follow_smooth = false;
  return cmd;
}
function choosePlane() {
  if (!pick?.axes) { showMessage('pick a point on the part first'); return; }
  return previewSheet({ cmd: 'plane_sheet', at: pick.at, normal: pick.axes[app.chosenAxis ?? 0] });
}
function chooseBoundary() {
  if (!pick) { showMessage('pick a point on the part first'); return; }
  const cmd = boundaryCommand(pick.surfacePoint);
  return cmd ? previewSheet(cmd) : undefined;
}
async function accept() {
  if (!preview) return;
  const r = await command('/api/accept', {}, 'accept sheet');
  if (r) clearPreview();
}
async function discard() {
  if (!preview) return;
  clearPreview();
  try { await postJson('/api/discard'); } catch { /* nothing kept anyway */ }
}
function clearPreview() {
  preview = null;
  disposeGroup(previewGroup);
  $('preview-info').textContent = '';
  updateButtons();
  requestRender();
}

// ---------- blocks ----------
let blockData = null;
const hexFaces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
function buildBlocks() {
  disposeGroup(layers.blocks);
  if (!blockData) return;
  const corners = blockData.arrays.corners;
  const count = corners.length / 24;
  const explode = Number($('explode').value);
  const all = new THREE.Vector3();
  for (let i = 0; i < corners.length; i += 3) all.add(new THREE.Vector3(corners[i], corners[i + 1], corners[i + 2]));
  all.multiplyScalar(1 / Math.max(1, corners.length / 3));
  const pos = [], col = [], edges = [];
  for (let b = 0; b < count; ++b) {
    const p = [];
    const c = new THREE.Vector3();
    for (let k = 0; k < 8; ++k) { p.push(new THREE.Vector3(corners[24 * b + 3 * k], corners[24 * b + 3 * k + 1], corners[24 * b + 3 * k + 2])); c.add(p[k]); }
    c.multiplyScalar(1 / 8);
    const offset = c.clone().sub(all).multiplyScalar(explode);
    const q = p.map((x) => x.clone().sub(c).multiplyScalar(explode > 0 ? 0.96 : 1).add(c).add(offset));
    const colour = new THREE.Color().setHSL(((b * 0.618) % 1), 0.45, 0.6);
    for (const f of hexFaces)
      for (const t of [[0, 1, 2], [0, 2, 3]])
        for (const i of t) { pos.push(...q[f[i]].toArray()); col.push(colour.r, colour.g, colour.b); }
    for (const f of hexFaces) for (let i = 0; i < 4; ++i) edges.push(...q[f[i]].toArray(), ...q[f[(i + 1) % 4]].toArray());
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  g.computeVertexNormals();
  layers.blocks.add(new THREE.Mesh(g, clipped(new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.7, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 }))));
  const eg = new THREE.BufferGeometry();
  eg.setAttribute('position', new THREE.Float32BufferAttribute(edges, 3));
  layers.blocks.add(new THREE.LineSegments(eg, clipped(new THREE.LineBasicMaterial({ color: 0x1d2330 }))));
  requestRender();
}
// New blocks (or hexes) sit inside the part: the layers that would hide them are switched off, and
// back on when those go (undo) or when a new sheet is accepted.
const autoHidden = new Set();
function showOnly(hidden) {
  for (const name of hidden) {
    const box = document.querySelector(`[data-layer="${name}"]`);
    if (box?.checked) { box.checked = false; autoHidden.add(name); }
  }
}
function restoreLayers(names = [...autoHidden], force = false) {
  for (const name of names) {
    const box = document.querySelector(`[data-layer="${name}"]`);
    if (box && (force || autoHidden.has(name))) box.checked = true;
    autoHidden.delete(name);
  }
}
async function loadBlocks() {
  blockData = await getBuffer('/api/blocks');
  showOnly(['boundary', 'zones', 'sheets']);
  const m = blockData.meta;
  $('blocks-info').className = 'info' + (m.conforming ? '' : ' bad');
  $('blocks-info').textContent = `${m.count} blocks, ${m.nodes} nodes, min corner Jacobian ${Number(m.min_corner_jacobian).toFixed(3)}` +
    (m.conforming ? '' : `\nnot conforming: ${(m.problems ?? []).join('; ')}`);
  buildBlocks();
}

// ---------- hex mesh and histogram ----------
let hexData = null;
let hexBin = null;
const sjColour = (v, c) => (v <= 0 ? c.setRGB(0.85, 0.1, 0.1) : c.setHSL(0.33 * Math.min(1, v), 0.7, 0.5));
function histogramBins(report, meta) {
  const h = report?.histogram ?? meta?.histogram;
  if (!h) return [];
  // The report's {bins, lo, hi, counts}, a list of counts, or a list of {lo, hi, count}.
  const list = Array.isArray(h) ? h : Array.isArray(h.counts) ? h.counts : Array.isArray(h.bins) ? h.bins : [];
  const lo = h.lo ?? -1, hi = h.hi ?? 1;
  return list.map((b, i) => (typeof b === 'number' ? { lo: lo + ((hi - lo) * i) / list.length, hi: lo + ((hi - lo) * (i + 1)) / list.length, count: b } : b));
}
function buildHex() {
  disposeGroup(layers.hex);
  if (!hexData) return;
  const { positions, quads, quad_hex: quadHex, jacobian, centroids } = hexData.arrays;
  const n = quadHex.length;
  const pos = new Float32Array(18 * n), col = new Float32Array(18 * n), edges = new Float32Array(24 * n);
  const c = new THREE.Color();
  const inBin = (v) => hexBin && v >= hexBin.lo && (v < hexBin.hi || (hexBin.hi >= 1 && v <= hexBin.hi));
  for (let q = 0; q < n; ++q) {
    const v = jacobian[quadHex[q]];
    if (hexBin) { if (inBin(v)) c.setRGB(0.9, 0.1, 0.8); else c.setRGB(0.8, 0.82, 0.85); } else sjColour(v, c);
    [0, 1, 2, 0, 2, 3].forEach((k, i) => {
      const p = quads[4 * q + k];
      pos.set(positions.subarray(3 * p, 3 * p + 3), 18 * q + 3 * i);
      col.set([c.r, c.g, c.b], 18 * q + 3 * i);
    });
    for (let k = 0; k < 4; ++k) {
      const a = quads[4 * q + k], b = quads[4 * q + ((k + 1) % 4)];
      edges.set(positions.subarray(3 * a, 3 * a + 3), 24 * q + 6 * k);
      edges.set(positions.subarray(3 * b, 3 * b + 3), 24 * q + 6 * k + 3);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.computeVertexNormals();
  layers.hex.add(new THREE.Mesh(g, clipped(new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.8, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 }))));
  const eg = new THREE.BufferGeometry();
  eg.setAttribute('position', new THREE.BufferAttribute(edges, 3));
  layers.hex.add(new THREE.LineSegments(eg, clipped(new THREE.LineBasicMaterial({ color: 0x2b3240, transparent: true, opacity: 0.5 }))));
  if (hexBin) {
    // Every hex of the bin, inner ones included, as a dot at its centre.
    const pts = [];
    for (let h = 0; h < jacobian.length; ++h) if (inBin(jacobian[h])) pts.push(centroids[3 * h], centroids[3 * h + 1], centroids[3 * h + 2]);
    const pg = new THREE.BufferGeometry();
    pg.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    layers.hex.add(new THREE.Points(pg, new THREE.PointsMaterial({ color: 0xd010c0, size: 6, sizeAttenuation: false, depthTest: false, transparent: true })));
    app.highlightedHexes = pts.length / 3;
  }
  requestRender();
}
function drawHistogram(bins) {
  const div = $('histogram');
  div.innerHTML = '';
  const max = Math.max(1, ...bins.map((b) => b.count));
  bins.forEach((b, i) => {
    const bar = document.createElement('div');
    bar.className = 'bar' + (b.hi <= 0 ? ' bad' : '') + (hexBin && hexBin.index === i ? ' sel' : '');
    bar.style.height = `${(100 * b.count) / max}%`;
    bar.title = `[${b.lo.toFixed(2)}, ${b.hi.toFixed(2)}): ${b.count} hexes`;
    bar.dataset.index = i;
    bar.addEventListener('click', () => {
      hexBin = hexBin?.index === i ? null : { ...b, index: i };
      buildHex();
      drawHistogram(bins);
    });
    div.appendChild(bar);
  });
}
async function loadHex() {
  hexData = await getBuffer('/api/hex');
  showOnly(['boundary', 'zones', 'sheets', 'blocks']);
  hexBin = null;
  const r = state.report.hex ?? hexData.meta;
  const f = (x) => (x === undefined ? '?' : Number(x).toFixed(3));
  $('hex-info').textContent = `${r.cells ?? hexData.meta.hexes} hexes, ${r.nodes ?? '?'} nodes; scaled Jacobian min ${f(r.min_scaled_jacobian ?? hexData.meta.histogram.min)}, mean ${f(r.mean_scaled_jacobian ?? hexData.meta.histogram.mean)}, inverted ${r.inverted ?? hexData.meta.histogram.inverted}`;
  drawHistogram(histogramBins(state.report.hex, hexData.meta));
  buildHex();
}

// CAD defects found at load (report cad.defects): what, where (click to fly there), and the healing.
function showCadDefects(cad) {
  const list = $('cad-defects');
  list.innerHTML = '';
  if (!cad || !cad.defects?.length) return;
  const head = document.createElement('li');
  head.innerHTML = `<b class="bad">${cad.defects.length} CAD defect${cad.defects.length > 1 ? 's' : ''}</b> ${cad.healing?.message ?? ''}`;
  list.appendChild(head);
  for (const d of cad.defects) {
    const li = document.createElement('li');
    const at = d.at.map((x) => Number(x.toPrecision(5))).join(', ');
    const what = d.kind === 'coincident_vertices' ? `vertices ${d.ids[0]} and ${d.ids[1]} ${d.size.toPrecision(3)} apart`
      : d.kind === 'tiny_curve' ? `curve ${d.ids[0]} ${d.size.toPrecision(3)} long` : `surface ${d.ids[0]} of area ${d.size.toPrecision(3)}`;
    li.textContent = `${what} at (${at})`;
    li.style.cursor = 'pointer';
    li.onclick = () => flyTo(new THREE.Vector3(...d.at));
    list.appendChild(li);
  }
}

// ---------- state from the server ----------
async function applyState(s) {
  state = s;
  const r = s.report ?? {};
  const modelKey = s.model ? keyOf([r.model, r.mesh, r.bbox]) : null;
  if (modelKey !== loadedKeys.model) {
    loadedKeys.model = modelKey;
    pick = null; drawPick(); clearPreview();
    app.chosenAxis = undefined;
    $('pick-info').textContent = pickHint;
    $('pick-info').className = 'info';
    if (!modelKey) { $('model-name').textContent = ''; $('model-info').textContent = ''; document.title = 'dualblock'; }
    if (modelKey) await loadBoundary(); else { disposeGroup(layers.boundary); disposeGroup(layers.curves); model = null; }
    for (const k of ['frames', 'zones', 'blocks', 'hex']) loadedKeys[k] = undefined;
    disposeGroup(layers.frames);
  }
  showCadDefects(s.model ? r.cad : null);
  const framesKey = s.frames ? keyOf([modelKey, r.frame, r.singularity?.lines]) : null;
  if (framesKey !== loadedKeys.frames) {
    loadedKeys.frames = framesKey;
    if (framesKey) await loadSingularities(); else disposeGroup(layers.singularities);
    // A new field (or undo across one) re-traces the sheets under the same ids: their surfaces are
    // new, their visibility stays.
    for (const [id, entry] of sheetMeshes) {
      disposeGroup(entry.group);
      layers.sheets.remove(entry.group);
      hiddenSheets[id] = !entry.visible;
    }
    sheetMeshes.clear();
    const now = (r.frame?.retraced ?? []).filter((x) => x.status === 'stopped' && x.was === 'closed');
    if (now.length) showMessage(`the new field stops sheet${now.length > 1 ? 's' : ''} ${now.map((x) => x.id).join(', ')} (traced again from their picks): see the sheet list`);
  }
  await syncSheets(s.frames ? r.sheets ?? [] : []);
  const zonesKey = s.check ? keyOf([framesKey, r.sheets?.map((x) => x.id), r.validity]) : null;
  if (zonesKey !== loadedKeys.zones) {
    loadedKeys.zones = zonesKey;
    if (zonesKey) await loadZones(); else { clearFocus(false); zoneData = null; buildZones(); }
    showValidity(r.validity);
  }
  const blocksKey = s.blocks ? keyOf([zonesKey, r.blocks]) : null;
  if (blocksKey !== loadedKeys.blocks) {
    loadedKeys.blocks = blocksKey;
    if (blocksKey) await loadBlocks(); else { blockData = null; buildBlocks(); $('blocks-info').textContent = ''; restoreLayers(); }
  }
  const hexKey = s.hex ? keyOf([blocksKey, r.hex]) : null;
  if (hexKey !== loadedKeys.hex) {
    loadedKeys.hex = hexKey;
    if (hexKey) await loadHex(); else {
      hexData = null; buildHex(); $('hex-info').textContent = ''; $('histogram').innerHTML = '';
      restoreLayers(blockData ? ['blocks'] : undefined);
    }
  }
  if (!s.preview && preview) clearPreview();
  showHistory(s.history);
  for (const name of Object.keys(layers)) if (name !== 'boundary') layers[name].visible = layerVisible(name);
  layers.boundary.visible = layerVisible('boundary') && !(zoneData && layerVisible('zones'));
  updateButtons();
  requestRender();
  app.stateVersion++;
}
// The steps undo and redo would take: done ones, newest last, then the undone ones (greyed).
function showHistory(history) {
  const ol = $('history');
  ol.innerHTML = '';
  for (const h of history?.undo ?? []) {
    const li = document.createElement('li');
    li.textContent = h.label;
    ol.appendChild(li);
  }
  ol.lastElementChild?.classList.add('current');
  for (const h of history?.redo ?? []) {
    const li = document.createElement('li');
    li.textContent = h.label;
    li.className = 'undone';
    li.title = 'undone: Redo brings it back';
    ol.appendChild(li);
  }
  $('history-box').querySelector('summary').textContent = `History (${history?.undo?.length ?? 0} steps)`;
}
function layerVisible(name) { return document.querySelector(`[data-layer="${name}"]`)?.checked ?? true; }
function updateButtons() {
  const has = (k) => Boolean(state?.[k]);
  $('undo').disabled = busy || !state?.can_undo;
  $('redo').disabled = busy || !state?.can_redo;
  // The buttons say what they will do: "Undo sheet #5", "Redo check".
  const undoStep = state?.history?.undo?.at(-1), redoStep = state?.history?.redo?.[0];
  $('undo').textContent = undoStep ? `Undo ${undoStep.label}` : 'Undo';
  $('redo').textContent = redoStep ? `Redo ${redoStep.label}` : 'Redo';
  $('accept').disabled = busy || !preview;
  $('discard').disabled = busy || !preview;
  $('frame').disabled = busy || !has('model');
  $('check').disabled = busy || !has('frames');
  $('blocks').disabled = busy || !has('frames');
  $('hex').disabled = busy || !has('blocks');
  $('export').disabled = busy || !has('model');
  for (const b of document.querySelectorAll('button.axis')) b.disabled = busy || !pick?.axes;
  $('boundary-sheet').disabled = busy || !pick;
  $('plane-sheet').disabled = busy || !pick?.axes;
}

// ---------- input ----------
let down = null;
canvas.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY, button: e.button }; });
canvas.addEventListener('pointerup', async (e) => {
  if (!down || down.button !== 0 || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4) return;
  down = null;
  screenRay(e.clientX, e.clientY);
  // An arrow first: it chooses the sheet normal.
  const arrowHit = raycaster.intersectObjects(pickGroup.children, true).find((h) => h.object.userData.axis !== undefined);
  if (arrowHit) { chooseAxis(arrowHit.object.userData.axis); return; }
  const hit = surfaceHit();
  if (!hit) return;
  await pickAt(hit.point.toArray(), hit);
});

// Loading replaces the session: asked first when it has sheets (undo brings it back, but few know).
function confirmReplace() {
  const n = state?.report?.sheets?.length ?? 0;
  return n === 0 || window.confirm(`Loading replaces this session and its ${n} sheet${n > 1 ? 's' : ''} (Undo brings them back). Load?`);
}
async function loadDemo() {
  if (!confirmReplace()) return;
  const tets = Number($('demo-tets').value) || 30000;
  const r = await command('/api/load_demo', { tets }, 'load demo');
  if (r && $('auto-frame').checked) await command('/api/frame', {}, 'frame');
}
async function loadPath() {
  const path = $('load-path').value.trim();
  if (!path) { showMessage('type a model path (relative to the working folder)'); return; }
  if (!confirmReplace()) return;
  const tets = Number($('demo-tets').value);
  const r = await command('/api/load', tets > 0 && !/\.(msh|vtk|mesh)$/i.test(path) ? { path, tets } : { path }, 'load');
  if (r && $('auto-frame').checked) await command('/api/frame', {}, 'frame');
}
async function saveJournal() {
  try {
    const text = await getText('/api/journal');
    const url = URL.createObjectURL(new Blob([text], { type: 'application/x-ndjson' }));
    const a = document.createElement('a');
    a.href = url;
    a.download = 'session.jsonl';
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  } catch (e) { showMessage(e.message); }
}
async function runHex() {
  const cells = Number($('hex-cells').value) || 4;
  await stageCommand('/api/hex', { cells }, 'hex mesh');
}
async function runExport() {
  const path = $('export-path').value.trim();
  const r = await command('/api/export', { path }, 'export');
  if (r) showMessage(`written ${path} in the working folder`, true);
}
function toggleHelp(show) {
  const h = $('help');
  h.hidden = show === undefined ? !h.hidden : !show;
}

$('load-demo').addEventListener('click', loadDemo);
$('load').addEventListener('click', loadPath);
$('frame').addEventListener('click', () => command('/api/frame', {}, 'frame'));
$('fit').addEventListener('click', fit);
$('clip').addEventListener('change', updateClip);
$('clip-axis').addEventListener('change', updateClip);
$('clip-offset').addEventListener('input', updateClip);
$('clip-flip').addEventListener('click', () => { clipFlip = !clipFlip; updateClip(); });
for (const b of document.querySelectorAll('button.axis')) b.addEventListener('click', () => chooseAxis(Number(b.dataset.axis)));
$('scan').addEventListener('click', scanAxis);
$('boundary-sheet').addEventListener('click', chooseBoundary);
$('plane-sheet').addEventListener('click', choosePlane);
$('accept').addEventListener('click', accept);
$('discard').addEventListener('click', discard);
$('undo').addEventListener('click', () => command('/api/undo', {}, 'undo'));
$('redo').addEventListener('click', () => command('/api/redo', {}, 'redo'));
// A stage asked again with nothing changed keeps its results (and those after it): say so.
async function stageCommand(path, body, label) {
  const r = await command(path, body, label);
  if (r && r.changed === false) showMessage(`${label}: nothing changed since the last ${label}; its results (and the later ones) stay`, true);
  return r;
}
$('check').addEventListener('click', () => stageCommand('/api/check', $('relax').checked ? { relax_3_5: true } : {}, 'check'));
$('blocks').addEventListener('click', () => stageCommand('/api/blocks', {}, 'blocks'));
$('cancel').addEventListener('click', async () => {
  try { await postJson('/api/cancel'); setStatus('cancelling…'); } catch (e) { showMessage(e.message); }
});
$('explode').addEventListener('input', buildBlocks);
$('hex').addEventListener('click', runHex);
$('export').addEventListener('click', runExport);
$('save-journal').addEventListener('click', saveJournal);
$('help-button').addEventListener('click', () => toggleHelp());
$('help-close').addEventListener('click', () => toggleHelp(false));
for (const box of document.querySelectorAll('[data-layer]'))
  box.addEventListener('change', () => {
    autoHidden.delete(box.dataset.layer);
    for (const name of Object.keys(layers)) layers[name].visible = layerVisible(name);
    layers.boundary.visible = layerVisible('boundary') && !(zoneData && layerVisible('zones'));
    requestRender();
  });

window.addEventListener('keydown', (e) => {
  const typing = ['INPUT', 'SELECT', 'TEXTAREA'].includes(document.activeElement?.tagName) && document.activeElement.type !== 'checkbox' && document.activeElement.type !== 'range';
  if (e.key === 'Escape') { if (!$('help').hidden) toggleHelp(false); else if (!preview && app.focus) clearFocus(); else discard(); return; }
  if (typing && e.key === 'Enter') { e.preventDefault(); enterInBox(document.activeElement); return; }
  if (typing) return;
  const mod = e.ctrlKey || e.metaKey;
  if (mod && (e.key === 'z' || e.key === 'Z')) {
    e.preventDefault();
    if (e.shiftKey) { if (state?.can_redo) command('/api/redo', {}, 'redo'); } else if (state?.can_undo) command('/api/undo', {}, 'undo');
    return;
  }
  if (mod && e.key === 'y') { e.preventDefault(); if (state?.can_redo) command('/api/redo', {}, 'redo'); return; }
  if (mod) return;
  if (['1', '2', '3'].includes(e.key)) { e.preventDefault(); chooseAxis(Number(e.key) - 1); }
  else if (e.key === 's' || e.key === 'S') { e.preventDefault(); scanAxis(); }
  else if (e.key === 'b' || e.key === 'B') chooseBoundary();
  else if (e.key === 'p' || e.key === 'P') choosePlane();
  else if (e.key === 'Enter') { e.preventDefault(); accept(); }  // not also a click on the focused button
  else if (e.key === 'f' || e.key === 'F') fit();
  else if (e.key === 'c' || e.key === 'C') { $('clip').checked = !$('clip').checked; updateClip(); }
  else if (e.key === 'h' || e.key === 'H' || e.key === '?') toggleHelp();
});

// Enter in a box: the box's own action (load, export, a boundary sheet with the new choices), else it
// accepts the preview as anywhere on the page, and says so.
function enterInBox(box) {
  const boundaryBoxes = ['boundary-offset', 'boundary-surfaces'];
  box.blur();
  if (box.id === 'load-path') loadPath();
  else if (box.id === 'export-path') runExport();
  else if (boundaryBoxes.includes(box.id) && pick && keyOf(boundaryCommand(pick.surfacePoint)) !== keyOf(preview?.command)) chooseBoundary();
  else if (preview) { showMessage('Enter: the preview is accepted (the box was left)', true); accept(); }
  else showMessage('Enter accepts a sheet preview; there is none (pick the part, then an axis)');
}

// For tests and benchmarks: read-only views and the screen position of a world point.
const app = {
  stats, timings: [], picks: 0, stateVersion: 0, lastError: null, progressShown: [], focus: null, pickOccluded: undefined,
  get state() { return state; },
  get busy() { return busy; },
  get preview() { return preview; },
  get pick() { return pick; },
  project(p) {
    const v = new THREE.Vector3(...p).project(camera);
    const r = canvas.getBoundingClientRect();
    return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
  },
  boundaryTriangleAt(clientX, clientY) {
    screenRay(clientX, clientY);
    return surfaceHit();
  },
  // Benchmarks: the same path as a click (pick, then an axis), without the ray cast.
  pickAt: (at) => pickAt(at),
  chooseAxis: (k) => chooseAxis(k),
  sheetColour: (id) => sheetColour(id).toArray(),
  runCommand: (path, body) => command(path, body),
  progressText: (p) => progressText(p),
  // Looks at the part from direction `dir` (world), as a standard view does.
  viewFrom: (dir) => viewFrom(new THREE.Vector3(...dir)),
  // Drawn materials the clipping plane does not cut while it is on (none should be).
  unclippedMaterials() {
    const names = [];
    if (!clipOn) return names;
    scene.traverse((o) => {
      // The section is the cut itself; markers say where a violation is, wherever it is.
      if (!o.material || !o.visible || o.parent === markerGroup || o.parent === sectionGroup) return;
      if (!(o.material.clippingPlanes?.length > 0)) names.push(o.parent?.name || o.type);
    });
    return names;
  },
  triangleVertices(face) {
    if (!model) return null;
    return [0, 1, 2].map((k) => model.triangles[3 * face + k]);
  },
};
window.dualblock = app;

(async () => {
  try {
    await applyState(await getJson('/api/state'));
    // The server holds a preview from before a reload: trace it again (the same sheet), so Enter accepts it.
    if (state?.preview && state.preview_command && !preview) await previewSheet(state.preview_command);
  } catch (e) { showMessage(`cannot reach the server: ${e.message}`); }
  app.ready = true;
})();
