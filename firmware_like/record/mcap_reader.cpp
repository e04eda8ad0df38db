#include "firmware_like/record/mcap_reader.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

#include <lz4frame.h>
#include <zstd.h>

#include "firmware_like/record/mcap_format.hpp"

namespace traverse::record {
namespace {

// Bounds-checked little-endian reads over a span; a read past the end sets `bad` and yields 0.
class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> bytes) : bytes_(bytes) {}
  bool bad() const { return bad_; }
  std::size_t left() const { return bytes_.size() - at_; }
  std::size_t at() const { return at_; }
  template <class T>
  T le() {
    if (left() < sizeof(T)) {
      bad_ = true;
      at_ = bytes_.size();
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= std::uint64_t{std::to_integer<std::uint8_t>(bytes_[at_ + i])} << (8 * i);
    at_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::span<const std::byte> take(std::uint64_t n) {
    if (n > left()) {
      bad_ = true;
      at_ = bytes_.size();
      return {};
    }
    const auto out = bytes_.subspan(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return out;
  }
  std::string string() {
    const auto n = le<std::uint32_t>();
    const auto s = take(n);
    return std::string(reinterpret_cast<const char*>(s.data()), s.size());
  }

 private:
  std::span<const std::byte> bytes_;
  std::size_t at_ = 0;
  bool bad_ = false;
};

bool parse_schema(std::span<const std::byte> content, McapSchema& s) {
  Cursor c(content);
  s.id = c.le<std::uint16_t>();
  s.name = c.string();
  s.encoding = c.string();
  s.data = c.string();
  return !c.bad() && s.id != 0;
}

bool parse_metadata(std::span<const std::byte> content, McapMetadata& out) {
  Cursor c(content);
  out.name = c.string();
  Cursor map(c.take(c.le<std::uint32_t>()));
  while (!c.bad() && !map.bad() && map.left() > 0) {
    std::string key = map.string();
    std::string value = map.string();
    if (!map.bad())
      out.pairs.emplace_back(std::move(key), std::move(value));
  }
  return !c.bad() && !map.bad();
}

bool parse_channel(std::span<const std::byte> content, McapChannel& ch) {
  Cursor c(content);
  ch.id = c.le<std::uint16_t>();
  ch.schema_id = c.le<std::uint16_t>();
  ch.topic = c.string();
  ch.message_encoding = c.string();
  Cursor map(c.take(c.le<std::uint32_t>()));
  while (!c.bad() && !map.bad() && map.left() > 0) {
    std::string key = map.string();
    std::string value = map.string();
    if (!map.bad())
      ch.metadata.emplace_back(std::move(key), std::move(value));
  }
  return !c.bad() && !map.bad();
}

class Reader {
 public:
  Reader(std::span<const std::byte> file, McapRecording& out, const McapReadLimits& limits)
      : file_(file), out_(out), limits_(limits) {}

  bool add_schema(std::span<const std::byte> content, std::string& why) {
    McapSchema s;
    if (!parse_schema(content, s)) {
      why = "a Schema record is malformed";
      return false;
    }
    if (const McapSchema* old = out_.schema(s.id)) {
      if (old->name != s.name || old->encoding != s.encoding || old->data != s.data) {
        why = "schema " + std::to_string(s.id) + " is defined twice, differently";
        return false;
      }
      return true;
    }
    out_.schemas.push_back(std::move(s));
    return true;
  }

  bool add_channel(std::span<const std::byte> content, std::string& why) {
    McapChannel ch;
    if (!parse_channel(content, ch)) {
      why = "a Channel record is malformed";
      return false;
    }
    if (ch.schema_id != 0 && out_.schema(ch.schema_id) == nullptr) {
      why = "channel " + std::to_string(ch.id) + " names schema " + std::to_string(ch.schema_id) +
            ", which is not defined before it";
      return false;
    }
    if (const McapChannel* old = out_.channel(ch.id)) {
      if (old->topic != ch.topic || old->schema_id != ch.schema_id ||
          old->message_encoding != ch.message_encoding) {
        why = "channel " + std::to_string(ch.id) + " is defined twice, differently";
        return false;
      }
      return true;
    }
    out_.channels.push_back(std::move(ch));
    return true;
  }

  bool add_message(std::span<const std::byte> content, std::string& why) {
    Cursor c(content);
    McapMessage m;
    m.channel = c.le<std::uint16_t>();
    m.sequence = c.le<std::uint32_t>();
    m.log_time = c.le<std::uint64_t>();
    m.publish_time = c.le<std::uint64_t>();
    if (c.bad()) {
      why = "a Message record is shorter than its header";
      return false;
    }
    if (out_.channel(m.channel) == nullptr) {
      why = "a message on channel " + std::to_string(m.channel) + ", which is not defined";
      return false;
    }
    const auto data = c.take(c.left());
    if (out_.payload.size() + data.size() > limits_.max_payload_bytes) {
      why = "the messages exceed the reader's limit of " +
            std::to_string(limits_.max_payload_bytes) + " bytes";
      return false;
    }
    m.data_offset = out_.payload.size();
    m.data_size = data.size();
    out_.payload.insert(out_.payload.end(), data.begin(), data.end());
    out_.messages.push_back(m);
    return true;
  }

  // The records inside a chunk (decompressed): Schema, Channel and Message only.
  bool read_chunk_records(std::span<const std::byte> records, std::string& why) {
    Cursor c(records);
    while (c.left() > 0) {
      const auto op = static_cast<Opcode>(c.le<std::uint8_t>());
      const std::uint64_t length = c.le<std::uint64_t>();
      const auto content = c.take(length);
      if (c.bad()) {
        why = "a record inside a chunk runs past the chunk's end";
        return false;
      }
      bool ok = true;
      switch (op) {
        case Opcode::kSchema:
          ok = add_schema(content, why);
          break;
        case Opcode::kChannel:
          ok = add_channel(content, why);
          break;
        case Opcode::kMessage:
          ok = add_message(content, why);
          break;
        default:
          why = "a chunk holds a record of opcode " + std::to_string(static_cast<unsigned>(op)) +
                " (only schemas, channels, messages)";
          return false;
      }
      if (!ok)
        return false;
    }
    return true;
  }

  // One Chunk record's content: decompress, check size and CRC, then its records. On failure
  // nothing of the chunk is kept.
  bool read_chunk(std::span<const std::byte> content, std::uint64_t end, std::string& why) {
    Cursor c(content);
    c.le<std::uint64_t>();  // message_start_time
    c.le<std::uint64_t>();  // message_end_time
    const std::uint64_t uncompressed_size = c.le<std::uint64_t>();
    const std::uint32_t uncompressed_crc = c.le<std::uint32_t>();
    const std::string compression_text = c.string();
    const std::uint64_t stored_size = c.le<std::uint64_t>();
    const auto stored = c.take(stored_size);
    if (c.bad()) {
      why = "a Chunk record is malformed";
      return false;
    }
    Compression compression;
    if (!compression_from_name(compression_text.data(), compression_text.size(), compression)) {
      why = "a chunk is compressed with \"" + compression_text + "\" (known: none, zstd, lz4)";
      return false;
    }
    if (uncompressed_size > limits_.max_chunk_bytes) {
      why = "a chunk claims " + std::to_string(uncompressed_size) + " bytes, over the limit of " +
            std::to_string(limits_.max_chunk_bytes);
      return false;
    }
    std::span<const std::byte> records = stored;
    if (compression != Compression::kNone) {
      scratch_.resize(static_cast<std::size_t>(uncompressed_size));
      if (!decompress(compression, stored, scratch_, why))
        return false;
      records = scratch_;
    } else if (stored.size() != uncompressed_size) {
      why = "an uncompressed chunk's records are not its uncompressed_size long";
      return false;
    }
    if (uncompressed_crc != 0 && crc32_update(0, records) != uncompressed_crc) {
      why = "a chunk's CRC does not match its records";
      return false;
    }
    const std::size_t schemas = out_.schemas.size(), channels = out_.channels.size(),
                      messages = out_.messages.size(), payload = out_.payload.size();
    if (!read_chunk_records(records, why)) {
      out_.schemas.resize(schemas);
      out_.channels.resize(channels);
      out_.messages.resize(messages);
      out_.payload.resize(payload);
      return false;
    }
    ++out_.chunks;
    out_.chunk_ends.emplace_back(end, out_.messages.size());
    return true;
  }

  static bool decompress(Compression compression, std::span<const std::byte> in,
                         std::vector<std::byte>& out, std::string& why) {
    if (compression == Compression::kZstd) {
      const unsigned long long frame = ZSTD_getFrameContentSize(in.data(), in.size());
      if (frame != ZSTD_CONTENTSIZE_UNKNOWN && frame != out.size()) {
        why = "a zstd chunk's frame size is not the chunk's uncompressed_size";
        return false;
      }
      const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
      if (ZSTD_isError(n) != 0u || n != out.size()) {
        why = "a zstd chunk does not decompress to its uncompressed_size";
        return false;
      }
      return true;
    }
    LZ4F_dctx* dctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION)) != 0u) {
      why = "lz4 cannot make a decompression context";
      return false;
    }
    std::size_t in_at = 0, out_at = 0;
    bool ok = true;
    for (;;) {
      std::size_t in_n = in.size() - in_at, out_n = out.size() - out_at;
      const std::size_t hint =
          LZ4F_decompress(dctx, out.data() + out_at, &out_n, in.data() + in_at, &in_n, nullptr);
      if (LZ4F_isError(hint) != 0u) {
        ok = false;
        break;
      }
      in_at += in_n;
      out_at += out_n;
      if (hint == 0)
        break;  // the frame is complete
      if (in_n == 0 && out_n == 0) {
        ok = false;  // no progress: input ended early or the output is too small
        break;
      }
    }
    LZ4F_freeDecompressionContext(dctx);
    if (!ok || out_at != out.size() || in_at != in.size()) {
      why = "an lz4 chunk does not decompress to its uncompressed_size";
      return false;
    }
    return true;
  }

