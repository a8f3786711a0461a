#!/usr/bin/env node
// The Foxglove WebSocket at /foxglove (docs/server.md "Foxglove WebSocket") with the real client,
// @foxglove/ws-protocol's FoxgloveClient over the `ws` package, against a real `jetsim serve` running a
// scenario with a fault: both subprotocols, serverInfo and the channels, the /telemetry rate, /tf and /scene
// checked against @foxglove/schemas' JSON schemas, the fault service changing a jet's detector status, and a
// foreign Origin refused before the upgrade. Prints one line per check, then "N passed, N failed".
//
//   node tests/web/foxglove.test.mjs --jetsim build/jetsim [--root .]

import fs from 'node:fs';
import { createRequire } from 'node:module';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { check, expect, finish, options, sleep, startJetsim, validate } from './support/harness.mjs';

const require = createRequire(import.meta.url);
const { FoxgloveClient } = require('@foxglove/ws-protocol');
const WebSocket = require('ws');
const schemas = require('@foxglove/schemas/jsonschema');

const here = path.dirname(fileURLToPath(import.meta.url));
const opts = options({ jetsim: '', root: path.resolve(here, '../..') });

const SUBPROTOCOLS = ['foxglove.websocket.v1', 'foxglove.sdk.v1'];

function startFoxgloveJetsim(runsDir) {
  // a scenario with a fault of its own (the right arm's shutdown at 15 s); the test injects another before it
  return startJetsim(opts.jetsim, ['--scenario', path.join(opts.root, 'scenarios', 'paper-right-arm-fault.json'),
    '--set', 'duration_s=600', '--runs-dir', runsDir, '--no-render']);
}

/** A FoxgloveClient on `ws` with one subprotocol; resolves once serverInfo, channels and services are in. */
function connect(port, subprotocol) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/foxglove`, [subprotocol]);
    const client = new FoxgloveClient({ ws });
    const got = { ws, client, info: null, channels: [], services: [], statuses: [], failures: [] };
    const timer = setTimeout(() => reject(new Error('no serverInfo/advertise/advertiseServices within 10 s')), 10000);
    const done = () => {
      if (got.info && got.channels.length && got.services.length) {
        clearTimeout(timer);
        resolve(got);
      }
    };
    client.on('error', (e) => reject(e));
    client.on('serverInfo', (m) => { got.info = m; done(); });
    client.on('advertise', (c) => { got.channels.push(...c); done(); });
    client.on('advertiseServices', (s) => { got.services.push(...s); done(); });
    client.on('status', (s) => got.statuses.push(s));
    client.on('serviceCallFailure', (f) => got.failures.push(f));
  });
}

const decoder = new TextDecoder();
const decode = (event) => JSON.parse(decoder.decode(event.data));

/** Messages of one channel for `ms` milliseconds. */
function collect(c, topic, ms) {
  const channel = c.channels.find((ch) => ch.topic === topic);
  expect(channel, `no channel ${topic}`);
  const sub = c.client.subscribe(channel.id);
  const out = [];
  const listener = (event) => {
    if (event.subscriptionId === sub) out.push({ timestamp: event.timestamp, body: decode(event) });
  };
  c.client.on('message', listener);
  return new Promise((resolve) => setTimeout(() => {
    c.client.off('message', listener);
    c.client.unsubscribe(sub);
    resolve(out);
  }, ms));
}

function callService(c, name, request) {
  const service = c.services.find((s) => s.name === name);
  expect(service, `no service ${name}`);
  const callId = Math.floor(Math.random() * 1e9);
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no answer to ${name} within 5 s`)), 5000);
    const onResponse = (r) => {
      if (r.callId !== callId) return;
      clearTimeout(timer);
      resolve({ ok: true, body: JSON.parse(decoder.decode(r.data)) });
    };
    const onFailure = (f) => {
      if (f.callId !== callId) return;
      clearTimeout(timer);
      resolve({ ok: false, message: f.message });
    };
    c.client.on('serviceCallResponse', onResponse);
    c.client.on('serviceCallFailure', onFailure);
    c.client.sendServiceCallRequest({
      serviceId: service.id, callId, encoding: 'json', data: new TextEncoder().encode(JSON.stringify(request)),
    });
  });
}

