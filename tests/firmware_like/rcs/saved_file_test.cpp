// Saved files: a round trip, then every way a file can be damaged or wrong (each prefix, each
// single bit flipped, wrong versions and kind, missing) refused with its exact message; the atomic
// replace leaves no .tmp and a failed save leaves the old file; save and load allocate nothing.
#include "firmware_like/rcs/saved_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "firmware_like/rcs/crc32c.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::rcs {
namespace {

std::vector<std::byte> pattern(std::size_t n) {
  std::vector<std::byte> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = static_cast<std::byte>((i * 37u + 11u) & 0xFFu);
  return v;
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const std::string& path, const char* data, std::size_t n) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(data, static_cast<std::streamsize>(n));
}

TEST(SavedFile, RoundTrip) {
  test::TempDir dir;
  const std::string path = (dir.path() / "a.trvs").string();
  const auto payload = pattern(100);
  const SavedResult saved = save_file(path, SavedKind::kRoute, 3, payload);
  ASSERT_TRUE(saved.ok()) << saved.what();
  EXPECT_EQ(std::filesystem::file_size(path), kSavedHeaderSize + 100);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  std::array<std::byte, 256> buffer{};
  const SavedResult loaded = load_file(path, SavedKind::kRoute, 3, buffer);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  ASSERT_EQ(loaded.payload_length, 100u);
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), buffer.begin()));

  // The header bytes as documented in docs/map-memory.md.
  const auto bytes = read_all(path);
  EXPECT_EQ(std::string(bytes.data(), 4), "TRVS");
  EXPECT_EQ(bytes[4], 1);  // format version 1, little-endian
  EXPECT_EQ(bytes[5], 0);
  EXPECT_EQ(bytes[6], 2);  // kind: route
  EXPECT_EQ(bytes[8], 3);  // payload version
  EXPECT_EQ(bytes[12], 100);
  EXPECT_EQ(static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[16])) |
                static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[17])) << 8 |
                static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[18])) << 16 |
                static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[19])) << 24,
            rcs::crc32c(payload));
}

TEST(SavedFile, EmptyPayloadAndPartsRoundTrip) {
  test::TempDir dir;
  const std::string path = (dir.path() / "e.trvs").string();
  ASSERT_TRUE(save_file(path, SavedKind::kMapMemory, 1, {}).ok());
  std::array<std::byte, 4> small{};
  const SavedResult empty = load_file(path, SavedKind::kMapMemory, 1, small);
  ASSERT_TRUE(empty.ok()) << empty.what();
  EXPECT_EQ(empty.payload_length, 0u);

  const auto a = pattern(10), b = pattern(7);
  const std::span<const std::byte> out[2] = {a, b};
  ASSERT_TRUE(save_file_parts(path, SavedKind::kMapMemory, 1, out).ok());
  std::array<std::byte, 17> whole{};
  ASSERT_TRUE(load_file(path, SavedKind::kMapMemory, 1, whole).ok());
  EXPECT_TRUE(std::equal(a.begin(), a.end(), whole.begin()));
  EXPECT_TRUE(std::equal(b.begin(), b.end(), whole.begin() + 10));
  std::array<std::byte, 3> p1{};
  std::array<std::byte, 14> p2{};
  const std::span<std::byte> in[2] = {p1, p2};
  ASSERT_TRUE(load_file_parts(path, SavedKind::kMapMemory, 1, in).ok());
  EXPECT_TRUE(std::equal(p1.begin(), p1.end(), whole.begin()));
  EXPECT_TRUE(std::equal(p2.begin(), p2.end(), whole.begin() + 3));
}

