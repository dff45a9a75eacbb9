// Click-to-preview latency of `dualblock serve` on S7 at about 134k and 350k tets.
// Server compute (the sheet trace, measured by the server) and transfer (HTTP round trip minus the
// trace, plus parsing) are timed here in node, without a browser: headless Chromium renders with
// software GL, so its drawing time says little about a real screen. With --browser, the page's own
// timings (fetch, mesh build, first frame drawn) are printed too.
// Usage: node bench/ui_latency.mjs [--cli build/release/apps/cli/dualblock] [--tets 134000,350000] [--picks 20] [--browser] [--detail] [--whole]
// --whole asks for the whole sheet at once (as the page did before quick previews).
// --detail prints each preview: total, trace wall and CPU time, encoding, size, tets, waves, face traces, stops.
import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, fallback) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : fallback; };
const cli = path.resolve(arg('--cli', path.join(root, 'build/release/apps/cli/dualblock')));
const tetsList = arg('--tets', '134000,350000').split(',').map(Number);
const picks = Number(arg('--picks', '20'));
const quickFirst = !process.argv.includes('--whole');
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
    // One preview request: its meta, size and times (the server's trace and encoding from its headers).
    const previewOnce = async (body) => {
      const t1 = performance.now();
      const r = await fetch(url + 'api/preview', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
      const buf = await r.arrayBuffer();
      const ms = performance.now() - t1;
      if (!r.ok) return null;
      const headerLength = new DataView(buf).getUint32(4, true);
      const meta = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 8, headerLength))).meta;
      const enc = Number((r.headers.get('Server-Timing') ?? '').match(/encode;dur=([\d.]+)/)?.[1] ?? NaN);
      return { meta, ms, enc, bytes: buf.byteLength };
    };
    const pickMs = [], trace = [], cpu = [], encode = [], transfer = [], total = [], whole = [], wholeCpu = [], bytes = [], rows = [];
    for (const [n, pick] of points.entries()) {
      const t0 = performance.now();
      await post(url + 'api/pick', { at: pick.at });
      pickMs.push(performance.now() - t0);
      // As the page asks: quickly first (a stopping sheet comes back at its first stop), then the whole
      // sheet when the first answer was partial. --whole: the whole sheet at once.
      const cmd = { cmd: 'sheet', at: pick.at, dir: pick.axes[n % 3] };
      const first = await previewOnce(quickFirst ? { ...cmd, quick: true } : cmd);
      if (!first) continue;
      const tFirst = performance.now() - t0;
      const rest = first.meta.partial ? await previewOnce(cmd) : null;
      const tWhole = performance.now() - t0;
      trace.push(first.meta.trace_ms);
      if (first.meta.trace_cpu_ms !== undefined) cpu.push(first.meta.trace_cpu_ms);
      if (Number.isFinite(first.enc)) encode.push(first.enc);
      transfer.push(first.ms - first.meta.trace_ms);
      total.push(tFirst);
      whole.push(tWhole);
      wholeCpu.push((first.meta.trace_cpu_ms ?? 0) + (rest?.meta.trace_cpu_ms ?? 0));
      bytes.push(first.bytes);
      rows.push({ n, axis: n % 3, total: tFirst, tWhole, meta: first.meta, kib: first.bytes / 1024, enc: first.enc, rest: rest?.meta });
    }
    if (process.argv.includes('--detail')) {
      // Each pick: where its time went, and what the trace did (then the whole sheet's, after a partial one).
      console.log('   #  axis   first  trace    cpu  encode  KiB     tets  status   waves  traces  stops');
      for (const { n, axis, total: t, tWhole, meta: m, kib, enc, rest } of rows) {
        console.log(`  ${String(n).padStart(2)}  ${axis}  ${t.toFixed(1).padStart(7)} ${m.trace_ms.toFixed(1).padStart(6)} ${(m.trace_cpu_ms ?? NaN).toFixed(1).padStart(6)} ${enc.toFixed(1).padStart(6)} ${kib.toFixed(0).padStart(5)} ${String(m.tets).padStart(7)}  ${(m.status + (m.partial ? '*' : '')).padEnd(8)}${String(m.waves ?? '').padStart(6)} ${String(m.face_traces ?? '').padStart(7)}  ${m.stops.map((s) => `${s.reason}x${s.tets}`).join(' ')}`);
        if (rest) console.log(`       whole ${tWhole.toFixed(1).padStart(7)} ${rest.trace_ms.toFixed(1).padStart(6)} ${(rest.trace_cpu_ms ?? NaN).toFixed(1).padStart(6)}              ${String(rest.tets).padStart(7)}  ${rest.status.padEnd(8)}${String(rest.waves ?? '').padStart(6)} ${String(rest.face_traces ?? '').padStart(7)}  ${rest.stops.map((s) => `${s.reason}x${s.tets}`).join(' ')}`);
      }
      console.log('  (* partial: the sheet to its first stop; "whole" is the sheet accepting gives, asked next)');
    }
    console.log(`  ${trace.length} previews (sheet normal cycling over the 3 frame axes)`);
    console.log(`  pick (point -> tet, axes):   ${stats(pickMs)}`);
    console.log(`  server trace:                ${stats(trace)}`);
    if (cpu.length) console.log(`  server trace CPU time:       ${stats(cpu)}`);
    if (encode.length) console.log(`  server summary + encoding:   ${stats(encode)}`);
    console.log(`  transfer + parse:            ${stats(transfer)}  (mean ${(bytes.reduce((a, b) => a + b, 0) / bytes.length / 1024).toFixed(0)} KiB)`);
    console.log(`  click -> preview data:       ${stats(total)}${quickFirst ? '  (the first answer: partial for a stopping sheet)' : ''}`);
    if (quickFirst) console.log(`  click -> whole sheet data:   ${stats(whole)}  (CPU of its traces: ${stats(wholeCpu)})`);
    if (process.argv.includes('--browser')) {
      const { chromium } = (await import('node:module')).createRequire(path.join(root, 'web/package.json'))('playwright-core');
      const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', headless: true,
        args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
               '--disable-background-networking', '--disable-component-update', '--disable-sync'] });
      const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
      await page.goto(url);
      await page.waitForFunction(() => window.dualblock?.ready && window.dualblock.state?.frames, null, { timeout: 120000 });
      // The axis is chosen once the pick is drawn (two frames, then 300 ms to read the arrows, as a
      // person does): otherwise the choice's answer waits behind the pick's software-GL frame.
      const fetchMs = [], buildMs = [], renderMs = [], pageTotal = [], pageWhole = [];
      for (const [n, pick] of points.slice(0, 8).entries()) {
        const { first, last } = await page.evaluate(async ([at, k]) => {
          await window.dualblock.pickAt(at);
          await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
          await new Promise((resolve) => setTimeout(resolve, 300));
          const before = window.dualblock.timings.length;
          const t0 = performance.now();
          await window.dualblock.chooseAxis(k);
          const done = performance.now() - t0;
          const timings = window.dualblock.timings.slice(before);
          return { first: timings[0], last: { ...timings.at(-1), done } };
        }, [pick.at, n % 3]);
        fetchMs.push(first.fetch_ms); buildMs.push(first.build_ms); renderMs.push(first.render_ms); pageTotal.push(first.total_ms);
        pageWhole.push(last.done);
      }
      console.log(`  browser (headless, software GL), ${fetchMs.length} previews, the first picture of each:`);
      console.log(`    fetch (trace + transfer):  ${stats(fetchMs)}`);
      console.log(`    three.js mesh build:       ${stats(buildMs)}`);
      console.log(`    first frame drawn:         ${stats(renderMs)}`);
      console.log(`    choose -> picture:         ${stats(pageTotal)}`);
      console.log(`    choose -> whole sheet:     ${stats(pageWhole)}`);
      await browser.close();
    }
  }
} finally {
  proc.kill('SIGTERM');
}
