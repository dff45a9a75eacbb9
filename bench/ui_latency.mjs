// Click-to-preview latency of `dualblock serve` on S7 at about 134k and 350k tets.
// Server compute (the sheet trace, measured by the server) and transfer (HTTP round trip minus the
// trace, plus parsing) are timed here in node, without a browser: headless Chromium renders with
// software GL, so its drawing time says little about a real screen. With --browser, the page's own
// timings (fetch, mesh build, first frame drawn) are printed too.
// Usage: node bench/ui_latency.mjs [--cli build/release/apps/cli/dualblock] [--tets 134000,350000] [--picks 20] [--browser]
import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, fallback) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : fallback; };
const cli = path.resolve(arg('--cli', path.join(root, 'build/release/apps/cli/dualblock')));
const tetsList = arg('--tets', '134000,350000').split(',').map(Number);
const picks = Number(arg('--picks', '20'));
const modelDir = path.resolve(root, '../shared/models/mambo/Simple');

function startServer() {
  return new Promise((resolve, reject) => {
    const proc = spawn(cli, ['-q', 'serve', '--port', '0', '--dir', modelDir], { stdio: ['ignore', 'pipe', 'inherit'] });
    let out = '';
    proc.stdout.on('data', (d) => { out += d; const m = out.match(/(http:\/\/127\.0\.0\.1:\d+\/)/); if (m) resolve({ url: m[1], proc }); });
    proc.on('exit', (c) => reject(new Error(`server exited ${c}`)));
  });
}
async function post(url, body) {
  const r = await fetch(url, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  if (!r.ok) throw new Error(`${url}: ${(await r.json()).error}`);
  return r;
}
const stats = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  return `median ${q(0.5).toFixed(1)}  p90 ${q(0.9).toFixed(1)}  max ${s[s.length - 1].toFixed(1)} ms`;
};

const { url, proc } = await startServer();
try {
  for (const tets of tetsList) {
    let t = performance.now();
    await post(url + 'api/load', { path: 'S7.step', tets });
    const load = performance.now() - t;
    t = performance.now();
    const frame = await (await post(url + 'api/frame', {})).json();
    const report = frame.state.report;
    console.log(`\nS7.step, ${report.mesh.tets} tets (asked ${tets}): load ${(load / 1000).toFixed(1)} s, frame ${((performance.now() - t) / 1000).toFixed(1)} s, ${report.singularity.lines} singular lines`);
    const [x0, y0, z0, x1, y1, z1] = report.bbox;
    // Deterministic points on a grid through the part; those outside or singular are skipped.
    const points = [];
    for (let i = 0; points.length < picks && i < 50 * picks; ++i) {
      const h = (k) => ((i * [0.6180339887, 0.7548776662, 0.5698402910][k]) % 1);
      const p = [x0 + (0.1 + 0.8 * h(0)) * (x1 - x0), y0 + (0.1 + 0.8 * h(1)) * (y1 - y0), z0 + (0.1 + 0.8 * h(2)) * (z1 - z0)];
      const pick = await (await post(url + 'api/pick', { at: p })).json();
      if (pick.inside && !pick.singular) points.push(pick);
    }
    const pickMs = [], trace = [], transfer = [], total = [], bytes = [];
    for (const [n, pick] of points.entries()) {
      const t0 = performance.now();
      await post(url + 'api/pick', { at: pick.at });
      pickMs.push(performance.now() - t0);
      const t1 = performance.now();
      const r = await fetch(url + 'api/preview', { method: 'POST', headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ cmd: 'sheet', at: pick.at, dir: pick.axes[n % 3] }) });
      const buf = await r.arrayBuffer();
      const t2 = performance.now();
      if (!r.ok) continue;
      const headerLength = new DataView(buf).getUint32(4, true);
      const meta = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 8, headerLength))).meta;
      trace.push(meta.trace_ms);
      transfer.push(t2 - t1 - meta.trace_ms);
      total.push(t2 - t0);
      bytes.push(buf.byteLength);
    }
    console.log(`  ${trace.length} previews (sheet normal cycling over the 3 frame axes)`);
    console.log(`  pick (point -> tet, axes):   ${stats(pickMs)}`);
    console.log(`  server trace:                ${stats(trace)}`);
    console.log(`  transfer + parse:            ${stats(transfer)}  (mean ${(bytes.reduce((a, b) => a + b, 0) / bytes.length / 1024).toFixed(0)} KiB)`);
    console.log(`  click -> preview data:       ${stats(total)}`);
    if (process.argv.includes('--browser')) {
      const { chromium } = (await import('node:module')).createRequire(path.join(root, 'web/package.json'))('playwright-core');
      const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', headless: true,
        args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
               '--disable-background-networking', '--disable-component-update', '--disable-sync'] });
      const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
      await page.goto(url);
      await page.waitForFunction(() => window.dualblock?.ready && window.dualblock.state?.frames, null, { timeout: 120000 });
      const fetchMs = [], buildMs = [], renderMs = [], pageTotal = [];
      for (const [n, pick] of points.slice(0, 8).entries()) {
        const timing = await page.evaluate(async ([at, k]) => {
          await window.dualblock.pickAt(at);
          await window.dualblock.chooseAxis(k);
          return window.dualblock.timings.at(-1);
        }, [pick.at, n % 3]);
        fetchMs.push(timing.fetch_ms); buildMs.push(timing.build_ms); renderMs.push(timing.render_ms); pageTotal.push(timing.total_ms);
      }
      console.log(`  browser (headless, software GL), ${fetchMs.length} previews:`);
      console.log(`    fetch (trace + transfer):  ${stats(fetchMs)}`);
      console.log(`    three.js mesh build:       ${stats(buildMs)}`);
      console.log(`    first frame drawn:         ${stats(renderMs)}`);
      console.log(`    choose -> picture:         ${stats(pageTotal)}`);
      await browser.close();
    }
  }
} finally {
  proc.kill('SIGTERM');
}