TEST(SavedFile, EveryPrefixIsRefusedAsTruncated) {
  test::TempDir dir;
  const std::string good = (dir.path() / "good.trvs").string();
  const std::string cut = (dir.path() / "cut.trvs").string();
  ASSERT_TRUE(save_file(good, SavedKind::kMapMemory, 1, pattern(16)).ok());
  const auto bytes = read_all(good);
  ASSERT_EQ(bytes.size(), 40u);
  std::array<std::byte, 64> buffer{};
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    write_all(cut, bytes.data(), n);
    const SavedResult r = load_file(cut, SavedKind::kMapMemory, 1, buffer);
    EXPECT_EQ(r.error, SavedError::kTruncated) << n;
    const std::string expected =
        n < kSavedHeaderSize
            ? cut + ": truncated (expected at least 24 bytes, got " + std::to_string(n) + ")"
            : cut + ": truncated (expected 40 bytes, got " + std::to_string(n) + ")";
    EXPECT_EQ(std::string(r.what()), expected);
  }
}

TEST(SavedFile, EverySingleBitFlipIsRefused) {
  test::TempDir dir;
  const std::string good = (dir.path() / "good.trvs").string();
  const std::string bad = (dir.path() / "bad.trvs").string();
  ASSERT_TRUE(save_file(good, SavedKind::kMapMemory, 1, pattern(16)).ok());
  const auto bytes = read_all(good);
  std::array<std::byte, 64> buffer{};
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto flipped = bytes;
      flipped[i] = static_cast<char>(flipped[i] ^ (1 << bit));
      write_all(bad, flipped.data(), flipped.size());
      const SavedResult r = load_file(bad, SavedKind::kMapMemory, 1, buffer);
      std::string expected;
      if (i < 4) {
        expected = bad + ": bad magic (not a Traverse saved file)";
      } else if (i < 6) {
        const unsigned version = i == 4 ? (1u ^ (1u << bit)) : (1u | (256u << bit));
        expected = bad + ": wrong format version (file has " + std::to_string(version) +
                   ", this build reads 1)";
      } else if (i < kSavedHeaderSize) {
        expected = bad + ": header checksum mismatch";
      } else {
        expected = bad + ": payload checksum mismatch";
      }
      EXPECT_FALSE(r.ok()) << i << ":" << bit;
      EXPECT_EQ(std::string(r.what()), expected) << i << ":" << bit;
    }
  }
}

TEST(SavedFile, WrongVersionsKindSizeAndMissingAreRefused) {
  test::TempDir dir;
  const std::string path = (dir.path() / "v.trvs").string();
  std::array<std::byte, 64> buffer{};
  ASSERT_TRUE(save_file(path, SavedKind::kRoute, 2, pattern(16)).ok());

  SavedResult r = load_file(path, SavedKind::kRoute, 1, buffer);
  EXPECT_EQ(r.error, SavedError::kWrongPayloadVersion);
  EXPECT_EQ(std::string(r.what()), path + ": wrong payload version (file has 2, expected 1)");

  r = load_file(path, SavedKind::kMapMemory, 2, buffer);
  EXPECT_EQ(r.error, SavedError::kWrongKind);
  EXPECT_EQ(std::string(r.what()),
            path + ": wrong kind (file holds route (2), expected map memory)");

  std::array<std::byte, 8> small{};
  r = load_file(path, SavedKind::kRoute, 2, small);
  EXPECT_EQ(r.error, SavedError::kPayloadTooLarge);
  EXPECT_EQ(std::string(r.what()), path + ": payload too large (16 bytes, buffer holds 8)");

  // A later format version, with a header otherwise valid for it.
  auto bytes = read_all(path);
  bytes[4] = 2;
  write_all(path, bytes.data(), bytes.size());
  r = load_file(path, SavedKind::kRoute, 2, buffer);
  EXPECT_EQ(r.error, SavedError::kWrongFormatVersion);
  EXPECT_EQ(std::string(r.what()),
            path + ": wrong format version (file has 2, this build reads 1)");

  // A byte appended after the payload.
  ASSERT_TRUE(save_file(path, SavedKind::kRoute, 2, pattern(16)).ok());
  bytes = read_all(path);
  bytes.push_back('x');
  write_all(path, bytes.data(), bytes.size());
  r = load_file(path, SavedKind::kRoute, 2, buffer);
  EXPECT_EQ(r.error, SavedError::kTrailingBytes);
  EXPECT_EQ(std::string(r.what()), path + ": trailing bytes (expected 40 bytes, got 41)");

  const std::string missing = (dir.path() / "none.trvs").string();
  r = load_file(missing, SavedKind::kRoute, 2, buffer);
  EXPECT_EQ(r.error, SavedError::kMissing);
  EXPECT_EQ(std::string(r.what()), missing + ": missing (no such file)");

  r = load_file(dir.path().string(), SavedKind::kRoute, 2, buffer);
  EXPECT_EQ(r.error, SavedError::kOpenFailed);
  EXPECT_EQ(std::string(r.what()), dir.path().string() + ": cannot open (not a regular file)");

  // A FIFO must not hang start-up waiting for a writer.
  const std::string fifo = (dir.path() / "fifo.trvs").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  r = load_file(fifo, SavedKind::kRoute, 2, buffer);
  EXPECT_EQ(std::string(r.what()), fifo + ": cannot open (not a regular file)");

  r = load_file(std::string(kSavedMaxPath + 1, 'a'), SavedKind::kRoute, 2, buffer);
  EXPECT_EQ(r.error, SavedError::kPathTooLong);
}

