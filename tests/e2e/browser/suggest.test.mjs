// The suggestions panel (issues 18 and 20): Suggest lists the report's suggestions, Apply runs one as
// an undo step, a state change clears the list; Auto blocks the cube and says what it did.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { openUi } from './harness.mjs';

let ui, page, idle;

before(async () => {
  ui = await openUi('ui-suggest', ['tests/data/models/cube.geo', '../shared/models/hexme/s15o_cylinder.stp']);
  ({ page, idle } = ui);
});

after(async () => ui?.close());

const app = (f, arg) => page.evaluate(f, arg);
const serverState = () => app(async () => (await fetch('/api/state')).json());

test('cube: suggest, apply, undo, auto', async () => {
  await page.fill('#demo-tets', '6000');
  await page.fill('#load-path', 'cube.geo');
  await page.click('#load');
  await page.waitForFunction(() => window.dualblock.state?.frames === true, null, { timeout: 120000 });
  await idle();
  assert.equal(await page.locator('#suggestions li').count(), 0);

  await page.click('#suggest');
  await page.waitForFunction(() => window.dualblock.state.report.suggestions !== undefined, null, { timeout: 60000 });
  await idle();
  const list = await app(() => window.dualblock.state.report.suggestions.list);
  assert.ok(list.length > 0, 'the cube with no sheet has its mid-sheets to suggest');
  const rows = page.locator('#suggestions li');
  assert.equal(await rows.count(), list.length);
  for (let i = 0; i < list.length; ++i) {
    const reason = (await rows.nth(i).locator('.reason').textContent()).trim();
    assert.ok(reason.length > 0);
    assert.equal(reason, list[i].reason);
  }
  // The first: a field sheet across the cube, traced closed when tried.
  assert.equal(list[0].command.cmd, 'sheet');
  assert.match(await rows.first().locator('.what').textContent(), /^field sheet ⟂ [xyz] \(\d+\.\d°\) at [xyz] = /);
  assert.match(await rows.first().locator('.trial').textContent(), /^trial: closed, [\d,]+ tets → \d+ violations?, score /);
  assert.match(await page.textContent('#suggest-info'), new RegExp(`^${list.length} suggestions? for 0 sheets`));
  // Hover marks the row's pick; Preview shows the sheet without running it; Esc lets it go.
  await rows.nth(1).hover();
  assert.equal(await app(() => window.dualblock.suggestionHover), 2);
  // Preview shows the sheet without running it; Esc lets it go.
  await rows.first().locator('button.show').click();
  await page.waitForFunction(() => window.dualblock.preview !== null, null, { timeout: 30000 });
  assert.deepEqual(await app(() => window.dualblock.preview.command.at), list[0].command.at);
  await page.keyboard.press('Escape');
  await page.waitForFunction(() => window.dualblock.preview === null, null, { timeout: 10000 });
  await page.locator('section:has(#suggestions)').screenshot({ path: path.join(ui.shots, '1-suggestions.png') });

  const before = await serverState();
  await rows.first().locator('button.apply').click();
  await page.waitForFunction(() => window.dualblock.state.report.sheets?.length === 1, null, { timeout: 60000 });
  await idle();
  const after = await serverState();
  assert.equal(after.journal_length, before.journal_length + 1);
  assert.equal(after.report.sheets.length, 1);
  assert.equal(after.history.undo.at(-1).command.cmd, 'sheet');
  assert.deepEqual(after.history.undo.at(-1).command.at, list[0].command.at);
  // The list was made for no sheet: it goes with the new state.
  assert.equal(after.report.suggestions, undefined);
  assert.equal(await rows.count(), 0);

  await page.click('#undo');
  await page.waitForFunction(() => (window.dualblock.state.report.sheets?.length ?? 0) === 0, null, { timeout: 60000 });
  await idle();
  assert.equal((await serverState()).report.sheets?.length ?? 0, 0);

  // G suggests again; then Auto (limit from the box) blocks the cube with no pick.
  await page.keyboard.press('g');
  await page.waitForFunction(() => window.dualblock.state.report.suggestions?.list?.length > 0, null, { timeout: 60000 });
  await idle();
  assert.ok(await rows.count() > 0);
  await page.fill('#auto-limit', '60');
  await page.click('#auto');
  await page.waitForFunction(() => window.dualblock.state.report.auto !== undefined, null, { timeout: 120000 });
  await idle();
  const auto = await app(() => window.dualblock.state.report.auto);
  assert.equal(auto.status, 'blocked', JSON.stringify(auto));
  assert.equal(auto.time_limit, 60);
  assert.match(await page.textContent('#auto-info'), new RegExp(`^auto: blocked: ${auto.sheets} sheets?, ${auto.accepted} moves taken`));
  const s = await serverState();
  assert.equal(s.report.sheets.length, auto.sheets);
  assert.equal(s.blocks, true);
  assert.equal(await rows.count(), 0);
  await page.locator('section:has(#suggestions)').screenshot({ path: path.join(ui.shots, '2-auto.png') });
});

