// The server's API (apps/server/api.cpp): JSON commands and DBB1 binary buffers.

// DBB1: "DBB1" | u32 header length | JSON header | 4-byte-aligned typed arrays (views, no copy).
export function parseBuffer(arrayBuffer) {
  const bytes = new Uint8Array(arrayBuffer);
  const magic = String.fromCharCode(...bytes.subarray(0, 4));
  if (magic !== 'DBB1') throw new Error('not a dualblock buffer');
  const headerLength = new DataView(arrayBuffer).getUint32(4, true);
  const header = JSON.parse(new TextDecoder().decode(bytes.subarray(8, 8 + headerLength)));
  const base = 8 + headerLength;
  const arrays = {};
  const types = { f32: Float32Array, u32: Uint32Array, i32: Int32Array };
  for (const a of header.arrays) arrays[a.name] = new types[a.type](arrayBuffer, base + a.offset, a.count);
  return { meta: header.meta, arrays, bytes: arrayBuffer.byteLength };
}

export class ApiError extends Error {
  constructor(status, message, body) {
    super(message);
    this.status = status;
    this.body = body;
  }
}

async function check(response) {
  if (response.ok) return response;
  let body = null;
  try { body = await response.json(); } catch { /* not JSON */ }
  throw new ApiError(response.status, body?.error ?? `HTTP ${response.status}`, body);
}

export async function getJson(path) {
  return (await check(await fetch(path))).json();
}

export async function postJson(path, body = {}) {
  const r = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  return (await check(r)).json();
}

export async function getBuffer(path) {
  return parseBuffer(await (await check(await fetch(path))).arrayBuffer());
}

export async function postBuffer(path, body) {
  const r = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  return parseBuffer(await (await check(r)).arrayBuffer());
}

export async function getText(path) {
  return (await check(await fetch(path))).text();
}
