// dualblock's browser UI: one page over one server session. Every action is a session command,
// so what the engineer does here is the journal that `dualblock run` replays.
import * as THREE from 'three';
import { computeBoundsTree, disposeBoundsTree, acceleratedRaycast } from 'three-mesh-bvh';
import { getJson, getText, postJson } from './api.js';
import { $, app, busy, command, hooks, keyOf, layerVisible, progressText, setState, setStatus, showMessage, state } from './session.js';
import { boxOnScreen, camera, canvas, clip, controls, disposeGroup, fit, layers, markerGroup, model, pickGroup, requestRender, scene, sectionGroup, setModel, setOrthographic, stats, viewFrom } from './scene.js';
import { autoHidden, buildBlocks, clearBlocks, clearHex, hexBox, loadBlocks, loadBoundary, loadHex, loadSection, loadSingularities, showCadDefects, toggleClipFlip, updateClip } from './layers.js';
import { clearFocus, clearZones, loadZones, showValidity, zoneData } from './zones.js';
import { hiddenSheets, sheetColour, sheetMeshes, syncSheets } from './sheets.js';
import { accept, boundaryCommand, chooseAxis, chooseWorldAxis, chooseBoundary, choosePlane, clearPick, clearPreview, discard, pick, pickAt, pickHint, preview, previewSheet, raycaster, scanAxis, screenRay, surfaceHit } from './picking.js';
import { keepBoxes, showHistory, updateButtons, updateLegend } from './panels.js';
import { addSurfaceAt, hoverAt, resetEntities, showCurveIds, showVertexIds } from './entities.js';
import { applySuggestion, runAuto, showSuggestions, suggest } from './suggestions.js';
import './style.css';

THREE.BufferGeometry.prototype.computeBoundsTree = computeBoundsTree;
THREE.BufferGeometry.prototype.disposeBoundsTree = disposeBoundsTree;
THREE.Mesh.prototype.raycast = acceleratedRaycast;

const loadedKeys = {};

// ---------- state from the server ----------
async function applyState(s) {
  setState(s);
  const r = s.report ?? {};
  const modelKey = s.model ? keyOf([r.model, r.mesh, r.bbox]) : null;
  if (modelKey !== loadedKeys.model) {
    loadedKeys.model = modelKey;
    clearPick();
    app.chosenAxis = undefined;
    $('pick-info').textContent = pickHint;
    $('pick-info').className = 'info';
    if (!modelKey) { $('model-name').textContent = ''; $('model-info').textContent = ''; document.title = 'dualblock'; }
    if (modelKey) { await loadBoundary(); resetEntities(); } else { disposeGroup(layers.boundary); disposeGroup(layers.curves); setModel(null); }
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
    if (zonesKey) await loadZones(); else clearZones();
    showValidity(r.validity);
  }
  const blocksKey = s.blocks ? keyOf([zonesKey, r.blocks]) : null;
  if (blocksKey !== loadedKeys.blocks) {
    loadedKeys.blocks = blocksKey;
    if (blocksKey) await loadBlocks(); else clearBlocks();
  }
  const hexKey = s.hex ? keyOf([blocksKey, r.hex]) : null;
  if (hexKey !== loadedKeys.hex) {
    loadedKeys.hex = hexKey;
    if (hexKey) await loadHex(); else {
      clearHex();
    }
  }
  if (!s.preview && preview) clearPreview();
  showHistory(s.history);
  showSuggestions(s.model ? r : null);
  for (const name of Object.keys(layers)) if (name !== 'boundary') layers[name].visible = layerVisible(name);
  layers.boundary.visible = layerVisible('boundary') && !(zoneData && layerVisible('zones'));
  updateButtons();
  updateLegend();
  requestRender();
  app.stateVersion++;
}
// ---------- input ----------
let down = null;
canvas.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY, button: e.button }; });
canvas.addEventListener('pointerup', async (e) => {
  if (!down || down.button !== 0 || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4) return;
  down = null;
  if (e.shiftKey) { addSurfaceAt(e.clientX, e.clientY); return; }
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
for (const b of document.querySelectorAll('[data-view]')) b.addEventListener('click', () => viewFrom(new THREE.Vector3(...b.dataset.view.split(',').map(Number))));
$('ortho').addEventListener('change', () => setOrthographic($('ortho').checked));
$('vertex-ids').addEventListener('change', () => showVertexIds($('vertex-ids').checked));
$('curve-ids').addEventListener('change', () => showCurveIds($('curve-ids').checked));
for (const [k, a] of ['x', 'y', 'z'].entries()) {
  $(`clip-${a}`).addEventListener('change', updateClip);
  $(`clip-offset-${a}`).addEventListener('input', updateClip);
  $(`clip-flip-${a}`).addEventListener('click', () => toggleClipFlip(k));
}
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
$('suggest').addEventListener('click', suggest);
$('auto').addEventListener('click', runAuto);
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
    if (box.dataset.layer === 'hex' && clip.on) loadSection();  // the hex cells or the tets
    updateLegend();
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
  else if (['x', 'y', 'z', 'X', 'Y', 'Z'].includes(e.key)) { e.preventDefault(); chooseWorldAxis('xyz'.indexOf(e.key.toLowerCase())); }
  else if (e.key === 's' || e.key === 'S') { e.preventDefault(); scanAxis(); }
  else if (e.key === 'b' || e.key === 'B') chooseBoundary();
  else if (e.key === 'p' || e.key === 'P') choosePlane();
  else if (e.key === 'Enter') { e.preventDefault(); accept(); }  // not also a click on the focused button
  else if (e.key === 'f' || e.key === 'F') fit();
  else if (e.key === 'g' || e.key === 'G') suggest();
  else if (e.key === 'o' || e.key === 'O') { $('ortho').checked = !$('ortho').checked; setOrthographic($('ortho').checked); }
  else if (e.key === 'c' || e.key === 'C') {
    // Off if any plane is on, else the z plane.
    const any = ['x', 'y', 'z'].some((a) => $(`clip-${a}`).checked);
    for (const a of ['x', 'y', 'z']) $(`clip-${a}`).checked = !any && a === 'z';
    updateClip();
  }
  else if (e.key === 'h' || e.key === 'H' || e.key === '?') toggleHelp();
});

