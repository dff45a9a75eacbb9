// The CAD entities under the cursor: the surface hovered is highlighted and named (with the zone and
// sheet there when those layers show), shift-click adds it to the boundary sheet's surfaces, and the
// CAD vertices can carry their ids.
import * as THREE from 'three';
import { $, app, layerVisible, showMessage } from './session.js';
import { canvas, clippedAway, clipping, disposeGroup, model, requestRender, scene } from './scene.js';
import { zoneData } from './zones.js';
import { sheetMeshes } from './sheets.js';
import { chooseBoundary, pick, preview, raycaster, screenRay, textSprite } from './picking.js';

const hoverGroup = new THREE.Group();
hoverGroup.name = 'hover';
scene.add(hoverGroup);
const vertexLabels = new THREE.Group();
vertexLabels.name = 'vertex ids';
scene.add(vertexLabels);
let trianglesBySurface = null;  // per model: surface id -> its boundary triangles
let hovered = null;             // { surface, zone, sheet }

function surfaceTriangles(surface) {
  if (!trianglesBySurface || trianglesBySurface.model !== model) {
    trianglesBySurface = { model, lists: new Map() };
    model.surfaceOf.forEach((s, t) => {
      if (!trianglesBySurface.lists.has(s)) trianglesBySurface.lists.set(s, []);
      trianglesBySurface.lists.get(s).push(t);
    });
  }
  return trianglesBySurface.lists.get(surface) ?? [];
}

function highlightSurface(surface) {
  disposeGroup(hoverGroup);
  if (surface === undefined) return;
  const tris = surfaceTriangles(surface);
  const pos = new Float32Array(9 * tris.length);
  tris.forEach((t, i) => {
    for (let k = 0; k < 3; ++k) pos.set(model.positions.subarray(3 * model.triangles[3 * t + k], 3 * model.triangles[3 * t + k] + 3), 9 * i + 3 * k);
  });
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  const m = new THREE.MeshBasicMaterial({ color: 0x3b7de0, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false,
    polygonOffset: true, polygonOffsetFactor: -1, polygonOffsetUnits: -1, clippingPlanes: clipping() });
  hoverGroup.add(new THREE.Mesh(g, m));
}

// What lies under the cursor: the boundary triangle (not cut away), its surface and zone, the first sheet.
function entitiesAt(clientX, clientY) {
  if (!model) return null;
  screenRay(clientX, clientY);
  const hit = raycaster.intersectObject(model.mesh, false).find((h) => !clippedAway(h.point));
  if (!hit) return null;
  const out = { surface: model.surfaceOf?.[hit.faceIndex], face: hit.faceIndex };
  if (zoneData && layerVisible('zones')) out.zone = zoneData.arrays.zone[hit.faceIndex];
  if (layerVisible('sheets')) {
    const meshes = [...sheetMeshes].filter(([, e]) => e.group.visible).flatMap(([id, e]) => e.group.children.map((c) => [id, c]));
    let best = null;
    for (const [id, mesh] of meshes) {
      const h = raycaster.intersectObject(mesh, false)[0];
      if (h && (!best || h.distance < best.distance)) best = { id, distance: h.distance };
    }
    if (best && best.distance < hit.distance + 1e-9) out.sheet = best.id;
  }
  return out;
}

function describe(e) {
  const parts = [`surface ${e.surface}`];
  if (e.zone !== undefined && e.zone !== 0xffffffff) parts.push(`zone ${e.zone}`);
  if (e.sheet !== undefined) parts.push(`sheet #${e.sheet}`);
  return parts.join(' · ');
}

let moveQueued = null;
canvas.addEventListener('pointermove', (ev) => {
  if (ev.buttons) return;  // orbiting
  const first = moveQueued === null;
  moveQueued = { x: ev.clientX, y: ev.clientY };
  if (!first) return;
  requestAnimationFrame(() => {
    const { x, y } = moveQueued;
    moveQueued = null;
    hoverAt(x, y);
  });
});
canvas.addEventListener('pointerleave', () => hoverAt(null, null));

export function hoverAt(clientX, clientY) {
  const e = clientX === null ? null : entitiesAt(clientX, clientY);
  const tip = $('hover');
  if (!e || e.surface === undefined) {
    if (hovered) { hovered = null; app.hovered = null; highlightSurface(undefined); tip.hidden = true; requestRender(); }
    return null;
  }
  if (hovered?.surface !== e.surface) highlightSurface(e.surface);
  hovered = e;
  app.hovered = { ...e, text: describe(e) };
  const r = canvas.getBoundingClientRect();
  tip.textContent = app.hovered.text + '  (shift-click: add to the boundary sheet)';
  tip.style.left = `${clientX - r.left + 14}px`;
  tip.style.top = `${clientY - r.top + 14}px`;
  tip.hidden = false;
  requestRender();
  return app.hovered;
}

// Shift-click: the surface under the cursor joins the boundary sheet's surfaces (previewed again).
export function addSurfaceAt(clientX, clientY) {
  const e = entitiesAt(clientX, clientY);
  if (e?.surface === undefined) return false;
  const box = $('boundary-surfaces');
  const ids = box.value.split(/[\s,]+/).filter((x) => x !== '');
  if (!ids.includes(String(e.surface))) ids.push(String(e.surface));
  box.value = ids.join(' ');
  showMessage(`boundary sheet surfaces: ${box.value}`, true);
  if (pick && preview?.command.cmd === 'boundary_sheet') chooseBoundary();
  return true;
}

// The CAD vertices' ids, as labels at their positions (the "vertex ids" box).
export function showVertexIds(on) {
  disposeGroup(vertexLabels);
  if (on && model?.geomVertices) {
    const gv = model.geomVertices;
    for (let v = 0; 3 * v + 2 < gv.length; ++v) {
      const s = textSprite(`V${v}`, 0x1d2330);
      s.scale.multiplyScalar(0.7);
      s.position.set(gv[3 * v], gv[3 * v + 1], gv[3 * v + 2]);
      vertexLabels.add(s);
    }
  }
  app.vertexLabels = vertexLabels.children.length;
  requestRender();
}
// The sharp curves' ids, each at the middle segment of its polyline (the "curve ids" box).
const curveLabels = new THREE.Group();
curveLabels.name = 'curve ids';
scene.add(curveLabels);
export function showCurveIds(on) {
  disposeGroup(curveLabels);
  if (on && model?.segmentCurve) {
    const bySegment = new Map();
    model.segmentCurve.forEach((c, i) => { if (!bySegment.has(c)) bySegment.set(c, []); bySegment.get(c).push(i); });
    for (const [c, segs] of bySegment) {
      const i = segs[Math.floor(segs.length / 2)];
      const a = model.segments[2 * i], b = model.segments[2 * i + 1];
      const s = textSprite(`C${c}`, 0x6b3fa0);
      s.scale.multiplyScalar(0.7);
      s.position.set(...[0, 1, 2].map((k) => (model.positions[3 * a + k] + model.positions[3 * b + k]) / 2));
      curveLabels.add(s);
    }
  }
  app.curveLabels = curveLabels.children.length;
  requestRender();
}
// A new model: nothing hovered, labels for its vertices and curves.
export function resetEntities() {
  hovered = null;
  highlightSurface(undefined);
  $('hover').hidden = true;
  showVertexIds($('vertex-ids').checked);
  showCurveIds($('curve-ids').checked);
}
