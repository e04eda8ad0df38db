// The operator key file (docs/security.md "The key file"): a good file, every refusal with its
// file:line (world-readable, group-writable, malformed TOML, a wrong length, a bad digit, key_id
// out of range, an unknown key), and the writer: mode 0600, never overwriting, read back equal.
#include "firmware_like/rcs/operator_key.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace traverse::rcs {
namespace {

constexpr const char* kGoodHex = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";

class OperatorKeyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/operator_key_test.XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text, mode_t mode = 0600) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    ::chmod(path.c_str(), mode);
    return path;
  }
  std::string key_text(const std::string& id, const std::string& hex) {
    return "# a key\nkey_id = " + id + "\nkey = \"" + hex + "\"\n";
  }

  std::string dir_;
};

TEST_F(OperatorKeyTest, ReadsAGoodFile) {
  const std::string path = write("good.key", key_text("7", kGoodHex));
  WireKey key;
  ConfigError error;
  ASSERT_TRUE(load_operator_key(path, key, error)) << error.to_string();
  EXPECT_EQ(key.id, 7u);
  for (std::size_t i = 0; i < key.bytes.size(); ++i)
    EXPECT_EQ(static_cast<unsigned>(key.bytes[i]), i);
}

TEST_F(OperatorKeyTest, RefusesAWorldReadableFile) {
  const std::string path = write("open.key", key_text("7", kGoodHex), 0644);
  WireKey key;
  ConfigError error;
  EXPECT_FALSE(load_operator_key(path, key, error));
  EXPECT_EQ(
      error.to_string(),
      path + ":0:0: key file has mode 0644: group and others must have no access (chmod 600)");
}

TEST_F(OperatorKeyTest, RefusesAGroupWritableFile) {
  const std::string path = write("group.key", key_text("7", kGoodHex), 0620);
  WireKey key;
  ConfigError error;
  EXPECT_FALSE(load_operator_key(path, key, error));
  EXPECT_NE(error.reason.find("mode 0620"), std::string::npos) << error.to_string();
}

TEST_F(OperatorKeyTest, RefusesMalformedTomlWithItsLine) {
  const std::string path = write("bad.key", "# a key\nkey_id = 7\nkey = \"00ff\n");
  WireKey key;
  ConfigError error;
  EXPECT_FALSE(load_operator_key(path, key, error));
  EXPECT_EQ(error.file, path);
  EXPECT_EQ(error.line, 3) << error.to_string();
}

TEST_F(OperatorKeyTest, RefusesAWrongLengthWithItsLine) {
  const std::string path = write("short.key", key_text("7", std::string(kGoodHex).substr(2)));
  WireKey key;
  ConfigError error;
  EXPECT_FALSE(load_operator_key(path, key, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.key, "key");
  EXPECT_NE(error.reason.find("not 62 characters"), std::string::npos) << error.to_string();
}

TEST_F(OperatorKeyTest, RefusesUpperCaseOrNonHexDigits) {
  std::string hex = kGoodHex;
  hex[10] = 'A';
  WireKey key;
  ConfigError error;
  EXPECT_FALSE(load_operator_key(write("upper.key", key_text("7", hex)), key, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_NE(error.reason.find("character 11"), std::string::npos) << error.to_string();
  hex = kGoodHex;
  hex[63] = 'g';
  EXPECT_FALSE(load_operator_key(write("g.key", key_text("7", hex)), key, error));
  EXPECT_NE(error.reason.find("character 64"), std::string::npos) << error.to_string();
}

TEST_F(OperatorKeyTest, RefusesKeyIdOutOfRangeOrMissing) {
  WireKey key;
  ConfigError error;
  EXPECT_FALSE(load_operator_key(write("zero.key", key_text("0", kGoodHex)), key, error));
  EXPECT_EQ(error.line, 2) << error.to_string();
  EXPECT_EQ(error.key, "key_id");
  EXPECT_FALSE(load_operator_key(write("big.key", key_text("4294967296", kGoodHex)), key, error));
  EXPECT_EQ(error.line, 2) << error.to_string();
  EXPECT_TRUE(load_operator_key(write("max.key", key_text("4294967295", kGoodHex)), key, error));
  EXPECT_EQ(key.id, 4294967295u);
  EXPECT_FALSE(load_operator_key(write("none.key", std::string("key = \"") + kGoodHex + "\"\n"),
                                 key, error));
  EXPECT_EQ(error.key, "key_id") << error.to_string();
  EXPECT_FALSE(load_operator_key(write("nokey.key", "key_id = 3\n"), key, error));
  EXPECT_EQ(error.key, "key") << error.to_string();
}

TEST_F(OperatorKeyTest, RefusesUnknownKeysAndMissingFiles) {
  WireKey key;
  ConfigError error;
  EXPECT_FALSE(load_operator_key(write("extra.key", key_text("7", kGoodHex) + "owner = \"x\"\n"),
                                 key, error));
  EXPECT_EQ(error.line, 4) << error.to_string();
  EXPECT_FALSE(load_operator_key(dir_ + "/absent.key", key, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_NE(error.reason.find("cannot open key file"), std::string::npos) << error.to_string();
}

TEST_F(OperatorKeyTest, WriterMakesA0600FileTheReaderAcceptsAndNeverOverwrites) {
  const mode_t old_umask = ::umask(0);  // the writer must not depend on the caller's umask
  const std::string path = dir_ + "/new.key";
  WireKey written;
  std::string error;
  ASSERT_TRUE(write_operator_key(path, 12, written, error)) << error;
  ::umask(old_umask);
  struct stat info {};
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 07777, 0600u);
  WireKey read;
  ConfigError config_error;
  ASSERT_TRUE(load_operator_key(path, read, config_error)) << config_error.to_string();
  EXPECT_EQ(read.id, 12u);
  EXPECT_EQ(read.bytes, written.bytes);
  EXPECT_NE(written.bytes, WireKey{}.bytes);  // random, not zero
  // A second key is different, and the first is never replaced.
  WireKey second;
  EXPECT_FALSE(write_operator_key(path, 13, second, error));
  EXPECT_NE(error.find("exists"), std::string::npos) << error;
  ASSERT_TRUE(load_operator_key(path, read, config_error));
  EXPECT_EQ(read.id, 12u);
  ASSERT_TRUE(write_operator_key(dir_ + "/other.key", 13, second, error)) << error;
  EXPECT_NE(second.bytes, written.bytes);
  EXPECT_FALSE(write_operator_key(dir_ + "/zero.key", 0, second, error));
  // No temporary file is left beside them.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 2);
}

}  // namespace
}  // namespace traverse::rcs
