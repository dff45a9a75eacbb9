// Dual zones, the check's violations and warnings, and a violation in focus (markers).
import * as THREE from 'three';
import { getBuffer } from './api.js';
import { $, app, layerVisible } from './session.js';
import { clip, clipped, clippedMaterials, disposeGroup, flyTo, layers, markerGroup, model, requestRender } from './scene.js';
import { loadSection } from './layers.js';
import { sheetMeshes } from './sheets.js';
import { updateLegend } from './panels.js';

// ---------- zones ----------
export let zoneData = null;
export let highlightedZones = null;
export function zoneColour(z, out, none = 0x999999) {
  if (z === 0xffffffff) return out.setHex(none);
  if (highlightedZones && !highlightedZones.has(z)) return out.setRGB(0.82, 0.84, 0.87);
  const hue = ((z * 0.618033988749895) % 1 + 1) % 1;
  return out.setHSL(hue, 0.55, highlightedZones ? 0.5 : 0.62);
}
export function buildZones() {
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
export async function loadZones() {
  zoneData = await getBuffer('/api/zones');
  clearFocus(false);
  highlightedZones = null;
  buildZones();
  if (clip.on) loadSection();
}
export function showValidity(validity) {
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
    li.addEventListener('click', () => {
      // A marker where it is (and on the CAD vertices it names), until Esc or another click.
      clearFocus();
      const vertices = w.entities.filter((e) => e.kind === 'vertex').map((e) => e.id);
      const gv = model?.geomVertices;
      const at = vertices.filter((id) => gv && 3 * id + 2 < gv.length).flatMap((id) => [gv[3 * id], gv[3 * id + 1], gv[3 * id + 2]]);
      markerGroup.add(marker(w.at, 0xe0a800, 16));
      if (at.length) markerGroup.add(marker(at, 0xff8c00, 12));
      app.focus = { warning: true, zones: [], sheets: [], vertices, markers: 1 + at.length / 3 };
      flyTo(w.at);
      app.flewTo = w.at;
      requestRender();
    });
    warnings.appendChild(li);
  });
}

export function marker(points, colour, size) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
  const m = new THREE.Points(g, new THREE.PointsMaterial({ color: colour, size, sizeAttenuation: false, depthTest: false, transparent: true }));
  m.renderOrder = 12;
  return m;
}
export function focusOn(v, validity, index) {
  clearFocus(false);
  const sheets = new Set(v.entities.filter((e) => e.kind === 'sheet').map((e) => e.id));
  for (const z of v.zones) for (const id of validity.zone_list?.[z]?.sheets ?? []) sheets.add(id);
  const vertices = v.entities.filter((e) => e.kind === 'vertex').map((e) => e.id);
  highlightedZones = new Set(v.zones);
  for (const [id, entry] of sheetMeshes) {
    entry.group.visible = entry.visible && sheets.has(id);
    entry.group.traverse((o) => { if (o.isMesh) { o.material.opacity = 0.3; o.material.transparent = true; o.material.depthWrite = false; } });
  }
  markerGroup.add(marker(v.at, 0xd0021b, 16));
  const gv = model?.geomVertices;
  const at = vertices.filter((id) => gv && 3 * id + 2 < gv.length).flatMap((id) => [gv[3 * id], gv[3 * id + 1], gv[3 * id + 2]]);
  if (at.length) markerGroup.add(marker(at, 0xff8c00, 12));
  app.focus = { index, zones: [...v.zones], sheets: [...sheets], vertices, markers: 1 + at.length / 3 };
  updateLegend();
  buildZones();
  if (clip.on) loadSection();
  requestRender();
}
export function clearFocus(rebuild = true) {
  disposeGroup(markerGroup);
  if (!app.focus) return;
  app.focus = null;
  highlightedZones = null;
  for (const x of $('violations').children) x.classList.remove('sel');
  for (const entry of sheetMeshes.values()) {
    entry.group.visible = entry.visible;
    entry.group.traverse((o) => { if (o.isMesh) { o.material.opacity = 0.85; o.material.depthWrite = false; } });
  }
  updateLegend();
  if (rebuild) { buildZones(); if (clip.on) loadSection(); requestRender(); }
}

export function clearZones() {
  clearFocus(false);
  zoneData = null;
  buildZones();
}

// The report's ten worst hexes (hex.worst): listed under the hex mesh and drawn as markers with the
// hex layer; a click flies to one and marks it larger.
export function showWorstHexes(worst) {
  const ul = $('worst-hexes');
  ul.innerHTML = '';
  for (const o of [...layers.hex.children]) if (o.userData.worst) { layers.hex.remove(o); o.geometry.dispose(); clippedMaterials.delete(o.material); o.material.dispose(); }
  app.worstMarkers = 0;
  if (!worst?.length) return;
  const dots = marker(worst.flatMap((w) => w.at), 0x7a1fa2, 9);
  clipped(dots.material);  // with the hexes: hidden where they are cut away
  dots.userData.worst = true;
  layers.hex.add(dots);
  app.worstMarkers = worst.length;
  worst.forEach((w, i) => {
    const li = document.createElement('li');
    li.textContent = `hex ${w.hex} (block ${w.block}): scaled Jacobian ${Number(w.scaled_jacobian).toFixed(3)}`;
    li.className = w.scaled_jacobian <= 0 ? 'bad' : '';
    li.title = 'Fly to it';
    li.addEventListener('click', () => {
      for (const o of [...layers.hex.children]) if (o.userData.chosen) { layers.hex.remove(o); o.geometry.dispose(); clippedMaterials.delete(o.material); o.material.dispose(); }
      const chosen = marker(w.at, 0xd0021b, 16);
      clipped(chosen.material);
      chosen.userData.worst = chosen.userData.chosen = true;
      layers.hex.add(chosen);
      for (const x of ul.children) x.classList.toggle('sel', x === li);
      flyTo(w.at, model ? model.diag * 0.6 : 1);
      app.flewTo = w.at;
      app.worstChosen = i;
    });
    ul.appendChild(li);
  });
}
