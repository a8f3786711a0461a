#!/usr/bin/env node
// The run browser (web/README.md "Run browser", docs/server.md "Run browser") against a real `jetsim serve` with
// rendering: a paper run with a fault finishes, a reset starts another, and the first is then an earlier run.
// GET /api/runs lists both, its files and a recorded frame are served and bad names refused; in headless Chromium
// the runs list replays it without a page reload: plots of its own data, its recorded fault in the events, the 3D
// view's frames at the replay clock, the speed setting, and back to live. Prints one line per check, then
// "N passed, N failed".
//
//   node tests/web/runs.test.mjs --jetsim build/jetsim [--root .] [--chromium /usr/bin/chromium]

import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { check, expect, finish, options, sleep, startJetsim, stopJetsim, scratchDir } from './support/harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const opts = options({ jetsim: '', root: path.resolve(here, '../..'), chromium: process.env.CHROMIUM || '/usr/bin/chromium' });

const getJson = async (url) => (await fetch(url)).json();

async function main() {
  const runsDir = scratchDir('jetsim-runs-test-');
  const server = await startJetsim(opts.jetsim, ['--scenario', path.join(opts.root, 'scenarios', 'paper-right-arm-fault.json'),
    '--set', 'duration_s=20', '--set', 'faults[0].t_s=8', '--speed', 'max', '--runs-dir', runsDir,
    '--web-root', path.join(opts.root, 'web')]);
  const { chromium } = await import('playwright-core');
  const browser = await chromium.launch({ executablePath: opts.chromium, headless: true,
    args: ['--disable-gpu', '--disable-dev-shm-usage'] });
  let earlier = '';
  try {
    await check('a finished run, then a reset: GET /api/runs lists both, newest first', async () => {
      for (let i = 0; i < 600 && !(await getJson(`${server.base}/api/health`)).finished; i++) await sleep(100);
      const reset = await fetch(`${server.base}/api/sim`, { method: 'POST', headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ action: 'reset' }) });
      expect(reset.ok, `reset: ${reset.status}`);
      const { runs } = await getJson(`${server.base}/api/runs`);
      console.log(`      ${runs.map((r) => `${r.name} ${r.scenario} ${r.sim_duration_s} s current ${r.current}`).join('; ')}`);
      expect(runs.length === 2, `${runs.length} runs`);
      expect(runs[0].current && !runs[1].current, 'the live run is not first');
      const old = runs[1];
      expect(old.scenario === 'paper-right-arm-fault' && old.survived === true && old.faults === 1,
        `the earlier run: ${JSON.stringify(old)}`);
      expect(Math.abs(old.sim_duration_s - 20) < 1e-6 && old.log_bytes > 0, `its duration ${old.sim_duration_s}`);
      earlier = old.name;
    });

    await check('its files and a recorded frame are served; bad names and times are refused', async () => {
      const base = `${server.base}/api/runs/${earlier}`;
      const log = await fetch(`${base}/log.csv`);
      expect(log.ok && (await log.text()).startsWith('t_s,thrust_N_1'), 'log.csv');
      expect((await getJson(`${base}/summary.json`)).scenario === 'paper-right-arm-fault', 'summary.json');
      const frame = await fetch(`${base}/frame.jpg?t=10&camera=front&width=320&height=240`);
      expect(frame.ok && frame.headers.get('content-type') === 'image/jpeg', `frame: ${frame.status}`);
      const bytes = new Uint8Array(await frame.arrayBuffer());
      expect(bytes[0] === 0xff && bytes[1] === 0xd8, 'not a JPEG');
      for (const [url, status] of [[`${server.base}/api/runs/nosuchrun/log.csv`, 404],
        [`${server.base}/api/runs/a%2Fb/log.csv`, 400], [`${base}/nothing`, 404], [`${base}/frame.jpg?t=abc`, 400]]) {
        const r = await fetch(url);
        expect(r.status === status, `${url}: ${r.status}, expected ${status}`);
        const body = await r.json();
        expect(body.error && body.error.code, `${url}: no error body`);
      }
      const post = await fetch(`${base}/log.csv`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: '{}' });
      expect(post.status === 405, `POST: ${post.status}`);
    });

    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    await page.goto(`${server.base}/`, { waitUntil: 'load', timeout: 20000 });
    const loaded = await page.evaluate(() => window.jetsim.state.jets.length);
    for (let i = 0; i < 100 && !(await page.evaluate(() => window.jetsim.state.jets.length)); i++) await sleep(100);
    console.log(`      page loaded (${loaded || 'waiting for'} jets)`);

    await check('the runs list replays the earlier run without a reload', async () => {
      await page.click('#runs-box summary');
      await page.waitForSelector(`#runs-list li[data-run="${earlier}"] button`, { timeout: 10000 });
      const marker = await page.evaluate(() => { window.__sameDocument = true; return true; });
      expect(marker, 'no marker');
      await page.click(`#runs-list li[data-run="${earlier}"] button`);
      await page.waitForSelector('#replay-bar:not([hidden])', { timeout: 10000 });
      await page.selectOption('#replay-speed', '5');
      expect(await page.evaluate(() => window.__sameDocument === true), 'the page was reloaded');
      expect((await page.textContent('#replay-name')) === earlier, 'the bar names another run');
    });

    await check('the replay plays at the chosen speed, plots its own data and shows its recorded fault', async () => {
      const t0 = await page.evaluate(() => window.jetsim.state.replay.t);
      await sleep(2000);
      const t1 = await page.evaluate(() => window.jetsim.state.replay.t);
      console.log(`      replay clock ${t0.toFixed(2)} → ${t1.toFixed(2)} s in 2 s of wall time at 5×`);
      expect(t1 - t0 > 6 && t1 - t0 < 11, `the clock moved ${(t1 - t0).toFixed(2)} s`);
      const span = await page.evaluate(() => {
        const t = window.jetsim.replayRing.window(-Infinity, [0])[0];
        return { n: t.length, last: t[t.length - 1] };
      });
      expect(span.n > 100 && Math.abs(span.last - t1) < 0.5, `replay plots: ${JSON.stringify(span)}`);
      const events = await page.textContent('#events-list');
      expect(/shutdown on jet 1 \(recorded\)/.test(events), `events: ${events.slice(0, 200)}`);
    });

    await check('the 3D view shows the run\'s recorded frames at the replay clock', async () => {
      let shown = '';
      for (let i = 0; i < 100; i++) {
        shown = await page.evaluate(() => window.jetsim.view.bitmapSimTime);
        if (shown) break;
        await sleep(100);
      }
      expect(shown !== '' && Number.isFinite(Number(shown)), `the view shows "${shown}"`);
      await page.click('#replay-play');  // pause, then seek: the view follows the clock
      await page.evaluate(() => window.jetsim.state.replay.seek(3));
      await page.evaluate(() => window.jetsim.view.poke());
      for (let i = 0; i < 50 && (await page.evaluate(() => window.jetsim.view.bitmapSimTime)) !== '3.000'; i++) await sleep(100);
      expect((await page.evaluate(() => window.jetsim.view.bitmapSimTime)) === '3.000', 'the view did not follow a seek to 3 s');
    });

    await check('back to live', async () => {
      await page.click('#replay-exit');
      expect(await page.isHidden('#replay-bar'), 'the replay bar stays');
      expect(await page.evaluate(() => window.jetsim.state.replay === null), 'still replaying');
      const before = await page.evaluate(() => window.jetsim.state.lastSeq);
      for (let i = 0; i < 50 && (await page.evaluate(() => window.jetsim.state.lastSeq)) === before; i++) await sleep(100);
      const after = await page.evaluate(() => window.jetsim.state.lastSeq);
      const h = await getJson(`${server.base}/api/health`);
      expect(after !== before || h.finished, 'no live telemetry after the replay');
    });
    await page.close();
  } finally {
    await browser.close();
    await stopJetsim(server);
  }
  finish();
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
