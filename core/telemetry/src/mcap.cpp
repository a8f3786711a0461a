// The MCAP writer (telemetry/mcap.hpp). Record layouts follow the specification's "Records" tables; integers are
// little-endian, strings and arrays carry a uint32 byte length ("Serialization"). docs/mcap.md has the file layout.
#include "jetsim/telemetry/mcap.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

#include "jetsim/common/error.hpp"

namespace jetsim::telemetry {

namespace {

static_assert(std::endian::native == std::endian::little, "the index entries are written as they lie in memory");

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Record sizes with their opcode and length prefix (1 + 8 bytes), for the size limit's projection.
constexpr std::uint64_t kMessageBytes = 9 + 2 + 4 + 8 + 8;                         // + data
constexpr std::uint64_t kChunkBytes = 9 + 8 + 8 + 8 + 4 + 4 + 8;                   // + records ("" compression)
constexpr std::uint64_t kMessageIndexBytes = 9 + 2 + 4;                            // + 16 per entry
constexpr std::uint64_t kChunkIndexBytes = 9 + 8 + 8 + 8 + 8 + 4 + 8 + 4 + 8 + 8;  // + 10 per channel
constexpr std::uint64_t kStatisticsBytes = 9 + 8 + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4;  // + 10 per channel
constexpr std::uint64_t kSummaryOffsetBytes = 9 + 1 + 8 + 8;
constexpr std::uint64_t kDataEndBytes = 9 + 4;
constexpr std::uint64_t kFooterBytes = 9 + 8 + 8 + 4;

// CRC-32 (ISO-HDLC: reflected polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF), the one MCAP uses.
constexpr std::array<std::uint32_t, 256> crcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = crcTable();
constexpr std::uint32_t kCrcInit = 0xFFFFFFFFu;

std::uint32_t crcUpdate(std::uint32_t crc, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  for (std::size_t i = 0; i < size; ++i) crc = kCrcTable[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return crc;
}
std::uint32_t crcFinal(std::uint32_t crc) {
  return crc ^ 0xFFFFFFFFu;
}

template <class T>
void append(std::vector<std::uint8_t>& out, T value) {
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &value, sizeof(T));
}
void appendBytes(std::vector<std::uint8_t>& out, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), p, p + size);
}
void appendString(std::vector<std::uint8_t>& out, std::string_view s) {
  append(out, static_cast<std::uint32_t>(s.size()));
  appendBytes(out, s.data(), s.size());
}
// Starts a record (opcode, length to be patched by endRecord); returns where it starts.
std::size_t beginRecord(std::vector<std::uint8_t>& out, Op op) {
  const std::size_t at = out.size();
  out.push_back(op);
  append(out, std::uint64_t{0});
  return at;
}
void endRecord(std::vector<std::uint8_t>& out, std::size_t at) {
  const std::uint64_t length = out.size() - at - 9;
  std::memcpy(out.data() + at + 1, &length, sizeof length);
}
void patchUint32(std::vector<std::uint8_t>& out, std::size_t at, std::size_t value) {
  const auto v = static_cast<std::uint32_t>(value);
  std::memcpy(out.data() + at, &v, sizeof v);
}

}  // namespace

McapWriter::~McapWriter() {
  close();
}

void McapWriter::requireOpen(const char* what) const {
  if (status_ == Status::idle)
    throwInputError(path_.empty() ? std::string("McapWriter") : path_,
                    std::string(what) + ": no MCAP file is open (never opened, or closed)");
}

void McapWriter::reset() {
  offset_ = 0;
  crc_ = kCrcInit;
  schemas_.clear();
  channels_.clear();
  chunk_.clear();
  chunk_channels_.clear();
  chunk_start_time_ = chunk_end_time_ = chunk_messages_ = 0;
  chunk_indexes_.clear();
  message_count_ = dropped_ = 0;
  chunk_count_ = 0;
  start_time_ = end_time_ = last_time_ = 0;
  summary_schema_bytes_ = summary_channel_bytes_ = 0;
  channels_in_file_ = schemas_in_file_ = 0;
}

void McapWriter::open(const std::string& path, std::string_view profile, std::string_view library) {
  if (status_ != Status::idle) throwInputError(path, "cannot open: the MCAP writer still has " + path_ + " open");
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throwInputError(path, "cannot open the MCAP file for writing");
  reset();
  file_ = file;
  path_ = path;
  status_ = Status::recording;
  chunk_.reserve(chunk_size_);
  chunk_indexes_.reserve(64 * (kChunkIndexBytes + 10 * 4));  // the first 64 chunks; then it doubles
  scratch_.clear();
  scratch_.reserve(256);
  put(kMagic, sizeof kMagic);
  const std::size_t at = beginRecord(scratch_, kHeader);
  appendString(scratch_, profile);
  appendString(scratch_, library);
  endRecord(scratch_, at);
  put(scratch_.data(), scratch_.size());
}