// Enter in a box: the box's own action (load, export, a boundary sheet with the new choices). Only the
// sheet's own boxes go on to accept the preview; Enter in another (the tets or cells asked) leaves the
// box and says that the preview waits: an option typed for a later step never accepts a sheet.
function enterInBox(box) {
  const boundaryBoxes = ['boundary-offset', 'boundary-surfaces'];
  box.blur();
  if (box.id === 'load-path') loadPath();
  else if (box.id === 'export-path') runExport();
  else if (box.id === 'auto-limit') runAuto();
  else if (boundaryBoxes.includes(box.id) && pick && keyOf(boundaryCommand(pick.surfacePoint)) !== keyOf(preview?.command)) chooseBoundary();
  else if (boundaryBoxes.includes(box.id) && preview) { showMessage('Enter: the preview is accepted (the box was left)', true); accept(); }
  else if (preview) showMessage('Enter left the box; the sheet preview is still pending: Enter again accepts it, Esc discards it', true);
  else showMessage('Enter accepts a sheet preview; there is none (pick the part, then an axis)');
}

// For tests and benchmarks: read-only views and the screen position of a world point.
Object.defineProperties(app, Object.getOwnPropertyDescriptors({
  stats,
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
  hoverAt: (x, y) => hoverAt(x, y),
  // The stop markers drawn: [{ sheet, count }] for the sheets shown.
  stopMarkers() {
    const out = [];
    layers.sheets.traverseVisible((o) => { if (o.userData.stops !== undefined) out.push({ sheet: o.userData.stops, count: o.geometry.attributes.position.count }); });
    return out;
  },
  get cameraType() { return camera.type; },
  // The share of the screen the hex mesh's box covers (0: off screen or around the camera).
  hexOnScreen: () => boxOnScreen(hexBox),
  // Moves the camera to look at `target` from `position` (tests: a view that shows nothing).
  lookFrom: (position, target) => { camera.position.set(...position); controls.target.set(...target); controls.update(); requestRender(); },
  pickLabels: () => pickGroup.children.filter((o) => o.userData.label).map((o) => o.userData.label),
  runCommand: (path, body) => command(path, body),
  applySuggestion: (rank) => applySuggestion(state.report.suggestions.list[rank - 1]),
  progressText: (p) => progressText(p),
  // Looks at the part from direction `dir` (world), as a standard view does.
  viewFrom: (dir) => viewFrom(new THREE.Vector3(...dir)),
  // Drawn materials the clipping plane does not cut while it is on (none should be).
  unclippedMaterials() {
    const names = [];
    if (!clip.on) return names;
    scene.traverse((o) => {
      // The section is the cut itself; markers say where a violation (or a suggestion's pick) is, wherever it is.
      if (!o.material || !o.visible || o.parent === markerGroup || o.parent === sectionGroup || o.parent?.name === 'suggestion') return;
      if (!(o.material.clippingPlanes?.length > 0)) names.push(o.parent?.name || o.type);
    });
    return names;
  },
  triangleVertices(face) {
    if (!model) return null;
    return [0, 1, 2].map((k) => model.triangles[3 * face + k]);
  },
}));
window.dualblock = app;
hooks.applyState = applyState;
hooks.updateButtons = updateButtons;

keepBoxes();
(async () => {
  try {
    await applyState(await getJson('/api/state'));
    // The server holds a preview from before a reload: trace it again (the same sheet), so Enter accepts it.
    if (state?.preview && state.preview_command && !preview) await previewSheet(state.preview_command);
  } catch (e) { showMessage(`cannot reach the server: ${e.message}`); }
  app.ready = true;
})();
