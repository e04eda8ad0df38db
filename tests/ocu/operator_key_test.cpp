// The operator key file (ocu/operator_key.hpp; contract section 2): keygen's file, its mode, and
// the refusals of its reader.
#include "ocu/operator_key.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "ocu/server.hpp"

namespace traverse::ocu {
namespace {

class OperatorKeyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("ocu-key-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  void write(const std::string& p, const std::string& text, mode_t mode) {
    std::ofstream(p) << text;
    ::chmod(p.c_str(), mode);
  }
  std::filesystem::path dir_;
};

TEST_F(OperatorKeyTest, KeygenWritesAMode0600FileThatReadsBack) {
  OperatorKey key;
  std::string error;
  ASSERT_TRUE(write_new_key_file(path("k"), 7, false, key, error)) << error;
  struct stat st {};
  ASSERT_EQ(::stat(path("k").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  OperatorKey back;
  ASSERT_TRUE(read_key_file(path("k"), back, error)) << error;
  EXPECT_EQ(back.key_id, 7u);
  EXPECT_EQ(back.key, key.key);
  OperatorKey other;
  ASSERT_TRUE(write_new_key_file(path("k2"), 7, false, other, error));
  EXPECT_NE(other.key, key.key);  // 32 random bytes each time
}

TEST_F(OperatorKeyTest, KeygenNeverOverwritesUnlessAsked) {
  OperatorKey key;
  std::string error;
  ASSERT_TRUE(write_new_key_file(path("k"), 1, false, key, error));
  OperatorKey again;
  EXPECT_FALSE(write_new_key_file(path("k"), 1, false, again, error));
  EXPECT_NE(error.find("--force"), std::string::npos);
  ASSERT_TRUE(write_new_key_file(path("k"), 2, true, again, error)) << error;
  OperatorKey back;
  ASSERT_TRUE(read_key_file(path("k"), back, error));
  EXPECT_EQ(back.key_id, 2u);
  EXPECT_FALSE(std::filesystem::exists(path("k.new")));
  EXPECT_FALSE(write_new_key_file(path("z"), 0, false, key, error));
}

TEST_F(OperatorKeyTest, TheFileTextIsTheContractsFormat) {
  OperatorKey key;
  key.key_id = 3;
  for (std::size_t i = 0; i < key.key.size(); ++i)
    key.key[i] = static_cast<std::uint8_t>(i * 8);
  const std::string text = key_file_text(key);
  EXPECT_NE(text.find("\nkey_id = 3\n"), std::string::npos);
  EXPECT_NE(text.find("\nkey = \"000810182028303840485058606870788088909"
                      "8a0a8b0b8c0c8d0d8e0e8f0f8\"\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.rfind("# Traverse operator key", 0), 0u);
}

TEST_F(OperatorKeyTest, TheReaderRefusesWhatTheContractRefuses) {
  const std::string good = "key_id = 1\nkey = \"" + std::string(64, 'a') + "\"\n";
  OperatorKey key;
  std::string error;
  write(path("open"), good, 0644);
  EXPECT_FALSE(read_key_file(path("open"), key, error));
  EXPECT_NE(error.find("group or others"), std::string::npos);
  write(path("ok"), good, 0600);
  EXPECT_TRUE(read_key_file(path("ok"), key, error)) << error;
  for (const std::string& bad :
       {std::string("key_id = 0\nkey = \"") + std::string(64, 'a') + "\"\n",
        std::string("key_id = 4294967296\nkey = \"") + std::string(64, 'a') + "\"\n",
        std::string("key_id = 1\nkey = \"") + std::string(63, 'a') + "\"\n",
        std::string("key_id = 1\nkey = \"") + std::string(64, 'A') + "\"\n",
        std::string("key_id = 1\n"), std::string("key = \"") + std::string(64, 'a') + "\"\n",
        good + "extra = 1\n"}) {
    write(path("bad"), bad, 0600);
    EXPECT_FALSE(read_key_file(path("bad"), key, error)) << bad;
    EXPECT_NE(error.find(path("bad")), std::string::npos) << error;
  }
}

TEST(ViewToken, IsTheHmacOfTheLabelUnderTheKey) {
  // HMAC-SHA-256 under a key of 32 bytes 0x0b, as Python's hmac module computes it.
  std::array<std::uint8_t, 32> key{};
  key.fill(0x0b);
  EXPECT_EQ(view_token(key).size(), 64u);
  EXPECT_EQ(view_token(key), "59b9977b2393c9cf432808de269c8060e446e9342aa118246096db9f50433d4a");
}

}  // namespace
}  // namespace traverse::ocu
