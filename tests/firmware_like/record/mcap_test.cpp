// The MCAP writer and reader (firmware_like/record): a file written with each compression reads
// back complete through its summary with every message in order; the writer allocates nothing
// after open(); a file cut at every chunk boundary and at random offsets reads up to its last
// whole chunk; damaged bytes are refused with a reason.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "firmware_like/record/mcap_format.hpp"
#include "firmware_like/record/mcap_reader.hpp"
#include "firmware_like/record/mcap_writer.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::record {
namespace {

std::vector<std::byte> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto b = std::as_bytes(std::span(c));
  return {b.begin(), b.end()};
}

// Message i of the test: channel i % 3, 20..2019 bytes of a pattern of i, log time 1000 * i.
struct Expected {
  std::uint16_t channel;
  std::uint64_t log_time;
  std::vector<std::byte> data;
};
Expected expected_message(int i) {
  Expected e{static_cast<std::uint16_t>(i % 3), 1000u * static_cast<std::uint64_t>(i), {}};
  e.data.resize(20 + static_cast<std::size_t>((i * 37) % 2000));
  for (std::size_t k = 0; k < e.data.size(); ++k)
    e.data[k] = static_cast<std::byte>((i + static_cast<int>(k) / 7) & 0xFF);
  return e;
}

constexpr int kMessages = 600;

std::string write_test_file(const test::TempDir& dir, Compression compression,
                            std::uint64_t* allocations = nullptr) {
  McapWriter w;
  const std::uint16_t s = w.add_schema("Thing", kSchemaEncoding, "struct Thing 8\n  0 u64 x: x\n");
  w.add_channel(s, "a", kMessageEncoding);
  const std::pair<std::string, std::string> meta[] = {{"type_id", "7"}};
  w.add_channel(s, "b", kMessageEncoding, meta);
  w.add_channel(0, "c", "raw");
  McapWriterOptions o;
  o.compression = compression;
  o.chunk_bytes = 16 * 1024;
  o.max_message_bytes = 4096;
  std::string error;
  EXPECT_TRUE(w.open(o, error)) << error;
  const std::string path =
      (dir.path() / (std::string("t_") + compression_name(compression) + ".mcap")).string();
  std::vector<Expected> all;
  for (int i = 0; i < kMessages; ++i)
    all.push_back(expected_message(i));
  test::AllocationGuard guard;
  EXPECT_EQ(w.begin_file(path.c_str()), WriteStatus::kOk);
  for (int i = 0; i < kMessages; ++i) {
    const Expected& e = all[static_cast<std::size_t>(i)];
    EXPECT_EQ(
        w.write_message(e.channel, static_cast<std::uint32_t>(i), e.log_time, e.log_time, e.data),
        WriteStatus::kOk);
  }
  EXPECT_EQ(w.end_file(), WriteStatus::kOk);
  if (allocations != nullptr)
    *allocations = guard.count();
  return path;
}

void expect_prefix(const McapRecording& r, std::size_t n) {
  ASSERT_EQ(r.messages.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const Expected e = expected_message(static_cast<int>(i));
    const McapMessage& m = r.messages[i];
    ASSERT_EQ(m.channel, e.channel) << i;
    ASSERT_EQ(m.sequence, i);
    ASSERT_EQ(m.log_time, e.log_time);
    const auto d = r.data(m);
    ASSERT_EQ(d.size(), e.data.size());
    ASSERT_EQ(std::memcmp(d.data(), e.data.data(), d.size()), 0) << i;
  }
}

class McapCompression : public ::testing::TestWithParam<Compression> {};

TEST_P(McapCompression, WrittenFileReadsCompleteThroughItsSummary) {
  test::TempDir dir;
  std::uint64_t allocations = 1;
  const std::string path = write_test_file(dir, GetParam(), &allocations);
  EXPECT_EQ(allocations, 0u) << "the writer allocated after open()";
  McapRecording r;
  ASSERT_TRUE(read_mcap_file(path, r)) << r.problem;
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.profile, "traverse");
  ASSERT_EQ(r.schemas.size(), 1u);
  EXPECT_EQ(r.schemas[0].name, "Thing");
  EXPECT_EQ(r.schemas[0].encoding, "traverse.struct");
  ASSERT_EQ(r.channels.size(), 3u);
  EXPECT_EQ(r.channels[1].topic, "b");
  ASSERT_EQ(r.channels[1].metadata.size(), 1u);
  EXPECT_EQ(r.channels[1].metadata[0].second, "7");
  EXPECT_EQ(r.channels[2].schema_id, 0);
  EXPECT_GT(r.chunks, 20u);  // 600 messages of ~1 KB in 16 KiB chunks
  expect_prefix(r, kMessages);
  EXPECT_EQ(r.count(0), 200u);
}