  // Record by record from the start: the damaged-file path (and the fallback when the summary
  // is unusable).
  void read_linear() {
    out_.schemas.clear();
    out_.channels.clear();
    out_.metadata.clear();
    out_.messages.clear();
    out_.payload.clear();
    out_.chunks = 0;
    out_.chunk_ends.clear();
    out_.good_bytes = 0;
    out_.complete = false;
    Cursor c(file_);
    const auto magic = c.take(sizeof(kMcapMagic));
    if (c.bad() || std::memcmp(magic.data(), kMcapMagic, sizeof(kMcapMagic)) != 0) {
      out_.problem = "not an MCAP file (no magic at the start)";
      return;
    }
    bool header = false;
    for (;;) {
      const std::size_t start = c.at();
      if (c.left() == 0) {
        out_.problem =
            "the file ends after " + std::to_string(start) + " bytes without a footer (cut short)";
        return;
      }
      const auto op = static_cast<Opcode>(c.le<std::uint8_t>());
      const std::uint64_t length = c.le<std::uint64_t>();
      const auto content = c.take(length);
      if (c.bad()) {
        out_.problem = "the file ends inside a record at byte " + std::to_string(start) +
                       " (cut short); read up to the last whole chunk";
        return;
      }
      if (!header && op != Opcode::kHeader) {
        out_.problem = "the first record is not a Header";
        return;
      }
      std::string why;
      bool ok = true;
      switch (op) {
        case Opcode::kHeader: {
          if (header) {
            ok = false;
            why = "a second Header record";
            break;
          }
          Cursor h(content);
          out_.profile = h.string();
          out_.library = h.string();
          ok = !h.bad();
          why = "the Header record is malformed";
          header = true;
          break;
        }
        case Opcode::kSchema:
          ok = add_schema(content, why);
          break;
        case Opcode::kChannel:
          ok = add_channel(content, why);
          break;
        case Opcode::kMessage:
          ok = add_message(content, why);
          break;
        case Opcode::kChunk:
          ok = read_chunk(content, c.at(), why);
          break;
        case Opcode::kMetadata: {
          McapMetadata m;
          ok = parse_metadata(content, m);
          why = "a Metadata record is malformed";
          if (ok)
            out_.metadata.push_back(std::move(m));
          break;
        }
        case Opcode::kDataEnd:
          // The data section is whole; what follows is the summary, unusable if we are here.
          out_.good_bytes = c.at();
          if (out_.problem.empty())
            out_.problem = "the data section is whole but the summary or footer is not usable";
          return;
        case Opcode::kFooter:
          out_.good_bytes = c.at();
          if (out_.problem.empty())
            out_.problem = "a footer without a DataEnd record";
          return;
        default:
          break;  // MessageIndex, Metadata, Attachment and unknown records: skipped
      }
      if (!ok) {
        out_.problem = why + " (at byte " + std::to_string(start) + ")";
        return;
      }
      out_.good_bytes = c.at();
    }
  }

