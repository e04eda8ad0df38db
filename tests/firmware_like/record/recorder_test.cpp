// The recorder (firmware_like/record/recorder): what its cycle reads from the channels reaches the
// file with the generation as the sequence and the cycle's time as the log time (in real time the
// time it was read); queued channels
// lose nothing between cycles; a full ring drops and counts instead of waiting; camera images are
// thinned to image_period_s; files rotate by size and the oldest go past the disk budget; the
// cycle and the writer thread allocate nothing after start().
#include "firmware_like/record/recorder.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/record/mcap_reader.hpp"
#include "firmware_like/record/message_schema.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::record {
namespace {

template <rcs::Message T>
rcs::ChannelSpec spec(const char* name, rcs::ChannelMode mode, std::uint32_t slots) {
  rcs::ChannelSpec s;
  s.name = name;
  s.type_name = T::kTypeName;
  s.type_id = T::kTypeId;
  s.message_size = sizeof(T);
  s.mode = mode;
  s.slots = slots;
  return s;
}

struct Fixture {
  rcs::ChannelStore store;
  rcs::ChannelWriter<msg::LocalPose> pose;
  rcs::ChannelWriter<rcs::NodeStatus> status;
  rcs::ChannelWriter<msg::CameraImage> image;
  Fixture() {
    rcs::ChannelPlacement p;
    p.source_file = "test";
    p.channels.push_back(spec<msg::LocalPose>("pose.local", rcs::ChannelMode::kLatest, 1));
    p.channels.push_back(spec<rcs::NodeStatus>("status", rcs::ChannelMode::kQueued, 8));
    p.channels.push_back(spec<msg::CameraImage>("sp1_left.image", rcs::ChannelMode::kLatest, 1));
    std::string error;
    EXPECT_TRUE(store.init(p, rcs::ShmRole::kCreate, &error)) << error;
    EXPECT_TRUE(store.writer("pose.local", pose, &error)) << error;
    EXPECT_TRUE(store.writer("status", status, &error)) << error;
    EXPECT_TRUE(store.writer("sp1_left.image", image, &error)) << error;
  }
};

rcs::CycleContext at_ms(std::int64_t ms) {
  rcs::CycleContext c;
  c.now = ms * rcs::kNanosPerMilli;
  return c;
}

TEST(Recorder, EveryMessageReachesTheFileWithItsGenerationAndCycleTime) {
  test::TempDir dir;
  Fixture f;
  Recorder r;
  RecorderOptions o;
  o.path = (dir.path() / "r.mcap").string();
  o.image_period_s = 0.1;
  o.ring_bytes = 8u << 20;
  std::string error;
  ASSERT_TRUE(r.init(f.store, o, error)) << error;
  ASSERT_TRUE(r.start(error)) << error;
  msg::LocalPose pose;
  rcs::NodeStatus status{};
  msg::CameraImage* image = new msg::CameraImage{};
  image->width = 4;
  image->height = 2;
  test::AllocationGuard guard;
  for (int k = 0; k < 50; ++k) {
    pose.x_m = k;
    f.pose.write(pose);
    // Three status messages per cycle: the queued channel keeps all of them.
    for (int j = 0; j < 3; ++j) {
      status.heartbeat = static_cast<std::uint32_t>(3 * k + j);
      f.status.write(status);
    }
    image->generation = static_cast<std::uint64_t>(k);
    f.image.write(*image);
    r.run_cycle(at_ms(20 * k));
  }
  r.stop();
  EXPECT_EQ(guard.count(), 0u) << "the cycle or the writer thread allocated";
  delete image;
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels()[0].recorded, 50u);
  EXPECT_EQ(r.channels()[1].recorded, 150u);
  EXPECT_EQ(r.channels()[1].missed, 0u);
  // One image every 100 ms of the 20 ms cycles: 10 of 50.
  EXPECT_EQ(r.channels()[2].recorded, 10u);
  EXPECT_EQ(r.channels()[2].skipped, 40u);
  EXPECT_EQ(r.write_errors(), 0u);

  McapRecording m;
  ASSERT_TRUE(read_mcap_file(o.path, m)) << m.problem;
  ASSERT_EQ(m.channels.size(), 3u);
  EXPECT_EQ(m.channels[0].topic, "pose.local");
  EXPECT_EQ(m.count(0), 50u);
  EXPECT_EQ(m.count(1), 150u);
  EXPECT_EQ(m.count(2), 10u);
  const McapSchema* schema = m.schema(m.channels[0].schema_id);
  ASSERT_NE(schema, nullptr);
  EXPECT_EQ(schema->name, "LocalPose");
  EXPECT_EQ(schema->data.rfind("struct LocalPose " + std::to_string(sizeof(msg::LocalPose)), 0),
            0u);
  std::uint64_t k = 0;
  for (const McapMessage& msg : m.messages) {
    if (msg.channel != 0)
      continue;
    EXPECT_EQ(msg.sequence, k);  // the channel's generation
    EXPECT_EQ(msg.log_time, k * 20 * rcs::kNanosPerMilli);
    // The bytes, zero-filled to the struct, are the message written.
    msg::LocalPose back{};
    const auto d = m.data(msg);
    ASSERT_LE(d.size(), sizeof(back));
    std::memcpy(&back, d.data(), d.size());
    EXPECT_EQ(back.x_m, static_cast<double>(k));
    ++k;
  }
  EXPECT_EQ(k, 50u);
}

