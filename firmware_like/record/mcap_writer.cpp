#include "firmware_like/record/mcap_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#define ZSTD_STATIC_LINKING_ONLY  // ZSTD_initStaticCCtx: a context that never allocates
#include <lz4frame.h>
#include <zstd.h>

namespace traverse::record {
namespace {

constexpr std::size_t kStagingBytes = 64 * 1024;
// Message record content before the data: channel u16, sequence u32, log and publish time u64.
constexpr std::size_t kMessageHeaderBytes = 2 + 4 + 8 + 8;

void put(std::vector<std::byte>& out, const void* p, std::size_t n) {
  if (n == 0)
    return;
  const std::size_t at = out.size();
  out.resize(at + n);
  std::memcpy(out.data() + at, p, n);
}
template <class T>
void put_le(std::vector<std::byte>& out, T v) {
  std::byte b[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i)
    b[i] = static_cast<std::byte>(static_cast<std::uint64_t>(v) >> (8 * i));
  put(out, b, sizeof(T));
}
void put_string(std::vector<std::byte>& out, std::string_view s) {
  put_le<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  put(out, s.data(), s.size());
}
// A whole record from its content.
std::vector<std::byte> make_record(Opcode op, const std::vector<std::byte>& content) {
  std::vector<std::byte> r;
  put_le<std::uint8_t>(r, static_cast<std::uint8_t>(op));
  put_le<std::uint64_t>(r, content.size());
  put(r, content.data(), content.size());
  return r;
}

template <class T>
void store_le(std::byte* p, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    p[i] = static_cast<std::byte>(static_cast<std::uint64_t>(v) >> (8 * i));
}

}  // namespace

const char* to_string(WriteStatus status) {
  switch (status) {
    case WriteStatus::kOk:
      return "ok";
    case WriteStatus::kNotOpen:
      return "no file open";
    case WriteStatus::kIo:
      return "write failed";
    case WriteStatus::kTooLarge:
      return "message larger than max_message_bytes";
    case WriteStatus::kCompress:
      return "compression failed";
    case WriteStatus::kBadChannel:
      return "no such channel";
    case WriteStatus::kFileFull:
      return "the file's chunk index is full";
  }
  return "?";
}

McapWriter::McapWriter() = default;

McapWriter::~McapWriter() {
  if (fd_ >= 0)
    end_file();
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::string_view data) {
  const std::uint16_t id = next_schema_id_++;
  std::vector<std::byte> c;
  put_le<std::uint16_t>(c, id);
  put_string(c, name);
  put_string(c, encoding);
  put_string(c, data);  // bytes, u32-length prefixed like a string
  schema_records_.push_back(make_record(Opcode::kSchema, c));
  return id;
}

std::uint16_t McapWriter::add_channel(
    std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
    std::span<const std::pair<std::string, std::string>> metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::vector<std::byte> c;
  put_le<std::uint16_t>(c, id);
  put_le<std::uint16_t>(c, schema_id);
  put_string(c, topic);
  put_string(c, message_encoding);
  std::vector<std::byte> map;
  for (const auto& [key, value] : metadata) {
    put_string(map, key);
    put_string(map, value);
  }
  put_le<std::uint32_t>(c, static_cast<std::uint32_t>(map.size()));
  put(c, map.data(), map.size());
  channel_records_.push_back(make_record(Opcode::kChannel, c));
  channels_.push_back(schema_id);
  return id;
}

void McapWriter::add_metadata(std::string_view name,
                              std::span<const std::pair<std::string, std::string>> pairs) {
  std::vector<std::byte> c;
  put_string(c, name);
  std::vector<std::byte> map;
  for (const auto& [key, value] : pairs) {
    put_string(map, key);
    put_string(map, value);
  }
  put_le<std::uint32_t>(c, static_cast<std::uint32_t>(map.size()));
  put(c, map.data(), map.size());
  metadata_records_.push_back(make_record(Opcode::kMetadata, c));
}

bool McapWriter::open(const McapWriterOptions& options, std::string& error) {
  options_ = options;
  opened_ = false;
  if (options.chunk_bytes < 1024 || options.chunk_bytes > (256u << 20) ||
      options.max_message_bytes < 1 || options.max_message_bytes > (256u << 20) ||
      options.max_messages_per_chunk < 1 || options.max_chunks_per_file < 1 || channels_.empty()) {
    error =
        "recorder: chunk_bytes 1 KiB..256 MiB, max_message_bytes 1 B..256 MiB, at least one "
        "message per chunk and chunk per file, and at least one channel";
    return false;
  }
  chunk_capacity_ =
      options.chunk_bytes + options.max_message_bytes + kRecordPrefixBytes + kMessageHeaderBytes;
  chunk_ = std::make_unique<std::byte[]>(chunk_capacity_);
  entries_ = std::make_unique<IndexEntry[]>(options.max_messages_per_chunk);
  switch (options.compression) {
    case Compression::kNone:
      compressed_capacity_ = 0;
      break;
    case Compression::kZstd: {
      compressed_capacity_ = ZSTD_compressBound(chunk_capacity_);
      const int level = std::clamp(options.zstd_level, 1, ZSTD_maxCLevel());
      options_.zstd_level = level;
      const std::size_t workspace = ZSTD_estimateCCtxSize(level);
      zstd_workspace_ = std::make_unique<std::byte[]>(workspace + 8);
      // The workspace must be 8-byte aligned: new[] of std::byte is at least that on our targets.
      zstd_ = ZSTD_initStaticCCtx(zstd_workspace_.get(), workspace);
      if (zstd_ == nullptr) {
        error = "recorder: zstd refused a static context";
        return false;
      }
      break;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t prefs{};
      compressed_capacity_ = LZ4F_compressFrameBound(chunk_capacity_, &prefs);
      break;
    }
  }
  if (compressed_capacity_ > 0)
    compressed_ = std::make_unique<std::byte[]>(compressed_capacity_);
  staging_ = std::make_unique<std::byte[]>(kStagingBytes);
  chunk_index_ = std::make_unique<ChunkIndexEntry[]>(options.max_chunks_per_file);
  index_offsets_ =
      std::make_unique<std::uint64_t[]>(options.max_chunks_per_file * channels_.size());
  file_channel_messages_ = std::make_unique<std::uint64_t[]>(channels_.size());
  opened_ = true;
  return true;
}

std::uint64_t McapWriter::channel_messages(std::uint16_t channel) const {
  return channel < channels_.size() && file_channel_messages_ ? file_channel_messages_[channel] : 0;
}

WriteStatus McapWriter::flush_staged() {
  std::size_t done = 0;
  while (done < staged_) {
    const ssize_t n = ::write(fd_, staging_.get() + done, staged_ - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      errno_ = n < 0 ? errno : EIO;
      return WriteStatus::kIo;
    }
    done += static_cast<std::size_t>(n);
    file_offset_ += static_cast<std::uint64_t>(n);
  }
  staged_ = 0;
  return WriteStatus::kOk;
}

WriteStatus McapWriter::emit(const void* bytes, std::size_t n) {
  crc_ = crc32_update(crc_, std::span(static_cast<const std::byte*>(bytes), n));
  if (staged_ + n <= kStagingBytes) {
    std::memcpy(staging_.get() + staged_, bytes, n);
    staged_ += n;
    return WriteStatus::kOk;
  }
  if (WriteStatus s = flush_staged(); s != WriteStatus::kOk)
    return s;
  const auto* p = static_cast<const std::byte*>(bytes);
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0 && errno == EINTR)
      continue;
    if (w <= 0) {
      errno_ = w < 0 ? errno : EIO;
      return WriteStatus::kIo;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
    file_offset_ += static_cast<std::uint64_t>(w);
  }
  return WriteStatus::kOk;
}

