#!/usr/bin/env node
// The MCAP writer (core/telemetry, docs/mcap.md) read by a third-party reader: jetsim_mcap_sample writes a known
// file (three JSON channels, 2000 + 1000 + 40 messages over 20 s from t = 1 s, 16 KiB chunks) and @mcap/core's
// McapIndexedReader (through the summary and the indexes, with CRC checks) and McapStreamReader (record by record
// from the start) read it back. Prints one line per check, then "N passed, N failed".
//
//   node tests/web/mcap_read.test.mjs --sample build/tests/jetsim_mcap_sample

import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import { McapIndexedReader, McapStreamReader } from '@mcap/core';

import { check, expect, FileReadable, finish, options } from './support/harness.mjs';

const opts = options({ sample: '' });
if (!opts.sample) throw new Error('--sample PATH (the jetsim_mcap_sample program) is required');

// What jetsim_mcap_sample writes (tests/telemetry/mcap_sample_main.cpp).
const expectedCounts = { '/jetsim/state': 2000, '/jetsim/jets': 1000, '/jetsim/events': 40 };
const expectedTotal = 3040;
const t0 = 1_000_000_000n;
const tEnd = t0 + 19_990_000_000n;


const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'jetsim-mcap-'));
const file = path.join(dir, 'sample.mcap');
try {
  const report = JSON.parse(execFileSync(opts.sample, [file], { encoding: 'utf8' }));
  const size = fs.statSync(file).size;
  const handle = await fs.promises.open(file, 'r');
  const decoder = new TextDecoder();
  let reader;
  let all = [];

  await check('the sample wrote what the test expects', () => {
    expect(report.messages === expectedTotal, `${report.messages} messages, expected ${expectedTotal}`);
    expect(report.chunks >= 10, `${report.chunks} chunks, expected several`);
  });

  await check('McapIndexedReader opens it (footer, summary CRC, statistics)', async () => {
    reader = await McapIndexedReader.Initialize({ readable: new FileReadable(handle, size) });
    expect(reader.header.library === 'jetsim', `library ${reader.header.library}`);
    expect(reader.header.profile === 'x-jetsim', `profile ${reader.header.profile}`);
    expect(reader.statistics, 'no Statistics record');
    expect(reader.statistics.messageCount === BigInt(expectedTotal), `messageCount ${reader.statistics.messageCount}`);
    expect(reader.statistics.chunkCount === report.chunks, `chunkCount ${reader.statistics.chunkCount}`);
    expect(reader.chunkIndexes.length === report.chunks, `${reader.chunkIndexes.length} chunk indexes`);
    expect(reader.statistics.messageStartTime === t0, `start ${reader.statistics.messageStartTime}`);
    expect(reader.statistics.messageEndTime === tEnd, `end ${reader.statistics.messageEndTime}`);
  });

  await check('every channel has a schema', () => {
    expect(reader.channelsById.size === 3, `${reader.channelsById.size} channels`);
    for (const channel of reader.channelsById.values()) {
      const schema = reader.schemasById.get(channel.schemaId);
      expect(channel.schemaId !== 0 && schema, `${channel.topic} has no schema`);
      expect(schema.encoding === 'jsonschema', `${channel.topic}: schema encoding ${schema.encoding}`);
      expect(JSON.parse(decoder.decode(schema.data)).type === 'object', `${channel.topic}: schema data`);
      expect(channel.messageEncoding === 'json', `${channel.topic}: encoding ${channel.messageEncoding}`);
      expect(channel.metadata.get('source') === 'sample', `${channel.topic}: metadata`);
    }
  });

  await check('per-channel counts: the statistics and the messages read (CRCs validated)', async () => {
    all = [];
    for await (const m of reader.readMessages({ validateCrcs: true })) all.push(m);
    expect(all.length === expectedTotal, `${all.length} messages read`);
    const counted = {};
    for (const m of all) {
      const topic = reader.channelsById.get(m.channelId).topic;
      counted[topic] = (counted[topic] ?? 0) + 1;
    }
    for (const [topic, n] of Object.entries(expectedCounts)) {
      expect(counted[topic] === n, `${topic}: ${counted[topic]} messages read, expected ${n}`);
      const id = [...reader.channelsById.values()].find((c) => c.topic === topic).id;
      const stat = reader.statistics.channelMessageCounts.get(id);
      expect(stat === BigInt(n), `${topic}: statistics count ${stat}, expected ${n}`);
    }
  });

  await check('timestamps increase', () => {
    for (let i = 1; i < all.length; i++)
      expect(all[i].logTime >= all[i - 1].logTime, `message ${i}: ${all[i].logTime} after ${all[i - 1].logTime}`);
    expect(all[0].logTime === t0 && all[all.length - 1].logTime === tEnd, 'first and last log times');
  });

  await check('payloads decode as the JSON written', () => {
    const nextSeq = new Map();
    for (const m of all) {
      const topic = reader.channelsById.get(m.channelId).topic;
      const p = JSON.parse(decoder.decode(m.data));
      expect(p.topic === topic, `payload topic ${p.topic} on ${topic}`);
      expect(BigInt(p.t_ns) === m.logTime && m.publishTime === m.logTime, `${topic} #${p.seq}: times`);
      expect(p.seq === m.sequence, `${topic}: payload seq ${p.seq}, record sequence ${m.sequence}`);
      expect(p.seq === (nextSeq.get(topic) ?? 0), `${topic}: sequence ${p.seq} out of order`);
      expect(Math.abs(p.value - Number(m.logTime) * 1e-9) < 1e-6, `${topic}: value ${p.value}`);
      nextSeq.set(topic, p.seq + 1);
    }
  });

  await check('readMessages with startTime/endTime seeks to the window', async () => {
    const readable = new FileReadable(handle, size);
    const seeking = await McapIndexedReader.Initialize({ readable });
    const startTime = 7_000_000_000n;
    const endTime = 8_500_000_000n;  // inclusive
    const before = readable.bytesRead;
    const window = [];
    for await (const m of seeking.readMessages({ startTime, endTime })) window.push(m);
    const expected = all.filter((m) => m.logTime >= startTime && m.logTime <= endTime);
    expect(window.length === expected.length && window.length > 0, `${window.length} messages, expected ${expected.length}`);
    for (let i = 0; i < window.length; i++)
      expect(window[i].logTime === expected[i].logTime && window[i].channelId === expected[i].channelId &&
             window[i].sequence === expected[i].sequence, `message ${i} of the window differs`);
    const read = readable.bytesRead - before;
    expect(read < size / 4, `read ${read} of ${size} bytes for 7.5 % of the recording: not seeking`);
    const topic = [...seeking.channelsById.values()].find((c) => c.topic === '/jetsim/events');
    const events = [];
    for await (const m of seeking.readMessages({ topics: ['/jetsim/events'], startTime, endTime })) events.push(m);
    expect(events.length === 4 && events.every((m) => m.channelId === topic.id), `${events.length} events`);
  });

  await check('McapStreamReader reads it from start to end (CRCs validated)', () => {
    const stream = new McapStreamReader({ validateCrcs: true });
    const bytes = fs.readFileSync(file);
    const types = {};
    const counts = {};
    const channels = new Map();
    let last = -1n;
    for (let at = 0; at < bytes.length; at += 5000) {  // in pieces, as from a socket or a pipe
      stream.append(bytes.subarray(at, Math.min(at + 5000, bytes.length)));
      for (let r; (r = stream.nextRecord());) {
        types[r.type] = (types[r.type] ?? 0) + 1;
        if (r.type === 'Channel') channels.set(r.id, r.topic);
        if (r.type === 'Message') {
          const topic = channels.get(r.channelId);
          expect(topic, `message on channel ${r.channelId} before its Channel record`);
          counts[topic] = (counts[topic] ?? 0) + 1;
          expect(r.logTime >= last, 'log times go back');
          last = r.logTime;
        }
      }
    }
    expect(stream.done(), 'the stream reader did not reach the footer');
    expect(types.Header === 1 && types.DataEnd === 1 && types.Footer === 1 && types.Statistics === 1, JSON.stringify(types));
    expect(types.MessageIndex >= report.chunks && types.ChunkIndex === report.chunks, JSON.stringify(types));
    for (const [topic, n] of Object.entries(expectedCounts))
      expect(counts[topic] === n, `${topic}: ${counts[topic]} messages streamed, expected ${n}`);
  });

  await handle.close();
} finally {
  fs.rmSync(dir, { recursive: true, force: true });
}

finish();
