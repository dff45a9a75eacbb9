// Side-panel widgets that only read the state: buttons, history.
import * as THREE from 'three';
import { $, app, busy, layerVisible, state } from './session.js';
import { layers, previewGroup } from './scene.js';
import { blockColour, sjColour, valenceColour } from './layers.js';
import { zoneColour, zoneData } from './zones.js';
import { sheetMeshes } from './sheets.js';
import { axisColours, axisText, pick, preview } from './picking.js';

// The steps undo and redo would take: done ones, newest last, then the undone ones (greyed).
export function showHistory(history) {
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
export function updateButtons() {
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
  $('suggest').disabled = busy || !has('frames');
  $('auto').disabled = busy || !has('frames');
  for (const b of document.querySelectorAll('#suggestions button')) b.disabled = busy || b.dataset.cannot === '1';
  for (const b of document.querySelectorAll('button.axis')) {
    b.disabled = busy || !pick?.axes;
    const k = Number(b.dataset.axis);
    b.textContent = pick?.axes ? axisText(pick.axes[k], k) : String(k + 1);  // "1 x 2°": its nearest world axis
  }
  $('boundary-sheet').disabled = busy || !pick;
  $('plane-sheet').disabled = busy || !pick?.axes;
  updateLegend();
}

// The legend over the view: what every colour shown means, for the layers on.
const hex = (c) => `#${c.getHexString()}`;
const swatch = (colour, title) => `<span class="swatch" style="background:${colour}" title="${title}"></span>`;
export function updateLegend() {
  const parts = [];
  const r = state?.report ?? {};
  const on = (name) => layerVisible(name) && layers[name].children.length > 0;
  if (on('hex')) {
    const c = new THREE.Color();
    const stops = [0, 0.25, 0.5, 0.75, 1].map((v) => `${hex(sjColour(v === 0 ? 1e-6 : v, c))} ${100 * v}%`);
    parts.push(`<div class="title">hex: scaled Jacobian</div><div class="bar" style="background:linear-gradient(to right, ${stops.join(', ')})"></div>` +
      `<div class="ticks"><span>0</span><span>0.5</span><span>1</span></div><div class="item">${swatch(hex(sjColour(-1, c)), 'inverted')} ≤ 0: inverted</div>` +
      (app.worstMarkers ? `<div class="item">${swatch('#7a1fa2', 'worst hexes')} dots: the ${app.worstMarkers} worst hexes (listed below)</div>` : ''));
  }
  if (on('blocks')) {
    const n = r.blocks?.count ?? 0;
    const list = Array.from({ length: Math.min(n, 24) }, (_, b) => swatch(hex(blockColour(b)), `block ${b}`)).join('');
    parts.push(`<div class="title">blocks: one colour each (${n})</div><div class="swatches">${list}${n > 24 ? '…' : ''}</div>`);
  }
  if (on('zones') && zoneData) {
    const n = r.validity?.dual_zones ?? 0;
    const c = new THREE.Color();
    const list = Array.from({ length: Math.min(n, 24) }, (_, z) => swatch(hex(zoneColour(z, c)), `zone ${z}`)).join('');
    parts.push(`<div class="title">zones: one colour each (${n})</div><div class="swatches">${list}${n > 24 ? '…' : ''}</div>` +
      (app.focus ? '<div class="item">grey: not in the violation in focus; red dot: where; orange: its CAD vertices</div>' : ''));
  }
  if (on('sheets') && sheetMeshes.size) {
    const list = [...sheetMeshes].map(([id, e]) => swatch(hex(e.colour), `sheet #${id}`)).join('');
    const stops = layers.sheets.children.some((g) => g.visible && g.children.some((o) => o.userData.stops !== undefined));
    parts.push(`<div class="title">sheets (as in the sheet list)</div><div class="swatches">${list}</div>` +
      (stops ? `<div class="item">${swatch('#d0021b', 'stops')} dots: where a sheet stops</div>` : ''));
  }
  if (previewGroup.children.length) parts.push(`<div class="item">${swatch('#ffc000', 'preview')} sheet preview</div>`);
  if (on('singularities') && (app.singularLines > 0 || r.singularity?.points_interior > 0 || r.singularity?.points_boundary > 0)) {
    parts.push('<div class="title">singular lines</div>' + [[3, false, 'valence 3'], [5, false, 'valence 5'], [0, false, 'other'], [0, true, 'mixed 3-5']]
      .map(([v, mixed, text]) => `<div class="item">${swatch(`#${new THREE.Color(valenceColour(v, mixed)).getHexString()}`, text)} ${text}</div>`).join('') +
      `<div class="item">${swatch('#111111', 'singular point')} singular points</div>`);
  }
  if (on('frames')) parts.push('<div class="title">frames: axes 1, 2, 3</div><div class="item">' +
    axisColours.map((c, k) => `${swatch(`#${new THREE.Color(c).getHexString()}`, `axis ${k + 1}`)} ${k + 1}`).join(' ') + '</div>');
  $('legend').innerHTML = parts.join('');
}

// The option boxes (data-persist: tets and cells asked, paths, boundary choices, relax) keep what was
// typed across reloads, in this browser's localStorage; a box never typed in keeps its default.
const storeKey = (box) => `dualblock.box.${box.id}`;
export function keepBoxes() {
  for (const box of document.querySelectorAll('[data-persist]')) {
    try {
      const kept = localStorage.getItem(storeKey(box));
      if (kept !== null) { if (box.type === 'checkbox') box.checked = kept === 'true'; else box.value = kept; }
    } catch { /* no storage (private mode): the defaults */ }
    const save = () => {
      try { localStorage.setItem(storeKey(box), box.type === 'checkbox' ? String(box.checked) : box.value); } catch { /* as above */ }
    };
    box.addEventListener('input', save);
    box.addEventListener('change', save);
  }
}
