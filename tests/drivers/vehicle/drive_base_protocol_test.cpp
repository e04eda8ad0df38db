// The Traverse drive-base protocol (config/vehicle.dbc): it parses, every message round-trips,
// the counter and checksum rule has known answers, and the mapping table resolves
// (DESIGN.md section 5).
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/frame_integrity.hpp"
#include "drivers/vehicle/signal_codec.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "tests/drivers/vehicle/round_trip.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::drivers::vehicle {
namespace {

using Frame = std::array<std::uint8_t, 8>;

const std::string kConfig = std::string(TRAVERSE_SOURCE_DIR) + "/config/";

class DriveBase : public ::testing::Test {
 protected:
  void SetUp() override {
    rcs::ConfigError error;
    ASSERT_TRUE(dbc_->load_file(kConfig + "vehicle.dbc", error)) << error.to_string();
    command_ = dbc_->find_message("WheelSpeedCommand");
    heartbeat_ = dbc_->find_message("Heartbeat");
    ASSERT_NE(command_, nullptr);
    ASSERT_NE(heartbeat_, nullptr);
    ASSERT_TRUE(resolve_integrity(*dbc_, *command_, "Counter", "Checksum", command_layout_, error))
        << error.to_string();
  }

  std::unique_ptr<Dbc> dbc_ = std::make_unique<Dbc>();
  const DbcMessage* command_ = nullptr;
  const DbcMessage* heartbeat_ = nullptr;
  IntegrityLayout command_layout_;
};

TEST_F(DriveBase, ParsesWithTheDocumentedIds) {
  struct Expected {
    const char* name;
    std::uint32_t id;
    std::uint8_t dlc;
  };
  const Expected expected[] = {
      {"EStop", 0x080, 2},       {"WheelSpeedCommand", 0x100, 8}, {"WheelEncoders", 0x200, 8},
      {"WheelSpeeds", 0x201, 4}, {"MotorCurrents", 0x202, 4},     {"BumperRange", 0x210, 5},
      {"Battery", 0x220, 5},     {"Temperatures", 0x221, 4},      {"Heartbeat", 0x300, 8},
  };
  ASSERT_EQ(dbc_->messages().size(), std::size(expected));
  for (const Expected& e : expected) {
    const DbcMessage* m = dbc_->find_message(e.id, false);
    ASSERT_NE(m, nullptr) << e.name;
    EXPECT_EQ(m->name.view(), e.name);
    EXPECT_EQ(m->dlc, e.dlc) << e.name;
  }
  EXPECT_EQ(dbc_->node_name(command_->sender), "TRAVERSE");
  EXPECT_EQ(dbc_->node_name(heartbeat_->sender), "DRIVE_BASE");
  const DbcSignal& mode = dbc_->signals_of(*command_)[dbc_->find_signal(*command_, "DriveMode")];
  EXPECT_EQ(dbc_->value_text(mode, 1), "Velocity");
}

TEST_F(DriveBase, EveryMessageRoundTrips) {
  EXPECT_GT(test::round_trip_every_message(*dbc_, 200, 7), 5000);
}

TEST_F(DriveBase, WheelSpeedCommandKnownFrame) {
  // Left 1 m/s (raw 1000 = 0x03E8), right -0.5 m/s (raw -500 = 0xFE0C), mode Velocity, counter 3
  // (byte 6 high nibble). Checksum: E8+03+0C+FE+01+00+30 + id bytes 00+01 = 0x227 -> 0x27.
  Frame data{};
  EncodeReport report;
  ASSERT_EQ(encode(*dbc_, *command_, std::array<double, 5>{1.0, -0.5, 1, 0, 0}, data, report),
            CodecError::kNone);
  seal_frame(*dbc_, *command_, command_layout_, 3, data);
  EXPECT_EQ(data, (Frame{0xE8, 0x03, 0x0C, 0xFE, 0x01, 0x00, 0x30, 0x27}));
  EXPECT_EQ(drive_base_checksum(0x100, data, 8, 7), 0x27);
  CounterTracker tracker;
  EXPECT_EQ(verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker),
            IntegrityError::kNone);
  // Speeds beyond the DBC's +-5 m/s are clamped and counted.
  ASSERT_EQ(encode(*dbc_, *command_, std::array<double, 5>{7.0, -9.0, 1, 0, 0}, data, report),
            CodecError::kNone);
  EXPECT_EQ(report.clamped_to_limits, 2);
  std::array<DecodedSignal, kMaxSignalsPerMessage> v{};
  ASSERT_EQ(decode(*dbc_, *command_, data, 8, v), CodecError::kNone);
  EXPECT_DOUBLE_EQ(v[0].physical, 5.0);
  EXPECT_DOUBLE_EQ(v[1].physical, -5.0);
}

