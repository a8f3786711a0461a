#!/usr/bin/env node
// The service keeps flying and a page opened late shows the run's past (issue 31, web/README.md "History"):
// `jetsim serve` with no --scenario (the default, open-ended hover-until-stopped.json) at 4× speed, then a page
// opened after more than a minute of simulated time. The run is still flying (health running, not finished),
// and the page's plots hold the last 30 s at once, from GET /api/runs/current/history, before any further frame
// could have filled them. Then a finite run that is over before the page opens: its plots are backfilled too.
// Prints one line per check, then "N passed, N failed".
//
//   node tests/web/history.test.mjs --jetsim build/jetsim [--root .] [--chromium /usr/bin/chromium]

import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { check, expect, finish, options, sleep, startJetsim, stopJetsim, scratchDir } from './support/harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const opts = options({ jetsim: '', root: path.resolve(here, '../..'), chromium: process.env.CHROMIUM || '/usr/bin/chromium' });

function startServer(extra) {
  const runsDir = scratchDir('jetsim-history-test-');
  return startJetsim(opts.jetsim, ['--runs-dir', runsDir, '--web-root', path.join(opts.root, 'web'), '--scenarios-dir',
    path.join(opts.root, 'scenarios'), '--no-render', ...extra]);
}

const health = async (base) => (await fetch(`${base}/api/health`)).json();

/** The page's plot ring, read back: its time span and the newest sample's time. */
const ringSpan = (page) => page.evaluate(() => {
  const r = window.jetsim.ring;
  const t = r.window(-Infinity, [])[0];
  return { n: t.length, first: t[0], last: t[t.length - 1], backfilled: window.jetsim.state.backfilled || 0 };
});

async function main() {
  const { chromium } = await import('playwright-core');
  const browser = await chromium.launch({ executablePath: opts.chromium, headless: true,
    args: ['--disable-gpu', '--disable-dev-shm-usage'] });
  try {
    const open = await startServer(['--speed', '4']);
    try {
      await check('the default scenario is open-ended and still flying after more than a minute', async () => {
        const session = await (await fetch(`${open.base}/api/session`)).json();
        expect(session.duration_s === null, `the default run has an end: duration_s ${session.duration_s}`);
        for (let i = 0; i < 600; i++) {
          const h = await health(open.base);
          if (h.sim_time_s >= 65) break;
          expect(h.running && !h.finished, `the run stopped at ${h.sim_time_s} s: ${JSON.stringify(h)}`);
          await sleep(100);
        }
        const h = await health(open.base);
        expect(h.sim_time_s >= 65, `only ${h.sim_time_s} s simulated`);
        expect(h.running && !h.finished, `not flying: ${JSON.stringify(h)}`);
        console.log(`      t = ${h.sim_time_s} s, running ${h.running}, finished ${h.finished}`);
      });

      await check('a page opened then shows the last 30 s at once', async () => {
        const page = await browser.newPage();
        await page.goto(`${open.base}/`, { waitUntil: 'load', timeout: 20000 });
        let span = null;
        for (let i = 0; i < 100; i++) {
          span = await ringSpan(page);
          if (span.backfilled > 0) break;
          await sleep(100);
        }
        const now = (await health(open.base)).sim_time_s;
        console.log(`      ring ${span.n} samples over [${span.first}, ${span.last}] s, ${span.backfilled} backfilled, now ${now} s`);
        expect(span.backfilled > 0, 'no history came');
        // live frames alone could only cover the few seconds since the page opened
        expect(span.last - span.first >= 29, `the plots cover only ${(span.last - span.first).toFixed(1)} s`);
        expect(span.first > 30, `the plots start at ${span.first} s, before the last 30 s`);
        const points = Number(await page.getAttribute('#plots [data-plot=thrust]', 'data-points'));
        expect(points >= 500, `the thrust plot draws ${points} points`);
        await page.close();
      });
    } finally {
      await stopJetsim(open);
    }

    const finite = await startServer(['--scenario', path.join(opts.root, 'scenarios', 'hover.json'), '--set',
      'duration_s=12', '--speed', 'max']);
    try {
      await check('a page opened after a run ended shows its plots', async () => {
        for (let i = 0; i < 300 && !(await health(finite.base)).finished; i++) await sleep(100);
        expect((await health(finite.base)).finished, 'the 12-s run did not finish');
        const page = await browser.newPage();
        await page.goto(`${finite.base}/`, { waitUntil: 'load', timeout: 20000 });
        let span = null;
        for (let i = 0; i < 100; i++) {
          span = await ringSpan(page);
          if (span.backfilled > 0) break;
          await sleep(100);
        }
        console.log(`      ring ${span.n} samples over [${span.first}, ${span.last}] s`);
        expect(span.backfilled > 0, 'no history came');
        expect(span.first < 0.5 && span.last > 11.5, `the plots cover [${span.first}, ${span.last}] s of a 12-s run`);
        await page.close();
      });
    } finally {
      await stopJetsim(finite);
    }
  } finally {
    await browser.close();
  }
  finish();
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