void McapWriter::setChunkSize(std::size_t bytes) {
  if (bytes == 0) throwInputError("McapWriter::setChunkSize", "the chunk size must be at least 1 byte");
  chunk_size_ = bytes;
  if (status_ == Status::recording) chunk_.reserve(chunk_size_);
}

std::uint16_t McapWriter::addSchema(std::string_view name, std::string_view encoding, std::string_view data) {
  requireOpen("addSchema");
  if (schemas_.size() >= 0xFFFF)
    throwInputError(path_, "addSchema '" + std::string(name) + "': no schema ids left (65535 are registered)");
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  Schema s;
  const std::size_t at = beginRecord(s.record, kSchema);
  append(s.record, id);
  appendString(s.record, name);
  appendString(s.record, encoding);
  appendString(s.record, data);
  endRecord(s.record, at);
  schemas_.push_back(std::move(s));
  return id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  requireOpen("addChannel");
  if (schema_id > schemas_.size())
    throwInputError(path_, "addChannel '" + std::string(topic) + "': unknown schema id " + std::to_string(schema_id));
  if (channels_.size() >= 0xFFFF)
    throwInputError(path_, "addChannel '" + std::string(topic) + "': no channel ids left (65535 are registered)");
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  Channel c;
  c.schema_id = schema_id;
  const std::size_t at = beginRecord(c.record, kChannel);
  append(c.record, id);
  append(c.record, schema_id);
  appendString(c.record, topic);
  appendString(c.record, message_encoding);
  const std::size_t map_at = c.record.size();
  append(c.record, std::uint32_t{0});
  for (const auto& [key, value] : metadata) {
    appendString(c.record, key);
    appendString(c.record, value);
  }
  patchUint32(c.record, map_at, c.record.size() - map_at - 4);
  endRecord(c.record, at);
  c.index.reserve(2 * 512);  // 512 messages per chunk before the first growth
  channels_.push_back(std::move(c));
  chunk_channels_.reserve(channels_.size());
  return id;
}

void McapWriter::put(const void* data, std::size_t size) {
  if (!file_ || status_ == Status::write_failed) return;
  if (std::fwrite(data, 1, size, file_) != size) return fail();
  crc_ = crcUpdate(crc_, data, size);
  offset_ += size;
}