TEST_F(DriveBase, CounterAndChecksumErrorsAreDistinct) {
  CounterTracker tracker;
  Frame data{};
  EncodeReport report;
  const std::array<double, 5> values{0.25, 0.25, 1, 0, 0};
  // 20 frames in sequence, wrapping 15 -> 0.
  for (int i = 0; i < 20; ++i) {
    ASSERT_EQ(encode(*dbc_, *command_, values, data, report), CodecError::kNone);
    seal_frame(*dbc_, *command_, command_layout_, static_cast<std::uint8_t>(i), data);
    EXPECT_EQ(verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker),
              IntegrityError::kNone)
        << i;
  }
  // Counter 19 % 16 = 3 was last; 5 means one frame was lost.
  seal_frame(*dbc_, *command_, command_layout_, 5, data);
  EXPECT_EQ(verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker),
            IntegrityError::kBadCounter);
  // The tracker follows the new value: 6 is fine again.
  seal_frame(*dbc_, *command_, command_layout_, 6, data);
  EXPECT_EQ(verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker),
            IntegrityError::kNone);
  // A repeated frame is a bad counter too.
  EXPECT_EQ(verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker),
            IntegrityError::kBadCounter);
  // A flipped bit is a bad checksum, and does not move the counter.
  seal_frame(*dbc_, *command_, command_layout_, 7, data);
  data[0] ^= 0x10;
  EXPECT_EQ(verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker),
            IntegrityError::kBadChecksum);
  data[0] ^= 0x10;
  EXPECT_EQ(verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker),
            IntegrityError::kNone);
  EXPECT_STREQ(to_string(IntegrityError::kBadCounter), "bad counter");
  EXPECT_STREQ(to_string(IntegrityError::kBadChecksum), "bad checksum");
  // The heartbeat follows the same rule.
  IntegrityLayout layout;
  rcs::ConfigError error;
  ASSERT_TRUE(resolve_integrity(*dbc_, *heartbeat_, "Counter", "Checksum", layout, error));
  EXPECT_EQ(layout.checksum_byte, 7);
  EXPECT_FALSE(resolve_integrity(*dbc_, *heartbeat_, "FaultCode", "Checksum", layout, error));
  EXPECT_NE(error.reason.find("4-bit"), std::string::npos) << error.reason;
  EXPECT_FALSE(resolve_integrity(*dbc_, *heartbeat_, "Counter", "Nope", layout, error));
}

TEST_F(DriveBase, CycleDoesNotAllocate) {
  CounterTracker tracker;
  Frame data{};
  std::array<DecodedSignal, kMaxSignalsPerMessage> v{};
  std::uint8_t counter = 0;
  std::uint64_t errors = 0;
  const std::uint64_t count = traverse::test::allocations_in_steady_state(10, 500, [&] {
    EncodeReport report;
    encode(*dbc_, *command_, std::array<double, 5>{0.5, -0.5, 1, 0, 0}, data, report);
    seal_frame(*dbc_, *command_, command_layout_, counter++, data);
    errors +=
        verify_frame(*dbc_, *command_, command_layout_, data, 8, tracker) != IntegrityError::kNone;
    const DbcMessage* m = nullptr;
    decode_frame(*dbc_, 0x100, false, data, 8, v, m);
  });
  EXPECT_EQ(count, 0u);
  EXPECT_EQ(errors, 0u);
}

