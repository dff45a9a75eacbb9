// The demo part in the browser: load, pick, preview, accept, undo, redo, check, blocks, journal.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { openUi, changedPixels, runCli, stableReport } from './harness.mjs';

let ui, page, idle, viewShot, dir;

before(async () => {
  ui = await openUi('ui-demo');
  ({ page, idle, viewShot, dir } = ui);
});

after(async () => ui?.close());

test('demo part: pick, preview, accept, undo, redo, check, blocks, journal', async () => {
  await page.fill('#demo-tets', '8000');
  await page.click('#load-demo');
  await page.waitForFunction(() => window.dualblock.state?.frames === true, null, { timeout: 120000 });
  await idle();
  const report = await page.evaluate(() => window.dualblock.state.report);
  assert.ok(report.mesh.tets > 4000, `tets: ${report.mesh.tets}`);
  assert.deepEqual(report.bbox.map((x) => Math.round(x * 1000) / 1000), [0, 0, 0, 4, 2, 1]);
  const framesBefore = await page.evaluate(() => window.dualblock.stats.frames);
  assert.ok(framesBefore > 0, 'the view rendered frames');

  const part = await viewShot('1-part');
  assert.ok(part.stats.variance > 100 && part.stats.colours > 20, `part render looks empty: ${JSON.stringify(part.stats)}`);

  // Click the top face (z = 1), away from the hole: the pick lands in a tet there.
  const target = [0.7, 0.6, 1.0];
  const xy = await page.evaluate((p) => window.dualblock.project(p), target);
  const triangle = await page.evaluate(({ x, y }) => {
    const h = window.dualblock.boundaryTriangleAt(x, y);
    return h && { face: h.face, kind: h.kind, point: h.point.toArray() };
  }, xy);
  assert.ok(triangle && triangle.kind === 'boundary', 'the click hits the boundary');
  assert.ok(Math.abs(triangle.point[2] - 1) < 1e-3, `on the top face: ${triangle.point}`);
  await page.mouse.click(xy.x, xy.y);
  await page.waitForFunction(() => window.dualblock.picks === 1 && window.dualblock.pick?.axes, null, { timeout: 30000 });
  const pick = await page.evaluate(() => window.dualblock.pick);
  // Same triangle or a neighbour: the picked point is within about an edge of the target.
  const d = Math.hypot(...pick.at.map((x, i) => x - target[i]));
  assert.ok(d < 2 * pick.edge_length, `pick at ${pick.at}, ${d} from the target (edge ${pick.edge_length})`);
  assert.equal(pick.hit.face === triangle.face || d < 2 * pick.edge_length, true);
  assert.equal(pick.axes.length, 3);
  for (const a of pick.axes) assert.ok(Math.abs(Math.hypot(...a) - 1) < 1e-6);
  assert.ok(pick.at[2] < 1 && pick.at[2] > 1 - pick.edge_length, 'the pick steps just inside the face');

  // One axis is the top face's normal; the x axis gives a vertical sheet across the part at x = 0.7.
  assert.ok(pick.axes.some((a) => Math.abs(a[2]) > 0.9), 'one axis is along the top face normal');
  const xAxis = pick.axes.findIndex((a) => Math.abs(a[0]) > 0.9);
  assert.ok(xAxis >= 0, 'one axis is along x');
  await page.keyboard.press(String(xAxis + 1));
  await page.waitForFunction(() => window.dualblock.preview && window.dualblock.timings.length === 1, null, { timeout: 30000 });
  const preview = await page.evaluate(() => ({ meta: window.dualblock.preview.meta, timing: window.dualblock.timings[0] }));
  assert.ok(preview.meta.tets > 50, `preview tets ${preview.meta.tets}`);
  assert.ok(preview.meta.triangles > 0);
  assert.ok(Math.abs(preview.meta.start_normal[0]) > 0.9, 'sheet normal along x');
  const withPreview = await viewShot('2-preview');
  assert.ok(changedPixels(part.png, withPreview.png) > 2000, 'the preview changed the picture');
  let state = await page.evaluate(() => window.dualblock.state);
  assert.equal(state.report.sheets.length, 0, 'a preview is not accepted');

  await page.keyboard.press('Enter');
  await page.waitForFunction(() => window.dualblock.state.report.sheets?.length === 1 && !window.dualblock.preview, null, { timeout: 30000 });
  await idle();
  assert.equal(await page.locator('#sheet-list li').count(), 1);
  await viewShot('3-accepted');

  await page.keyboard.press('Control+z');
  await page.waitForFunction(() => window.dualblock.state.report.sheets?.length === 0 && window.dualblock.state.can_redo, null, { timeout: 30000 });
  await idle();
  assert.equal(await page.locator('#sheet-list li').count(), 0);
  await page.keyboard.press('Control+Shift+Z');
  await page.waitForFunction(() => window.dualblock.state.report.sheets?.length === 1, null, { timeout: 30000 });
  await idle();
  assert.equal(await page.locator('#sheet-list li').count(), 1);

  // A boundary sheet on the picked top face at a chosen offset: the pick names the surface, the
  // preview gives the offset taken; Esc discards it.
  assert.match(await page.locator('#pick-info').textContent(), /surface \d+/);
  await page.fill('#boundary-offset', '0.05');
  await page.locator('#boundary-offset').blur();
  await page.keyboard.press('b');
  await page.waitForFunction(() => window.dualblock.preview?.meta.kind === 'boundary', null, { timeout: 30000 });
  const boundaryPreview = await page.evaluate(() => window.dualblock.preview.meta);
  assert.ok(Math.abs(boundaryPreview.offset - 0.05) < 1e-12, `offset ${boundaryPreview.offset}`);
  assert.match(await page.locator('#preview-info').textContent(), /offset 0\.0500/);
  await page.keyboard.press('Escape');
  await page.waitForFunction(() => !window.dualblock.preview, null, { timeout: 10000 });
  // P: the plane through the pick normal to the last chosen axis (x here): flat at x = pick.at[0].
  await page.keyboard.press('p');
  await page.waitForFunction(() => window.dualblock.preview?.meta.kind === 'plane', null, { timeout: 30000 });
  assert.equal(await page.evaluate(() => window.dualblock.preview.meta.status), 'closed');
  await page.keyboard.press('Escape');
  await page.waitForFunction(() => !window.dualblock.preview, null, { timeout: 10000 });
  await page.fill('#boundary-offset', '');
  await page.fill('#boundary-surfaces', 'x');
  await page.locator('#boundary-surfaces').blur();
  await page.keyboard.press('b');
  await page.waitForFunction(() => /not a list of surface ids/.test(window.dualblock.lastError ?? ''), null, { timeout: 5000 });
  await page.fill('#boundary-surfaces', '');
  state = await page.evaluate(() => window.dualblock.state);
  assert.equal(state.report.sheets.length, 1, 'previews are not accepted');

  await page.click('#check');
  await page.waitForFunction(() => window.dualblock.state.check === true, null, { timeout: 60000 });
  await idle();
  state = await page.evaluate(() => window.dualblock.state);
  const validity = state.report.validity;
  assert.ok(validity.dual_zones >= 2, `zones ${validity.dual_zones}`);
  assert.equal(await page.locator('#violations li').count(), validity.violations.length);
  const zones = await viewShot('4-zones');
  assert.ok(zones.stats.colours > 20 && changedPixels(withPreview.png, zones.png) > 2000, 'zones are coloured');
  if (validity.violations.length) {
    await page.locator('#violations li').first().click();
    await page.waitForFunction(() => window.dualblock.flewTo, null, { timeout: 5000 });
    assert.deepEqual(await page.evaluate(() => window.dualblock.flewTo), validity.violations[0].at);
  }

  // One sheet cannot block this part: blocks fails, and says why.
  await page.click('#blocks');
  await idle();
  state = await page.evaluate(() => window.dualblock.state);
  if (!validity.valid) {
    assert.equal(state.blocks, false);
    assert.match(await page.evaluate(() => window.dualblock.lastError), /invalid/);
  }

  // The journal of this session replays with `dualblock run` to the same report.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save-journal')]);
  const journal = path.join(dir, 'session.jsonl');
  await download.saveAs(journal);
  const text = fs.readFileSync(journal, 'utf8');
  assert.match(text, /"cmd":"load"/);
  assert.match(text, /"cmd":"sheet"/);
  assert.match(text, /"cmd":"undo"/);
  const run = runCli(['-q', 'run', journal, '--json'], dir);
  assert.equal(run.status, 0, run.stderr);
  const replayed = JSON.parse(run.stdout);
  const served = await (await fetch(ui.server.url + 'api/report')).json();
  assert.deepEqual(stableReport(replayed), stableReport(served));
});