WriteStatus McapWriter::emit_u16(std::uint16_t v) {
  std::byte b[2];
  store_le(b, v);
  return emit(b, 2);
}
WriteStatus McapWriter::emit_u32(std::uint32_t v) {
  std::byte b[4];
  store_le(b, v);
  return emit(b, 4);
}
WriteStatus McapWriter::emit_u64(std::uint64_t v) {
  std::byte b[8];
  store_le(b, v);
  return emit(b, 8);
}
WriteStatus McapWriter::emit_string(std::string_view s) {
  if (WriteStatus st = emit_u32(static_cast<std::uint32_t>(s.size())); st != WriteStatus::kOk)
    return st;
  return emit(s.data(), s.size());
}
WriteStatus McapWriter::emit_record_start(Opcode op, std::uint64_t length) {
  if (WriteStatus st = emit_u8(static_cast<std::uint8_t>(op)); st != WriteStatus::kOk)
    return st;
  return emit_u64(length);
}

WriteStatus McapWriter::begin_file(const char* path) {
  if (!opened_)
    return WriteStatus::kNotOpen;
  if (fd_ >= 0)
    end_file();
  fd_ = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    errno_ = errno;
    return WriteStatus::kIo;
  }
  staged_ = 0;
  file_offset_ = 0;
  crc_ = 0;
  chunk_length_ = 0;
  entry_count_ = 0;
  chunk_count_ = 0;
  file_messages_ = 0;
  file_start_time_ = 0;
  file_end_time_ = 0;
  std::fill_n(file_channel_messages_.get(), channels_.size(), 0);
  std::fill_n(index_offsets_.get(), options_.max_chunks_per_file * channels_.size(), 0);
  WriteStatus s = emit(kMcapMagic, sizeof(kMcapMagic));
  const std::string_view profile(kMcapProfile);
  const std::string_view library(options_.library);
  if (s == WriteStatus::kOk)
    s = emit_record_start(Opcode::kHeader, 8 + profile.size() + library.size());
  if (s == WriteStatus::kOk)
    s = emit_string(profile);
  if (s == WriteStatus::kOk)
    s = emit_string(library);
  for (const std::vector<std::byte>& r : schema_records_) {
    if (s == WriteStatus::kOk)
      s = emit(r.data(), r.size());
  }
  for (const std::vector<std::byte>& r : channel_records_) {
    if (s == WriteStatus::kOk)
      s = emit(r.data(), r.size());
  }
  for (const std::vector<std::byte>& r : metadata_records_) {
    if (s == WriteStatus::kOk)
      s = emit(r.data(), r.size());
  }
  if (s == WriteStatus::kOk)
    s = flush_staged();
  return s;
}