void McapWriter::fail() {
  status_ = Status::write_failed;
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

std::uint64_t McapWriter::finishedSizeWith(const Channel& ch, std::size_t size) const {
  const Schema* schema = ch.schema_id ? &schemas_[ch.schema_id - 1u] : nullptr;
  const bool chunk_new = !ch.in_chunk;
  const bool file_new = !ch.in_file;
  const std::uint64_t k = chunk_channels_.size() + (chunk_new ? 1 : 0);
  const std::uint64_t records = chunk_.size() + kMessageBytes + size + (chunk_new ? ch.record.size() : 0) +
                                (chunk_new && schema && !schema->in_chunk ? schema->record.size() : 0);
  const std::uint64_t schemas = summary_schema_bytes_ + (schema && !schema->in_file ? schema->record.size() : 0);
  const std::uint64_t channels = summary_channel_bytes_ + (file_new ? ch.record.size() : 0);
  const std::uint64_t groups = (schemas > 0 ? 1 : 0) + (channels > 0 ? 1 : 0) + 2;  // + Statistics, ChunkIndexes
  return offset_ + kChunkBytes + records + kMessageIndexBytes * k + 16 * (chunk_messages_ + 1) + kDataEndBytes +
         schemas + channels + kStatisticsBytes + 10 * (channels_in_file_ + (file_new ? 1 : 0)) + chunk_indexes_.size() +
         kChunkIndexBytes + 10 * k + kSummaryOffsetBytes * groups + kFooterBytes + sizeof kMagic;
}

void McapWriter::appendToChunk(Channel& ch, std::uint16_t channel_id) {
  if (ch.in_chunk) return;
  if (ch.schema_id) {
    Schema& s = schemas_[ch.schema_id - 1u];
    if (!s.in_chunk) appendBytes(chunk_, s.record.data(), s.record.size());
    s.in_chunk = true;
    if (!s.in_file) {
      s.in_file = true;
      summary_schema_bytes_ += s.record.size();
      ++schemas_in_file_;
    }
  }
  appendBytes(chunk_, ch.record.data(), ch.record.size());
  ch.in_chunk = true;
  chunk_channels_.push_back(channel_id);
  if (!ch.in_file) {
    ch.in_file = true;
    summary_channel_bytes_ += ch.record.size();
    ++channels_in_file_;
  }
}

bool McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                       std::uint64_t publish_time_ns, const void* data, std::size_t size) {
  requireOpen("write");
  if (channel_id == 0 || channel_id > channels_.size())
    throwInputError(path_, "write: unknown channel id " + std::to_string(channel_id) + " (" +
                               std::to_string(channels_.size()) + " channels are registered)");
  if (message_count_ + dropped_ > 0 && log_time_ns < last_time_)
    throwInputError(path_, "write: log time " + std::to_string(log_time_ns) + " ns on channel " +
                               std::to_string(channel_id) + " is before the previous message's " +
                               std::to_string(last_time_) + " ns (messages must come in log-time order)");
  last_time_ = log_time_ns;
  Channel& ch = channels_[channel_id - 1u];
  if (status_ == Status::recording && chunk_messages_ > 0) {
    std::uint64_t added = kMessageBytes + size;
    if (!ch.in_chunk) {
      added += ch.record.size();
      if (ch.schema_id && !schemas_[ch.schema_id - 1u].in_chunk) added += schemas_[ch.schema_id - 1u].record.size();
    }
    if (chunk_.size() + added > chunk_size_) flushChunk();
  }
  if (status_ == Status::recording && size_limit_ > 0 && finishedSizeWith(ch, size) > size_limit_) {
    finish();
    if (status_ == Status::recording) status_ = Status::size_limit;
  }
  if (status_ != Status::recording) {
    ++dropped_;
    return false;
  }

  appendToChunk(ch, channel_id);
  const std::uint64_t record_offset = chunk_.size();
  chunk_.push_back(kMessage);
  append(chunk_, static_cast<std::uint64_t>(kMessageBytes - 9 + size));
  append(chunk_, channel_id);
  append(chunk_, sequence);
  append(chunk_, log_time_ns);
  append(chunk_, publish_time_ns);
  appendBytes(chunk_, data, size);
  ch.index.push_back(log_time_ns);
  ch.index.push_back(record_offset);
  ++ch.message_count;

  if (chunk_messages_ == 0) chunk_start_time_ = log_time_ns;
  chunk_end_time_ = log_time_ns;
  ++chunk_messages_;
  if (message_count_ == 0) start_time_ = log_time_ns;
  end_time_ = log_time_ns;
  ++message_count_;
  return true;
}

void McapWriter::flushChunk() {
  const std::uint64_t chunk_start = offset_;
  scratch_.clear();
  const std::size_t at = beginRecord(scratch_, kChunk);
  append(scratch_, chunk_start_time_);
  append(scratch_, chunk_end_time_);
  append(scratch_, static_cast<std::uint64_t>(chunk_.size()));
  append(scratch_, crcFinal(crcUpdate(kCrcInit, chunk_.data(), chunk_.size())));
  appendString(scratch_, "");  // uncompressed: docs/mcap.md "Why uncompressed"
  append(scratch_, static_cast<std::uint64_t>(chunk_.size()));
  endRecord(scratch_, at);
  const std::uint64_t length = kChunkBytes - 9 + chunk_.size();  // endRecord saw the header only
  std::memcpy(scratch_.data() + 1, &length, sizeof length);
  put(scratch_.data(), scratch_.size());
  put(chunk_.data(), chunk_.size());
  const std::uint64_t chunk_length = offset_ - chunk_start;

  // The MessageIndex records in channel-id order; the ChunkIndex (summary) points at each.
  std::sort(chunk_channels_.begin(), chunk_channels_.end());
  const std::uint64_t index_start = offset_;
  std::uint64_t index_length = 0;
  const std::size_t ci = beginRecord(chunk_indexes_, kChunkIndex);
  append(chunk_indexes_, chunk_start_time_);
  append(chunk_indexes_, chunk_end_time_);
  append(chunk_indexes_, chunk_start);
  append(chunk_indexes_, chunk_length);
  append(chunk_indexes_, static_cast<std::uint32_t>(10 * chunk_channels_.size()));
  for (const std::uint16_t id : chunk_channels_) {
    append(chunk_indexes_, id);
    append(chunk_indexes_, index_start + index_length);
    index_length += kMessageIndexBytes + 8 * channels_[id - 1u].index.size();
  }
  append(chunk_indexes_, index_length);
  appendString(chunk_indexes_, "");
  append(chunk_indexes_, static_cast<std::uint64_t>(chunk_.size()));  // compressed size: the same
  append(chunk_indexes_, static_cast<std::uint64_t>(chunk_.size()));
  endRecord(chunk_indexes_, ci);

  for (const std::uint16_t id : chunk_channels_) {
    Channel& ch = channels_[id - 1u];
    const std::size_t entries_bytes = 8 * ch.index.size();
    scratch_.clear();
    scratch_.push_back(kMessageIndex);
    append(scratch_, static_cast<std::uint64_t>(2 + 4 + entries_bytes));
    append(scratch_, id);
    append(scratch_, static_cast<std::uint32_t>(entries_bytes));
    put(scratch_.data(), scratch_.size());
    put(ch.index.data(), entries_bytes);
    ch.index.clear();
    ch.in_chunk = false;
  }
  for (Schema& s : schemas_) s.in_chunk = false;
  chunk_channels_.clear();
  chunk_.clear();
  chunk_messages_ = 0;
  ++chunk_count_;
}

