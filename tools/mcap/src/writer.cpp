#include "hil/mcap/writer.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <stdexcept>

namespace hil::mcap {

namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::size_t kChunkSize = 1 << 20;  // uncompressed bytes per chunk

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
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian serialization (https://mcap.dev/spec#serialization).
void u8(std::string& b, std::uint8_t v) { b.push_back(static_cast<char>(v)); }
void u16(std::string& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void u32(std::string& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void u64(std::string& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void str(std::string& b, const std::string& s) {
  u32(b, static_cast<std::uint32_t>(s.size()));
  b += s;
}
void map_ss(std::string& b, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    str(body, k);
    str(body, v);
  }
  str(b, body);  // a map is its byte length, then its entries
}
std::string record(std::uint8_t op, const std::string& content) {
  std::string r;
  u8(r, op);
  u64(r, content.size());
  return r + content;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

Writer::Writer(const std::string& file, const std::string& library) : file_(file) {
  out_.open(file, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot create " + file);
  write(std::string(kMagic, sizeof kMagic));
  std::string h;
  str(h, "");  // profile: none of the well-known ones (ros1, ros2) applies
  str(h, library);
  write(record(kHeader, h));
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
  }
}

void Writer::write(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw std::runtime_error("cannot write " + file_ + " (disk full or read-only?)");
  crc_ = crc32(bytes.data(), bytes.size(), crc_);
  if (in_summary_) summary_crc_ = crc32(bytes.data(), bytes.size(), summary_crc_);
  pos_ += bytes.size();
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  std::string s;
  u16(s, id);
  str(s, name);
  str(s, encoding);
  str(s, data);
  schemas_.push_back(record(kSchema, s));
  chunk_ += schemas_.back();
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::string c;
  u16(c, id);
  u16(c, schema);
  str(c, topic);
  str(c, message_encoding);
  map_ss(c, metadata);
  channels_.push_back(record(kChannel, c));
  chunk_ += channels_.back();
  channel_counts_[id] = 0;
  return id;
}

void Writer::add_message(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time_ns,
                         std::uint64_t publish_time_ns, const std::string& data) {
  std::string m;
  u16(m, channel);
  u32(m, sequence);
  u64(m, log_time_ns);
  u64(m, publish_time_ns);
  m += data;
  chunk_index_[channel].push_back({log_time_ns, chunk_.size()});
  chunk_ += record(kMessage, m);
  if (!chunk_has_messages_ || log_time_ns < chunk_start_) chunk_start_ = log_time_ns;
  if (!chunk_has_messages_ || log_time_ns > chunk_end_) chunk_end_ = log_time_ns;
  chunk_has_messages_ = true;
  if (message_count_ == 0 || log_time_ns < first_time_) first_time_ = log_time_ns;
  if (message_count_ == 0 || log_time_ns > last_time_) last_time_ = log_time_ns;
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= kChunkSize) flush_chunk();
}

void Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& entries) {
  flush_chunk();  // metadata records are not allowed inside chunks
  std::string m;
  str(m, name);
  map_ss(m, entries);
  const std::string r = record(kMetadata, m);
  metadata_offsets_.push_back({pos_, r.size()});
  metadata_names_.push_back(name);
  write(r);
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci;
  ci.start = chunk_has_messages_ ? chunk_start_ : 0;
  ci.end = chunk_has_messages_ ? chunk_end_ : 0;
  ci.offset = pos_;
  std::string c;
  u64(c, ci.start);
  u64(c, ci.end);
  u64(c, chunk_.size());
  u32(c, crc32(chunk_.data(), chunk_.size()));
  str(c, "");  // no compression
  u64(c, chunk_.size());
  c += chunk_;
  const std::string r = record(kChunk, c);
  ci.length = r.size();
  ci.size = chunk_.size();
  write(r);
  const std::uint64_t index_start = pos_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string mi;
    u16(mi, channel);
    u32(mi, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      u64(mi, t);
      u64(mi, off);
    }
    ci.index_offsets[channel] = pos_;
    write(record(kMessageIndex, mi));
  }
  ci.index_length = pos_ - index_start;
  chunks_.push_back(ci);
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  flush_chunk();
  std::string de;
  u32(de, crc_);
  write(record(kDataEnd, de));

  // Summary: every group of one opcode together, each found by a summary offset.
  const std::uint64_t summary_start = pos_;
  summary_crc_ = 0;
  in_summary_ = true;
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = pos_;
    for (const auto& r : records) write(r);
    groups.push_back({op, start, pos_ - start});
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  {
    std::string s;
    u64(s, message_count_);
    u16(s, static_cast<std::uint16_t>(schemas_.size()));
    u32(s, static_cast<std::uint32_t>(channels_.size()));
    u32(s, 0);  // attachments
    u32(s, static_cast<std::uint32_t>(metadata_names_.size()));
    u32(s, static_cast<std::uint32_t>(chunks_.size()));
    u64(s, message_count_ ? first_time_ : 0);
    u64(s, message_count_ ? last_time_ : 0);
    std::string counts;
    for (const auto& [ch, n] : channel_counts_) {
      u16(counts, ch);
      u64(counts, n);
    }
    str(s, counts);
    group(kStatistics, {record(kStatistics, s)});
  }
  std::vector<std::string> chunk_indexes;
  for (const auto& ci : chunks_) {
    std::string r;
    u64(r, ci.start);
    u64(r, ci.end);
    u64(r, ci.offset);
    u64(r, ci.length);
    std::string offsets;
    for (const auto& [ch, off] : ci.index_offsets) {
      u16(offsets, ch);
      u64(offsets, off);
    }
    str(r, offsets);
    u64(r, ci.index_length);
    str(r, "");
    u64(r, ci.size);  // compressed size: uncompressed
    u64(r, ci.size);
    chunk_indexes.push_back(record(kChunkIndex, r));
  }
  group(kChunkIndex, chunk_indexes);
  std::vector<std::string> metadata_indexes;
  for (std::size_t i = 0; i < metadata_names_.size(); ++i) {
    std::string r;
    u64(r, metadata_offsets_[i].first);
    u64(r, metadata_offsets_[i].second);
    str(r, metadata_names_[i]);
    metadata_indexes.push_back(record(kMetadataIndex, r));
  }
  group(kMetadataIndex, metadata_indexes);
  const std::uint64_t offsets_start = pos_;
  for (const auto& g : groups) {
    std::string r;
    u8(r, g.op);
    u64(r, g.start);
    u64(r, g.length);
    write(record(kSummaryOffset, r));
  }
  // Footer: the summary CRC runs from the summary start through summary_offset_start.
  std::string footer;
  u8(footer, kFooter);
  u64(footer, 8 + 8 + 4);
  u64(footer, summary_start);
  u64(footer, offsets_start);
  const std::uint32_t summary_crc = crc32(footer.data(), footer.size(), summary_crc_);
  u32(footer, summary_crc);
  write(footer);
  write(std::string(kMagic, sizeof kMagic));
  out_.close();
  if (!out_) throw std::runtime_error("cannot write " + file_ + " (disk full or read-only?)");
}

}  // namespace hil::mcap