// kill -9 and a power cut leave a prefix of the file: every cut keeps each chunk that is whole.
TEST_P(McapCompression, CutFilesReadUpToTheirLastWholeChunk) {
  test::TempDir dir;
  const std::string path = write_test_file(dir, GetParam());
  const std::vector<std::byte> bytes = file_bytes(path);
  McapRecording whole;
  ASSERT_TRUE(read_mcap(bytes, whole));
  std::vector<std::uint64_t> cuts;
  for (const auto& [end, count] : whole.chunk_ends) {
    cuts.push_back(end - 1);
    cuts.push_back(end);
    cuts.push_back(end + 1);
  }
  std::mt19937 random(7);
  for (int i = 0; i < 200; ++i)
    cuts.push_back(std::uniform_int_distribution<std::uint64_t>(0, bytes.size() - 1)(random));
  for (const std::uint64_t cut : cuts) {
    const std::span<const std::byte> prefix(bytes.data(), static_cast<std::size_t>(cut));
    McapRecording r;
    EXPECT_FALSE(read_mcap(prefix, r)) << cut;
    std::size_t expected = 0;
    for (const auto& [end, count] : whole.chunk_ends)
      if (end <= cut)
        expected = count;
    EXPECT_FALSE(r.problem.empty());
    expect_prefix(r, expected);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "cut at " << cut << ": " << r.problem;
      return;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, McapCompression,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4));

TEST(McapReader, AFlippedByteInAChunkStopsReadingThereWithAReason) {
  test::TempDir dir;
  const std::string path = write_test_file(dir, Compression::kNone);
  std::vector<std::byte> bytes = file_bytes(path);
  McapRecording whole;
  ASSERT_TRUE(read_mcap(bytes, whole));
  ASSERT_GT(whole.chunk_ends.size(), 5u);
  // A byte inside the fourth chunk's records: its CRC fails, the three before it are kept.
  const auto at = static_cast<std::size_t>(whole.chunk_ends[3].first - 50);
  bytes[at] ^= std::byte{0x40};
  McapRecording r;
  EXPECT_FALSE(read_mcap(bytes, r));
  EXPECT_NE(r.problem.find("CRC"), std::string::npos) << r.problem;
  expect_prefix(r, whole.chunk_ends[2].second);
}

TEST(McapReader, RefusesWhatIsNotMcap) {
  McapRecording r;
  const std::string text = "not an mcap file at all, just text";
  EXPECT_FALSE(read_mcap(std::as_bytes(std::span(text)), r));
  EXPECT_NE(r.problem.find("magic"), std::string::npos);
  EXPECT_TRUE(r.messages.empty());
  EXPECT_FALSE(read_mcap_file("/nonexistent/x.mcap", r));
  EXPECT_NE(r.problem.find("cannot open"), std::string::npos);
}

// Metadata records (the recorder's "traverse.run") come back through the summary path and the
// record-by-record path alike.
TEST(McapReader, MetadataReadsBackCompleteAndCut) {
  test::TempDir dir;
  McapWriter w;
  w.add_channel(0, "x", "raw");
  const std::pair<std::string, std::string> pairs[] = {{"config_dir", "/c"}, {"run", "2"}};
  w.add_metadata("traverse.run", pairs);
  std::string error;
  ASSERT_TRUE(w.open(McapWriterOptions{}, error)) << error;
  const std::string path = (dir.path() / "m.mcap").string();
  ASSERT_EQ(w.begin_file(path.c_str()), WriteStatus::kOk);
  const std::byte b[4] = {std::byte{1}, std::byte{2}, std::byte{3}, std::byte{4}};
  ASSERT_EQ(w.write_message(0, 0, 5, 5, b), WriteStatus::kOk);
  ASSERT_EQ(w.end_file(), WriteStatus::kOk);
  const std::vector<std::byte> bytes = file_bytes(path);
  for (const std::size_t size : {bytes.size(), bytes.size() - 40}) {
    McapRecording r;
    EXPECT_EQ(read_mcap(std::span(bytes).first(size), r), size == bytes.size());
    const McapMetadata* m = r.find_metadata("traverse.run");
    ASSERT_NE(m, nullptr) << size;
    ASSERT_NE(m->find("run"), nullptr);
    EXPECT_EQ(*m->find("run"), "2");
    EXPECT_EQ(m->find("nothing"), nullptr);
  }
}

TEST(McapCrc, MatchesZlibsCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32_update(0, std::as_bytes(std::span(check))), 0xCBF43926u);
  // In pieces, the same.
  const std::uint32_t a = crc32_update(0, std::as_bytes(std::span(check).first(4)));
  EXPECT_EQ(crc32_update(a, std::as_bytes(std::span(check).subspan(4))), 0xCBF43926u);
}

TEST(McapWriter, RefusesAMessageLargerThanItsLimitAndWritesWithoutAFile) {
  McapWriter w;
  w.add_channel(0, "x", "raw");
  McapWriterOptions o;
  o.max_message_bytes = 16;
  std::string error;
  ASSERT_TRUE(w.open(o, error)) << error;
  const std::byte big[17] = {};
  EXPECT_EQ(w.write_message(0, 0, 0, 0, big), WriteStatus::kNotOpen);
  test::TempDir dir;
  ASSERT_EQ(w.begin_file((dir.path() / "x.mcap").c_str()), WriteStatus::kOk);
  EXPECT_EQ(w.write_message(0, 0, 0, 0, big), WriteStatus::kTooLarge);
  EXPECT_EQ(w.write_message(1, 0, 0, 0, std::span(big).first(4)), WriteStatus::kBadChannel);
  EXPECT_EQ(w.end_file(), WriteStatus::kOk);
  EXPECT_EQ(w.begin_file("/nonexistent/dir/x.mcap"), WriteStatus::kIo);
}

}  // namespace
}  // namespace traverse::record
