// A sheet that stops (the cylinder's field at tau 16 has lines across it): its stops are markers
// that go with the sheet, and the sheet list flies to them.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { openUi } from './harness.mjs';

let ui, page, idle;

before(async () => {
  ui = await openUi('ui-stops', ['../shared/models/hexme/s15o_cylinder.stp']);
  ({ page, idle } = ui);
});

after(async () => ui?.close());

const app = (f, arg) => page.evaluate(f, arg);

test('cylinder: the stops of a sheet are marked and listed', async () => {
  await page.uncheck('#auto-frame');
  await page.fill('#demo-tets', '5000');
  await page.fill('#load-path', 's15o_cylinder.stp');
  await page.click('#load');
  await page.waitForFunction(() => window.dualblock.state?.model === true, null, { timeout: 120000 });
  await idle();
  await app(() => window.dualblock.runCommand('/api/frame', { tau: 16 }));
  await app(() => window.dualblock.runCommand('/api/accept', { cmd: 'sheet', at: [0.1, 1, 15], dir: [0, 1, 0] }));
  await idle();
  const sheet = await app(() => window.dualblock.state.report.sheets[0]);
  assert.equal(sheet.status, 'stopped');
  assert.ok(sheet.stops.length > 0);
  const markers = await app(() => window.dualblock.stopMarkers());
  assert.deepEqual(markers, [{ sheet: sheet.id, count: sheet.stops.length }]);
  const stops = page.locator('#sheet-list li .stops');
  assert.match(await stops.textContent(), new RegExp(`^${sheet.stops.length} stops?$`));
  await stops.click();
  assert.deepEqual(await app(() => window.dualblock.flewTo), sheet.stops[0].at);
  assert.match(await page.textContent('#message'), new RegExp(`sheet #${sheet.id} stops here: ${sheet.stops[0].reason}`));
  // Hidden with its sheet.
  await page.locator('#sheet-list li input').first().uncheck();
  assert.deepEqual(await app(() => window.dualblock.stopMarkers()), []);
});
