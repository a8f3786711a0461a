#!/usr/bin/env node
// A foreign web page against a real `jetsim serve`, in headless Chromium (docs/server.md "Security"): a page
// from a second local origin (a static server on another port) and a page on a name rebound to 127.0.0.1 try
// the requests a browser lets any page send: fetch POSTs (JSON, preflighted; and a body without a type, which
// needs no preflight and which the API would take), a form POST and a WebSocket command. None may reach the
// simulation: the fault list stays empty. The same requests from the service's own page do reach it (the
// control that shows they are real). Prints one line per check, then "N passed, N failed".
//
//   node tests/web/foreign_origin.test.mjs --jetsim build/jetsim [--root .] [--chromium /usr/bin/chromium]

import { spawn } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { check, expect, finish, sleep } from './support/harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const opts = { jetsim: '', root: path.resolve(here, '../..'), chromium: process.env.CHROMIUM || '/usr/bin/chromium' };
for (let i = 2; i < process.argv.length; i++) {
  const a = process.argv[i];
  const v = process.argv[++i];
  if (a === '--jetsim') opts.jetsim = v;
  else if (a === '--root') opts.root = v;
  else if (a === '--chromium') opts.chromium = v;
  else throw new Error(`unknown option ${a}`);
}


/** An HTTP server on a free loopback port; resolves to it once listening. */
function listen(handler) {
  return new Promise((resolve) => {
    const s = http.createServer(handler);
    s.listen(0, '127.0.0.1', () => resolve(s));
  });
}

async function startJetsim(runsDir) {
  const portServer = await listen(() => {});
  const port = portServer.address().port;
  await new Promise((r) => portServer.close(r));
  const child = spawn(opts.jetsim, [
    'serve', '--port', String(port), '--scenario', path.join(opts.root, 'scenarios', 'hover.json'),
    '--set', 'duration_s=600', '--runs-dir', runsDir, '--web-root', path.join(opts.root, 'web'), '--no-render',
  ], { stdio: ['ignore', 'pipe', 'pipe'] });
  let output = '';
  child.stdout.on('data', (d) => { output += d; });
  child.stderr.on('data', (d) => { output += d; });
  const base = `http://127.0.0.1:${port}`;
  for (let i = 0; i < 300; i++) {
    if (child.exitCode !== null) throw new Error(`jetsim serve exited: ${output.slice(-1000)}`);
    try {
      if ((await fetch(`${base}/api/health`)).ok) return { child, port, base };
    } catch {
      // not up yet
    }
    await sleep(100);
  }
  child.kill('SIGKILL');
  throw new Error(`jetsim serve did not answer: ${output.slice(-1000)}`);
}

/** What a page tries: each attempt's outcome as text, collected in the page. */
function attackScript(target) {
  return `
    window.attempts = (async () => {
      const target = ${JSON.stringify(target)};
      const out = {};
      const fault = JSON.stringify({ jet: 'r_arm_jet_turbine', kind: 'stuck' });
      try {
        const r = await fetch(target + '/api/faults', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: fault });
        out.json = 'status ' + r.status;
      } catch (e) { out.json = 'refused: ' + e.message; }
      try {
        const r = await fetch(target + '/api/faults', { method: 'POST', mode: 'no-cors', body: new Blob([fault]) });
        out.untyped = 'sent (' + r.type + ')';
      } catch (e) { out.untyped = 'refused: ' + e.message; }
      out.ws = await new Promise((resolve) => {
        let ws;
        try { ws = new WebSocket(target.replace('http', 'ws') + '/ws'); } catch (e) { return resolve('refused: ' + e.message); }
        const timer = setTimeout(() => resolve('no answer'), 5000);
        ws.onopen = () => ws.send(JSON.stringify({ type: 'command', command: 'faults', request_id: 1, jet: 2, kind: 'stuck' }));
        ws.onmessage = (m) => { const j = JSON.parse(m.data); if (j.type === 'ack' || j.type === 'error') { clearTimeout(timer); resolve(j.type + ' ' + (j.status || '')); ws.close(); } };
        ws.onerror = () => { clearTimeout(timer); resolve('refused'); };
      });
      return out;
    })();`;
}

