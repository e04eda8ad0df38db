// The counter epoch (docs/security.md "The channel bridge"): it grows at every start whatever the
// real-time clock says (a board without a battery-backed clock starts in 1970), follows the clock
// when that is ahead, starts from the clock with a warning when the file is damaged, and refuses
// when it cannot be saved, naming the file.
#include "firmware_like/rcs/counter_epoch.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "tests/support/temp_dir.hpp"

namespace traverse::rcs {
namespace {

TEST(CounterEpoch, GrowsAtEveryStartEvenWithTheClockIn1970) {
  test::TempDir dir;
  const std::string path = (dir.path() / "bridge_epoch.trvs").string();
  CounterEpoch epoch;
  std::string error;
  ASSERT_TRUE(next_counter_epoch(path, 0, epoch, error)) << error;
  EXPECT_EQ(epoch.epoch, 1u);  // a first start, no clock
  EXPECT_EQ(epoch.warning, "");
  for (std::uint32_t want = 2; want <= 5; ++want) {
    ASSERT_TRUE(next_counter_epoch(path, 0, epoch, error)) << error;
    EXPECT_EQ(epoch.epoch, want);
  }
  // A clock that is set moves it ahead; a clock set back later does not move it back.
  ASSERT_TRUE(next_counter_epoch(path, 1'800'000'000, epoch, error)) << error;
  EXPECT_EQ(epoch.epoch, 1'800'000'000u);
  ASSERT_TRUE(next_counter_epoch(path, 1'700'000'000, epoch, error)) << error;
  EXPECT_EQ(epoch.epoch, 1'800'000'001u);
}

TEST(CounterEpoch, ADamagedFileStartsFromTheClockWithAWarning) {
  test::TempDir dir;
  const std::string path = dir.write("bridge_epoch.trvs", "not a saved file at all");
  CounterEpoch epoch;
  std::string error;
  ASSERT_TRUE(next_counter_epoch(path, 1'750'000'000, epoch, error)) << error;
  EXPECT_EQ(epoch.epoch, 1'750'000'000u);
  EXPECT_NE(epoch.warning.find(path), std::string::npos) << epoch.warning;
  EXPECT_NE(epoch.warning.find("real-time clock"), std::string::npos) << epoch.warning;
  // Saved again, whole: the next start reads it.
  ASSERT_TRUE(next_counter_epoch(path, 0, epoch, error)) << error;
  EXPECT_EQ(epoch.epoch, 1'750'000'001u);
  EXPECT_EQ(epoch.warning, "");
}

TEST(CounterEpoch, AnEpochThatCannotBeSavedIsRefusedNamingTheFile) {
  test::TempDir dir;
  const std::string path = (dir.path() / "no_such_folder" / "bridge_epoch.trvs").string();
  CounterEpoch epoch;
  std::string error;
  EXPECT_FALSE(next_counter_epoch(path, 1'750'000'000, epoch, error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  // And one past 2^32 - 1 (a clock past 2106) would wrap: refused.
  const std::string late = (dir.path() / "late.trvs").string();
  EXPECT_FALSE(next_counter_epoch(late, 0x1'0000'0000ll, epoch, error));
  EXPECT_NE(error.find("2^32 - 1"), std::string::npos) << error;
}

}  // namespace
}  // namespace traverse::rcs
