// Suggestions and auto blocking: `suggest` lists the commands that would take the sheets towards
// blocks (the server keeps the list in the report while the sheets are the ones it was made for, so
// the panel shows whatever the last state says); each row's Apply runs one through the session's
// commands (undo, busy, errors as for any other). `auto` blocks the part with no picks.
import * as THREE from 'three';
import { $, app, busy, command, showMessage } from './session.js';
import { disposeGroup, flyTo, model, requestRender, scene } from './scene.js';
import { previewSheet } from './picking.js';
import { marker } from './zones.js';

// Hovering a row marks its pick on the part (no trace: Preview traces it).
const hoverGroup = new THREE.Group();
hoverGroup.name = 'suggestion';
scene.add(hoverGroup);
function markRow(s) {
  disposeGroup(hoverGroup);
  app.suggestionHover = s?.rank ?? null;
  if (s?.command.at) hoverGroup.add(marker(s.command.at, 0xc000c0, 14));
  requestRender();
}

const num = (v) => Number(v).toPrecision(4);
const point = (p) => `(${p.map(num).join(', ')})`;
// "⟂ z (0.0°) at z = 0.5": the world axis nearest a direction, the angle to it and the level there.
function across(dir, at) {
  let j = 0;
  for (let i = 1; i < 3; ++i) if (Math.abs(dir[i]) > Math.abs(dir[j])) j = i;
  const deg = (Math.acos(Math.min(1, Math.abs(dir[j]) / Math.hypot(...dir))) * 180) / Math.PI;
  return `⟂ ${'xyz'[j]} (${deg.toFixed(1)}°) at ${'xyz'[j]} = ${num(at[j])}`;
}

// What a suggested command is, in words: its kind, axis and position.
export function describeCommand(cmd) {
  if (cmd.cmd === 'remove_sheet') return `remove sheet #${cmd.id}`;
  if (cmd.cmd === 'sheet' && cmd.dir && cmd.at) return `field sheet ${across(cmd.dir, cmd.at)}${cmd.snap !== undefined ? `, snap ${num(cmd.snap)}` : ''}`;
  if (cmd.cmd === 'plane_sheet' && cmd.normal && cmd.at) return `plane sheet ${across(cmd.normal, cmd.at)}`;
  if (cmd.cmd === 'boundary_sheet') {
    const parts = [cmd.at ? `at ${point(cmd.at)}` : '', cmd.surfaces ? `surfaces ${cmd.surfaces.join(' ')}` : '',
      cmd.offset !== undefined ? `offset ${num(cmd.offset)}` : ''].filter(Boolean);
    return `boundary sheet ${parts.join(', ')}`;
  }
  return cmd.cmd;
}

// What trying it gave: the sheet traced (or removed) and the check of the sheets with it.
export function describeTrial(t) {
  if (!t) return 'not tried';
  const head = t.status === 'error' ? `error: ${t.message}` : `${t.status}${t.tets ? `, ${t.tets.toLocaleString('en')} tets` : ''}${t.status === 'stopped' && t.message ? ` (${t.message})` : ''}`;
  if (t.status === 'error') return head;
  return `${head} → ${t.valid ? 'valid' : `${t.violations} violation${t.violations === 1 ? '' : 's'}`}, score ${Number(t.score).toFixed(2)}`;
}

export async function suggest() {
  const r = await command('/api/suggest', {}, 'suggest');
  const n = r?.state?.report?.suggestions?.list?.length;
  if (r && n === 0) showMessage('suggest: nothing to suggest for these sheets', true);
}

// The replaced sheet goes first (two undo steps then); a failed removal stops there.
export async function applySuggestion(s) {
  if (busy) { showMessage('a command is running: wait for it to finish (or Cancel it)'); return null; }
  if (s.replaces) {
    const r = await command('/api/remove', { id: s.replaces }, `remove sheet #${s.replaces}`);
    if (!r) return null;
  }
  const r = await command('/api/command', s.command, `suggestion ${s.rank}`);
  if (r) showMessage(`applied suggestion ${s.rank}: ${describeCommand(s.command)}`, true);
  return r;
}

export async function runAuto() {
  const box = $('auto-limit').value.trim();
  const limit = Number(box);
  if (box !== '' && !(limit > 0 && limit <= 3600)) { showMessage(`time limit: '${box}' is not a number of seconds in (0, 3600]`); return null; }
  const r = await command('/api/auto', box === '' ? {} : { time_limit: limit }, 'auto');
  const a = r?.state?.report?.auto;
  if (a) {
    const why = a.status === 'blocked' ? '' : partialReason(r.state.report);
    showMessage(`auto: ${a.status}${why ? ` (${why})` : ''}, ${a.sheets} sheet${a.sheets === 1 ? '' : 's'} (${a.accepted} moves taken, ${a.tried} tried)`, a.status === 'blocked');
  }
  return r;
}