WriteStatus McapWriter::write_message(std::uint16_t channel, std::uint32_t sequence,
                                      std::uint64_t log_time, std::uint64_t publish_time,
                                      std::span<const std::byte> data) {
  if (fd_ < 0)
    return WriteStatus::kNotOpen;
  if (channel >= channels_.size())
    return WriteStatus::kBadChannel;
  if (data.size() > options_.max_message_bytes)
    return WriteStatus::kTooLarge;
  const std::size_t record = kRecordPrefixBytes + kMessageHeaderBytes + data.size();
  if (chunk_length_ > 0 && (chunk_length_ + record > options_.chunk_bytes ||
                            entry_count_ >= options_.max_messages_per_chunk)) {
    if (WriteStatus s = flush_chunk(); s != WriteStatus::kOk)
      return s;
  }
  if (file_full())
    return WriteStatus::kFileFull;
  std::byte* p = chunk_.get() + chunk_length_;
  store_le<std::uint8_t>(p, static_cast<std::uint8_t>(Opcode::kMessage));
  store_le<std::uint64_t>(p + 1, kMessageHeaderBytes + data.size());
  store_le<std::uint16_t>(p + 9, channel);
  store_le<std::uint32_t>(p + 11, sequence);
  store_le<std::uint64_t>(p + 15, log_time);
  store_le<std::uint64_t>(p + 23, publish_time);
  if (!data.empty())
    std::memcpy(p + 31, data.data(), data.size());
  entries_[entry_count_++] = IndexEntry{channel, log_time, chunk_length_};
  if (chunk_length_ == 0) {
    chunk_start_time_ = log_time;
    chunk_end_time_ = log_time;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  chunk_length_ += record;
  if (file_messages_ == 0)
    file_start_time_ = file_end_time_ = log_time;
  file_start_time_ = std::min(file_start_time_, log_time);
  file_end_time_ = std::max(file_end_time_, log_time);
  ++file_messages_;
  ++file_channel_messages_[channel];
  return WriteStatus::kOk;
}

std::size_t McapWriter::compress(std::size_t& out_size) {
  switch (options_.compression) {
    case Compression::kNone:
      out_size = chunk_length_;
      return 1;
    case Compression::kZstd: {
      const std::size_t n =
          ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.get(), compressed_capacity_,
                            chunk_.get(), chunk_length_, options_.zstd_level);
      if (ZSTD_isError(n) != 0u)
        return 0;
      out_size = n;
      return 1;
    }
    case Compression::kLz4: {
      // LZ4F_compressFrame keeps its context on the stack and, with its defaults (auto flush,
      // fast level), allocates nothing.
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = chunk_length_;
      const std::size_t n = LZ4F_compressFrame(compressed_.get(), compressed_capacity_,
                                               chunk_.get(), chunk_length_, &prefs);
      if (LZ4F_isError(n) != 0u)
        return 0;
      out_size = n;
      return 1;
    }
  }
  return 0;
}

