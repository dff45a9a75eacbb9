// The cube, for what a new user tripped over (issue 20): labels, history, layers, focus, clipping,
// Enter in boxes, reloads with a preview, repeated commands, a second model.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { openUi } from './harness.mjs';

let ui, page, idle, viewShot;

before(async () => {
  ui = await openUi('ui-session', ['tests/data/models/cube.geo']);
  ({ page, idle, viewShot } = ui);
});

after(async () => ui?.close());

const app = (f, arg) => page.evaluate(f, arg);
const centre = [0.47, 0.52, 0.49];

// Picks `at` and previews the sheet normal to the frame axis nearest world axis `world`.
async function previewAxis(at, world) {
  const n = await app(() => window.dualblock.timings.length);
  const k = await app(async ([p, w]) => {
    const pick = await window.dualblock.pickAt(p);
    return pick.axes.findIndex((a) => Math.abs(a[w]) > 0.9);
  }, [at, world]);
  assert.ok(k >= 0);
  await page.keyboard.press(String(k + 1));
  await page.waitForFunction((m) => window.dualblock.timings.length > m && window.dualblock.preview, n, { timeout: 30000 });
}
const sheetCount = () => app(() => window.dualblock.state.report.sheets?.length ?? 0);
async function acceptWith(key) {
  const n = await sheetCount();
  await page.keyboard.press(key);
  await page.waitForFunction((m) => window.dualblock.state.report.sheets?.length === m + 1, n, { timeout: 30000 });
  await idle();
}

