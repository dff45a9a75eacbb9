// The layers drawn from the server's buffers: part, singular lines, section, blocks, hex mesh.
import * as THREE from 'three';
import { getBuffer, postBuffer } from './api.js';
import { $, app, layerVisible, showMessage, state } from './session.js';
import { applyClipping, clip, clipped, clipping, clipPlanes, disposeGroup, fit, flyTo, keepInView, layers, model, requestRender, sectionGroup, setDepthRange, setModel } from './scene.js';
import { showWorstHexes, zoneColour } from './zones.js';
import { glyphLength, pick } from './picking.js';

export async function loadBoundary() {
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
  setModel({ min, max, center: min.clone().add(max).multiplyScalar(0.5), diag: max.distanceTo(min), mesh, meta: b.meta,
            positions: b.arrays.positions, triangles: b.arrays.triangles, surfaceOf: b.arrays.surface,
            geomVertices: b.arrays.geom_vertices, segments: b.arrays.segments, segmentCurve: b.arrays.segment_curve });
  setDepthRange(model.diag);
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

// ---------- singularity graph ----------
export const valenceColour = (v, mixed) => (mixed ? 0x9b59b6 : v === 3 ? 0x1f6fe0 : v === 5 ? 0xe0331f : 0xe0a800);
export async function loadSingularities() {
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
export let sectionTimer = null;
export function toggleClipFlip(k) { clip.flip[k] = !clip.flip[k]; updateClip(); }
export function updateClip() {
  if (!model) return;
  for (let k = 0; k < 3; ++k) {
    const t = Number($(`clip-offset-${'xyz'[k]}`).value);
    const lo = model.min.getComponent(k), hi = model.max.getComponent(k);
    const v = lo + t * (hi - lo);
    // Keeps the side where n . p + constant >= 0: by default the part below the plane, which the
    // default view (from above) then shows cut open.
    const n = new THREE.Vector3().setComponent(k, clip.flip[k] ? 1 : -1);
    clipPlanes[k].set(n, clip.flip[k] ? -v : v);
    clip.axes[k] = $(`clip-${'xyz'[k]}`).checked;
  }
  clip.on = clip.axes.some(Boolean);
  applyClipping(pick ? glyphLength() : 0);
  clearTimeout(sectionTimer);
  if (!clip.on) { disposeGroup(sectionGroup); requestRender(); return; }
  sectionTimer = setTimeout(loadSection, 120);
  requestRender();
}
// A section per plane on, each cut by the other planes (three planes open a corner).
export async function loadSection() {
  if (!clip.on || !model) return;
  const planes = clipping();
  const hexes = hexData && layerVisible('hex');
  try {
    const buffers = await Promise.all(planes.map((p) => postBuffer(hexes ? '/api/hex_section' : '/api/section',
      { origin: p.normal.clone().multiplyScalar(-p.constant).toArray(), normal: p.normal.toArray() })));
    disposeGroup(sectionGroup);
    app.hexSection = 0;
    buffers.forEach((s, i) => {
      const others = planes.filter((_, j) => j !== i);
      for (const o of hexes ? hexSectionObjects(s) : [tetSectionObject(s)]) {
        o.material.clippingPlanes = others;
        sectionGroup.add(o);
      }
      if (hexes) app.hexSection += s.meta.hexes;
    });
    app.sections = buffers.length;
    requestRender();
  } catch (e) { showMessage(e.message); }
}
function tetSectionObject(s) {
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
  return mesh;
}

// With the hex mesh shown, the section is the hexes the plane cuts, whole, coloured by quality: the
// cells inside, not only the shell.
function hexSectionObjects(s) {
  const { positions, quads, quad_hex: quadHex } = s.arrays;
  const n = quadHex.length;
  const pos = new Float32Array(18 * n), col = new Float32Array(18 * n), edges = new Float32Array(24 * n);
  const c = new THREE.Color();
  const at = (q, k) => positions.subarray(3 * quads[4 * q + k], 3 * quads[4 * q + k] + 3);
  for (let q = 0; q < n; ++q) {
    sjColour(hexData.arrays.jacobian[quadHex[q]], c);
    [0, 1, 2, 0, 2, 3].forEach((k, i) => { pos.set(at(q, k), 18 * q + 3 * i); col.set([c.r, c.g, c.b], 18 * q + 3 * i); });
    for (let k = 0; k < 4; ++k) { edges.set(at(q, k), 24 * q + 6 * k); edges.set(at(q, (k + 1) % 4), 24 * q + 6 * k + 3); }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.computeVertexNormals();
  const mesh = new THREE.Mesh(g, new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.8, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 }));
  mesh.name = 'hex section';
  const eg = new THREE.BufferGeometry();
  eg.setAttribute('position', new THREE.BufferAttribute(edges, 3));
  return [mesh, new THREE.LineSegments(eg, new THREE.LineBasicMaterial({ color: 0x2b3240, transparent: true, opacity: 0.6 }))];
}

// ---------- blocks ----------
export let blockData = null;
export const blockColour = (b) => new THREE.Color().setHSL(((b * 0.618) % 1), 0.45, 0.6);
export const hexFaces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
export function buildBlocks() {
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
    const colour = blockColour(b);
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
export const autoHidden = new Set();
export function showOnly(hidden) {
  for (const name of hidden) {
    const box = document.querySelector(`[data-layer="${name}"]`);
    if (box?.checked) { box.checked = false; autoHidden.add(name); }
  }
}
export function restoreLayers(names = [...autoHidden], force = false) {
  for (const name of names) {
    const box = document.querySelector(`[data-layer="${name}"]`);
    if (box && (force || autoHidden.has(name))) box.checked = true;
    autoHidden.delete(name);
  }
}
export async function loadBlocks() {
  blockData = await getBuffer('/api/blocks');
  showOnly(['boundary', 'zones', 'sheets']);
  const m = blockData.meta;
  $('blocks-info').className = 'info' + (m.conforming ? '' : ' bad');
  $('blocks-info').textContent = `${m.count} blocks, ${m.nodes} nodes, min corner Jacobian ${Number(m.min_corner_jacobian).toFixed(3)}` +
    (m.conforming ? '' : `\nnot conforming: ${(m.problems ?? []).join('; ')}`);
  buildBlocks();
}

// ---------- hex mesh and histogram ----------
export let hexData = null;
export let hexBin = null;
export const sjColour = (v, c) => (v <= 0 ? c.setRGB(0.85, 0.1, 0.1) : c.setHSL(0.33 * Math.min(1, v), 0.7, 0.5));
export function histogramBins(report, meta) {
  const h = report?.histogram ?? meta?.histogram;
  if (!h) return [];
  // The report's {bins, lo, hi, counts}, a list of counts, or a list of {lo, hi, count}.
  const list = Array.isArray(h) ? h : Array.isArray(h.counts) ? h.counts : Array.isArray(h.bins) ? h.bins : [];
  const lo = h.lo ?? -1, hi = h.hi ?? 1;
  return list.map((b, i) => (typeof b === 'number' ? { lo: lo + ((hi - lo) * i) / list.length, hi: lo + ((hi - lo) * (i + 1)) / list.length, count: b } : b));
}
export function buildHex() {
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
  showWorstHexes(state.report.hex?.worst);  // their markers go with the hex layer
  requestRender();
}
// The report's scaled-Jacobian histogram: a bar per bin with its count, the axes labelled; a click
// on a bar highlights its hexes.
export function drawHistogram(bins) {
  const div = $('histogram');
  div.innerHTML = '';
  const max = Math.max(1, ...bins.map((b) => b.count));
  bins.forEach((b, i) => {
    const bar = document.createElement('div');
    bar.className = 'bar' + (b.hi <= 0 ? ' bad' : '') + (hexBin && hexBin.index === i ? ' sel' : '');
    bar.style.height = `${(100 * b.count) / max}%`;
    bar.title = `[${b.lo.toFixed(2)}, ${b.hi.toFixed(2)}): ${b.count} hexes`;
    bar.dataset.index = i;
    if (b.count > 0) bar.innerHTML = `<span class="count">${b.count}</span>`;
    bar.addEventListener('click', () => {
      hexBin = hexBin?.index === i ? null : { ...b, index: i };
      buildHex();
      drawHistogram(bins);
    });
    div.appendChild(bar);
  });
  $('histogram-y').textContent = bins.length ? `${max} hexes` : '';
  const lo = bins[0]?.lo, hi = bins.at(-1)?.hi;
  $('histogram-x').innerHTML = bins.length
    ? `<span>${lo}</span><span>scaled Jacobian per hex (red: inverted, ≤ 0)</span><span>${hi}</span>` : '';
}
export async function loadHex() {
  hexData = await getBuffer('/api/hex');
  showOnly(['boundary', 'zones', 'sheets', 'blocks']);
  hexBin = null;
  const r = state.report.hex ?? hexData.meta;
  const f = (x) => (x === undefined ? '?' : Number(x).toFixed(3));
  // Coverage is part of the verdict: a mesh with perfect hexes that leaves part of the part out is
  // not a result (the report's hex.covering and hex.problems).
  const inverted = r.inverted ?? hexData.meta.histogram.inverted;
  const covering = r.covering !== false;
  const ratio = r.volume_ratio === undefined ? '' : `; covers ${(100 * r.volume_ratio).toFixed(1)}% of the part`;
  $('hex-info').className = 'info' + (covering && !inverted ? '' : ' bad');
  $('hex-info').textContent = `${r.cells ?? hexData.meta.hexes} hexes, ${r.nodes ?? '?'} nodes; scaled Jacobian min ${f(r.min_scaled_jacobian ?? hexData.meta.histogram.min)}, mean ${f(r.mean_scaled_jacobian ?? hexData.meta.histogram.mean)}, inverted ${inverted}${ratio}` +
    ((r.problems ?? []).length ? `\nnot a valid mesh of the part: ${r.problems.join('; ')}` : '');
  drawHistogram(histogramBins(state.report.hex, hexData.meta));
  buildHex();
  // A new hex mesh is shown: its layer on (it may have been switched off), the camera on it.
  restoreLayers(['hex'], true);
  hexBox.setFromArray(hexData.arrays.positions);
  keepInView(hexBox);
  if (clip.on) loadSection();
}
export const hexBox = new THREE.Box3();

// CAD defects found at load (report cad.defects): what, where (click to fly there), and the healing.
export function showCadDefects(cad) {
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

export function clearBlocks() {
  blockData = null;
  buildBlocks();
  $('blocks-info').textContent = '';
  restoreLayers();
}
export function clearHex() {
  hexData = null;
  hexBox.makeEmpty();
  buildHex();
  $('hex-info').textContent = '';
  drawHistogram([]);
  showWorstHexes([]);
  if (clip.on) loadSection();
  restoreLayers(blockData ? ['blocks'] : undefined);
}
