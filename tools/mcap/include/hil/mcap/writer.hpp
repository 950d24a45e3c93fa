// The small MCAP writer `hil export --mcap` needs (MCAP is not packaged in Debian):
// schemas, channels, messages in uncompressed chunks with their message indexes,
// metadata, and the summary (schemas, channels, statistics, chunk and metadata indexes,
// summary offsets) so indexed readers (Foxglove, PlotJuggler, @mcap/core's
// McapIndexedReader) seek without scanning. CRCs are written for the data section, each
// chunk and the summary. Format: https://mcap.dev/spec (major version 0).
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace hil::mcap {

class Writer {
 public:
  /// Creates `file`. Throws std::runtime_error naming the file when it cannot.
  explicit Writer(const std::string& file, const std::string& library = "hil");
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// A schema; returns its id (from 1).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A channel on `schema` (0: none); returns its id.
  std::uint16_t add_channel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// A message; log_time and publish_time in ns. Throws std::runtime_error on a write error.
  void add_message(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, const std::string& data);
  /// A metadata record (name and key-value pairs).
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& entries);
  /// Writes the last chunk, the summary and the footer. Throws std::runtime_error when
  /// the file could not be written in full (the destructor closes without throwing).
  void close();

  std::uint64_t messages() const { return message_count_; }

 private:
  struct ChunkIndex {
    std::uint64_t start = 0, end = 0, offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0, size = 0;
  };
  void write(const std::string& bytes);
  void flush_chunk();

  std::string file_;
  std::ofstream out_;
  std::uint64_t pos_ = 0;
  std::uint32_t crc_ = 0;          // running CRC32 of every byte written (the data section's)
  std::uint32_t summary_crc_ = 0;  // of the bytes written since the summary started
  bool in_summary_ = false;
  bool closed_ = false;
  std::vector<std::string> schemas_, channels_;  // their records, for the summary
  std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_offsets_;
  std::vector<std::string> metadata_names_;
  std::vector<ChunkIndex> chunks_;
  // The chunk being built.
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  // Statistics.
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
};

/// CRC-32 (IEEE 802.3, as MCAP uses it) of `n` bytes, continuing from `crc`.
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

}  // namespace hil::mcap
