// Side-panel widgets that only read the state: buttons, history.
import { $, busy, state } from './session.js';
import { pick, preview } from './picking.js';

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
  for (const b of document.querySelectorAll('button.axis')) b.disabled = busy || !pick?.axes;
  $('boundary-sheet').disabled = busy || !pick;
  $('plane-sheet').disabled = busy || !pick?.axes;
}