WriteStatus McapWriter::flush_chunk() {
  if (fd_ < 0)
    return WriteStatus::kNotOpen;
  if (chunk_length_ == 0)
    return WriteStatus::kOk;
  if (file_full())
    return WriteStatus::kFileFull;
  std::size_t stored = 0;
  if (compress(stored) == 0)
    return WriteStatus::kCompress;
  const std::byte* data =
      options_.compression == Compression::kNone ? chunk_.get() : compressed_.get();
  const std::uint32_t uncompressed_crc =
      crc32_update(0, std::span<const std::byte>(chunk_.get(), chunk_length_));
  const std::string_view compression(compression_name(options_.compression));
  const std::uint64_t content = 8 + 8 + 8 + 4 + 4 + compression.size() + 8 + stored;
  ChunkIndexEntry& ci = chunk_index_[chunk_count_];
  ci.start_time = chunk_start_time_;
  ci.end_time = chunk_end_time_;
  ci.offset = file_offset_ + staged_;
  ci.length = kRecordPrefixBytes + content;
  ci.compressed_size = stored;
  ci.uncompressed_size = chunk_length_;
  WriteStatus s = emit_record_start(Opcode::kChunk, content);
  if (s == WriteStatus::kOk)
    s = emit_u64(chunk_start_time_);
  if (s == WriteStatus::kOk)
    s = emit_u64(chunk_end_time_);
  if (s == WriteStatus::kOk)
    s = emit_u64(chunk_length_);
  if (s == WriteStatus::kOk)
    s = emit_u32(uncompressed_crc);
  if (s == WriteStatus::kOk)
    s = emit_string(compression);
  if (s == WriteStatus::kOk)
    s = emit_u64(stored);
  if (s == WriteStatus::kOk)
    s = emit(data, stored);
  // One MessageIndex per channel with messages in the chunk, in channel order.
  const std::uint64_t index_start = file_offset_ + staged_;
  std::uint64_t* offsets = index_offsets_.get() + chunk_count_ * channels_.size();
  for (std::uint16_t c = 0; c < channels_.size() && s == WriteStatus::kOk; ++c) {
    std::uint32_t count = 0;
    for (std::size_t i = 0; i < entry_count_; ++i)
      count += entries_[i].channel == c ? 1u : 0u;
    if (count == 0)
      continue;
    offsets[c] = file_offset_ + staged_;
    s = emit_record_start(Opcode::kMessageIndex, 2 + 4 + 16ull * count);
    if (s == WriteStatus::kOk)
      s = emit_u16(c);
    if (s == WriteStatus::kOk)
      s = emit_u32(16u * count);
    for (std::size_t i = 0; i < entry_count_ && s == WriteStatus::kOk; ++i) {
      if (entries_[i].channel != c)
        continue;
      s = emit_u64(entries_[i].log_time);
      if (s == WriteStatus::kOk)
        s = emit_u64(entries_[i].offset);
    }
  }
  ci.index_length = file_offset_ + staged_ - index_start;
  // The chunk and its index reach the kernel now, whole.
  if (s == WriteStatus::kOk)
    s = flush_staged();
  if (s != WriteStatus::kOk)
    return s;
  ++chunk_count_;
  chunk_length_ = 0;
  entry_count_ = 0;
  return WriteStatus::kOk;
}