  // Through the footer and the summary; false (with `why`) when they are not sound, leaving
  // `out_` to be filled by read_linear.
  bool read_summary(std::string& why) {
    constexpr std::size_t kTail = kRecordPrefixBytes + kFooterContentBytes + sizeof(kMcapMagic);
    if (file_.size() < sizeof(kMcapMagic) + kTail) {
      why = "too short for a footer";
      return false;
    }
    if (std::memcmp(file_.data(), kMcapMagic, sizeof(kMcapMagic)) != 0 ||
        std::memcmp(file_.data() + file_.size() - sizeof(kMcapMagic), kMcapMagic,
                    sizeof(kMcapMagic)) != 0) {
      why = "no magic at the start or the end";
      return false;
    }
    const std::size_t footer_at = file_.size() - kTail;
    Cursor f(file_.subspan(footer_at, kTail));
    const auto op = static_cast<Opcode>(f.le<std::uint8_t>());
    const std::uint64_t length = f.le<std::uint64_t>();
    const std::uint64_t summary_start = f.le<std::uint64_t>();
    const std::uint64_t summary_offset_start = f.le<std::uint64_t>();
    const std::uint32_t summary_crc = f.le<std::uint32_t>();
    if (op != Opcode::kFooter || length != kFooterContentBytes) {
      why = "the last record is not a Footer";
      return false;
    }
    if (summary_start == 0 || summary_start > footer_at ||
        (summary_offset_start != 0 &&
         (summary_offset_start < summary_start || summary_offset_start > footer_at))) {
      why = "the footer has no summary, or points outside the file";
      return false;
    }
    // Within the file (checked above), so it fits a size_t on a 32-bit board too.
    const auto start = static_cast<std::size_t>(summary_start);
    if (summary_crc != 0) {
      const auto covered = file_.subspan(start, footer_at + kRecordPrefixBytes + 16 - start);
      if (crc32_update(0, covered) != summary_crc) {
        why = "the summary's CRC does not match";
        return false;
      }
    }
    // The header is still read from the front.
    Cursor head(file_.subspan(sizeof(kMcapMagic)));
    if (static_cast<Opcode>(head.le<std::uint8_t>()) != Opcode::kHeader) {
      why = "the first record is not a Header";
      return false;
    }
    Cursor header(head.take(head.le<std::uint64_t>()));
    out_.profile = header.string();
    out_.library = header.string();
    if (head.bad() || header.bad()) {
      why = "the Header record is malformed";
      return false;
    }
    // Metadata records sit in the data section, before the first chunk: read from the front.
    for (;;) {
      const auto rop = static_cast<Opcode>(head.le<std::uint8_t>());
      const auto content = head.take(head.le<std::uint64_t>());
      if (head.bad() || rop == Opcode::kChunk || rop == Opcode::kDataEnd)
        break;
      McapMetadata m;
      if (rop == Opcode::kMetadata && parse_metadata(content, m))
        out_.metadata.push_back(std::move(m));
    }
    const std::size_t summary_end =
        summary_offset_start != 0 ? static_cast<std::size_t>(summary_offset_start) : footer_at;
    Cursor s(file_.subspan(start, summary_end - start));
    struct ChunkRef {
      std::uint64_t offset, length;
    };
    std::vector<ChunkRef> chunks;
    bool have_statistics = false;
    std::uint64_t stated_messages = 0;
    std::uint32_t stated_chunks = 0;
    while (s.left() > 0) {
      const auto rop = static_cast<Opcode>(s.le<std::uint8_t>());
      const auto content = s.take(s.le<std::uint64_t>());
      if (s.bad()) {
        why = "a summary record runs past the summary";
        return false;
      }
      if (rop == Opcode::kSchema && !add_schema(content, why))
        return false;
      if (rop == Opcode::kChannel && !add_channel(content, why))
        return false;
      if (rop == Opcode::kChunkIndex) {
        Cursor ci(content);
        ci.le<std::uint64_t>();
        ci.le<std::uint64_t>();
        ChunkRef ref{ci.le<std::uint64_t>(), ci.le<std::uint64_t>()};
        if (ci.bad() || ref.offset < sizeof(kMcapMagic) || ref.offset > summary_start ||
            ref.length > summary_start - ref.offset) {
          why = "a chunk index points outside the data section";
          return false;
        }
        chunks.push_back(ref);
      }
      if (rop == Opcode::kStatistics) {
        Cursor st(content);
        stated_messages = st.le<std::uint64_t>();
        st.le<std::uint16_t>();
        st.le<std::uint32_t>();
        st.le<std::uint32_t>();
        st.le<std::uint32_t>();
        stated_chunks = st.le<std::uint32_t>();
        have_statistics = !st.bad();
      }
    }
    std::sort(chunks.begin(), chunks.end(),
              [](const ChunkRef& a, const ChunkRef& b) { return a.offset < b.offset; });
    for (const ChunkRef& ref : chunks) {
      Cursor rc(file_.subspan(static_cast<std::size_t>(ref.offset),
                              static_cast<std::size_t>(ref.length)));
      const auto rop = static_cast<Opcode>(rc.le<std::uint8_t>());
      const auto content = rc.take(rc.le<std::uint64_t>());
      if (rc.bad() || rop != Opcode::kChunk || rc.left() != 0) {
        why = "a chunk index does not point at a whole Chunk record";
        return false;
      }
      if (!read_chunk(content, ref.offset + ref.length, why))
        return false;
    }
    if (have_statistics &&
        (stated_messages != out_.messages.size() || stated_chunks != chunks.size())) {
      why = "the statistics do not count the messages and chunks the index gives";
      return false;
    }
    out_.good_bytes = file_.size();
    out_.complete = true;
    return true;
  }

