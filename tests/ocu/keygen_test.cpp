// `traverse-ocu keygen` (ocu/keygen.hpp): a file the vehicle's reader takes, mode 0600, never
// over an existing key unless asked; and the viewer token of a station that needs the key.
#include "ocu/keygen.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "firmware_like/rcs/operator_key.hpp"
#include "ocu/server.hpp"

namespace traverse::ocu {
namespace {

class KeygenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("ocu-keygen-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(KeygenTest, WritesAMode0600FileTheVehicleReads) {
  rcs::WireKey key;
  std::string error;
  ASSERT_TRUE(keygen(path("k"), 7, false, key, error)) << error;
  struct stat st {};
  ASSERT_EQ(::stat(path("k").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  rcs::WireKey back;
  rcs::ConfigError read_error;
  ASSERT_TRUE(rcs::load_operator_key(path("k"), back, read_error)) << read_error.to_string();
  EXPECT_EQ(back.id, 7u);
  EXPECT_EQ(back.bytes, key.bytes);
  rcs::WireKey other;
  ASSERT_TRUE(keygen(path("k2"), 7, false, other, error));
  EXPECT_NE(other.bytes, key.bytes);  // 32 random bytes each time
}

TEST_F(KeygenTest, NeverOverwritesUnlessAsked) {
  rcs::WireKey key, again;
  std::string error;
  ASSERT_TRUE(keygen(path("k"), 1, false, key, error));
  EXPECT_FALSE(keygen(path("k"), 1, false, again, error));
  EXPECT_NE(error.find("--force"), std::string::npos) << error;
  ASSERT_TRUE(keygen(path("k"), 2, true, again, error)) << error;
  rcs::WireKey back;
  rcs::ConfigError read_error;
  ASSERT_TRUE(rcs::load_operator_key(path("k"), back, read_error));
  EXPECT_EQ(back.id, 2u);
  EXPECT_EQ(back.bytes, again.bytes);
  EXPECT_FALSE(std::filesystem::exists(path("k.new")));
  EXPECT_FALSE(keygen(path("z"), 0, false, key, error));  // key id 0 is never a key
}

TEST(ViewToken, IsTheHmacOfTheLabelUnderTheKey) {
  // HMAC-SHA-256 under a key of 32 bytes 0x0b, as Python's hmac module computes it.
  std::array<std::byte, 32> key{};
  key.fill(std::byte{0x0b});
  EXPECT_EQ(view_token(key), "59b9977b2393c9cf432808de269c8060e446e9342aa118246096db9f50433d4a");
}

}  // namespace
}  // namespace traverse::ocu