WriteStatus McapWriter::write_summary() {
  const std::size_t channel_total = channels_.size();
  // DataEnd: the CRC of every byte before it (the magic, the Header and the data records).
  WriteStatus s = emit_record_start(Opcode::kDataEnd, 4);
  if (s == WriteStatus::kOk)
    s = emit_u32(crc_);
  const std::uint64_t summary_start = file_offset_ + staged_;
  crc_ = 0;  // from here on: the summary's CRC
  const std::uint64_t schema_start = summary_start;
  for (const std::vector<std::byte>& r : schema_records_) {
    if (s == WriteStatus::kOk)
      s = emit(r.data(), r.size());
  }
  const std::uint64_t channel_start = file_offset_ + staged_;
  for (const std::vector<std::byte>& r : channel_records_) {
    if (s == WriteStatus::kOk)
      s = emit(r.data(), r.size());
  }
  const std::uint64_t statistics_start = file_offset_ + staged_;
  std::uint32_t counted_channels = 0;
  for (std::size_t c = 0; c < channel_total; ++c)
    counted_channels += file_channel_messages_[c] > 0 ? 1u : 0u;
  if (s == WriteStatus::kOk)
    s = emit_record_start(Opcode::kStatistics,
                          8 + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4 + 10ull * counted_channels);
  if (s == WriteStatus::kOk)
    s = emit_u64(file_messages_);
  if (s == WriteStatus::kOk)
    s = emit_u16(static_cast<std::uint16_t>(schema_records_.size()));
  if (s == WriteStatus::kOk)
    s = emit_u32(static_cast<std::uint32_t>(channel_total));
  if (s == WriteStatus::kOk)
    s = emit_u32(0);  // attachments
  if (s == WriteStatus::kOk)
    s = emit_u32(0);  // metadata
  if (s == WriteStatus::kOk)
    s = emit_u32(static_cast<std::uint32_t>(chunk_count_));
  if (s == WriteStatus::kOk)
    s = emit_u64(file_start_time_);
  if (s == WriteStatus::kOk)
    s = emit_u64(file_end_time_);
  if (s == WriteStatus::kOk)
    s = emit_u32(10u * counted_channels);
  for (std::uint16_t c = 0; c < channel_total && s == WriteStatus::kOk; ++c) {
    if (file_channel_messages_[c] == 0)
      continue;
    s = emit_u16(c);
    if (s == WriteStatus::kOk)
      s = emit_u64(file_channel_messages_[c]);
  }
  const std::uint64_t chunk_index_start = file_offset_ + staged_;
  const std::string_view compression(compression_name(options_.compression));
  for (std::size_t k = 0; k < chunk_count_ && s == WriteStatus::kOk; ++k) {
    const ChunkIndexEntry& ci = chunk_index_[k];
    const std::uint64_t* offsets = index_offsets_.get() + k * channel_total;
    std::uint32_t indexed = 0;
    for (std::size_t c = 0; c < channel_total; ++c)
      indexed += offsets[c] != 0 ? 1u : 0u;
    s = emit_record_start(Opcode::kChunkIndex,
                          8 + 8 + 8 + 8 + 4 + 10ull * indexed + 8 + 4 + compression.size() + 8 + 8);
    if (s == WriteStatus::kOk)
      s = emit_u64(ci.start_time);
    if (s == WriteStatus::kOk)
      s = emit_u64(ci.end_time);
    if (s == WriteStatus::kOk)
      s = emit_u64(ci.offset);
    if (s == WriteStatus::kOk)
      s = emit_u64(ci.length);
    if (s == WriteStatus::kOk)
      s = emit_u32(10u * indexed);
    for (std::uint16_t c = 0; c < channel_total && s == WriteStatus::kOk; ++c) {
      if (offsets[c] == 0)
        continue;
      s = emit_u16(c);
      if (s == WriteStatus::kOk)
        s = emit_u64(offsets[c]);
    }
    if (s == WriteStatus::kOk)
      s = emit_u64(ci.index_length);
    if (s == WriteStatus::kOk)
      s = emit_string(compression);
    if (s == WriteStatus::kOk)
      s = emit_u64(ci.compressed_size);
    if (s == WriteStatus::kOk)
      s = emit_u64(ci.uncompressed_size);
  }
  const std::uint64_t summary_end = file_offset_ + staged_;
  // SummaryOffset records: where each group of the summary starts and how long it is.
  const struct {
    Opcode op;
    std::uint64_t start;
    std::uint64_t end;
  } groups[] = {{Opcode::kSchema, schema_start, channel_start},
                {Opcode::kChannel, channel_start, statistics_start},
                {Opcode::kStatistics, statistics_start, chunk_index_start},
                {Opcode::kChunkIndex, chunk_index_start, summary_end}};
  const std::uint64_t summary_offset_start = summary_end;
  for (const auto& g : groups) {
    if (g.end == g.start || s != WriteStatus::kOk)
      continue;
    s = emit_record_start(Opcode::kSummaryOffset, 1 + 8 + 8);
    if (s == WriteStatus::kOk)
      s = emit_u8(static_cast<std::uint8_t>(g.op));
    if (s == WriteStatus::kOk)
      s = emit_u64(g.start);
    if (s == WriteStatus::kOk)
      s = emit_u64(g.end - g.start);
  }
  // The footer's CRC covers the summary, the summary offsets and the footer up to the CRC.
  if (s == WriteStatus::kOk)
    s = emit_record_start(Opcode::kFooter, kFooterContentBytes);
  if (s == WriteStatus::kOk)
    s = emit_u64(summary_start);
  if (s == WriteStatus::kOk)
    s = emit_u64(summary_offset_start);
  if (s == WriteStatus::kOk)
    s = emit_u32(crc_);
  if (s == WriteStatus::kOk)
    s = emit(kMcapMagic, sizeof(kMcapMagic));
  if (s == WriteStatus::kOk)
    s = flush_staged();
  return s;
}

WriteStatus McapWriter::end_file() {
  if (fd_ < 0)
    return WriteStatus::kNotOpen;
  WriteStatus s = flush_chunk();
  if (s == WriteStatus::kOk)
    s = write_summary();
  ::close(fd_);
  fd_ = -1;
  return s;
}

}  // namespace traverse::record
