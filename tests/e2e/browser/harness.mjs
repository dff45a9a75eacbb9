// Shared by the browser tests: a `dualblock serve` in a temporary folder, Debian's Chromium through
// playwright-core (never a downloaded browser), PNG checks without extra packages.
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { fileURLToPath } from 'node:url';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');
const requireWeb = createRequire(path.join(root, 'web', 'package.json'));
export const { chromium } = requireWeb('playwright-core');

export const cli = path.resolve(process.env.DUALBLOCK_CLI ?? path.join(root, 'build/release/apps/cli/dualblock'));
export const chromiumPath = process.env.DUALBLOCK_CHROMIUM ?? '/usr/bin/chromium';

export function tempDir(name) {
  return fs.mkdtempSync(path.join(os.tmpdir(), `dualblock-${name}-`));
}

// Starts the server on a free port; resolves with { url, proc, dir, stop }.
export function startServer(dir, args = []) {
  return new Promise((resolve, reject) => {
    const proc = spawn(cli, ['-q', 'serve', ...args, '--port', '0', '--dir', dir], { cwd: dir, stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}${err}`)), 60000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/(http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) { clearTimeout(timer); resolve({ url: m[1], proc, dir, stop: () => proc.kill('SIGTERM'), log: () => out + err }); }
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('error', (e) => { clearTimeout(timer); reject(e); });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`server exited ${code}: ${out}${err}`)); });
  });
}

export async function launch() {
  // playwright gives every launch a fresh temporary profile (it refuses --user-data-dir here).
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
           '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  return browser;
}

export function runCli(args, cwd) {
  return spawnSync(cli, args, { cwd, encoding: 'utf8', maxBuffer: 64 << 20 });
}

// Decodes an 8-bit RGB(A) PNG (what Chromium's screenshots are) into { width, height, channels, data }.
export function decodePng(buffer) {
  let pos = 8, width = 0, height = 0, channels = 0;
  const idat = [];
  while (pos < buffer.length) {
    const len = buffer.readUInt32BE(pos);
    const type = buffer.toString('ascii', pos + 4, pos + 8);
    const body = buffer.subarray(pos + 8, pos + 8 + len);
    if (type === 'IHDR') {
      width = body.readUInt32BE(0); height = body.readUInt32BE(4);
      if (body[8] !== 8) throw new Error('only 8-bit PNGs');
      channels = { 2: 3, 6: 4 }[body[9]];
      if (!channels) throw new Error(`PNG colour type ${body[9]}`);
    } else if (type === 'IDAT') idat.push(body);
    else if (type === 'IEND') break;
    pos += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const data = Buffer.alloc(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? data[y * stride + x - channels] : 0;
      const b = y > 0 ? data[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? data[(y - 1) * stride + x - channels] : 0;
      let v = line[x];
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) { const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c); v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      data[y * stride + x] = v & 255;
    }
  }
  return { width, height, channels, data };
}

// Luminance statistics of an image: a blank or single-colour render has almost no variance.
export function imageStats(png) {
  const { width, height, channels, data } = png;
  let sum = 0, sum2 = 0;
  const colours = new Set();
  const n = width * height;
  for (let i = 0; i < n; ++i) {
    const r = data[i * channels], g = data[i * channels + 1], b = data[i * channels + 2];
    const l = 0.299 * r + 0.587 * g + 0.114 * b;
    sum += l; sum2 += l * l;
    if (colours.size < 5000) colours.add((r << 16) | (g << 8) | b);
  }
  const mean = sum / n;
  return { mean, variance: sum2 / n - mean * mean, colours: colours.size };
}

// Pixels that differ between two same-size images (a layer appeared, a colour changed).
export function changedPixels(a, b) {
  let changed = 0;
  const n = a.width * a.height;
  for (let i = 0; i < n; ++i)
    for (let k = 0; k < 3; ++k)
      if (Math.abs(a.data[i * a.channels + k] - b.data[i * b.channels + k]) > 24) { changed++; break; }
  return changed;
}

// The report without what legitimately differs between two runs (timings, the model's path).
export function stableReport(report) {
  const r = JSON.parse(JSON.stringify(report));
  delete r.timings_s;
  if (r.model) delete r.model.path;
  for (const s of r.sheets ?? []) delete s.time_ms;
  return r;
}

// One UI session for a test file: a server in a fresh folder (with `files` copied in from the
// project), Chromium on its page, and screenshot helpers. Call `close()` in `after`.
export async function openUi(name, files = []) {
  const dir = tempDir(name);
  const shots = path.join(dir, 'screenshots');
  fs.mkdirSync(shots);
  for (const f of files) fs.copyFileSync(path.join(root, f), path.join(dir, path.basename(f)));
  const server = await startServer(dir);
  const browser = await launch();
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
  page.on('pageerror', (e) => console.error('page error:', e.message));
  await page.goto(server.url);
  await page.waitForFunction(() => window.dualblock?.ready === true, null, { timeout: 30000 });
  const capture = async (file, target) => {
    await target.screenshot({ path: file });
    const png = decodePng(fs.readFileSync(file));
    return { file, png, stats: imageStats(png) };
  };
  return {
    dir, shots, server, browser, page,
    idle: () => page.waitForFunction(() => window.dualblock.ready && !window.dualblock.busy, null, { timeout: 120000 }),
    // The 3D view alone (the panel would dominate the statistics).
    viewShot: (shotName) => capture(path.join(shots, `${shotName}.png`), page.locator('#view')),
    close: async () => {
      await browser?.close();
      server?.stop();
      console.log(`screenshots in ${shots}`);
    },
  };
}
