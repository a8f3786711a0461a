#!/usr/bin/env node
// run.mcap of a paper run, read by @mcap/core (docs/mcap.md "Recordings"): `jetsim run
// scenarios/paper-right-arm-fault.json` writes it beside log.csv; McapIndexedReader opens it through its summary.
// Every channel has its schema, /telemetry has one message per log.csv row with the row's time, every channel's
// timestamps increase, /tf and /scene validate against @foxglove/schemas, /events holds the scenario's fault and
// the detector's declarations, and --no-mcap writes none. Prints one line per check, then "N passed, N failed".
//
//   node tests/web/mcap_run.test.mjs --jetsim build/jetsim [--root .]

import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { McapIndexedReader } from '@mcap/core';

import { check, expect, FileReadable, finish, options, sleep, startJetsim, stopJetsim, validate, scratchDir } from './support/harness.mjs';

const require = createRequire(import.meta.url);
const schemas = require('@foxglove/schemas/jsonschema');

const here = path.dirname(fileURLToPath(import.meta.url));
const opts = options({ jetsim: '', root: path.resolve(here, '../..') });

const out = scratchDir('jetsim-mcap-run-');
const scenario = path.join(opts.root, 'scenarios', 'paper-right-arm-fault.json');
execFileSync(opts.jetsim, ['run', scenario, '--out', out], { stdio: ['ignore', 'ignore', 'inherit'] });

const logRows = fs.readFileSync(path.join(out, 'log.csv'), 'utf8').trim().split('\n').slice(1)
  .map((line) => Number(line.slice(0, line.indexOf(','))));
const file = path.join(out, 'run.mcap');
const handle = await fs.promises.open(file, 'r');
const size = (await handle.stat()).size;
let reader = null;
const byTopic = new Map();

await check('McapIndexedReader opens run.mcap and every channel has its schema', async () => {
  reader = await McapIndexedReader.Initialize({ readable: new FileReadable(handle, size) });
  const topics = [...reader.channelsById.values()].map((c) => c.topic).sort();
  expect(JSON.stringify(topics) === JSON.stringify(['/events', '/scene', '/telemetry', '/tf']), `channels ${topics}`);
  for (const c of reader.channelsById.values()) {
    const s = reader.schemasById.get(c.schemaId);
    expect(c.schemaId !== 0 && s, `${c.topic} has no schema`);
    expect(c.messageEncoding === 'json' && s.encoding === 'jsonschema', `${c.topic}: ${c.messageEncoding}/${s.encoding}`);
    const schema = JSON.parse(new TextDecoder().decode(s.data));
    expect(schema.type === 'object' && !JSON.stringify(schema).includes('$ref'), `${c.topic}: not a self-contained object schema`);
    byTopic.set(c.id, { topic: c.topic, messages: [] });
  }
  console.log(`      ${(size / 1e6).toFixed(1)} MB, ${reader.chunkIndexes.length} chunks, ${reader.statistics.messageCount} messages`);
});

await check('the messages decode, and each channel\'s timestamps increase', async () => {
  for await (const m of reader.readMessages()) {
    const entry = byTopic.get(m.channelId);
    entry.messages.push({ t: m.logTime, body: JSON.parse(new TextDecoder().decode(m.data)) });
  }
  for (const { topic, messages } of byTopic.values()) {
    expect(messages.length > 0, `${topic}: no messages`);
    for (let i = 1; i < messages.length; i++)
      expect(messages[i].t >= messages[i - 1].t && (topic === '/events' || messages[i].t > messages[i - 1].t),
        `${topic}: time goes back at message ${i}`);
  }
  const counts = Object.fromEntries([...byTopic.values()].map((e) => [e.topic, e.messages.length]));
  console.log(`      ${JSON.stringify(counts)}`);
});

const topic = (name) => [...byTopic.values()].find((e) => e.topic === name).messages;

