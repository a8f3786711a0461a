// What the node tests of tests/web share: named checks with a summary line, a free loopback port, a real
// `jetsim serve` child, the file reader that @mcap/core's indexed reader wants, and a JSON-schema validator for
// the subset @foxglove/schemas uses.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import net from 'node:net';

/** The tests' command line (--jetsim, --root, --chromium, --sample …) over `defaults`; an unknown option throws. */
export function options(defaults) {
  const opts = { ...defaults };
  for (let i = 2; i < process.argv.length; i++) {
    const key = process.argv[i].replace(/^--/, '');
    if (!(key in opts) || !process.argv[i].startsWith('--')) throw new Error(`unknown option ${process.argv[i]}`);
    opts[key] = process.argv[++i];
  }
  return opts;
}

const results = [];

/** Runs one named check; prints "ok" or "FAIL" with the reason and remembers the outcome. */
export async function check(name, fn) {
  try {
    await fn();
    results.push(true);
    console.log(`ok    ${name}`);
  } catch (e) {
    results.push(false);
    console.log(`FAIL  ${name}: ${e && e.message ? e.message : e}`);
  }
}

export function expect(condition, message) {
  if (!condition) throw new Error(message);
}

/** Prints "N passed, N failed" and exits with 1 when a check failed (or none ran). */
const scratchDirs = [];

/// A fresh directory under the system's temporary directory, removed by finish() (kept with KEEP_SCRATCH=1).
export function scratchDir(prefix) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), prefix));
  scratchDirs.push(dir);
  return dir;
}

export function finish() {
  if (!process.env.KEEP_SCRATCH) for (const dir of scratchDirs) fs.rmSync(dir, { recursive: true, force: true });
  const failed = results.filter((r) => !r).length;
  console.log(`${results.length - failed} passed, ${failed} failed`);
  process.exit(failed || results.length === 0 ? 1 : 0);
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export function freePort() {
  return new Promise((resolve) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

/** `jetsim serve` on a free loopback port with `args`; resolves once /api/health answers. */
export async function startJetsim(jetsim, args) {
  const port = await freePort();
  const child = spawn(jetsim, ['serve', '--port', String(port), ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  let output = '';
  child.stdout.on('data', (d) => { output += d; });
  child.stderr.on('data', (d) => { output += d; });
  const base = `http://127.0.0.1:${port}`;
  for (let i = 0; i < 300; i++) {
    if (child.exitCode !== null) throw new Error(`jetsim serve exited: ${output.slice(-1000)}`);
    try {
      if ((await fetch(`${base}/api/health`)).ok) return { child, port, base, output: () => output };
    } catch {
      // not up yet
    }
    await sleep(100);
  }
  child.kill('SIGKILL');
  throw new Error(`jetsim serve did not answer: ${output.slice(-1000)}`);
}

/** Stops a server of startJetsim with SIGTERM and waits for it. */
export async function stopJetsim(server) {
  if (server.child.exitCode !== null) return;
  server.child.kill('SIGTERM');
  await new Promise((r) => server.child.once('exit', r));
}

/** The IReadable McapIndexedReader wants, over a file handle; counts the bytes it reads. */
export class FileReadable {
  constructor(handle, size) {
    this.handle = handle;
    this.fileSize = size;
    this.bytesRead = 0;
  }
  async size() {
    return BigInt(this.fileSize);
  }
  async read(offset, length) {
    if (offset + length > BigInt(this.fileSize)) throw new Error(`read past the end: ${offset} + ${length}`);
    const buffer = new Uint8Array(Number(length));
    const { bytesRead } = await this.handle.read(buffer, 0, buffer.length, Number(offset));
    if (bytesRead !== buffer.length) throw new Error(`short read at ${offset}`);
    this.bytesRead += bytesRead;
    return buffer;
  }
}

/** A small JSON-schema validator for what @foxglove/schemas uses: type, properties, required, items,
 *  minimum, maximum, minItems, maxItems, enum, const, oneOf. Returns a list of "path: problem". */
export function validate(value, schema, at = '$', errors = []) {
  const typeOk = (t) => {
    if (t === 'object') return value !== null && typeof value === 'object' && !Array.isArray(value);
    if (t === 'array') return Array.isArray(value);
    if (t === 'string') return typeof value === 'string';
    if (t === 'number') return typeof value === 'number' && Number.isFinite(value);
    if (t === 'integer') return Number.isInteger(value);
    if (t === 'boolean') return typeof value === 'boolean';
    if (t === 'null') return value === null;
    return false;
  };
  if (schema.type !== undefined) {
    const types = Array.isArray(schema.type) ? schema.type : [schema.type];
    if (!types.some(typeOk)) {
      errors.push(`${at}: expected ${types.join('|')}, got ${JSON.stringify(value)}`);
      return errors;
    }
  }
  if ('const' in schema && value !== schema.const) errors.push(`${at}: expected ${schema.const}`);
  if (schema.enum && !schema.enum.includes(value)) errors.push(`${at}: not one of ${schema.enum}`);
  if (schema.oneOf) {
    const matching = schema.oneOf.filter((s) => validate(value, s, at, []).length === 0).length;
    if (matching !== 1) errors.push(`${at}: matches ${matching} of oneOf`);
  }
  if (typeof value === 'number') {
    if (schema.minimum !== undefined && value < schema.minimum) errors.push(`${at}: below ${schema.minimum}`);
    if (schema.maximum !== undefined && value > schema.maximum) errors.push(`${at}: above ${schema.maximum}`);
  }
  if (Array.isArray(value)) {
    if (schema.minItems !== undefined && value.length < schema.minItems) errors.push(`${at}: too few items`);
    if (schema.maxItems !== undefined && value.length > schema.maxItems) errors.push(`${at}: too many items`);
    if (schema.items) value.forEach((v, i) => validate(v, schema.items, `${at}[${i}]`, errors));
  } else if (value !== null && typeof value === 'object') {
    for (const key of schema.required || []) if (!(key in value)) errors.push(`${at}: missing ${key}`);
    for (const [key, sub] of Object.entries(schema.properties || {}))
      if (key in value) validate(value[key], sub, `${at}.${key}`, errors);
  }
  return errors;
}