void McapWriter::finish() {
  if (chunk_messages_ > 0) flushChunk();
  scratch_.clear();
  const std::size_t de = beginRecord(scratch_, kDataEnd);
  append(scratch_, crcFinal(crc_));  // data section CRC: from the leading magic up to DataEnd (docs/mcap.md)
  endRecord(scratch_, de);
  put(scratch_.data(), scratch_.size());

  const std::uint64_t summary_start = offset_;
  crc_ = kCrcInit;
  struct Group {
    Op op;
    std::uint64_t start, length;
  };
  std::array<Group, 4> groups{};
  std::size_t n_groups = 0;
  auto group = [&](Op op, std::uint64_t start) {
    if (offset_ > start) groups[n_groups++] = {op, start, offset_ - start};
  };
  std::uint64_t start = offset_;
  for (const Schema& s : schemas_)
    if (s.in_file) put(s.record.data(), s.record.size());
  group(kSchema, start);
  start = offset_;
  for (const Channel& c : channels_)
    if (c.in_file) put(c.record.data(), c.record.size());
  group(kChannel, start);

  start = offset_;
  scratch_.clear();
  const std::size_t st = beginRecord(scratch_, kStatistics);
  append(scratch_, message_count_);
  append(scratch_, schemas_in_file_);
  append(scratch_, static_cast<std::uint32_t>(channels_in_file_));
  append(scratch_, std::uint32_t{0});  // attachments
  append(scratch_, std::uint32_t{0});  // metadata
  append(scratch_, chunk_count_);
  append(scratch_, message_count_ ? start_time_ : std::uint64_t{0});
  append(scratch_, message_count_ ? end_time_ : std::uint64_t{0});
  append(scratch_, static_cast<std::uint32_t>(10 * channels_in_file_));
  for (std::size_t i = 0; i < channels_.size(); ++i)
    if (channels_[i].in_file) {
      append(scratch_, static_cast<std::uint16_t>(i + 1));
      append(scratch_, channels_[i].message_count);
    }
  endRecord(scratch_, st);
  put(scratch_.data(), scratch_.size());
  group(kStatistics, start);
  start = offset_;
  put(chunk_indexes_.data(), chunk_indexes_.size());
  group(kChunkIndex, start);

  const std::uint64_t summary_offset_start = offset_;
  scratch_.clear();
  for (std::size_t i = 0; i < n_groups; ++i) {
    const std::size_t so = beginRecord(scratch_, kSummaryOffset);
    scratch_.push_back(groups[i].op);
    append(scratch_, groups[i].start);
    append(scratch_, groups[i].length);
    endRecord(scratch_, so);
  }
  scratch_.push_back(kFooter);
  append(scratch_, static_cast<std::uint64_t>(kFooterBytes - 9));
  append(scratch_, summary_start);
  append(scratch_, summary_offset_start);
  put(scratch_.data(), scratch_.size());
  const std::uint32_t summary_crc = crcFinal(crc_);  // the summary through the footer's summary_offset_start
  put(&summary_crc, sizeof summary_crc);
  put(kMagic, sizeof kMagic);
  if (file_ && std::fclose(file_) != 0) status_ = Status::write_failed;
  file_ = nullptr;
}

void McapWriter::close() {
  if (status_ == Status::recording) finish();
  if (file_) std::fclose(file_);
  file_ = nullptr;
  status_ = Status::idle;
}

}  // namespace jetsim::telemetry