TEST(SavedFile, ReplaceIsAtomicAndAFailedSaveKeepsTheOldFile) {
  test::TempDir dir;
  const std::string path = (dir.path() / "m.trvs").string();
  std::array<std::byte, 64> buffer{};
  ASSERT_TRUE(save_file(path, SavedKind::kRoute, 1, pattern(8)).ok());
  ASSERT_TRUE(save_file(path, SavedKind::kRoute, 1, pattern(12)).ok());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  SavedResult r = load_file(path, SavedKind::kRoute, 1, buffer);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.payload_length, 12u);

  // The temporary cannot be created (a directory is in the way; this holds even for root).
  std::filesystem::create_directory(path + ".tmp");
  r = save_file(path, SavedKind::kRoute, 1, pattern(20));
  EXPECT_EQ(r.error, SavedError::kWriteFailed);
  EXPECT_EQ(std::string(r.what()),
            path + ": save failed: cannot create " + path + ".tmp (Is a directory)");
  std::filesystem::remove(path + ".tmp");
  r = load_file(path, SavedKind::kRoute, 1, buffer);
  ASSERT_TRUE(r.ok()) << r.what();
  EXPECT_EQ(r.payload_length, 12u);

  // A path in a missing directory.
  const std::string nowhere = (dir.path() / "no" / "m.trvs").string();
  r = save_file(nowhere, SavedKind::kRoute, 1, pattern(20));
  EXPECT_EQ(std::string(r.what()), nowhere + ": save failed: cannot create " + nowhere +
                                       ".tmp (No such file or directory)");

  // A directory that is not writable (root ignores permissions, so only as another user).
  if (::geteuid() != 0) {
    ::chmod(dir.path().c_str(), 0555);
    r = save_file(path, SavedKind::kRoute, 1, pattern(20));
    ::chmod(dir.path().c_str(), 0755);
    EXPECT_EQ(std::string(r.what()),
              path + ": save failed: cannot create " + path + ".tmp (Permission denied)");
    r = load_file(path, SavedKind::kRoute, 1, buffer);
    ASSERT_TRUE(r.ok()) << r.what();
    EXPECT_EQ(r.payload_length, 12u);
  }
}

TEST(SavedFile, SaveAndLoadAllocateNothing) {
  test::TempDir dir;
  const std::string path = (dir.path() / "z.trvs").string();
  const auto payload = pattern(300);
  std::array<std::byte, 512> buffer{};
  bool all_ok = true;
  const auto allocations = test::allocations_in_steady_state(2, 20, [&] {
    all_ok = save_file(path, SavedKind::kMapMemory, 1, payload).ok() && all_ok;
    all_ok = load_file(path, SavedKind::kMapMemory, 1, buffer).ok() && all_ok;
    all_ok =
        load_file(path, SavedKind::kRoute, 1, buffer).error == SavedError::kWrongKind && all_ok;
  });
  EXPECT_TRUE(all_ok);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace traverse::rcs
