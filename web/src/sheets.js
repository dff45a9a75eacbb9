// Accepted sheets: their surfaces, colours and the sheet list.
import * as THREE from 'three';
import { getBuffer } from './api.js';
import { $, app, command, layerVisible } from './session.js';
import { beforeRender, clipped, disposeGroup, layers, previewGroup, requestRender } from './scene.js';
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
beforeRender.push(updatePartOpacity);
