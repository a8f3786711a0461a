// An MCAP recording writer (docs/mcap.md), written from the MCAP format specification (major version 0,
// "File Structure", "Records", "Serialization"): uncompressed chunks, a message index after each chunk, a summary
// section with statistics and chunk indexes, so that indexed readers can seek by time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace jetsim::telemetry {

/// Writes one MCAP file: magic, Header, Chunks (each followed by its MessageIndex records), DataEnd, the summary
/// (Schemas, Channels, Statistics, ChunkIndexes), SummaryOffsets, Footer, magic. Messages must come in
/// non-decreasing log time. In steady state write() allocates nothing: the chunk buffer and the per-channel index
/// entries keep their capacity from chunk to chunk; only the chunk index list, which grows with the file, grows
/// geometrically (docs/mcap.md "Cost"). Not thread safe.
class McapWriter {
 public:
  /// What the writer is doing. write() records only while `recording`.
  enum class Status {
    idle,         // never opened, or closed
    recording,    // open, messages are written
    size_limit,   // the next message would have passed the size limit: the file was finished, messages are dropped
    write_failed  // the file could not be written (disk full, …): messages are dropped, the file is not valid
  };

  static constexpr std::size_t kDefaultChunkSize = std::size_t{1} << 20;  // uncompressed records per chunk

  McapWriter() = default;
  ~McapWriter();  // close()
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Creates (truncates) `path` and writes the magic and the Header. Throws InputError naming the path when it
  /// cannot be opened, or when the writer has not been closed since the last open (also after the size limit).
  void open(const std::string& path, std::string_view profile = "", std::string_view library = "jetsim");
  /// Registers a schema (encoding e.g. "jsonschema"; data its text) and returns its id (1, 2, …). Its record goes
  /// into each chunk where one of its channels first appears, and into the summary. Throws InputError unless open.
  std::uint16_t addSchema(std::string_view name, std::string_view encoding, std::string_view data);
  /// Registers a channel on `schema_id` (0: no schema) and returns its id (1, 2, …). Throws InputError unless open
  /// or for an unknown schema id.
  std::uint16_t addChannel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// Appends one message. Returns false, and counts the message as dropped, once the size limit was reached or a
  /// write failed (status()). Throws InputError when not open, for an unknown channel id, or for a log time before
  /// the previous message's.
  bool write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             const void* data, std::size_t size);
  /// Finishes the file (last chunk, DataEnd, summary, footer, magic) and closes it; nothing when not open.
  void close();

  /// Uncompressed bytes of records per chunk before a new chunk starts (a larger message gets a chunk of its own).
  /// Takes effect from the next chunk. Throws InputError for 0.
  void setChunkSize(std::size_t bytes);
  /// The finished file never exceeds `bytes` (0: no limit): the message that would pass it finishes the file and
  /// stops the recording (docs/mcap.md "Size limit"). A limit below the size of the file without messages leaves
  /// that minimal file.
  void setSizeLimit(std::uint64_t bytes) { size_limit_ = bytes; }

  Status status() const { return status_; }
  const std::string& path() const { return path_; }
  std::uint64_t messageCount() const { return message_count_; }
  std::uint64_t droppedMessages() const { return dropped_; }
  std::uint32_t chunkCount() const { return chunk_count_; }
  /// Bytes written to the file so far (the current chunk is not among them until it is finished).
  std::uint64_t bytesWritten() const { return offset_; }

 private:
  struct Schema {
    std::vector<std::uint8_t> record;  // the serialized Schema record (opcode, length, content)
    bool in_chunk = false;
    bool in_file = false;
  };
  struct Channel {
    std::uint16_t schema_id = 0;
    std::vector<std::uint8_t> record;  // the serialized Channel record
    bool in_chunk = false;
    bool in_file = false;
    std::uint64_t message_count = 0;
    std::vector<std::uint64_t> index;  // this chunk's (log_time, offset) pairs, flattened
  };

  void requireOpen(const char* what) const;
  void put(const void* data, std::size_t size);
  std::uint64_t finishedSizeWith(const Channel& channel, std::size_t size) const;
  void appendToChunk(Channel& channel, std::uint16_t channel_id);
  void flushChunk();
  void finish();
  void fail();
  void reset();

  std::FILE* file_ = nullptr;
  std::string path_;
  Status status_ = Status::idle;
  std::size_t chunk_size_ = kDefaultChunkSize;
  std::uint64_t size_limit_ = 0;

  std::uint64_t offset_ = 0;                   // bytes written to the file
  std::uint32_t crc_ = 0;                      // running CRC (not finalized) of the data section, then of the summary
  std::vector<Schema> schemas_;                // id - 1
  std::vector<Channel> channels_;              // id - 1
  std::vector<std::uint8_t> chunk_;            // the current chunk's records
  std::vector<std::uint16_t> chunk_channels_;  // channel ids with messages in the current chunk, in first-use order
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
  std::uint64_t chunk_messages_ = 0;
  std::vector<std::uint8_t> chunk_indexes_;  // the summary's ChunkIndex records so far
  std::vector<std::uint8_t> scratch_;        // one MessageIndex or summary record at a time

  std::uint64_t message_count_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint32_t chunk_count_ = 0;
  std::uint64_t start_time_ = 0;  // of the messages written
  std::uint64_t end_time_ = 0;
  std::uint64_t last_time_ = 0;              // of the last message given, written or dropped: the order check
  std::uint64_t summary_schema_bytes_ = 0;   // Schema records the summary will hold
  std::uint64_t summary_channel_bytes_ = 0;  // Channel records the summary will hold
  std::uint16_t channels_in_file_ = 0;
  std::uint16_t schemas_in_file_ = 0;
};

}  // namespace jetsim::telemetry
