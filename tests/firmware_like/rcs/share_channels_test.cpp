// The one rule that shares a placement's channels (rcs::share_channels, channel_config.hpp): the
// endpoint names it gives, the instance suffix, the names it refuses, and a placement shared by
// it really reaching a second store that attaches (ShmRole::kAttach) as the operator station does;
// the segments go at a clean exit and a crashed owner's are replaced by the next start.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <string>

#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/shm_segment.hpp"

namespace traverse::rcs {
namespace {

struct Reading {
  static constexpr std::uint16_t kTypeId = 9101;
  static constexpr const char* kTypeName = "TestReading";
  std::uint64_t value = 0;
  std::uint32_t tag = 0;
  std::uint32_t pad = 0;
};

constexpr std::array<MessageTypeInfo, 1> kTypes = {{type_info_of<Reading>()}};

constexpr const char* kPlacement = R"(
[[channel]]
name = "wm1.layers"
type = "TestReading"
mode = "latest"
storage = "local"

[[channel]]
name = "sp1_left.command"
type = "TestReading"
mode = "queued"
queue = 4
storage = "shm"
endpoint = "/somewhere.else"

[[channel]]
name = "to_planner"
type = "TestReading"
mode = "latest"
storage = "udp"
endpoint = "127.0.0.1:47999"
)";

ChannelPlacement load() {
  ChannelPlacement placement;
  ConfigError error;
  EXPECT_TRUE(parse_channel_placement(kPlacement, "channels.toml", kTypes, placement, error))
      << error.to_string();
  return placement;
}

// A per-process instance, so parallel test runs never meet.
std::string instance(const char* what) {
  return std::string(what) + "-" + std::to_string(getpid());
}

TEST(SharedChannelEndpoint, IsThePrefixTheNameAndTheInstance) {
  EXPECT_EQ(shared_channel_endpoint("wm1.layers", ""), "/traverse-vehicle.wm1.layers");
  EXPECT_EQ(shared_channel_endpoint("sp1_left.image", "hil-42"),
            "/traverse-vehicle.sp1_left.image.hil-42");
  EXPECT_EQ(shared_channel_endpoint("a", "Eye_0"), "/traverse-vehicle.a.Eye_0");
  const std::string longest(kMaxShareInstanceLength, 'x');
  const std::string name(kMaxChannelNameLength, 'c');
  const std::string endpoint = shared_channel_endpoint(name, longest);
  EXPECT_EQ(endpoint.size(), 18 + 31 + 1 + 64u);
  EXPECT_TRUE(ShmSegment::valid_name(endpoint));
}

TEST(SharedChannelEndpoint, RefusesWhatCannotBeMappedWithoutRewritingIt) {
  EXPECT_EQ(shared_channel_endpoint("wm1/layers", ""), "");  // '/' would nest the name
  EXPECT_EQ(shared_channel_endpoint("Wm1", ""), "");         // not a channel name
  EXPECT_EQ(shared_channel_endpoint("", ""), "");
  EXPECT_EQ(shared_channel_endpoint(std::string(kMaxChannelNameLength + 1, 'c'), ""), "");
  EXPECT_EQ(shared_channel_endpoint("wm1.layers", "a.b"), "");  // '.' separates the instance
  EXPECT_EQ(shared_channel_endpoint("wm1.layers", "a b"), "");
  EXPECT_EQ(shared_channel_endpoint("wm1.layers", std::string(kMaxShareInstanceLength + 1, 'x')),
            "");
  EXPECT_TRUE(valid_share_instance("hil-123_eye0"));
  EXPECT_FALSE(valid_share_instance(""));
}

TEST(ShareChannels, MakesEveryLocalAndShmChannelSharedAndKeepsUdp) {
  ChannelPlacement placement = load();
  std::string error;
  ASSERT_TRUE(share_channels(placement, "run7", error)) << error;
  ASSERT_EQ(placement.channels.size(), 3u);
  EXPECT_EQ(placement.channels[0].storage, ChannelStorage::kShm);
  EXPECT_EQ(placement.channels[0].endpoint, "/traverse-vehicle.wm1.layers.run7");
  EXPECT_EQ(placement.channels[1].storage, ChannelStorage::kShm);
  EXPECT_EQ(placement.channels[1].endpoint, "/traverse-vehicle.sp1_left.command.run7");
  EXPECT_EQ(placement.channels[1].mode, ChannelMode::kQueued);
  EXPECT_EQ(placement.channels[1].slots, 4u);
  EXPECT_EQ(placement.channels[2].storage, ChannelStorage::kUdp);
  EXPECT_EQ(placement.channels[2].endpoint, "127.0.0.1:47999");

  ChannelPlacement unnamed = load();
  ASSERT_TRUE(share_channels(unnamed, "", error)) << error;
  EXPECT_EQ(unnamed.channels[0].endpoint, "/traverse-vehicle.wm1.layers");
}

TEST(ShareChannels, RefusesABadNameOrInstanceAndLeavesThePlacementAlone) {
  ChannelPlacement placement = load();
  placement.channels[1].name = "sp1 left";  // only a placement built in code can hold this
  std::string error;
  EXPECT_FALSE(share_channels(placement, "", error));
  EXPECT_EQ(error,
            "channels.toml:8: channel \"sp1 left\": cannot be shared: a shared channel's name "
            "must be 1..31 characters of [a-z0-9_.]");
  EXPECT_EQ(placement.channels[0].storage, ChannelStorage::kLocal) << "unchanged on failure";
  EXPECT_EQ(placement.channels[1].endpoint, "/somewhere.else");

  ChannelPlacement other = load();
  EXPECT_FALSE(share_channels(other, "a/b", error));
  EXPECT_NE(error.find("instance \"a/b\""), std::string::npos) << error;
  EXPECT_EQ(other.channels[0].storage, ChannelStorage::kLocal);
}

TEST(ShareChannels, ASecondStoreAttachesAndReadsWhatTheOwnerWrites) {
  const std::string name = instance("attach");
  ChannelPlacement placement = load();
  std::string error;
  ASSERT_TRUE(share_channels(placement, name, error)) << error;
  {
    ChannelStore owner;
    ASSERT_TRUE(owner.init(placement, ShmRole::kCreate, &error)) << error;
    ChannelWriter<Reading> writer;
    ASSERT_TRUE(owner.writer("wm1.layers", writer, &error)) << error;

    // The attaching process's view: the same file through the same rule.
    ChannelPlacement theirs = load();
    ASSERT_TRUE(share_channels(theirs, name, error)) << error;
    ChannelStore viewer;
    ASSERT_TRUE(viewer.init(theirs, ShmRole::kAttach, &error)) << error;
    ChannelReader<Reading> reader;
    ASSERT_TRUE(viewer.reader("wm1.layers", reader, &error)) << error;

    writer.write(Reading{1234, 7, 0});
    Reading got;
    EXPECT_TRUE(reader.read(got).is_new());
    EXPECT_EQ(got.value, 1234u);
    EXPECT_EQ(got.tag, 7u);
    EXPECT_GT(viewer.shm_bytes(), 0u);
    EXPECT_EQ(owner.local_bytes() > 0, true) << "the udp channel stays in the arena";
  }
  // A clean exit unlinks every segment: nothing is left to attach to.
  ShmSegment gone;
  EXPECT_EQ(ShmSegment::attach("/traverse-vehicle.wm1.layers." + name, 0, gone).error,
            ShmError::kNotFound);
  EXPECT_EQ(ShmSegment::attach("/traverse-vehicle.sp1_left.command." + name, 0, gone).error,
            ShmError::kNotFound);
}

TEST(ShareChannels, ACrashedOwnersSegmentsAreReplacedByTheRestart) {
  const std::string name = instance("crash");
  ChannelPlacement placement = load();
  std::string error;
  ASSERT_TRUE(share_channels(placement, name, error)) << error;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The owner dies without its destructors running, as a crash would.
    auto* store = new ChannelStore;
    std::string e;
    _exit(store->init(placement, ShmRole::kCreate, &e) ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string segment = "/traverse-vehicle.wm1.layers." + name;
  ShmSegment left;
  ASSERT_TRUE(ShmSegment::attach(segment, 0, left).ok()) << "a crash leaves the segment";
  left.reset();

  ChannelStore restarted;
  ASSERT_TRUE(restarted.init(placement, ShmRole::kCreate, &error)) << error;
  // And a second live owner under the same instance is refused, never shared.
  ChannelStore rival;
  EXPECT_FALSE(rival.init(placement, ShmRole::kCreate, &error));
  EXPECT_NE(error.find(segment), std::string::npos) << error;
}

}  // namespace
}  // namespace traverse::rcs
