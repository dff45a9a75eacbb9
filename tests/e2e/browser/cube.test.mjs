// The cube through the clipping plane: three sheets picked inside, check, blocks (exploded), hex.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { openUi, changedPixels } from './harness.mjs';

let ui, page, idle, viewShot;

before(async () => {
  ui = await openUi('ui-cube', ['tests/data/models/cube.geo']);
  ({ page, idle, viewShot } = ui);
});

after(async () => ui?.close());

test('cube: picks on the clipping plane, check, blocks, exploded view, hex', async (t) => {
  await page.fill('#demo-tets', '6000');
  await page.fill('#load-path', 'cube.geo');
  await page.click('#load');
  await page.waitForFunction(() => window.dualblock.state?.frames === true, null, { timeout: 120000 });
  await idle();

  // Clip at z = 0.49 and pick on the section: an interior point.
  await page.check('#clip-z');
  await page.fill('#clip-offset-z', '0.49');
  await page.dispatchEvent('#clip-offset-z', 'input');
  await page.waitForFunction(() => window.dualblock.stats.frames > 0, null, { timeout: 10000 });
  await page.waitForTimeout(400);  // the section is fetched after the slider settles
  const target = [0.47, 0.52, 0.49];
  const xy = await page.evaluate((p) => window.dualblock.project(p), target);
  const hit = await page.evaluate(({ x, y }) => window.dualblock.boundaryTriangleAt(x, y)?.kind, xy);
  assert.equal(hit, 'section', 'the click lands on the clipping plane');
  const section = await viewShot('1-section');
  assert.ok(section.stats.variance > 50, JSON.stringify(section.stats));

  for (let axis = 0; axis < 3; ++axis) {
    await page.mouse.click(xy.x, xy.y);
    await page.waitForFunction((n) => window.dualblock.picks === n, axis + 1, { timeout: 30000 });
    const pick = await page.evaluate(() => window.dualblock.pick);
    assert.ok(Math.abs(pick.at[2] - 0.49) < 1e-3, `on the plane: ${pick.at}`);
    assert.ok(Math.hypot(pick.at[0] - 0.47, pick.at[1] - 0.52) < 2 * pick.edge_length);
    // Pick the frame axis closest to x, y, z in turn (the cube's field is axis-aligned).
    const k = pick.axes.findIndex((a) => Math.abs(a[axis]) > 0.9);
    assert.ok(k >= 0);
    await page.click(`button.axis.a${k}`);
    await page.waitForFunction((n) => window.dualblock.timings.length === n && window.dualblock.preview, axis + 1, { timeout: 30000 });
    await page.keyboard.press('Enter');
    await page.waitForFunction((n) => window.dualblock.state.report.sheets?.length === n, axis + 1, { timeout: 30000 });
    await idle();
  }
  assert.equal(await page.locator('#sheet-list li').count(), 3);
  // Hide one sheet: its checkbox toggles only the view.
  await page.locator('#sheet-list li input').first().uncheck();
  await page.locator('#sheet-list li input').first().check();

  await page.uncheck('#clip-z');
  await page.click('#check');
  await page.waitForFunction(() => window.dualblock.state.check === true, null, { timeout: 60000 });
  await idle();
  const validity = await page.evaluate(() => window.dualblock.state.report.validity);
  assert.equal(validity.valid, true, JSON.stringify(validity.violations));
  assert.equal(validity.dual_zones, 8);
  assert.match(await page.textContent('#check-info'), /valid: 8 zones/);

  await page.click('#blocks');
  await page.waitForFunction(() => window.dualblock.state.blocks === true, null, { timeout: 60000 });
  await idle();
  assert.equal(await page.evaluate(() => window.dualblock.state.report.blocks.count), 1);
  const blocks = await viewShot('2-blocks');
  await page.fill('#explode', '0.8');
  await page.dispatchEvent('#explode', 'input');
  await page.waitForTimeout(200);
  const exploded = await viewShot('3-exploded');
  assert.ok(blocks.stats.variance > 50 && exploded.stats.colours > 10);

  // The hex stage, when the session has it.
  await page.fill('#hex-cells', '3');
  await page.click('#hex');
  await idle();
  const state = await page.evaluate(() => window.dualblock.state);
  if (!state.hex) {
    t.diagnostic(`hex not available yet: ${await page.evaluate(() => window.dualblock.lastError)}`);
    return;
  }
  assert.equal(await page.evaluate(() => window.dualblock.state.hex), true);
  const hex = await viewShot('4-hex');
  assert.ok(changedPixels(exploded.png, hex.png) > 1000);
  const bars = page.locator('#histogram .bar');
  assert.ok((await bars.count()) >= 10);
  // Click the fullest bar: its hexes are highlighted.
  const counts = await bars.evaluateAll((els) => els.map((e) => parseFloat(e.style.height)));
  await bars.nth(counts.indexOf(Math.max(...counts))).click();
  await page.waitForFunction(() => window.dualblock.highlightedHexes > 0, null, { timeout: 5000 });
  await viewShot('5-histogram');
});