test('cube: the session never surprises', async () => {
  // Bug 10 and 6: the file's name and its real tet count; "a command is running" goes with the command.
  await page.fill('#demo-tets', '6000');
  await page.fill('#load-path', 'cube.geo');
  await page.click('#load');
  await app(() => window.dualblock.runCommand('/api/frame'));  // while the load runs
  assert.match(await page.textContent('#message'), /a command is running/);
  await page.waitForFunction(() => window.dualblock.state?.frames === true, null, { timeout: 120000 });
  await idle();
  assert.equal(await page.locator('#message.show').count(), 0, 'the busy message went with the command');
  assert.equal(await page.textContent('#model-name'), 'cube.geo');
  const tets = await app(() => window.dualblock.state.report.mesh.tets);
  assert.match(await page.textContent('#model-info'), new RegExp(`^${tets.toLocaleString('en')} tets \\(aimed at 6,000\\)`));
  assert.equal(await app(() => window.dualblock.progressText({ command: 'hex', step: 'hex: smoothing', fraction: 0.4 })), 'hex: smoothing 40%');
  assert.equal(await app(() => window.dualblock.progressText({ command: 'frame', step: 'frame', fraction: -1 })), 'frame');
  const bars = await app(() => window.dualblock.progressShown);
  for (let i = 1; i < bars.length; ++i) assert.ok(bars[i] >= bars[i - 1], `the bar went back: ${bars}`);

  // Bug 2: the undo button says what it undoes; the history lists the steps.
  assert.equal(await page.textContent('#undo'), 'Undo frame field');
  await previewAxis(centre, 0);
  await acceptWith('Enter');
  assert.equal(await page.textContent('#undo'), 'Undo sheet #1');
  assert.deepEqual(await page.locator('#history li').allTextContents(), ['load cube.geo', 'frame field', 'sheet #1']);

  // Bug 9, and the second trial: Enter in a box that is not the sheet's (the cells box) never accepts
  // the preview; it leaves the box and says that the preview waits, and Enter again accepts it.
  await previewAxis(centre, 1);
  await page.focus('#hex-cells');
  const journal = await app(async () => (await (await fetch('/api/state')).json()).journal_length);
  await page.keyboard.press('Enter');
  await page.waitForTimeout(500);
  assert.equal(await app(async () => (await (await fetch('/api/state')).json()).journal_length), journal, 'Enter in the cells box accepted the sheet');
  assert.ok(await app(() => window.dualblock.preview), 'the preview is still pending');
  assert.match(await page.textContent('#message'), /still pending/);
  assert.notEqual(await app(() => document.activeElement?.id), 'hex-cells');
  await acceptWith('Enter');

  // Bug 8: a reload with a preview pending shows it again, and Enter accepts it.
  await previewAxis(centre, 2);
  await page.reload();
  await page.waitForFunction(() => window.dualblock?.ready && window.dualblock.preview, null, { timeout: 60000 });
  assert.equal(await app(() => window.dualblock.preview.command.cmd), 'sheet');
  await acceptWith('Enter');
  assert.equal(await sheetCount(), 3);

  // Bug 1: Check after Hex keeps the blocks and the hex mesh, and is no undo step.
  for (const id of ['#check', '#blocks']) {
    await page.click(id);
    await idle();
  }
  // The second trial: a hex mesh never leaves the view empty, whatever the hex box and the camera were.
  await page.uncheck('[data-layer="hex"]');
  await app(() => window.dualblock.lookFrom([30, 30, 30], [60, 60, 60]));  // looking away from the part
  await page.fill('#hex-cells', '2');
  await page.click('#hex');
  await page.waitForFunction(() => window.dualblock.state.hex === true, null, { timeout: 60000 });
  await idle();
  assert.equal(await page.isChecked('[data-layer="hex"]'), true, 'the new hex mesh is shown');
  assert.ok(await app(() => window.dualblock.hexOnScreen()) > 0.05, 'the hex mesh is in view');
  await page.waitForTimeout(300);
  assert.ok((await viewShot('hex-in-view')).stats.colours > 20, 'the view shows the hex mesh');
  const steps = await page.locator('#history li').count();
  await page.click('#check');
  await idle();
  assert.equal(await app(() => window.dualblock.state.hex), true);
  assert.match(await page.textContent('#message'), /nothing changed/);
  assert.equal(await page.locator('#history li').count(), steps);
  assert.equal(await page.textContent('#undo'), 'Undo hex mesh');
  await page.click('#undo');
  await idle();
  assert.equal(await page.textContent('#redo'), 'Redo hex mesh');
  assert.equal(await page.locator('#history li.undone').count(), 1);
  await page.click('#redo');
  await idle();

  // Bug 7: a sheet accepted after Hex (which switched the sheets off) is shown; colours differ.
  assert.equal(await page.isChecked('[data-layer="sheets"]'), false);
  await previewAxis([0.25, 0.25, 0.25], 0);
  await acceptWith('Enter');
  assert.equal(await page.isChecked('[data-layer="sheets"]'), true);
  assert.equal(await page.isChecked('[data-layer="boundary"]'), true, 'blocks and hex went: the part is back');
  const colours = await app(() => Array.from({ length: 12 }, (_, i) => window.dualblock.sheetColour(i + 1)));
  for (let i = 0; i < colours.length; ++i)
    for (let j = i + 1; j < colours.length; ++j) {
      const d = Math.hypot(...colours[i].map((c, k) => c - colours[j][k]));
      assert.ok(d > 0.12, `sheets #${i + 1} and #${j + 1} look alike (${d.toFixed(3)})`);
    }

  // Bug 4: the clipping plane cuts everything drawn; a pick seen from the far side is hidden.
  await app(() => window.dualblock.pickAt([0.5, 0.5, 0.999]));
  await page.uncheck('[data-layer="sheets"]');
  await page.check('#clip-z');
  await page.waitForTimeout(300);
  assert.deepEqual(await app(() => window.dualblock.unclippedMaterials()), []);
  await page.uncheck('#clip-z');
  await app(() => window.dualblock.viewFrom([0, 0, 1]));
  await page.waitForTimeout(200);
  assert.equal(await app(() => window.dualblock.pickOccluded), false);
  await app(() => window.dualblock.viewFrom([0, 0, -1]));
  await page.waitForFunction(() => window.dualblock.pickOccluded === true, null, { timeout: 5000 });

  // Bug 3: another model forgets the pick of the previous one.
  assert.match(await page.textContent('#pick-info'), /tet \d+/);
  await page.fill('#demo-tets', '3000');
  await page.fill('#load-path', 'cube.geo');  // the page was reloaded
  page.once('dialog', (d) => d.accept());  // the confirmation before replacing a session with sheets
  await page.click('#load');
  await page.waitForFunction(() => window.dualblock.state?.report.mesh?.tets < 5000, null, { timeout: 60000 })
    .catch(async (e) => { throw new Error(`${e.message}: ${await app(() => window.dualblock.lastError)}`); });
  await idle();
  assert.equal(await sheetCount(), 0);
  assert.doesNotMatch(await page.textContent('#pick-info'), /tet \d+/);
  assert.equal(await app(() => window.dualblock.pick), null);
  // Bug 5: one sheet: a zone holds four CAD vertices; its violation marks the zone and the vertices.
  await previewAxis(centre, 0);
  await acceptWith('Enter');
  await page.click('#check');
  await idle();
  const violations = await app(() => window.dualblock.state.report.validity.violations);
  const i = violations.findIndex((v) => v.zones.length && v.entities.some((e) => e.kind === 'vertex'));
  assert.ok(i >= 0, JSON.stringify(violations));
  await page.locator('#violations li').nth(i).click();
  await page.waitForFunction(() => window.dualblock.focus, null, { timeout: 5000 });
  const focus = await app(() => window.dualblock.focus);
  assert.deepEqual(focus.zones, violations[i].zones);
  assert.deepEqual(focus.sheets, await app(() => window.dualblock.state.report.sheets.map((x) => x.id)));
  assert.equal(focus.markers, 1 + violations[i].entities.filter((e) => e.kind === 'vertex').length);
  await page.waitForTimeout(500);  // the flight
  const shot = await viewShot('violation');
  assert.ok(shot.stats.colours > 20);
  await page.keyboard.press('Escape');
  assert.equal(await app(() => window.dualblock.focus), null);
});

test('cube: the option boxes are kept across reloads', async () => {
  const boxes = { '#demo-tets': '7000', '#hex-cells': '3', '#boundary-offset': '0.05', '#boundary-surfaces': '2 5', '#export-path': 'mesh.vtu' };
  for (const [box, value] of Object.entries(boxes)) await page.fill(box, value);
  await page.uncheck('#boundary-smooth');
  await page.check('#relax');
  await page.uncheck('#auto-frame');
  await page.reload();
  await page.waitForFunction(() => window.dualblock?.ready === true, null, { timeout: 60000 });
  for (const [box, value] of Object.entries(boxes)) assert.equal(await page.inputValue(box), value, box);
  assert.equal(await page.isChecked('#boundary-smooth'), false);
  assert.equal(await page.isChecked('#relax'), true);
  assert.equal(await page.isChecked('#auto-frame'), false);
  assert.equal(await page.inputValue('#load-path'), 'cube.geo');  // typed in the first test
});