TEST_F(DriveBase, DefaultMappingResolves) {
  SignalMap map;
  rcs::ConfigError error;
  const auto bindings = default_signal_bindings();
  EXPECT_EQ(bindings.size(), kLogicalSignalCount);
  ASSERT_TRUE(map.resolve(*dbc_, bindings, "defaults", error)) << error.to_string();
  for (std::size_t i = 0; i < kLogicalSignalCount; ++i)
    EXPECT_TRUE(map.mapped(static_cast<LogicalSignal>(i))) << kLogicalSignalNames[i];
  const SignalRef front = map[LogicalSignal::kBumperFront];
  const DbcMessage& m = dbc_->messages()[front.message];
  EXPECT_EQ(m.name.view(), "BumperRange");
  EXPECT_EQ(dbc_->signals_of(m)[front.signal].name.view(), "BumperCenter");
}

TEST_F(DriveBase, MappingFileMatchesTheDefaults) {
  SignalMap from_file;
  SignalMap defaults;
  rcs::ConfigError error;
  ASSERT_TRUE(load_signal_map(kConfig + "vehicle_signals.toml", *dbc_, from_file, error))
      << error.to_string();
  ASSERT_TRUE(defaults.resolve(*dbc_, default_signal_bindings(), "defaults", error));
  for (std::size_t i = 0; i < kLogicalSignalCount; ++i) {
    const auto s = static_cast<LogicalSignal>(i);
    EXPECT_EQ(from_file[s].message, defaults[s].message) << kLogicalSignalNames[i];
    EXPECT_EQ(from_file[s].signal, defaults[s].signal) << kLogicalSignalNames[i];
  }
}

TEST_F(DriveBase, MappingErrorsNameTheEntry) {
  traverse::test::TempDir dir;
  SignalMap map;
  rcs::ConfigError error;
  const std::string head = "[signals]\nwheel_speed_left_cmd = \"WheelSpeedCommand.LeftSpeedCmd\"\n";
  EXPECT_FALSE(load_signal_map(
      dir.write("a.toml", head + "wheel_speed_right_cmd = \"WheelSpeedCommand.Nope\"\n"), *dbc_,
      map, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.key, "wheel_speed_right_cmd");
  EXPECT_NE(error.reason.find("no signal 'Nope'"), std::string::npos) << error.reason;
  EXPECT_FALSE(load_signal_map(
      dir.write("b.toml", head + "wheel_speed_right_cmd = \"Missing.LeftSpeedCmd\"\n"), *dbc_, map,
      error));
  EXPECT_NE(error.reason.find("message 'Missing'"), std::string::npos) << error.reason;
  EXPECT_FALSE(load_signal_map(dir.write("c.toml", head), *dbc_, map, error));
  EXPECT_EQ(error.key, "wheel_speed_right_cmd");
  EXPECT_NE(error.reason.find("required"), std::string::npos) << error.reason;
  EXPECT_FALSE(
      load_signal_map(dir.write("d.toml", head + "wheel_sped = \"A.B\"\n"), *dbc_, map, error));
  EXPECT_EQ(error.line, 3);
  EXPECT_FALSE(load_signal_map(dir.write("e.toml", head + "wheel_speed_right_cmd = \"NoDot\"\n"),
                               *dbc_, map, error));
  EXPECT_NE(error.reason.find("Message.Signal"), std::string::npos) << error.reason;
  // A failed load leaves the earlier map alone.
  EXPECT_FALSE(map.mapped(LogicalSignal::kWheelSpeedLeftCmd));
}

}  // namespace
}  // namespace traverse::drivers::vehicle