// A stopped sheet: its suggestion with snap replaces it (remove first, then the sheet: two undo steps).
test('cylinder: a suggestion that replaces a stopped sheet', async () => {
  await app(() => window.dualblock.runCommand('/api/load', { path: 's15o_cylinder.stp', tets: 5000 }));
  await app(() => window.dualblock.runCommand('/api/frame', { tau: 16 }));
  await app(() => window.dualblock.runCommand('/api/accept', { cmd: 'sheet', at: [0.1, 1, 15], dir: [0, 1, 0] }));
  await idle();
  const stopped = await app(() => window.dualblock.state.report.sheets[0]);
  assert.equal(stopped.status, 'stopped');
  await page.click('#suggest');
  await page.waitForFunction(() => window.dualblock.state.report.suggestions !== undefined, null, { timeout: 60000 });
  await idle();
  const list = await app(() => window.dualblock.state.report.suggestions.list);
  const k = list.findIndex((x) => x.replaces === stopped.id);
  assert.ok(k >= 0, JSON.stringify(list.map((x) => x.reason)));
  const row = page.locator('#suggestions li').nth(k);
  assert.match(await row.locator('.what').textContent(), new RegExp(`^remove #${stopped.id}, then field sheet .*, snap `));
  const before = await serverState();
  await row.locator('button.apply').click();
  await page.waitForFunction((id) => window.dualblock.state.report.sheets?.length === 1 && window.dualblock.state.report.sheets[0].id !== id, stopped.id, { timeout: 60000 });
  await idle();
  const after = await serverState();
  assert.equal(after.journal_length, before.journal_length + 2);
  assert.deepEqual(after.history.undo.slice(-2).map((h) => h.command.cmd), ['remove_sheet', 'sheet']);
  assert.equal(after.history.undo.at(-1).command.snap, list[k].command.snap);
  await page.click('#undo');
  await page.waitForFunction(() => (window.dualblock.state.report.sheets?.length ?? 0) === 0, null, { timeout: 60000 });
  await idle();
  await page.click('#undo');
  await page.waitForFunction((id) => window.dualblock.state.report.sheets?.[0]?.id === id, stopped.id, { timeout: 60000 });
  await idle();
});

// Auto on the demo part runs to its time limit: Cancel stops it and the session stays as it was.
test('demo: Cancel stops auto', async () => {
  await app(() => window.dualblock.runCommand('/api/load_demo', { tets: 8000 }));
  await app(() => window.dualblock.runCommand('/api/frame', {}));
  await idle();
  const before = await serverState();
  await page.fill('#auto-limit', '300');
  await page.click('#auto');
  await page.waitForFunction(() => /^auto/.test(document.getElementById('status-text').textContent) && window.dualblock.busy, null, { timeout: 30000 });
  await page.waitForTimeout(1500);
  await page.click('#cancel');
  await idle();
  const after = await serverState();
  assert.equal(after.journal_length, before.journal_length);
  assert.equal(after.report.auto, undefined);
  assert.equal(after.report.sheets?.length ?? 0, 0);
  assert.equal(await page.textContent('#auto-info'), '');
  assert.match(await app(() => window.dualblock.lastError), /cancel/i);
});
