// The MCAP writer (telemetry/mcap.hpp) read back by a small reader of its own, written from the MCAP specification
// and sharing no code with the writer: it walks the records by opcode and length and checks the magic at both ends,
// the chunk, data-section and summary CRCs (a bitwise CRC-32, not the writer's table), that every index and offset
// lands on the record it names, and that the Statistics match what was written. Also the size limit, an empty file,
// the errors and that write() allocates nothing in steady state.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/telemetry/mcap.hpp"

using jetsim::InputError;
using jetsim::telemetry::McapWriter;

namespace {

std::uint32_t crc32Bitwise(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

[[noreturn]] void malformed(const std::string& what) {
  throw std::runtime_error("malformed MCAP: " + what);
}

/// Little-endian fields out of a byte range, with bounds checks.
struct Cursor {
  const std::uint8_t* p;
  std::size_t end;
  std::size_t pos = 0;
  template <class T>
  T get() {
    if (pos + sizeof(T) > end) malformed("a field runs past its record");
    T v;
    std::memcpy(&v, p + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = get<std::uint32_t>();
    if (pos + n > end) malformed("a string runs past its record");
    std::string s(reinterpret_cast<const char*>(p + pos), n);
    pos += n;
    return s;
  }
  bool done() const { return pos == end; }
};

struct SchemaRecord {
  std::uint16_t id;
  std::string name, encoding, data;
};
SchemaRecord readSchema(Cursor& c) {
  SchemaRecord s{c.get<std::uint16_t>(), c.str(), c.str(), c.str()};
  if (!c.done()) malformed("a Schema record with bytes after its data");
  return s;
}
struct ChannelRecord {
  std::uint16_t id, schema_id;
  std::string topic, encoding;
  std::map<std::string, std::string> metadata;
};
ChannelRecord readChannel(Cursor& c) {
  ChannelRecord ch{c.get<std::uint16_t>(), c.get<std::uint16_t>(), c.str(), c.str(), {}};
  const std::size_t end = c.pos + 4 + c.get<std::uint32_t>();
  while (c.pos < end) {
    std::string key = c.str();
    ch.metadata[key] = c.str();
  }
  if (c.pos != end || !c.done()) malformed("a Channel record's metadata runs past its length");
  return ch;
}

struct Message {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::string data;
};
struct ChunkSeen {
  std::uint64_t offset, length, start_time, end_time, records_size;
  std::map<std::uint16_t, std::uint64_t> index_offsets;  // MessageIndex record per channel after the chunk
  std::uint64_t index_length = 0;
};
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t start_time = 0, end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};
struct McapFile {
  std::string profile, library;
  std::vector<Message> messages;
  std::vector<ChunkSeen> chunks;
  std::map<std::uint16_t, std::string> topics;          // Channel records of the data section
  std::map<std::uint16_t, std::string> summary_topics;  // and of the summary
  std::set<std::uint16_t> summary_schemas;
  std::map<std::uint16_t, ChannelRecord> channels;  // as the chunks hold them
  int statistics_records = 0;
  Statistics stats;
  std::size_t size = 0;
};

std::vector<std::uint8_t> readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// One record at `pos`: its opcode, content range and the offset after it.
struct Record {
  std::uint8_t op;
  std::size_t content, length, next;
};
Record recordAt(const std::vector<std::uint8_t>& f, std::size_t pos, std::size_t limit) {
  if (pos + 9 > limit) malformed("a record header at " + std::to_string(pos) + " runs past its section");
  std::uint64_t length;
  std::memcpy(&length, f.data() + pos + 1, 8);
  if (length > limit - pos - 9) malformed("the record at " + std::to_string(pos) + " runs past its section");
  return {f[pos], pos + 9, static_cast<std::size_t>(length), pos + 9 + static_cast<std::size_t>(length)};
}

/// Walks the whole file; throws on a structural error, EXPECTs on the cross-checks.
McapFile parseMcap(const std::string& path) {
  const std::vector<std::uint8_t> f = readFile(path);
  McapFile out;
  out.size = f.size();
  if (f.size() < 8 + 9 + 29 + 8) malformed("too short");
  EXPECT_EQ(std::memcmp(f.data(), kMagic, 8), 0) << "leading magic";
  EXPECT_EQ(std::memcmp(f.data() + f.size() - 8, kMagic, 8), 0) << "trailing magic";
  const std::size_t footer_at = f.size() - 8 - 29;
  const Record footer = recordAt(f, footer_at, f.size() - 8);
  if (footer.op != 0x02 || footer.length != 20) malformed("no Footer before the trailing magic");
  Cursor fc{f.data(), footer.next, footer.content};
  const auto summary_start = fc.get<std::uint64_t>();
  const auto summary_offset_start = fc.get<std::uint64_t>();
  const auto summary_crc = fc.get<std::uint32_t>();

  // Header, then the data section up to DataEnd.
  Record r = recordAt(f, 8, footer_at);
  if (r.op != 0x01) malformed("the first record is not the Header");
  Cursor hc{f.data(), r.next, r.content};
  out.profile = hc.str();
  out.library = hc.str();
  EXPECT_TRUE(hc.done());
  std::size_t pos = r.next;
  std::set<std::uint16_t> schemas_seen;
  std::map<std::size_t, Message> chunk_messages;  // offset in the current chunk's records → message
  std::size_t records_at = 0;                     // where the current chunk's records start in the file
  bool data_end = false;
  while (!data_end) {
    r = recordAt(f, pos, footer_at);
    Cursor c{f.data(), r.next, r.content};
    switch (r.op) {
      case 0x06: {
        ChunkSeen chunk{pos, r.next - pos, c.get<std::uint64_t>(), c.get<std::uint64_t>(), 0, {}, 0};
        const auto uncompressed_size = c.get<std::uint64_t>();
        const auto crc = c.get<std::uint32_t>();
        EXPECT_EQ(c.str(), "") << "compression";
        const auto records_size = c.get<std::uint64_t>();
        if (records_size != r.next - c.pos) malformed("the chunk's records length disagrees with its record's");
        EXPECT_EQ(uncompressed_size, records_size);
        EXPECT_NE(crc, 0u) << "the chunk CRC is computed";
        EXPECT_EQ(crc, crc32Bitwise(f.data() + c.pos, records_size)) << "chunk at " << pos;
        chunk.records_size = records_size;
        records_at = c.pos;
        chunk_messages.clear();
        std::set<std::uint16_t> chunk_channels;
        std::uint64_t first = 0, last = 0;
        for (std::size_t q = records_at; q < r.next;) {
          const Record in = recordAt(f, q, r.next);
          Cursor ic{f.data(), in.next, in.content};
          if (in.op == 0x03) {
            const SchemaRecord schema = readSchema(ic);
            EXPECT_NE(schema.id, 0);
            schemas_seen.insert(schema.id);
          } else if (in.op == 0x04) {
            const ChannelRecord ch = readChannel(ic);
            EXPECT_TRUE(ch.schema_id == 0 || schemas_seen.count(ch.schema_id))
                << "channel " << ch.id << " before its schema";
            out.topics[ch.id] = ch.topic;
            out.channels[ch.id] = ch;
            chunk_channels.insert(ch.id);
          } else if (in.op == 0x05) {
            Message m{
                ic.get<std::uint16_t>(), ic.get<std::uint32_t>(), ic.get<std::uint64_t>(), ic.get<std::uint64_t>(), {}};
            m.data.assign(reinterpret_cast<const char*>(f.data() + ic.pos), in.next - ic.pos);
            EXPECT_TRUE(chunk_channels.count(m.channel)) << "each chunk holds the Channel records it uses";
            if (chunk_messages.empty()) first = m.log_time;
            last = m.log_time;
            chunk_messages[q - records_at] = m;
            out.messages.push_back(m);
          } else {
            malformed("opcode " + std::to_string(in.op) + " inside a chunk");
          }
          q = in.next;
        }
        EXPECT_EQ(chunk.start_time, first);
        EXPECT_EQ(chunk.end_time, last);
        out.chunks.push_back(chunk);
        break;
      }
      case 0x07: {
        if (out.chunks.empty()) malformed("a MessageIndex before any chunk");
        ChunkSeen& chunk = out.chunks.back();
        const auto id = c.get<std::uint16_t>();
        const auto bytes = c.get<std::uint32_t>();
        if (bytes % 16 != 0 || c.pos + bytes != r.next) malformed("a MessageIndex array of the wrong length");
        EXPECT_EQ(chunk.index_offsets.count(id), 0u) << "one MessageIndex per channel and chunk";
        chunk.index_offsets[id] = pos;
        chunk.index_length += r.next - pos;
        std::size_t entries = 0;
        for (std::uint32_t e = 0; e < bytes / 16; ++e) {
          const auto log_time = c.get<std::uint64_t>();
          const auto offset = c.get<std::uint64_t>();
          if (offset >= chunk.records_size) malformed("a MessageIndex offset past its chunk");
          EXPECT_EQ(f[records_at + offset], 0x05) << "a MessageIndex offset lands on a Message record";
          auto m = chunk_messages.find(offset);
          if (m == chunk_messages.end()) malformed("a MessageIndex offset is not a Message record's start");
          EXPECT_EQ(m->second.channel, id);
          EXPECT_EQ(m->second.log_time, log_time);
          ++entries;
        }
        std::size_t expected = 0;
        for (const auto& [_, m] : chunk_messages) expected += m.channel == id;
        EXPECT_EQ(entries, expected) << "every message of channel " << id << " is indexed";
        break;
      }
      case 0x0F: {
        EXPECT_EQ(c.get<std::uint32_t>(), crc32Bitwise(f.data(), pos)) << "data section CRC";
        data_end = true;
        break;
      }
      default:
        malformed("opcode " + std::to_string(r.op) + " in the data section");
    }
    pos = r.next;
  }

  // The summary: grouped by opcode, each group where its SummaryOffset says, each index on its record.
  EXPECT_EQ(summary_start, pos) << "the summary starts after DataEnd";
  EXPECT_EQ(summary_crc, crc32Bitwise(f.data() + summary_start, footer_at + 1 + 8 + 8 + 8 - summary_start));
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> groups;   // opcode → (start, length) as walked
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> offsets;  // as the SummaryOffsets say
  std::size_t chunk_index = 0;
  std::uint8_t previous = 0;
  for (pos = summary_start; pos < footer_at; pos = r.next) {
    r = recordAt(f, pos, footer_at);
    Cursor c{f.data(), r.next, r.content};
    if (r.op != previous) {
      EXPECT_EQ(groups.count(r.op), 0u) << "summary records grouped by opcode";
      groups[r.op] = {pos, 0};
    }
    groups[r.op].second += r.next - pos;
    previous = r.op;
    if (r.op == 0x0E) {
      if (offsets.empty()) {
        EXPECT_EQ(summary_offset_start, pos) << "summary_offset_start";
      }
      const auto op = c.get<std::uint8_t>();
      const auto start = c.get<std::uint64_t>();
      offsets[op] = {start, c.get<std::uint64_t>()};
      continue;
    }
    EXPECT_TRUE(offsets.empty()) << "nothing but SummaryOffsets after the first";
    if (r.op == 0x03) {
      out.summary_schemas.insert(readSchema(c).id);
    } else if (r.op == 0x04) {
      const ChannelRecord ch = readChannel(c);
      EXPECT_TRUE(ch.schema_id == 0 || out.summary_schemas.count(ch.schema_id))
          << "the summary has channel " << ch.id << "'s schema";
      out.summary_topics[ch.id] = ch.topic;
    } else if (r.op == 0x0B) {
      ++out.statistics_records;
      Statistics& s = out.stats;
      s.message_count = c.get<std::uint64_t>();
      s.schema_count = c.get<std::uint16_t>();
      s.channel_count = c.get<std::uint32_t>();
      s.attachment_count = c.get<std::uint32_t>();
      s.metadata_count = c.get<std::uint32_t>();
      s.chunk_count = c.get<std::uint32_t>();
      s.start_time = c.get<std::uint64_t>();
      s.end_time = c.get<std::uint64_t>();
      const auto bytes = c.get<std::uint32_t>();
      EXPECT_EQ(bytes % 10, 0u);
      for (std::uint32_t i = 0; i < bytes / 10; ++i) {
        const auto id = c.get<std::uint16_t>();
        s.channel_message_counts[id] = c.get<std::uint64_t>();
        EXPECT_TRUE(out.summary_topics.count(id)) << "Channel records precede the Statistics";
      }
    } else if (r.op == 0x08) {
      if (chunk_index >= out.chunks.size()) malformed("more ChunkIndexes than chunks");
      const ChunkSeen& chunk = out.chunks[chunk_index++];
      EXPECT_EQ(c.get<std::uint64_t>(), chunk.start_time);
      EXPECT_EQ(c.get<std::uint64_t>(), chunk.end_time);
      const auto offset = c.get<std::uint64_t>();
      if (offset >= footer_at) malformed("a ChunkIndex offset past the data section");
      EXPECT_EQ(offset, chunk.offset);
      EXPECT_EQ(f[offset], 0x06) << "a ChunkIndex points at a Chunk";
      EXPECT_EQ(c.get<std::uint64_t>(), chunk.length);
      const auto bytes = c.get<std::uint32_t>();
      std::map<std::uint16_t, std::uint64_t> index_offsets;
      for (std::uint32_t i = 0; i < bytes / 10; ++i) {
        const auto id = c.get<std::uint16_t>();
        index_offsets[id] = c.get<std::uint64_t>();
        if (index_offsets[id] + 11 > footer_at) malformed("a message index offset past the data section");
        EXPECT_EQ(f[index_offsets[id]], 0x07) << "a ChunkIndex points at a MessageIndex";
        std::uint16_t indexed;
        std::memcpy(&indexed, f.data() + index_offsets[id] + 9, 2);
        EXPECT_EQ(indexed, id);
        EXPECT_TRUE(out.summary_topics.count(id)) << "the summary has the channels its chunk indexes name";
      }
      EXPECT_EQ(index_offsets, chunk.index_offsets);
      EXPECT_EQ(c.get<std::uint64_t>(), chunk.index_length);
      EXPECT_EQ(c.str(), "");
      EXPECT_EQ(c.get<std::uint64_t>(), chunk.records_size);
      EXPECT_EQ(c.get<std::uint64_t>(), chunk.records_size);
    } else {
      malformed("opcode " + std::to_string(r.op) + " in the summary");
    }
    EXPECT_TRUE(c.done()) << "record at " << pos << " has bytes the reader did not read";
  }
  EXPECT_EQ(chunk_index, out.chunks.size()) << "a ChunkIndex for every chunk";
  groups.erase(0x0E);
  EXPECT_EQ(offsets, groups) << "each SummaryOffset names its group's start and length";
  EXPECT_EQ(out.summary_topics, out.topics) << "the summary repeats the data section's channels";
  return out;
}

std::string tempPath(const std::string& name) {
  return testing::TempDir() + "/jetsim_mcap_" + name + ".mcap";
}

std::string payload(std::size_t i, std::size_t size) {
  std::string s(size, 'a');
  for (std::size_t k = 0; k < size; ++k) s[k] = static_cast<char>('a' + (i + k) % 26);
  return s;
}

TEST(McapWriter, ReaderCrcIsTheStandardOne) {
  const char* check = "123456789";
  EXPECT_EQ(crc32Bitwise(reinterpret_cast<const std::uint8_t*>(check), 9), 0xCBF43926u);
}

TEST(McapWriter, MessagesRoundTripAcrossSeveralChunks) {
  const std::string path = tempPath("chunks");
  McapWriter w;
  w.setChunkSize(4096);
  w.open(path, "x-jetsim");
  const auto state_schema = w.addSchema("jetsim.State", "jsonschema", R"({"type":"object"})");
  const auto log_schema = w.addSchema("jetsim.Log", "jsonschema", R"({"type":"object"})");
  const std::uint16_t ids[3] = {w.addChannel(state_schema, "/state", "json", {{"rate_hz", "100"}}),
                                w.addChannel(log_schema, "/log", "json"), w.addChannel(0, "/raw", "x-bytes")};
  std::vector<Message> written;
  std::map<std::uint16_t, std::uint64_t> counts;
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const std::uint16_t ch = ids[i % 7 == 0 ? 1 : i % 3 == 0 ? 2 : 0];
    const std::uint64_t t = 1'000'000'000ull + 1'000'000ull * (i / 2);  // pairs share a time
    const std::size_t size = i == 1500 ? 10000 : 20 + i % 90;           // one message larger than a chunk
    Message m{ch, i, t, t + 7, payload(i, size)};
    ASSERT_TRUE(w.write(m.channel, m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size()));
    written.push_back(m);
    ++counts[ch];
  }
  EXPECT_EQ(w.messageCount(), 3000u);
  w.close();
  EXPECT_EQ(w.status(), McapWriter::Status::idle);

  const McapFile f = parseMcap(path);
  EXPECT_EQ(f.profile, "x-jetsim");
  EXPECT_EQ(f.library, "jetsim");
  ASSERT_EQ(f.messages.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(f.messages[i].channel, written[i].channel);
    EXPECT_EQ(f.messages[i].sequence, written[i].sequence);
    EXPECT_EQ(f.messages[i].log_time, written[i].log_time);
    EXPECT_EQ(f.messages[i].publish_time, written[i].publish_time);
    EXPECT_EQ(f.messages[i].data, written[i].data);
  }
  EXPECT_GT(f.chunks.size(), 20u);
  for (const ChunkSeen& c : f.chunks) {
    if (c.records_size > 4096) {
      EXPECT_GT(c.records_size, 10000u) << "only the oversized message passes the size";
    }
  }
  EXPECT_EQ(f.statistics_records, 1);
  EXPECT_EQ(f.stats.message_count, 3000u);
  EXPECT_EQ(f.stats.schema_count, 2);
  EXPECT_EQ(f.stats.channel_count, 3u);
  EXPECT_EQ(f.stats.attachment_count, 0u);
  EXPECT_EQ(f.stats.metadata_count, 0u);
  EXPECT_EQ(f.stats.chunk_count, f.chunks.size());
  EXPECT_EQ(f.stats.chunk_count, w.chunkCount());
  EXPECT_EQ(f.stats.start_time, written.front().log_time);
  EXPECT_EQ(f.stats.end_time, written.back().log_time);
  EXPECT_EQ(f.stats.channel_message_counts, counts);
  EXPECT_EQ(f.summary_topics.at(ids[0]), "/state");
  EXPECT_EQ(f.channels.at(ids[0]).metadata, (std::map<std::string, std::string>{{"rate_hz", "100"}}));
  EXPECT_EQ(f.channels.at(ids[2]).encoding, "x-bytes");
  EXPECT_EQ(f.summary_schemas, (std::set<std::uint16_t>{state_schema, log_schema}));
  EXPECT_EQ(f.size, w.bytesWritten());
}

TEST(McapWriter, EmptyFileIsValid) {
  const std::string path = tempPath("empty");
  {
    McapWriter w;
    w.open(path);
    w.addChannel(w.addSchema("s", "jsonschema", "{}"), "/unused", "json");
  }  // the destructor closes
  const McapFile f = parseMcap(path);
  EXPECT_TRUE(f.messages.empty());
  EXPECT_TRUE(f.chunks.empty());
  EXPECT_EQ(f.statistics_records, 1);
  EXPECT_EQ(f.stats.message_count, 0u);
  EXPECT_EQ(f.stats.chunk_count, 0u);
  EXPECT_EQ(f.stats.start_time, 0u);
  EXPECT_EQ(f.stats.end_time, 0u);
  EXPECT_EQ(f.stats.channel_count, 0u) << "only channels with messages are in the file";
  EXPECT_TRUE(f.summary_topics.empty());
}

TEST(McapWriter, SizeLimitFinishesAValidFileAndDropsTheRest) {
  const std::string path = tempPath("limit");
  const std::string data = payload(0, 100);
  // Limits that stop inside a chunk and at its rollover; the file uses the limit up to about one message, its index
  // entry and a new chunk's records and indexes (< 500 bytes here).
  for (std::uint64_t limit = 5000; limit < 40000; limit += 1237) {
    SCOPED_TRACE("limit " + std::to_string(limit));
    McapWriter w;
    w.setChunkSize(4096);
    w.setSizeLimit(limit);
    w.open(path);
    const auto a = w.addChannel(w.addSchema("s", "jsonschema", "{}"), "/a", "json", {{"k", "v"}});
    const auto b = w.addChannel(0, "/b", "json");
    std::uint64_t accepted = 0;
    bool stopped = false;
    for (std::uint32_t i = 0; i < 1000; ++i) {
      const bool ok = w.write(i % 2 ? b : a, i, 1000ull * i, 1000ull * i, data.data(), data.size());
      if (stopped) {
        EXPECT_FALSE(ok) << "recording does not resume";
      }
      stopped = stopped || !ok;
      accepted += ok;
    }
    EXPECT_TRUE(stopped);
    EXPECT_EQ(w.status(), McapWriter::Status::size_limit);
    EXPECT_EQ(w.messageCount(), accepted);
    EXPECT_EQ(w.droppedMessages(), 1000u - accepted);
    EXPECT_FALSE(w.write(a, 1000, 2'000'000, 2'000'000, data.data(), data.size()));  // still dropping
    EXPECT_THROW(w.write(a, 1001, 1, 1, data.data(), data.size()), InputError) << "the order is still checked";
    w.close();

    const McapFile f = parseMcap(path);
    EXPECT_LE(f.size, limit);
    EXPECT_GT(f.size, limit - 500);
    EXPECT_EQ(f.messages.size(), accepted);
    EXPECT_EQ(f.stats.message_count, accepted);
    EXPECT_EQ(f.stats.end_time, 1000ull * (accepted - 1)) << "dropped messages are not in the statistics";
    EXPECT_GE(f.chunks.size(), limit / 6000) << "several chunks";
  }
}

TEST(McapWriter, ReaderCatchesACorruptedChunk) {
  const std::string path = tempPath("corrupt");
  {
    McapWriter w;
    w.open(path);
    const auto ch = w.addChannel(0, "/x", "json");
    for (std::uint32_t i = 0; i < 10; ++i) w.write(ch, i, i, i, "{}", 2);
  }
  std::vector<std::uint8_t> bytes = readFile(path);
  bytes[bytes.size() / 3] ^= 0x01;  // inside the chunk's records
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  testing::TestPartResultArray failures;
  {
    testing::ScopedFakeTestPartResultReporter reporter(testing::ScopedFakeTestPartResultReporter::INTERCEPT_ALL_THREADS,
                                                       &failures);
    try {
      parseMcap(path);
    } catch (const std::runtime_error&) {
      ADD_FAILURE() << "malformed";
    }
  }
  EXPECT_GT(failures.size(), 0) << "a flipped bit fails the chunk or data section CRC";
}

TEST(McapWriter, BadStateAndBadInputAreInputErrorsNamingWhat) {
  auto message = [](auto&& call) -> std::string {
    try {
      call();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no InputError)";
  };
  McapWriter w;
  const char byte = 0;
  EXPECT_NE(message([&] { w.write(1, 0, 0, 0, &byte, 1); }).find("write: no MCAP file is open"), std::string::npos);
  const std::string missing = testing::TempDir() + "/no/such/dir/x.mcap";
  EXPECT_NE(message([&] { w.open(missing); }).find(missing), std::string::npos);
  EXPECT_THROW(w.setChunkSize(0), InputError);

  const std::string path = tempPath("errors");
  w.open(path);
  EXPECT_NE(message([&] { w.open(path); }).find("still has"), std::string::npos);
  EXPECT_NE(message([&] { w.addChannel(3, "/x", "json"); }).find("unknown schema id 3"), std::string::npos);
  const auto ch = w.addChannel(0, "/x", "json");
  EXPECT_NE(message([&] { w.write(0, 0, 0, 0, &byte, 1); }).find("unknown channel id 0"), std::string::npos);
  EXPECT_NE(message([&] { w.write(ch + 1, 0, 0, 0, &byte, 1); }).find("unknown channel id 2"), std::string::npos);
  EXPECT_TRUE(w.write(ch, 0, 50, 50, &byte, 1));
  EXPECT_TRUE(w.write(ch, 1, 50, 50, &byte, 1)) << "equal times are in order";
  EXPECT_NE(message([&] { w.write(ch, 2, 49, 49, &byte, 1); }).find("before the previous message's 50 ns"),
            std::string::npos);
  w.close();
  const std::string after = message([&] { w.write(ch, 3, 60, 60, &byte, 1); });
  EXPECT_NE(after.find(path), std::string::npos) << after;
  EXPECT_NE(after.find("no MCAP file is open"), std::string::npos) << after;
  EXPECT_THROW(w.addSchema("s", "", ""), InputError);
  EXPECT_EQ(parseMcap(path).stats.message_count, 2u) << "the rejected messages left the file valid";

  w.open(path);  // a writer can be reused for the next file
  EXPECT_EQ(w.messageCount(), 0u);
  w.close();
  EXPECT_EQ(parseMcap(path).stats.message_count, 0u);
}

TEST(McapWriter, WriteAllocatesNothingInSteadyState) {
  const std::string path = tempPath("allocation");
  McapWriter w;
  w.setChunkSize(8192);
  w.open(path);
  const auto a = w.addChannel(w.addSchema("s", "jsonschema", "{}"), "/a", "json");
  const auto b = w.addChannel(0, "/b", "json");
  const std::string data = payload(3, 64);
  std::uint32_t i = 0;
  auto some = [&](std::uint32_t n) {
    for (std::uint32_t k = 0; k < n; ++k, ++i) w.write(i % 3 ? a : b, i, 1000ull * i, 1000ull * i, data.data(), 64);
  };
  some(1000);  // warm up: several chunks, the index vectors at their size
  const std::uint32_t chunks_before = w.chunkCount();
  const long before = jetsim::test::heapAllocations();
  some(2000);
  const long allocations = jetsim::test::heapAllocations() - before;
  EXPECT_GT(w.chunkCount(), chunks_before + 10) << "the measured messages cross chunk boundaries";
  EXPECT_EQ(allocations, 0);
  w.close();
  EXPECT_EQ(parseMcap(path).stats.message_count, 3000u);
}

}  // namespace
