// Picking a tet, its frame axes, previews of sheets and their acceptance.
import * as THREE from 'three';
import { getJson, postBuffer, postJson } from './api.js';
import { $, app, busy, command, layerVisible, showBusyMessage, showMessage, state } from './session.js';
import { applyClipping, beforeRender, camera, canvas, clip, clipped, clippedAway, disposeGroup, glyphClipped, layers, model, nextFrame, pickGroup, previewGroup, requestRender, sectionGroup } from './scene.js';
import { sheetObject } from './sheets.js';
import { updateButtons } from './panels.js';

// ---------- pick, preview, accept ----------
export const pickHint = 'Click the part (or the clipping plane) to pick a tet.';
export let pick = null;     // server's pick answer + the clicked surface point
export let preview = null;  // { command, meta }
export const axisColours = [0xdd3333, 0x22aa22, 0x3366dd];
export const raycaster = new THREE.Raycaster();

export function screenRay(clientX, clientY) {
  const r = canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  raycaster.firstHitOnly = false;
}

export function surfaceHit() {
  const hits = [];
  if (model) {
    for (const h of raycaster.intersectObject(model.mesh, false)) {
      if (clippedAway(h.point)) continue;  // cut away: not visible
      hits.push({ point: h.point, normal: h.face.normal.clone(), face: h.faceIndex, kind: 'boundary', distance: h.distance });
      break;
    }
  }
  for (const s of sectionGroup.children) {
    if (!s.userData.tet) continue;  // the hex section: cells to look at, not tets to pick
    const h = raycaster.intersectObject(s, false)[0];
    if (h) hits.push({ point: h.point, normal: null, face: h.faceIndex, kind: 'section', distance: h.distance, tet: s.userData.tet[h.faceIndex] });
  }
  hits.sort((a, b) => a.distance - b.distance);
  return hits[0] ?? null;
}

export async function pickAt(point, hit = {}) {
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
                   'choose an axis: click an arrow, press 1, 2, 3, or X, Y, Z for the one nearest that world axis; B: boundary sheet; S: scan the axis'];
    $('pick-info').textContent = lines.join('\n');
    $('pick-info').className = 'info' + (p.singular ? ' bad' : '');
    const f = await postBuffer('/api/frames', { at: p.at, radius: 3.5 * p.edge_length, max: 400 });
    drawFrames(f, p.edge_length);
    updateButtons();
    return p;
  } catch (e) { showMessage(e.message); return null; }
}

// "1 ~ +x (2.1 deg), ...": each arrow's nearest world axis, as the report's start.axes names it.
// Each frame axis's nearest world axis ({ j, sign, deg }): what the arrows, buttons and X/Y/Z keys say.
export function nearestWorld(a) {
  let j = 0;
  for (let i = 1; i < 3; ++i) if (Math.abs(a[i]) > Math.abs(a[j])) j = i;
  return { j, sign: a[j] < 0 ? '-' : '+', deg: (Math.acos(Math.min(1, Math.abs(a[j]) / Math.hypot(...a))) * 180) / Math.PI };
}
export const axisText = (a, k) => { const w = nearestWorld(a); return `${k + 1} ${'xyz'[w.j]} ${w.deg.toFixed(0)}°`; };
// A label that keeps its size on screen, drawn over everything (but cut like the glyph).
export function textSprite(text, colour) {
  const c = document.createElement('canvas');
  const ctx = c.getContext('2d');
  ctx.font = 'bold 28px system-ui, sans-serif';
  c.width = Math.ceil(ctx.measureText(text).width) + 12;
  c.height = 38;
  ctx.font = 'bold 28px system-ui, sans-serif';
  ctx.fillStyle = '#ffffffe6';
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = `#${new THREE.Color(colour).getHexString()}`;
  ctx.fillText(text, 6, 29);
  const texture = new THREE.CanvasTexture(c);
  texture.colorSpace = THREE.SRGBColorSpace;  // the canvas's colours, not washed out
  const sprite = new THREE.Sprite(glyphClipped(new THREE.SpriteMaterial({ map: texture, depthTest: false, transparent: true, sizeAttenuation: false })));
  sprite.scale.set((0.024 * c.width) / c.height, 0.024, 1);
  sprite.renderOrder = 11;
  sprite.userData.label = text;
  return sprite;
}
// The frame axis nearest world axis j (the X, Y, Z keys).
export function chooseWorldAxis(j) {
  if (!pick?.axes) { showMessage('pick a point on the part first'); return; }
  let k = 0;
  for (let i = 1; i < 3; ++i) if (Math.abs(pick.axes[i][j]) > Math.abs(pick.axes[k][j])) k = i;
  return chooseAxis(k);
}
export function axisLabels(axes) {
  return (axes ?? []).map((a, k) => {
    let j = 0;
    for (let i = 1; i < 3; ++i) if (Math.abs(a[i]) > Math.abs(a[j])) j = i;
    const deg = (Math.acos(Math.min(1, Math.abs(a[j]) / Math.hypot(...a))) * 180) / Math.PI;
    return `${k + 1} ~ ${a[j] < 0 ? '-' : '+'}${'xyz'[j]} (${deg.toFixed(1)}°)`;
  }).join(', ');
}