async function main() {
  const { chromium } = await import('playwright-core');
  const runsDir = fs.mkdtempSync(path.join(os.tmpdir(), 'jetsim-origin-test-'));
  const jetsim = await startJetsim(runsDir);
  const faults = async () => (await (await fetch(`${jetsim.base}/api/faults`)).json()).faults.length;
  // the second origin: a page that attacks the service, and a form that posts to it
  const attacker = await listen((req, res) => {
    res.setHeader('Content-Type', 'text/html');
    if (req.url.startsWith('/form')) {
      res.end(`<form id="f" method="POST" enctype="text/plain" action="${jetsim.base}/api/faults">
        <input name='{"jet": 0, "kind": "shutdown", "x": "' value='"}'></form>`);
    } else {
      res.end(`<!doctype html><title>elsewhere</title><script>${attackScript(jetsim.base)}</script>`);
    }
  });
  const attackerBase = `http://127.0.0.1:${attacker.address().port}`;
  const browser = await chromium.launch({
    executablePath: opts.chromium,
    headless: true,
    args: ['--disable-gpu', '--disable-dev-shm-usage', '--host-resolver-rules=MAP rebound.example 127.0.0.1'],
  });
  try {
    const page = await browser.newPage();

    await check('a page of another origin: JSON fetch, untyped fetch and WebSocket command are all refused', async () => {
      await page.goto(attackerBase + '/');
      const out = await page.evaluate(() => window.attempts);
      console.log(`      ${JSON.stringify(out)}`);
      expect(out.json.startsWith('refused'), `the JSON POST was answered: ${out.json}`);
      expect(out.ws === 'refused', `the WebSocket was not refused: ${out.ws}`);
      await sleep(300);
      expect((await faults()) === 0, `${await faults()} faults reached the simulation`);
    });

    await check('a form POST from another origin does not reach the simulation', async () => {
      await page.goto(attackerBase + '/form');
      const response = page.waitForNavigation();
      await page.evaluate(() => document.getElementById('f').submit());
      const r = await response;
      expect(r && r.status() === 403, `the form was answered ${r ? r.status() : 'nothing'}`);
      expect((await faults()) === 0, 'the form POST injected a fault');
    });

    await check('a page on a name rebound to 127.0.0.1 is refused, and so are its same-origin requests', async () => {
      const r = await page.goto(`http://rebound.example:${jetsim.port}/`);
      expect(r.status() === 403, `the page was served with ${r.status()}`);
      expect((await r.text()).includes('host_not_allowed'), 'not refused for its Host');
      const status = await page.evaluate(async () => (await fetch('/api/faults', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ jet: 1, kind: 'shutdown' }) })).status);
      expect(status === 403, `its same-origin POST got ${status}`);
      expect((await faults()) === 0, 'the rebound page injected a fault');
    });

    await check('the same requests from the service\'s own page reach it (the control)', async () => {
      await page.goto(jetsim.base + '/');
      await page.addScriptTag({ content: attackScript(jetsim.base) });
      const out = await page.evaluate(() => window.attempts);
      console.log(`      ${JSON.stringify(out)}`);
      expect(out.json === 'status 201', `JSON POST: ${out.json}`);
      expect(out.ws === 'ack 201', `WebSocket command: ${out.ws}`);
      for (let i = 0; i < 50 && (await faults()) < 3; i++) await sleep(100);  // recorded by the simulation thread
      await sleep(300);
      expect((await faults()) === 3, `${await faults()} faults, expected 3 (JSON, untyped, WebSocket)`);
    });
  } finally {
    await browser.close();
    attacker.close();
    jetsim.child.kill('SIGINT');
    await new Promise((r) => jetsim.child.on('exit', r));
    fs.rmSync(runsDir, { recursive: true, force: true });
  }
  finish();
}

main().catch((e) => {
  console.log(`FAIL  ${e && e.stack ? e.stack : e}`);
  console.log(`0 passed, 1 failed`);
  process.exit(1);
});