 private:
  std::span<const std::byte> file_;
  McapRecording& out_;
  McapReadLimits limits_;
  std::vector<std::byte> scratch_;
};

}  // namespace

const McapChannel* McapRecording::channel(std::uint16_t id) const {
  for (const McapChannel& c : channels)
    if (c.id == id)
      return &c;
  return nullptr;
}

const McapMetadata* McapRecording::find_metadata(const std::string& name) const {
  for (const McapMetadata& m : metadata)
    if (m.name == name)
      return &m;
  return nullptr;
}

const McapSchema* McapRecording::schema(std::uint16_t id) const {
  for (const McapSchema& s : schemas)
    if (s.id == id)
      return &s;
  return nullptr;
}

std::uint64_t McapRecording::count(std::uint16_t channel_id) const {
  return static_cast<std::uint64_t>(
      std::count_if(messages.begin(), messages.end(),
                    [&](const McapMessage& m) { return m.channel == channel_id; }));
}

bool read_mcap(std::span<const std::byte> file, McapRecording& out, const McapReadLimits& limits) {
  out = McapRecording{};
  Reader reader(file, out, limits);
  std::string why;
  if (reader.read_summary(why))
    return true;
  // Not complete: from the start, chunk by chunk.
  reader.read_linear();
  if (out.problem.empty())
    out.problem = why;
  else if (!why.empty())
    out.problem += "; summary: " + why;
  return false;
}

bool read_mcap_file(const std::string& path, McapRecording& out, const McapReadLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out = McapRecording{};
    out.problem = path + ": cannot open";
    return false;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  const bool ok = read_mcap(std::as_bytes(std::span(bytes)), out, limits);
  if (!ok)
    out.problem = path + ": " + out.problem;
  return ok;
}

}  // namespace traverse::record