async function main() {
  const runsDir = fs.mkdtempSync(path.join(os.tmpdir(), 'jetsim-foxglove-test-'));
  const jetsim = await startFoxgloveJetsim(runsDir);
  const clients = [];
  try {
    for (const sub of SUBPROTOCOLS) {
      await check(`subprotocol ${sub}: echoed, serverInfo, four json channels with jsonschema, services`, async () => {
        const c = await connect(jetsim.port, sub);
        clients.push(c);
        expect(c.ws.protocol === sub, `the server chose '${c.ws.protocol}'`);
        expect(c.info.capabilities.includes('services'), `capabilities ${c.info.capabilities}`);
        expect(JSON.stringify(c.info.supportedEncodings) === '["json"]', `supportedEncodings ${c.info.supportedEncodings}`);
        const topics = c.channels.map((ch) => ch.topic).sort();
        expect(JSON.stringify(topics) === '["/events","/scene","/telemetry","/tf"]', `topics ${topics}`);
        for (const ch of c.channels) {
          expect(ch.encoding === 'json' && ch.schemaEncoding === 'jsonschema', `${ch.topic}: ${ch.encoding}/${ch.schemaEncoding}`);
          const schema = JSON.parse(ch.schema);
          expect(schema.type === 'object', `${ch.topic}: schema type ${schema.type}`);
          expect(!ch.schema.includes('$ref'), `${ch.topic}: the schema has a $ref`);
        }
        expect(c.channels.find((ch) => ch.topic === '/tf').schemaName === 'foxglove.FrameTransforms', 'the /tf schema name');
        expect(c.channels.find((ch) => ch.topic === '/scene').schemaName === 'foxglove.SceneUpdate', 'the /scene schema name');
        expect(c.services.some((s) => s.name === '/fault') && c.services.some((s) => s.name === '/trajectory'),
          `services ${c.services.map((s) => s.name)}`);
      });
    }
    const c = clients[0];
    expect(c, 'no client connected');

    let rate = 0;
    await check('/telemetry: at least 25 decoded messages per second over 3 s, with the frame\'s fields', async () => {
      const messages = await collect(c, '/telemetry', 3000);
      rate = messages.length / 3;
      console.log(`      /telemetry: ${messages.length} messages in 3.0 s = ${rate.toFixed(1)} per second`);
      expect(rate >= 25, `only ${rate.toFixed(1)} messages per second`);
      const m = messages[messages.length - 1].body;
      expect(m.jets.length === 4, `${m.jets.length} jets`);
      for (const key of ['thrust_N', 'rpm_meas', 'rpm_ref', 'status', 'capacity'])
        expect(key in m.jets[0], `jets[0] has no ${key}`);
      for (const key of ['momentum_error', 'errors', 'com_m', 'com_ref_m', 'rpy_deg', 'rpy_ref_deg', 't_s'])
        expect(key in m, `no ${key}`);
      const schema = JSON.parse(c.channels.find((ch) => ch.topic === '/telemetry').schema);
      const errors = validate(m, schema);
      expect(errors.length === 0, `not valid against its advertised schema: ${errors.slice(0, 3)}`);
      // the timestamp is simulation time in nanoseconds
      const last = messages[messages.length - 1];
      expect(Math.abs(Number(last.timestamp) / 1e9 - m.t_s) < 1e-6, `timestamp ${last.timestamp} vs t_s ${m.t_s}`);
      expect(messages.every((x, i) => i === 0 || x.timestamp > messages[i - 1].timestamp), 'timestamps do not increase');
    });

    await check('/tf: foxglove.FrameTransforms along the URDF tree to every link, valid against @foxglove/schemas', async () => {
      const messages = await collect(c, '/tf', 600);
      expect(messages.length > 0, 'no /tf message');
      const m = messages[messages.length - 1].body;
      const errors = validate(m, schemas.FrameTransforms);
      expect(errors.length === 0, `invalid: ${errors.slice(0, 3)}`);
      const urdf = await (await fetch(`${jetsim.base}/api/robot.urdf`)).text();
      const links = [...urdf.matchAll(/<link\s+name="([^"]+)"/g)].map((x) => x[1]);
      const children = new Set(m.transforms.map((t) => t.child_frame_id));
      expect(links.length > 0 && links.every((l) => children.has(l)), `links without a transform: ${links.filter((l) => !children.has(l))}`);
      // the URDF's own tree, so a 3D panel's URDF layer and /tf agree on every frame's parent
      const urdfParent = new Map([...urdf.matchAll(/<joint[\s\S]*?<\/joint>/g)].map((j) => [
        /<child\s+link="([^"]+)"/.exec(j[0])[1], /<parent\s+link="([^"]+)"/.exec(j[0])[1]]));
      const fromWorld = m.transforms.filter((t) => t.parent_frame_id === 'world');
      expect(fromWorld.length === 1 && !urdfParent.has(fromWorld[0].child_frame_id), `world → ${fromWorld.map((t) => t.child_frame_id)}, not the URDF root alone`);
      const wrong = m.transforms.filter((t) => t.parent_frame_id !== 'world' && urdfParent.get(t.child_frame_id) !== t.parent_frame_id);
      expect(wrong.length === 0, `parents unlike the URDF's: ${wrong.slice(0, 3).map((t) => `${t.parent_frame_id} → ${t.child_frame_id}`)}`);
      const q = m.transforms[0].rotation;
      expect(Math.abs(Math.hypot(q.x, q.y, q.z, q.w) - 1) < 1e-9, 'a rotation is not a unit quaternion');
      console.log(`      ${m.transforms.length} transforms for ${links.length} URDF links`);
    });

    await check('/scene: foxglove.SceneUpdate of the bodies and four plumes, valid against @foxglove/schemas', async () => {
      const messages = await collect(c, '/scene', 600);
      expect(messages.length > 0, 'no /scene message');
      const m = messages[messages.length - 1].body;
      const errors = validate(m, schemas.SceneUpdate);
      expect(errors.length === 0, `invalid: ${errors.slice(0, 3)}`);
      const primitives = m.entities.reduce((n, e) => n + e.cubes.length + e.cylinders.length + e.spheres.length, 0);
      const arrows = m.entities.reduce((n, e) => n + e.arrows.length, 0);
      expect(primitives > 0, 'no body primitives');
      expect(arrows === 4, `${arrows} plume arrows`);
    });

    await check('bad messages get an error status naming the problem, and the connection stays up', async () => {
      c.statuses.length = 0;
      c.ws.send('{"op": "subscribe", "subscriptions": [{"id": 900, "channelId": 77}]}');
      c.ws.send('{not json');
      for (let i = 0; i < 50 && c.statuses.length < 2; i++) await sleep(50);
      expect(c.statuses.length >= 2, `${c.statuses.length} status messages`);
      expect(c.statuses.every((s) => s.level === 2), 'not level error');
      expect(c.statuses[0].message.includes('unknown channel id 77'), c.statuses[0].message);
      expect(c.statuses[1].message.includes('malformed_json'), c.statuses[1].message);
      const unknown = await callServiceRaw(c, 4242);
      expect(unknown.includes('unknown service id 4242'), unknown);
    });

    await check('the trajectory service takes a maneuver as POST /api/trajectory does', async () => {
      const maneuver = await callService(c, '/trajectory', { maneuver: 'hover', duration_s: 1 });
      expect(maneuver.ok && maneuver.body.status === 202, `trajectory answer ${JSON.stringify(maneuver)}`);
      const bad = await callService(c, '/trajectory', { maneuver: 'somersault', duration_s: 1 });
      expect(!bad.ok && bad.message.includes('unknown_maneuver'), `an unknown maneuver: ${JSON.stringify(bad)}`);
    });

    await check('the fault service (kind and jet as POST /api/faults) changes that jet\'s detector status in /telemetry', async () => {
      const before = await collect(c, '/telemetry', 300);
      const jet = before[before.length - 1].body.jets[0];
      expect(jet.status === 0, `jet 0 is already ${jet.status}`);
      const bad = await callService(c, '/fault', { jet: 'no_such_jet', kind: 'shutdown' });
      expect(!bad.ok && bad.message.includes('unknown_jet'), `an unknown jet: ${JSON.stringify(bad)}`);
      const answer = await callService(c, '/fault', { jet: jet.name, kind: 'shutdown' });
      expect(answer.ok && answer.body.status === 201, `answer ${JSON.stringify(answer)}`);
      expect(answer.body.result.jet_name === jet.name, `result ${JSON.stringify(answer.body.result)}`);
      const events = collect(c, '/events', 3000);
      const after = await collect(c, '/telemetry', 3000);
      const changed = after.find((m) => m.body.jets[0].status !== 0);
      expect(changed, 'jet 0 stayed healthy for 3 s after the shutdown');
      console.log(`      ${jet.name}: status ${changed.body.jets[0].status} (${changed.body.jets[0].status_name}) at t = ${changed.body.t_s} s`);
      const kinds = (await events).map((e) => e.body.kind);
      expect(kinds.includes('detector_status'), `/events had ${kinds}`);
    });

    await check('a foreign Origin is refused before the upgrade (403)', async () => {
      const status = await new Promise((resolve) => {
        const ws = new WebSocket(`ws://127.0.0.1:${jetsim.port}/foxglove`, [SUBPROTOCOLS[0]], { origin: 'http://evil.example' });
        ws.on('unexpected-response', (req, res) => { resolve(res.statusCode); req.destroy(); });
        ws.on('open', () => { resolve('open'); ws.close(); });
        ws.on('error', () => {});
      });
      expect(status === 403, `got ${status}`);
    });

    await check('an upgrade without a Foxglove subprotocol is refused (400)', async () => {
      const status = await new Promise((resolve) => {
        const ws = new WebSocket(`ws://127.0.0.1:${jetsim.port}/foxglove`, ['chat']);
        ws.on('unexpected-response', (req, res) => { resolve(res.statusCode); req.destroy(); });
        ws.on('open', () => { resolve('open'); ws.close(); });
        ws.on('error', () => {});
      });
      expect(status === 400, `got ${status}`);
    });
  } finally {
    for (const c of clients) c.client.close();
    jetsim.child.kill('SIGINT');
    await new Promise((r) => jetsim.child.on('exit', r));
    fs.rmSync(runsDir, { recursive: true, force: true });
  }
  finish();
}

/** A call to a service id the server never advertised; resolves to the failure's message. */
function callServiceRaw(c, serviceId) {
  const callId = 31337;
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no serviceCallFailure within 5 s')), 5000);
    c.client.on('serviceCallFailure', (f) => {
      if (f.callId !== callId) return;
      clearTimeout(timer);
      resolve(f.message);
    });
    c.client.sendServiceCallRequest({ serviceId, callId, encoding: 'json', data: new TextEncoder().encode('{}') });
  });
}

main().catch((e) => {
  console.log(`FAIL  ${e && e.stack ? e.stack : e}`);
  console.log(`0 passed, 1 failed`);
  process.exit(1);
});
