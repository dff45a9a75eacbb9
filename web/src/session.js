// The session as the page sees it: the server's state, commands one at a time, progress and messages.
import { getJson, postJson } from './api.js';

export const $ = (id) => document.getElementById(id);
// What main.js wires in: the page's reaction to a new state, and the buttons' refresh.
export const hooks = { applyState: async () => {}, updateButtons: () => {} };
// ---------- status, progress, messages ----------
export let busy = false;
export let messageTimer = null;
export let busyMessage = false;  // the message up is "a command is running": it goes when the command ends
export function showMessage(text, ok = false) {
  const m = $('message');
  m.textContent = text;
  m.className = 'show' + (ok ? ' ok' : '');
  busyMessage = false;
  clearTimeout(messageTimer);
  messageTimer = setTimeout(() => { m.className = ''; }, ok ? 3000 : 8000);
  if (!ok) app.lastError = text;
}
export function showBusyMessage(text) { showMessage(text); busyMessage = true; }
// "hex: smoothing 40%": the step names its command already (the session's steps are "hex: ...").
export function progressText(p) {
  const step = p.step && p.step.startsWith(p.command) ? p.step : p.step ? `${p.command}: ${p.step}` : p.command;
  return `${step}${p.fraction >= 0 ? ` ${Math.round(100 * p.fraction)}%` : ''}`;
}
export function setStatus(text) { $('status-text').textContent = text; }
export let progressTimer = null;
export function startProgress(label) {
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
export function stopProgress() {
  busy = false;
  document.body.classList.remove('busy');
  clearInterval(progressTimer);
  $('progress').className = '';
  $('progress-bar').style.width = '0';
  $('cancel').hidden = true;
  if (busyMessage) { $('message').className = ''; busyMessage = false; }
  setStatus('ready');
  hooks.updateButtons();
}

export let state = null;
export function setState(s) { state = s; }
// A state-changing command; the page stays live while it runs (progress polled on the side).
export async function command(path, body = {}, label = path.replace('/api/', '')) {
  if (busy) { showBusyMessage('a command is running: wait for it to finish (or Cancel it)'); return null; }
  startProgress(label);
  try {
    const r = await postJson(path, body);
    await hooks.applyState(r.state);
    return r;
  } catch (e) {
    showMessage(e.message);
    if (e.body?.state) await hooks.applyState(e.body.state);
    return null;
  } finally {
    stopProgress();
  }
}

export function keyOf(value) { return JSON.stringify(value ?? null); }
export function layerVisible(name) { return document.querySelector(`[data-layer="${name}"]`)?.checked ?? true; }
// For tests and benchmarks (window.dualblock): counters the modules keep; main.js adds the views.
export const app = { timings: [], picks: 0, stateVersion: 0, lastError: null, progressShown: [], focus: null, pickOccluded: undefined };