// scan: the pick traced at offsets along the chosen axis; a tick per offset (green closed, red stopped).
export async function scanAxis() {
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

export const glyphLength = () => (pick && model ? Math.max(4 * pick.edge_length, 0.06 * model.diag) : 0);
// Drawn over everything while the pick can be seen; behind the part (the view turned to its far
// side, part opaque) it is depth-tested, so the part hides it.
export const occlusionRay = new THREE.Raycaster();
export function updatePickOcclusion() {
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
    .find((h) => !clippedAway(h.point));
  const occluded = !seeThrough && layerVisible('boundary') && hit !== undefined && hit.distance < dist - slack;
  if (occluded === app.pickOccluded) return;
  app.pickOccluded = occluded;
  pickGroup.traverse((o) => { if (o.material) o.material.depthTest = occluded; });
}
export function drawPick() {
  disposeGroup(pickGroup);
  app.pickOccluded = undefined;
  applyClipping(glyphLength());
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
    const label = textSprite(axisText(a, k), axisColours[k]);
    label.position.copy(at).addScaledVector(new THREE.Vector3(...a), length * 1.15);
    pickGroup.add(label);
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

export function drawFrames(f, edge) {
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

export let previewInFlight = null, previewQueued = null;
let previewToken = 0;  // bumped when the preview is cleared: answers that come later are dropped
// Draws a preview answer; false when it came too late (the preview was accepted, discarded or replaced).
async function showPreview(cmd, b, t0, token, first) {
  if (token !== previewToken) return false;
  const t1 = performance.now();
  disposeGroup(previewGroup);
  previewGroup.add(sheetObject(b, new THREE.Color(0xffc000), 0.8));
  const t2 = performance.now();
  const t3 = await nextFrame();
  if (token !== previewToken) return false;
  preview = { command: cmd, meta: b.meta };
  const timing = { server_ms: b.meta.trace_ms, fetch_ms: t1 - t0, build_ms: t2 - t1, render_ms: t3 - t2, total_ms: t3 - t0,
                   bytes: b.bytes, triangles: b.meta.triangles, tets: b.meta.tets, partial: !!b.meta.partial, first };
  app.timings.push(timing);
  const stops = b.meta.stops.map((s) => `  ${s.reason}: ${s.message}`).join('\n');
  $('preview-info').className = 'info' + (b.meta.status === 'stopped' ? ' bad' : '');
  $('preview-info').textContent = `preview: ${b.meta.kind} sheet, ${b.meta.tets} tets, ${b.meta.status}` +
    `${b.meta.partial ? ' (shown to its first stop; tracing the rest...)' : ''}` +
    `${b.meta.offset !== undefined ? `, offset ${b.meta.offset.toPrecision(3)}` : ''}` +
    `${stops ? '\n' + stops : ''}\n${timing.total_ms.toFixed(0)} ms (trace ${timing.server_ms.toFixed(0)} ms)  Enter: accept, Esc: discard`;
  return true;
}
// A field sheet is asked for quickly first: a sheet that stops comes back as soon as it does (its
// verdict), drawn to that point; the whole sheet (what accepting gives) follows unless another choice
// is waiting.
export async function previewSheet(cmd) {
  if (busy) { showBusyMessage('a command is running: wait for it to finish (or Cancel it)'); return; }
  if (previewInFlight) { previewQueued = cmd; return previewInFlight; }  // keep only the latest choice
  const run = async () => {
    const token = ++previewToken;
    let t0 = performance.now();
    try {
      const b = await postBuffer('/api/preview', cmd.cmd === 'sheet' ? { ...cmd, quick: true } : cmd);
      if (await showPreview(cmd, b, t0, token, true) && b.meta.partial && !previewQueued) {
        updateButtons();
        t0 = performance.now();
        await showPreview(cmd, await postBuffer('/api/preview', cmd), t0, token, false);
      }
    } catch (e) {
      if (token === previewToken) {
        disposeGroup(previewGroup);
        preview = null;
        $('preview-info').className = 'info bad';
        $('preview-info').textContent = e.message;
        requestRender();
      }
    }
    updateButtons();
  };
  previewInFlight = run();
  await previewInFlight;
  previewInFlight = null;
  if (previewQueued) { const next = previewQueued; previewQueued = null; await previewSheet(next); }
}
export function chooseAxis(k) {
  if (!pick?.axes) { showMessage('pick a point on the part first'); return; }
  app.chosenAxis = k;
  return previewSheet({ cmd: 'sheet', at: pick.at, dir: pick.axes[k] });
}
// The boundary sheet command with the user's choices; null (and a message) when one is malformed.
export function boundaryCommand(at) {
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
export function choosePlane() {
  if (!pick?.axes) { showMessage('pick a point on the part first'); return; }
  return previewSheet({ cmd: 'plane_sheet', at: pick.at, normal: pick.axes[app.chosenAxis ?? 0] });
}
export function chooseBoundary() {
  if (!pick) { showMessage('pick a point on the part first'); return; }
  const cmd = boundaryCommand(pick.surfacePoint);
  return cmd ? previewSheet(cmd) : undefined;
}
export async function accept() {
  if (!preview) return;
  // The whole sheet may still be on its way: the server then holds it, and accepting takes it as is.
  if (previewInFlight) await previewInFlight;
  if (!preview) return;
  const r = await command('/api/accept', {}, 'accept sheet');
  if (r) clearPreview();
}
export async function discard() {
  if (!preview) return;
  clearPreview();
  const inFlight = previewInFlight;
  if (inFlight) await inFlight;  // its answer would leave the server holding the preview again
  try { await postJson('/api/discard'); } catch { /* nothing kept anyway */ }
}
export function clearPreview() {
  ++previewToken;
  preview = null;
  disposeGroup(previewGroup);
  $('preview-info').textContent = '';
  updateButtons();
  requestRender();
}

export function clearPick() {
  pick = null;
  drawPick();
  clearPreview();
}
beforeRender.push(updatePickOcclusion);
