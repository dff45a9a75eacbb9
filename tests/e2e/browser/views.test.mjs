// The cube through the new controls: hover and shift-click on surfaces, vertex ids, X/Y/Z keys and labelled arrows, the sheet list, legends, the
// labelled histogram, the hex cells a clipping plane cuts, standard views, the orthographic camera, Cancel.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { openUi, changedPixels } from './harness.mjs';

let ui, page, idle, viewShot;

before(async () => {
  ui = await openUi('ui-views', ['tests/data/models/cube.geo']);
  ({ page, idle, viewShot } = ui);
});

after(async () => ui?.close());

const app = (f, arg) => page.evaluate(f, arg);
const centre = [0.47, 0.52, 0.49];

test('cube: keys by world axis, sheet list, legends, views, cancel', async () => {
  await page.fill('#demo-tets', '6000');
  await page.fill('#load-path', 'cube.geo');
  await page.click('#load');
  await page.waitForFunction(() => window.dualblock.state?.frames === true, null, { timeout: 120000 });
  await idle();

  // Entities: hover names the surface under the cursor; shift-click adds it to the boundary sheet.
  const top = await app((p) => window.dualblock.project(p), [0.5, 0.5, 1]);
  await page.mouse.move(top.x, top.y);
  await page.waitForFunction(() => window.dualblock.hovered?.surface !== undefined, null, { timeout: 5000 });
  const surface = await app(() => window.dualblock.hovered.surface);
  assert.match(await page.textContent('#hover'), new RegExp(`^surface ${surface}`));
  await page.keyboard.down('Shift');
  await page.mouse.click(top.x, top.y);
  await page.keyboard.up('Shift');
  assert.equal(await page.inputValue('#boundary-surfaces'), String(surface));
  assert.equal(await app(() => window.dualblock.pick), null, 'a shift-click picks nothing');
  await page.fill('#boundary-surfaces', '');
  await page.check('#vertex-ids');
  assert.equal(await app(() => window.dualblock.vertexLabels), await app(() => window.dualblock.state.report.geometry.vertices));
  await page.uncheck('#vertex-ids');
  // The cube's 12 edges are sharp curves: 12 labels.
  await page.check('#curve-ids');
  assert.equal(await app(() => window.dualblock.curveLabels), 12);
  await page.uncheck('#curve-ids');
  await page.mouse.move(2, 2);

  // X, Y, Z: the frame axis nearest each world axis; the arrows and buttons name it with the angle.
  for (const [n, key] of ['x', 'y', 'z'].entries()) {
    await app((p) => window.dualblock.pickAt(p), centre);
    const labels = await app(() => window.dualblock.pickLabels());
    assert.equal(labels.length, 3);
    for (const l of labels) assert.match(l, /^[123] [xyz] \d+°$/);
    assert.deepEqual([...labels.map((l) => l[2])].sort(), ['x', 'y', 'z'], 'the cube field is axis-aligned');
    assert.match(await page.textContent('button.axis.a0'), /^1 [xyz] \d+°$/);
    await page.keyboard.press(key);
    await page.waitForFunction((m) => window.dualblock.preview && window.dualblock.timings.length === m, n + 1, { timeout: 30000 });
    assert.ok(Math.abs(await app((j) => window.dualblock.preview.meta.start_normal[j], n)) > 0.9, `${key}: normal along ${key}`);
    await page.keyboard.press('Enter');
    await page.waitForFunction((m) => window.dualblock.state.report.sheets?.length === m, n + 1, { timeout: 30000 });
    await idle();
  }

  // The sheet list: kind, normal and position, tets; hover highlights, a click flies to it.
  const rows = page.locator('#sheet-list li');
  assert.equal(await rows.count(), 3);
  assert.match(await rows.nth(0).textContent(), /#1 field sheet ⟂ x \(\d+\.\d°\) at x = 0\.4\d+ · \d+ tets, closed/);
  assert.match(await rows.nth(2).textContent(), /#3 field sheet ⟂ z /);
  await rows.nth(1).hover();
  assert.equal(await app(() => window.dualblock.hoveredSheet), 2);
  await rows.nth(1).locator('.name').click();
  const bbox = await app(() => window.dualblock.state.report.sheets[1].bbox);
  const flew = await app(() => window.dualblock.flewTo);
  for (let k = 0; k < 3; ++k) assert.ok(Math.abs(flew[k] - (bbox[k] + bbox[k + 3]) / 2) < 1e-9);
  await page.mouse.move(5, 5);
  assert.equal(await app(() => window.dualblock.hoveredSheet), null);
  // The legend names the colours on show.
  const legend = await page.textContent('#legend');
  assert.match(legend, /sheets \(as in the sheet list\)/);
  assert.match(legend, /frames: axes 1, 2, 3/);
  assert.equal(await page.locator('#legend .swatch[title^="sheet #"]').count(), 3);

  // Hex: the scaled-Jacobian legend; the histogram's axes labelled, its counts the hex count.
  await page.click('#check');
  await idle();
  await page.click('#blocks');
  await idle();
  assert.match(await page.textContent('#legend'), /blocks: one colour each \(1\)/);
  await page.fill('#hex-cells', '2');
  await page.click('#hex');
  await page.waitForFunction(() => window.dualblock.state.hex === true, null, { timeout: 60000 });
  await idle();
  assert.match(await page.textContent('#legend'), /hex: scaled Jacobian.*inverted/);
  assert.match(await page.textContent('#histogram-x'), /scaled Jacobian/);
  const counts = (await page.locator('#histogram .count').allTextContents()).map(Number);
  assert.equal(counts.reduce((a, b) => a + b, 0), await app(() => window.dualblock.state.report.hex.cells));
  assert.equal(await page.textContent('#histogram-y'), `${Math.max(...counts)} hexes`);
  // The report's worst hexes: listed, drawn as markers, a click flies to one.
  const worst = await app(() => window.dualblock.state.report.hex.worst);
  assert.ok(worst.length > 0);
  assert.equal(await app(() => window.dualblock.worstMarkers), worst.length);
  await page.click('#worst-box summary');
  const worstRows = page.locator('#worst-hexes li');
  assert.equal(await worstRows.count(), worst.length);
  assert.match(await worstRows.first().textContent(), new RegExp(`^hex ${worst[0].hex} \\(block 0\\)`));
  await worstRows.first().click();
  assert.deepEqual(await app(() => window.dualblock.flewTo), worst[0].at);

  // Clipped with the hex mesh shown: the cells the plane cuts, whole (z = 0.49: the lower 4 of 8),
  // and with a second plane at x = 0.3 four more, each section cut by the other plane.
  await page.fill('#clip-offset-z', '0.49');
  await page.check('#clip-z');
  await page.waitForFunction(() => window.dualblock.hexSection === 4, null, { timeout: 10000 });
  await page.fill('#clip-offset-x', '0.3');
  await page.check('#clip-x');
  await page.waitForFunction(() => window.dualblock.hexSection === 8 && window.dualblock.sections === 2, null, { timeout: 10000 });
  assert.deepEqual(await app(() => window.dualblock.unclippedMaterials()), []);
  const cells = await viewShot('hex-section');
  assert.ok(cells.stats.colours > 10, JSON.stringify(cells.stats));
  await page.uncheck('#clip-x');
  await page.uncheck('#clip-z');

  // Standard views and the orthographic camera.
  await page.click('[data-view="1,0,0"]');
  const fromX = await viewShot('view-x');
  await page.click('[data-view="0,0,1"]');
  const fromZ = await viewShot('view-z');
  assert.ok(changedPixels(fromX.png, fromZ.png) > 1000, 'two views, two pictures');
  // The axis triad in the lower right corner: the blue z arrow stands up in the view from +X.
  const { width, height, channels, data } = fromX.png;
  let blue = 0;
  for (let y = height - 90; y < height; ++y)
    for (let x = width - 90; x < width; ++x) {
      const i = (y * width + x) * channels;
      if (data[i + 2] > 150 && data[i] < 120 && data[i + 1] < 160) blue++;
    }
  assert.ok(blue > 20, `triad: ${blue} blue pixels in the corner`);
  await page.check('#ortho');
  assert.equal(await app(() => window.dualblock.cameraType), 'OrthographicCamera');
  await page.click('[data-view="0.55,-0.8,0.6"]');
  const ortho = await viewShot('ortho-iso');
  assert.ok(ortho.stats.variance > 50 && ortho.stats.colours > 10, JSON.stringify(ortho.stats));
  // Picking works through the orthographic camera too: the top face's centre.
  const xy = await app((p) => window.dualblock.project(p), [0.5, 0.5, 1]);
  const hit = await app(({ x, y }) => window.dualblock.boundaryTriangleAt(x, y)?.point.toArray(), xy);
  assert.ok(hit && Math.abs(hit[2] - 1) < 1e-3 && Math.hypot(hit[0] - 0.5, hit[1] - 0.5) < 0.02, `hit ${hit}`);
  await page.uncheck('#ortho');
  assert.equal(await app(() => window.dualblock.cameraType), 'PerspectiveCamera');

  // Cancel: a long hex mesh stops, and the session is as it was (the 8 hexes stay).
  await page.fill('#hex-cells', '96');  // 884,736 hexes: seconds
  await page.click('#hex');
  await page.waitForSelector('#cancel:not([hidden])', { timeout: 5000 });
  await page.waitForTimeout(200);
  await page.click('#cancel');
  await idle();
  assert.match(await app(() => window.dualblock.lastError), /cancelled; nothing changed/);
  assert.equal(await app(() => window.dualblock.state.report.hex.cells), 8);
  assert.equal(await page.isHidden('#cancel'), true);
});
