// Accepted sheets: their surfaces, colours and the sheet list.
import * as THREE from 'three';
import { getBuffer } from './api.js';
import { $, app, command, layerVisible, showMessage } from './session.js';
import { marker } from './zones.js';
import { beforeRender, clipped, disposeGroup, flyTo, layers, model, previewGroup, requestRender } from './scene.js';
import { restoreLayers } from './layers.js';

// Sheets lie inside the part: it turns translucent while any is shown.
export function updatePartOpacity() {
  // A violation in focus hides the sheets in front of its zone: the part stays opaque to show it.
  const seeThrough = !app.focus && (previewGroup.children.length > 0 || (layerVisible('sheets') && sheetMeshes.size > 0));
  for (const group of [layers.boundary, layers.zones])
    for (const mesh of group.children)
      if (mesh.isMesh) { mesh.material.transparent = seeThrough; mesh.material.opacity = seeThrough ? 0.45 : 1; mesh.material.depthWrite = !seeThrough; }
}
// ---------- sheets ----------
export const sheetMeshes = new Map();  // id -> { group, colour, visible }
export const hiddenSheets = {};  // id -> true: hidden by the user (kept when the sheet is traced again)
// Golden-angle hues (137.5° apart), with the lightness cycling over three levels: ids 8 or 13 apart,
// whose hues come within 20°, differ in lightness (#9 was nearly #1's colour).
export const sheetColour = (id) => new THREE.Color().setHSL(((id * 0.381966) % 1 + 0.08) % 1, 0.7, [0.42, 0.56, 0.7][id % 3]);
export const seenSheets = new Set();  // ids this page has listed: a new one was just accepted
export function sheetObject(buffer, colour, opacity) {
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
export async function syncSheets(list) {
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
    // Where it stops: red markers that go with the sheet (hidden with it, cut by the planes).
    if (s.stops?.length) {
      const stops = marker(s.stops.flatMap((x) => x.at), 0xd0021b, 11);
      clipped(stops.material);
      stops.userData.stops = s.id;
      group.add(stops);
    }
    layers.sheets.add(group);
    const visible = !hiddenSheets[s.id];
    group.visible = visible;
    sheetMeshes.set(s.id, { group, colour, visible });
  }
  showSheetList(list);
}

// "⟂ +x (2.1°) at x = 0.470": the world axis nearest the sheet's normal at its pick, and where it is
// along it; a boundary sheet names its offset.
export function sheetWhere(s) {
  const n = s.start?.normal, at = s.start?.at;
  if (s.kind === 'boundary') return s.offset !== undefined ? `offset ${Number(s.offset).toPrecision(3)}` : '';
  if (!n || !at) return '';
  let j = 0;
  for (let i = 1; i < 3; ++i) if (Math.abs(n[i]) > Math.abs(n[j])) j = i;
  const deg = (Math.acos(Math.min(1, Math.abs(n[j]) / Math.hypot(...n))) * 180) / Math.PI;
  return `⟂ ${'xyz'[j]} (${deg.toFixed(1)}°) at ${'xyz'[j]} = ${at[j].toPrecision(4)}`;
}
// Hover: the sheet stands out (opaque, lit), the others fade.
function highlightSheet(id) {
  app.hoveredSheet = id;
  for (const [other, entry] of sheetMeshes)
    entry.group.traverse((o) => {
      if (!o.isMesh) return;  // the surface, not its stop markers
      o.material.opacity = id === null ? 0.85 : other === id ? 1 : 0.2;
      o.material.emissive?.setHex(other === id ? 0x333333 : 0x000000);
    });
  requestRender();
}
function showSheetList(list) {
  const ul = $('sheet-list');
  ul.innerHTML = '';
  for (const s of list) {
    const entry = sheetMeshes.get(s.id);
    const li = document.createElement('li');
    li.dataset.id = s.id;
    const stops = s.stops?.length ?? 0;
    li.innerHTML = `<span class="swatch" style="background:#${entry.colour.getHexString()}"></span>
      <label class="eye" title="show or hide this sheet"><input type="checkbox" ${entry.visible ? 'checked' : ''}></label>
      <span class="name" title="fly to it"><b>#${s.id}</b> ${s.kind} sheet ${sheetWhere(s)}<br><span class="sub"> · ${s.tets.toLocaleString('en')} tets, ${s.status}` +
      `${stops ? `, <b class="bad stops" title="fly to the stops in turn">${stops} stop${stops > 1 ? 's' : ''}</b>` : ''}${s.warnings?.length ? ' <b class="bad">⚠</b>' : ''}</span></span>
      <button title="Remove the sheet">✕</button>`;
    const notes = [...(s.stops ?? []).map((x) => `${x.reason}: ${x.message}`), ...(s.warnings ?? [])];
    if (notes.length) li.title = notes.join('\n');
    li.querySelector('input').addEventListener('change', (e) => {
      entry.visible = e.target.checked;
      hiddenSheets[s.id] = !entry.visible;
      entry.group.visible = entry.visible;
      requestRender();
    });
    li.addEventListener('mouseenter', () => highlightSheet(s.id));
    li.addEventListener('mouseleave', () => highlightSheet(null));
    let nextStop = 0;
    li.querySelector('.stops')?.addEventListener('click', (e) => {
      e.stopPropagation();
      const stop = s.stops[nextStop++ % s.stops.length];
      flyTo(stop.at, model ? model.diag * 0.4 : 1);
      app.flewTo = stop.at;
      showMessage(`sheet #${s.id} stops here: ${stop.reason}: ${stop.message}`, true);
    });
    li.querySelector('.name').addEventListener('click', () => {
      // The middle of the sheet's cuts, from far enough to see it whole.
      const b = s.bbox;
      const at = b ? [0, 1, 2].map((k) => (b[k] + b[k + 3]) / 2) : s.start.at;
      const size = b ? Math.hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]) : 0;
      flyTo(at, Math.max(size * 1.4, model ? model.diag * 0.5 : 1));
      app.flewTo = at;
    });
    li.querySelector('button').addEventListener('click', () => command('/api/remove', { id: s.id }, `remove sheet ${s.id}`));
    ul.appendChild(li);
  }
}
beforeRender.push(updatePartOpacity);