await check('/telemetry has one message per log.csv row, at the row\'s time', async () => {
  const tel = topic('/telemetry');
  expect(tel.length === logRows.length, `${tel.length} messages for ${logRows.length} log rows`);
  for (let i = 0; i < tel.length; i++) {
    const t = Number(tel[i].t) / 1e9;
    expect(Math.abs(t - logRows[i]) < 1e-6, `message ${i} at ${t} s, row at ${logRows[i]} s`);
    expect(Math.abs(tel[i].body.t_s - logRows[i]) < 1e-6, `message ${i} says t_s ${tel[i].body.t_s}`);
  }
  const schema = JSON.parse(new TextDecoder().decode(reader.schemasById.get(
    [...reader.channelsById.values()].find((c) => c.topic === '/telemetry').schemaId).data));
  const errors = validate(tel[tel.length - 1].body, schema);
  expect(errors.length === 0, `the last message does not match its own schema: ${errors.slice(0, 3)}`);
});

await check('/tf and /scene validate against @foxglove/schemas', async () => {
  for (const [name, schema] of [['/tf', schemas.FrameTransforms], ['/scene', schemas.SceneUpdate]]) {
    const messages = topic(name);
    for (const i of [0, Math.floor(messages.length / 2), messages.length - 1]) {
      const errors = validate(messages[i].body, schema);
      expect(errors.length === 0, `${name} message ${i}: ${errors.slice(0, 3)}`);
    }
  }
  expect(topic('/tf')[0].body.transforms.length >= 20, 'too few transforms');
});

await check('/events holds the scenario\'s fault and the detector\'s declarations', async () => {
  const events = topic('/events').map((e) => e.body);
  const fault = events.find((e) => e.kind === 'fault_injected');
  expect(fault && fault.jet === 1 && fault.fault === 'shutdown' && Math.abs(fault.t_s - 15) < 0.011,
    `no right-arm shutdown at 15 s: ${JSON.stringify(fault)}`);
  const declared = events.filter((e) => e.kind === 'detector_status' && e.jet === 1).map((e) => e.status);
  expect(declared.includes(1) && declared.includes(2), `the right arm's statuses: ${declared}`);
});

await handle.close();

await check('--no-mcap writes no run.mcap', async () => {
  const none = scratchDir('jetsim-mcap-none-');
  const hover = path.join(opts.root, 'scenarios', 'hover.json');
  execFileSync(opts.jetsim, ['run', hover, '--out', none, '--no-mcap', '--set', 'duration_s=1'], { stdio: 'ignore' });
  expect(fs.existsSync(path.join(none, 'log.csv')) && !fs.existsSync(path.join(none, 'run.mcap')), 'run.mcap written');
});

await check('a service run records run.mcap too, with the service\'s events', async () => {
  const runs = scratchDir('jetsim-mcap-serve-');
  const server = await startJetsim(opts.jetsim, ['--scenario', path.join(opts.root, 'scenarios', 'hover.json'),
    '--set', 'duration_s=3', '--speed', 'max', '--runs-dir', runs, '--no-render']);
  try {
    for (let i = 0; i < 300 && !(await (await fetch(`${server.base}/api/health`)).json()).finished; i++) await sleep(100);
  } finally {
    await stopJetsim(server);
  }
  const [dir] = fs.readdirSync(runs);
  const rows = fs.readFileSync(path.join(runs, dir, 'log.csv'), 'utf8').trim().split('\n').length - 1;
  const h = await fs.promises.open(path.join(runs, dir, 'run.mcap'), 'r');
  try {
    const r = await McapIndexedReader.Initialize({ readable: new FileReadable(h, (await h.stat()).size) });
    const ids = Object.fromEntries([...r.channelsById.values()].map((c) => [c.topic, c.id]));
    let telemetry = 0;
    const kinds = [];
    for await (const m of r.readMessages()) {
      if (m.channelId === ids['/telemetry']) ++telemetry;
      if (m.channelId === ids['/events']) kinds.push(JSON.parse(new TextDecoder().decode(m.data)).kind);
    }
    expect(telemetry === rows, `${telemetry} /telemetry messages for ${rows} log rows`);
    expect(kinds.includes('run_finished'), `events: ${kinds}`);
    console.log(`      ${rows} rows, events ${[...new Set(kinds)]}`);
  } finally {
    await h.close();
  }
});

finish();