function row(s) {
  const li = document.createElement('li');
  li.dataset.rank = s.rank;
  const t = s.trial;
  const mark = !t ? '' : t.status === 'error' || t.status === 'stopped' ? 'bad' : t.valid ? 'good' : '';
  li.innerHTML = `<span class="name"><b>${s.rank}.</b> <span class="reason"></span><br><span class="what"></span><br><span class="trial ${mark}"></span></span>
    <span class="acts"><button class="apply" title="Run it (an undo step${s.replaces ? `; sheet #${s.replaces} is removed first: two steps` : ''})">Apply</button></span>`;
  li.querySelector('.reason').textContent = s.reason;
  li.querySelector('.what').textContent = (s.replaces ? `remove #${s.replaces}, then ` : '') + describeCommand(s.command);
  li.querySelector('.trial').textContent = `trial: ${describeTrial(t)}`;
  if (t?.status === 'error') {
    // Its trial failed: applying it would fail the same way.
    const apply = li.querySelector('.apply');
    apply.disabled = true;
    apply.dataset.cannot = '1';
    apply.title = 'Its trial failed (see the trial line): it cannot be applied as it is';
  }
  li.title = `${s.source}${s.rule ? ` (rule ${s.rule})` : ''}: ${JSON.stringify(s.command)}`;
  if (s.command.cmd !== 'remove_sheet') {
    const show = document.createElement('button');
    show.className = 'show';
    show.textContent = 'Preview';
    show.title = 'Preview the sheet (Enter accepts it as a sheet of its own, Esc discards it)';
    show.addEventListener('click', () => previewSheet(s.command));
    li.querySelector('.acts').prepend(show);
  }
  li.querySelector('.apply').addEventListener('click', () => applySuggestion(s));
  li.addEventListener('mouseenter', () => markRow(s));
  li.addEventListener('mouseleave', () => markRow(null));
  li.querySelector('.name').addEventListener('click', () => {
    if (s.command.at) { flyTo(s.command.at, model ? model.diag * 0.6 : 1); app.flewTo = s.command.at; }
  });
  return li;
}

// The list of the report (none once the sheets or the field changed) and the last auto's summary.
export function showSuggestions(report) {
  const ul = $('suggestions');
  const sug = report?.suggestions;
  const key = JSON.stringify(sug ?? null);
  if (key !== ul.dataset.key) {
    ul.dataset.key = key;
    ul.innerHTML = '';
    markRow(null);
    for (const s of sug?.list ?? []) ul.appendChild(row(s));
  }
  const info = $('suggest-info');
  info.textContent = !sug ? '' : `${sug.list.length} suggestion${sug.list.length === 1 ? '' : 's'} for ${sug.sheets.length} sheet${sug.sheets.length === 1 ? '' : 's'} ` +
    `(${sug.valid ? 'valid' : `${sug.violations} violation${sug.violations === 1 ? '' : 's'}`} now; ${sug.tried} tried in ${Number(sug.seconds).toFixed(2)} s)`;
  const a = report?.auto;
  const autoInfo = $('auto-info');
  const why = a && a.status !== 'blocked' ? partialReason(report) : '';
  autoInfo.className = a ? `info ${a.status === 'blocked' ? 'good' : 'bad'}` : 'info';
  autoInfo.textContent = !a ? '' : `auto: ${a.status}${why ? ` (${why})` : ''}${a.timed_out ? ', time limit reached' : ''}: ${a.sheets} sheet${a.sheets === 1 ? '' : 's'}, ` +
    `${a.accepted} moves taken, ${a.backtracks} taken back, ${a.tried} tried, ${a.rounds} round${a.rounds === 1 ? '' : 's'}, ${Number(a.seconds).toFixed(1)} s` +
    (a.moves?.length ? `\n${a.moves.slice(0, 12).map((m) => `${m.kind}: ${m.reason}`).join('\n')}${a.moves.length > 12 ? `\n… ${a.moves.length - 12} more` : ''}` : '');
}

// Why a state the search left is not `blocked`, from the report keys auto's verdict reads.
export function partialReason(report) {
  const v = report?.validity, b = report?.blocks, h = report?.hex;
  const plural = (n, word) => `${n} ${word}${n === 1 ? '' : 's'}`;
  if (!v) return 'not checked';
  if (!v.valid) return `not valid: ${plural(v.violations?.length ?? 0, 'violation')}`;
  if (!b) return 'no blocks';
  if (b.conforming === false) return 'the blocks are not conforming';
  if (b.angle_problems?.length)
    return `${plural(b.angle_problems.length, 'block')} with a corner at 180° or more: its hexes flatten as they are refined`;
  if (!h) return 'no hex mesh';
  if (h.inverted > 0) return `${plural(h.inverted, 'inverted hex')}`;
  if (h.covering === false) return 'the hex mesh does not cover the part';
  return '';
}