// In real time a recorder cycle that starts late reads messages released after its own
// scheduled start: their log time is when they were read, never before their stamps.
TEST(Recorder, InRealTimeTheLogTimeIsWhenTheMessageWasRead) {
  struct LateClock final : rcs::Clock {
    rcs::Nanos t = 0;
    rcs::Nanos now() const override { return t; }
    void sleep_until(rcs::Nanos) override {}
  } clock;
  test::TempDir dir;
  Fixture f;
  Recorder r;
  RecorderOptions o;
  o.path = (dir.path() / "r.mcap").string();
  o.channels = {"pose.local"};
  std::string error;
  ASSERT_TRUE(r.init(f.store, o, error)) << error;
  ASSERT_TRUE(r.start(error, &clock)) << error;
  msg::LocalPose pose;
  f.pose.write(pose);
  clock.t = 57 * rcs::kNanosPerMilli;  // the 40 ms cycle ran 17 ms late
  r.run_cycle(at_ms(40));
  f.pose.write(pose);
  clock.t = 59 * rcs::kNanosPerMilli;  // a clock behind the schedule never moves a time back
  r.run_cycle(at_ms(60));
  r.stop();
  McapRecording m;
  ASSERT_TRUE(read_mcap_file(o.path, m)) << m.problem;
  ASSERT_EQ(m.messages.size(), 2u);
  EXPECT_EQ(m.messages[0].log_time, std::uint64_t{57} * rcs::kNanosPerMilli);
  EXPECT_EQ(m.messages[1].log_time, std::uint64_t{60} * rcs::kNanosPerMilli);
}

TEST(Recorder, AFullRingDropsAndCountsWithoutWaiting) {
  test::TempDir dir;
  Fixture f;
  Recorder r;
  RecorderOptions o;
  o.path = (dir.path() / "r.mcap").string();
  o.channels = {"status"};
  // The least the recorder accepts: two whole messages and their headers.
  o.ring_bytes = 2 * (24 + sizeof(rcs::NodeStatus)) + 64;
  std::string error;
  ASSERT_TRUE(r.init(f.store, o, error)) << error;
  ASSERT_TRUE(r.start(error)) << error;
  rcs::NodeStatus status;
  std::memset(static_cast<void*>(&status), 0x5A,
              sizeof(status));  // no trailing zeros: every message full size
  for (int j = 0; j < 8; ++j)
    f.status.write(status);
  r.run_cycle(at_ms(0));  // 8 new in one cycle: more than the ring holds
  r.stop();
  const RecordedChannel& c = r.channels()[0];
  EXPECT_GT(c.dropped, 0u);
  EXPECT_EQ(c.recorded + c.dropped, 8u);
  McapRecording m;
  ASSERT_TRUE(read_mcap_file(o.path, m)) << m.problem;
  EXPECT_EQ(m.count(0), c.recorded);
}

TEST(Recorder, RotatesBySizeAndDeletesTheOldestPastTheBudget) {
  test::TempDir dir;
  Fixture f;
  Recorder r;
  RecorderOptions o;
  o.path = (dir.path() / "r.mcap").string();
  o.channels = {"status"};
  o.compression = Compression::kNone;
  o.chunk_bytes = 4096;
  o.rotate_bytes = 16 * 1024;
  o.disk_budget_bytes = 64 * 1024;
  o.wait_for_room = true;
  std::string error;
  ASSERT_TRUE(r.init(f.store, o, error)) << error;
  ASSERT_TRUE(r.start(error)) << error;
  rcs::NodeStatus status;
  std::memset(static_cast<void*>(&status), 0x5A, sizeof(status));
  for (int k = 0; k < 400; ++k) {
    status.heartbeat = static_cast<std::uint32_t>(k + 1);
    f.status.write(status);
    r.run_cycle(at_ms(20 * k));
  }
  r.stop();
  EXPECT_EQ(r.channels()[0].recorded, 400u);
  const std::vector<std::string> files = r.files();
  ASSERT_GE(files.size(), 3u);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "r_0000.mcap"));
  std::uintmax_t total = 0;
  std::uint64_t messages = 0;
  for (const std::string& file : files) {
    total += std::filesystem::file_size(file);
    McapRecording m;
    ASSERT_TRUE(read_mcap_file(file, m)) << m.problem;
    messages += m.messages.size();
  }
  EXPECT_LE(total, o.disk_budget_bytes + 8 * 1024);  // the open file may pass by a chunk
  EXPECT_LT(messages, 400u);
  EXPECT_TRUE(std::filesystem::exists(files.back()));
}

TEST(MessageSchema, EveryKernelAndCatalogTypeHasASchemaAndTrailingZerosAreLeftOut) {
  EXPECT_EQ(recorded_types().size(), 3u + 18u);
  for (const RecordedType& t : recorded_types()) {
    const std::string text = schema_text(t);
    EXPECT_EQ(text.rfind(std::string("struct ") + t.type_name + " " + std::to_string(t.size), 0),
              0u)
        << text;
  }
  EXPECT_NE(find_recorded_type(msg::CameraImage::kTypeId), nullptr);
  EXPECT_EQ(find_recorded_type(9999), nullptr);
  std::byte m[40] = {};
  EXPECT_EQ(encoded_size(m), 0u);
  m[0] = std::byte{1};
  EXPECT_EQ(encoded_size(m), 1u);
  m[20] = std::byte{2};
  EXPECT_EQ(encoded_size(m), 21u);
  m[39] = std::byte{3};
  EXPECT_EQ(encoded_size(m), 40u);
}

}  // namespace
}  // namespace traverse::record
