// The channel placement loader: a valid file gives the expected specs, and each kind of mistake
// stops start-up with the exact file, line and key. Files are written to a temporary folder.
#include "firmware_like/rcs/channel_config.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <future>
#include <string>

#include "firmware_like/rcs/endpoint.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::rcs {
namespace {

constexpr std::array<MessageTypeInfo, 3> kTypes = {{
    {"DriveCommand", 120, 24},
    {"VehicleStatus", 121, 64},
    {"LocalPose", 130, 48},
}};

class ChannelConfigTest : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return dir_.write(name, text);
  }

  // Loads text from a file and expects failure; returns the error.
  ConfigError fail(const std::string& text) {
    path_ = write("channels.toml", text);
    ChannelPlacement placement;
    placement.source_file = "untouched";
    ConfigError error;
    EXPECT_FALSE(load_channel_placement(path_, kTypes, placement, error));
    EXPECT_EQ(placement.source_file, "untouched");  // out is left alone on failure
    EXPECT_TRUE(placement.channels.empty());
    EXPECT_EQ(error.file, path_);
    return error;
  }

  test::TempDir dir_;
  std::string path_;
};

constexpr const char* kValid = R"(# Two boards' worth of channels.
[[channel]]
name = "drive_command"
type = "DriveCommand"
mode = "latest"
storage = "local"

[[channel]]   # status to the OCU bridge
name = "vehicle.status"
type = "VehicleStatus"
mode = "queued"
queue = 16
storage = "udp"
endpoint = "10.0.0.2:7400"

[[channel]]
name = "local_pose"
type = "LocalPose"
mode = "latest"
queue = 1
storage = "shm"
endpoint = "/traverse.local_pose"
)";

TEST_F(ChannelConfigTest, ValidFileGivesExpectedSpecs) {
  const std::string path = write("channels.toml", kValid);
  ChannelPlacement placement;
  ConfigError error;
  ASSERT_TRUE(load_channel_placement(path, kTypes, placement, error)) << error.to_string();
  EXPECT_EQ(placement.source_file, path);
  ASSERT_EQ(placement.channels.size(), 3u);

  const ChannelSpec& a = placement.channels[0];
  EXPECT_EQ(a.name, "drive_command");
  EXPECT_EQ(a.type_name, "DriveCommand");
  EXPECT_EQ(a.type_id, 120);
  EXPECT_EQ(a.message_size, 24u);
  EXPECT_EQ(a.mode, ChannelMode::kLatest);
  EXPECT_EQ(a.slots, kDefaultLatestSlots);
  EXPECT_EQ(a.storage, ChannelStorage::kLocal);
  EXPECT_EQ(a.endpoint, "");
  EXPECT_EQ(a.line, 2);

  const ChannelSpec& b = placement.channels[1];
  EXPECT_EQ(b.name, "vehicle.status");
  EXPECT_EQ(b.type_name, "VehicleStatus");
  EXPECT_EQ(b.type_id, 121);
  EXPECT_EQ(b.message_size, 64u);
  EXPECT_EQ(b.mode, ChannelMode::kQueued);
  EXPECT_EQ(b.slots, 16u);
  EXPECT_EQ(b.storage, ChannelStorage::kUdp);
  EXPECT_EQ(b.endpoint, "10.0.0.2:7400");
  EXPECT_EQ(b.line, 8);

  const ChannelSpec& c = placement.channels[2];
  EXPECT_EQ(c.name, "local_pose");
  EXPECT_EQ(c.type_id, 130);
  EXPECT_EQ(c.message_size, 48u);
  EXPECT_EQ(c.mode, ChannelMode::kLatest);
  EXPECT_EQ(c.slots, 1u);
  EXPECT_EQ(c.storage, ChannelStorage::kShm);
  EXPECT_EQ(c.endpoint, "/traverse.local_pose");
  EXPECT_EQ(c.line, 16);
}

TEST_F(ChannelConfigTest, ParseFromTextMatchesFile) {
  ChannelPlacement placement;
  ConfigError error;
  ASSERT_TRUE(parse_channel_placement(kValid, "inline.toml", kTypes, placement, error))
      << error.to_string();
  EXPECT_EQ(placement.source_file, "inline.toml");
  EXPECT_EQ(placement.channels.size(), 3u);
}

TEST_F(ChannelConfigTest, EmptyFileHasNoChannels) {
  ChannelPlacement placement;
  ConfigError error;
  ASSERT_TRUE(parse_channel_placement("# nothing yet\n", "empty.toml", kTypes, placement, error));
  EXPECT_TRUE(placement.channels.empty());
}

TEST_F(ChannelConfigTest, ExampleFileInTheRepositoryLoads) {
  const std::filesystem::path example =
      std::filesystem::path(TRAVERSE_SOURCE_DIR) / "config" / "channels.example.toml";
  constexpr std::array<MessageTypeInfo, 4> kExampleTypes = {{
      {"DriveCommand", 120, 24},
      {"VehicleStatus", 121, 64},
      {"LocalPose", 130, 48},
      {"Waypoints", 140, 1032},
  }};
  ChannelPlacement placement;
  ConfigError error;
  ASSERT_TRUE(load_channel_placement(example.string(), kExampleTypes, placement, error))
      << error.to_string();
  EXPECT_GE(placement.channels.size(), 3u);
}

TEST_F(ChannelConfigTest, MissingFile) {
  const std::string path = (dir_.path() / "nope.toml").string();
  ChannelPlacement placement;
  ConfigError error;
  ASSERT_FALSE(load_channel_placement(path, kTypes, placement, error));
  EXPECT_EQ(error.file, path);
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.key, "");
  EXPECT_EQ(error.to_string(), path + ":0:0: cannot open file (No such file or directory)");
}

TEST_F(ChannelConfigTest, SyntaxError) {
  const ConfigError e = fail("[[channel]]\nname = \"a\"\ntype = DriveCommand\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_GT(e.column, 0);
  EXPECT_EQ(e.key, "");
  EXPECT_FALSE(e.reason.empty());
  EXPECT_EQ(e.to_string().rfind(path_ + ":3:", 0), 0u) << e.to_string();
}

TEST_F(ChannelConfigTest, DuplicateKeyIsASyntaxError) {
  const ConfigError e = fail("[[channel]]\nname = \"a\"\nname = \"b\"\n");
  EXPECT_EQ(e.line, 3);
}

TEST_F(ChannelConfigTest, UnknownKeyInChannel) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
      "storage = \"local\"\nslots = 4\n");
  EXPECT_EQ(e.line, 6);
  EXPECT_EQ(e.column, 1);
  EXPECT_EQ(e.key, "slots");
  EXPECT_EQ(e.to_string(), path_ +
                               ":6:1: key 'slots': unknown key (allowed: name, type, mode, queue, "
                               "storage, endpoint)");
}

TEST_F(ChannelConfigTest, UnknownKeyReportedIsTheFirstInTheFile) {
  // "zebra" sorts after "apple" but comes first in the file.
  const ConfigError e = fail("[[channel]]\nzebra = 1\napple = 2\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.key, "zebra");
}

TEST_F(ChannelConfigTest, UnknownKeyAtTopLevel) {
  const ConfigError e = fail("version = 1\n[[channel]]\nname = \"a\"\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.key, "version");
  EXPECT_EQ(e.to_string(), path_ + ":1:1: key 'version': unknown key (allowed: channel)");
}

TEST_F(ChannelConfigTest, MisspelledSectionIsAnUnknownKey) {
  const ConfigError e = fail("\n[[channels]]\nname = \"a\"\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.key, "channels");
}

TEST_F(ChannelConfigTest, ChannelMustBeAnArrayOfTables) {
  const ConfigError e = fail("[channel]\nname = \"a\"\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.key, "channel");
  EXPECT_NE(e.reason.find("[[channel]]"), std::string::npos) << e.reason;
}

TEST_F(ChannelConfigTest, WrongType) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"queued\"\n"
      "queue = \"eight\"\nstorage = \"local\"\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_EQ(e.column, 9);
  EXPECT_EQ(e.key, "queue");
  EXPECT_EQ(e.to_string(), path_ + ":5:9: key 'queue': must be an integer (got string)");
}

TEST_F(ChannelConfigTest, WrongTypeForName) {
  const ConfigError e = fail("[[channel]]\nname = 7\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.key, "name");
  EXPECT_EQ(e.reason, "must be a string (got integer)");
}

TEST_F(ChannelConfigTest, QueueOutOfRange) {
  for (const char* value : {"0", "4097", "-3"}) {
    const ConfigError e =
        fail(std::string("[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"queued\"\n"
                         "storage = \"local\"\nqueue = ") +
             value + "\n");
    EXPECT_EQ(e.line, 6) << value;
    EXPECT_EQ(e.key, "queue");
    EXPECT_EQ(e.reason, std::string("must be in 1..4096 (got ") + value + ")");
  }
}

TEST_F(ChannelConfigTest, BadModeValue) {
  const ConfigError e =
      fail("[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"newest\"\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.key, "mode");
  EXPECT_EQ(e.reason, "must be one of \"latest\", \"queued\" (got \"newest\")");
}

TEST_F(ChannelConfigTest, BadStorageValue) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\nstorage = \"tcp\"\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_EQ(e.key, "storage");
  EXPECT_EQ(e.reason, "must be one of \"local\", \"shm\", \"udp\" (got \"tcp\")");
}

TEST_F(ChannelConfigTest, MissingRequiredKeyPointsAtTheChannel) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\nstorage = \"local\"\n"
      "\n[[channel]]\nname = \"b\"\nmode = \"latest\"\nstorage = \"local\"\n");
  EXPECT_EQ(e.line, 7);
  EXPECT_EQ(e.key, "type");
  EXPECT_EQ(e.to_string(), path_ + ":7:1: key 'type': missing required key");
}

TEST_F(ChannelConfigTest, QueuedNeedsQueue) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"queued\"\nstorage = "
      "\"local\"\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.key, "queue");
  EXPECT_EQ(e.reason, "missing required key (a queued channel needs its length)");
}

TEST_F(ChannelConfigTest, DuplicateChannelNameNamesBothLines) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\nstorage = \"local\"\n"
      "[[channel]]\nname = \"b\"\ntype = \"DriveCommand\"\nmode = \"latest\"\nstorage = \"local\"\n"
      "[[channel]]\ntype = \"LocalPose\"\nname = \"a\"\n");
  EXPECT_EQ(e.line, 13);
  EXPECT_EQ(e.key, "name");
  EXPECT_EQ(e.to_string(),
            path_ + ":13:8: key 'name': duplicate channel name \"a\" (first declared at line 2)");
}

TEST_F(ChannelConfigTest, SharedMemorySegmentUsedTwice) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\nstorage = \"shm\"\n"
      "endpoint = \"/traverse.x\"\n"
      "[[channel]]\nname = \"b\"\ntype = \"LocalPose\"\nmode = \"latest\"\nstorage = \"shm\"\n"
      "endpoint = \"/traverse.x\"\n");
  EXPECT_EQ(e.to_string(),
            path_ +
                ":12:12: key 'endpoint': shm segment \"/traverse.x\" already used by "
                "channel \"a\" (line 1)");
}

TEST_F(ChannelConfigTest, UdpEndpointsMayBeShared) {
  ChannelPlacement placement;
  ConfigError error;
  EXPECT_TRUE(parse_channel_placement(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\nstorage = \"udp\"\n"
      "endpoint = \"127.0.0.1:5600\"\n"
      "[[channel]]\nname = \"b\"\ntype = \"LocalPose\"\nmode = \"latest\"\nstorage = \"udp\"\n"
      "endpoint = \"127.0.0.1:5600\"\n",
      "x.toml", kTypes, placement, error))
      << error.to_string();
  EXPECT_EQ(placement.channels.size(), 2u);
}

TEST_F(ChannelConfigTest, IllFormedChannelName) {
  for (const char* name : {"Drive", "drive-command", "", "a_name_that_is_far_too_long_to_fit"}) {
    const ConfigError e = fail(std::string("[[channel]]\nname = \"") + name + "\"\n");
    EXPECT_EQ(e.line, 2) << name;
    EXPECT_EQ(e.key, "name");
    EXPECT_EQ(e.reason,
              std::string("must be 1..31 characters of [a-z0-9_.] (got \"") + name + "\")");
  }
  // 31 characters is the limit, and fine.
  ChannelPlacement placement;
  ConfigError error;
  EXPECT_TRUE(parse_channel_placement(
      "[[channel]]\nname = \"abcdefghijklmnopqrstuvwxyz01234\"\ntype = \"LocalPose\"\n"
      "mode = \"latest\"\nstorage = \"local\"\n",
      "x.toml", kTypes, placement, error))
      << error.to_string();
}

TEST_F(ChannelConfigTest, UnknownMessageTypeListsKnownOnes) {
  const ConfigError e = fail("[[channel]]\nname = \"a\"\ntype = \"DriveComand\"\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.key, "type");
  EXPECT_EQ(e.reason,
            "unknown message type \"DriveComand\" (known: DriveCommand, VehicleStatus, LocalPose)");
}

TEST_F(ChannelConfigTest, EndpointMissingForShmAndUdp) {
  for (const char* storage : {"shm", "udp"}) {
    const ConfigError e =
        fail(std::string("[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
                         "storage = \"") +
             storage + "\"\n");
    EXPECT_EQ(e.line, 1) << storage;
    EXPECT_EQ(e.key, "endpoint");
    EXPECT_EQ(e.reason,
              std::string("missing required key (storage \"") + storage + "\" needs an endpoint)");
  }
}

TEST_F(ChannelConfigTest, EndpointNotAllowedForLocal) {
  const ConfigError e = fail(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
      "storage = \"local\"\nendpoint = \"/x\"\n");
  EXPECT_EQ(e.line, 6);
  EXPECT_EQ(e.key, "endpoint");
  EXPECT_EQ(e.reason, "not allowed for storage \"local\"");
}

TEST_F(ChannelConfigTest, IllFormedShmEndpoint) {
  for (const char* endpoint : {"traverse.drive", "/", "/a/b", "/sp ace"}) {
    const ConfigError e =
        fail(std::string("[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
                         "storage = \"shm\"\nendpoint = \"") +
             endpoint + "\"\n");
    EXPECT_EQ(e.line, 6) << endpoint;
    EXPECT_EQ(e.key, "endpoint");
    EXPECT_NE(e.reason.find("shm segment name"), std::string::npos) << e.reason;
  }
}

TEST_F(ChannelConfigTest, IllFormedUdpEndpoint) {
  for (const char* endpoint : {"10.0.0.2", "10.0.0.2:", ":7400", "10.0.0.2:0", "10.0.0.2:65536",
                               "10.0.0.2:74x0", "host name:80", "10.0.0.2:07400"}) {
    const ConfigError e =
        fail(std::string("[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
                         "storage = \"udp\"\nendpoint = \"") +
             endpoint + "\"\n");
    EXPECT_EQ(e.line, 6) << endpoint;
    EXPECT_EQ(e.key, "endpoint");
    EXPECT_EQ(e.reason, std::string("udp endpoint must be \"a.b.c.d:port\" or \"localhost:port\" "
                                    "with port 1..65535 (got \"") +
                            endpoint + "\")");
  }
  ChannelPlacement placement;
  ConfigError error;
  EXPECT_TRUE(parse_channel_placement(
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
      "storage = \"udp\"\nendpoint = \"localhost:65535\"\n",
      "x.toml", kTypes, placement, error))
      << error.to_string();
}

// The placement accepts exactly what the UDP driver can open (rcs/endpoint.hpp): numeric IPv4 or
// localhost, no host names (no DNS at start-up), port 1..65535.
TEST_F(ChannelConfigTest, UdpEndpointMustBeWhatTheDriverOpens) {
  const ConfigError e = fail(
      "# the OCU by name: the bridge could not open it\n"
      "[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
      "storage = \"udp\"\nendpoint = \"ocu.local:7000\"\n");
  EXPECT_EQ(
      e.to_string(),
      path_ +
          ":7:12: key 'endpoint': udp endpoint must be \"a.b.c.d:port\" or \"localhost:port\" with "
          "port 1..65535 (got \"ocu.local:7000\")");
  for (const char* bad : {"ocu-laptop:7000", "127.0.0.1:0", "localhost:0", "127.0.0.1:65536",
                          "localhost:65536", "LOCALHOST:7000", "10.0.0.256:7000", "10.0.0:7000"}) {
    const ConfigError b =
        fail(std::string("[[channel]]\nname = \"a\"\ntype = \"DriveCommand\"\nmode = \"latest\"\n"
                         "storage = \"udp\"\nendpoint = \"") +
             bad + "\"\n");
    EXPECT_EQ(b.line, 6) << bad;
    EXPECT_EQ(b.key, "endpoint") << bad;
  }
  for (const char* good : {"127.0.0.1:7000", "localhost:7000", "10.0.0.2:1", "0.0.0.0:65535"}) {
    const std::string path = write("good.toml", std::string("[[channel]]\nname = \"a\"\n"
                                                            "type = \"DriveCommand\"\n"
                                                            "mode = \"latest\"\nstorage = \"udp\"\n"
                                                            "endpoint = \"") +
                                                    good + "\"\n");
    ChannelPlacement placement;
    ConfigError error;
    ASSERT_TRUE(load_channel_placement(path, kTypes, placement, error)) << error.to_string();
    ASSERT_EQ(placement.channels.size(), 1u);
    EXPECT_EQ(placement.channels[0].endpoint, good);
  }
  EXPECT_TRUE(valid_udp_peer_endpoint("127.0.0.1:7000"));
  EXPECT_FALSE(valid_udp_peer_endpoint("ocu.local:7000"));
}

// The reusable table helpers, as the vehicle and course loaders will use them.
TEST(ConfigTable, HelpersReadAndCheckValues) {
  ConfigDocument doc;
  ConfigError error;
  ASSERT_TRUE(
      doc.parse("speed = 1\nwidth = 0.75\nenabled = true\nname = \"lagr\"\ncount = 5000000000\n"
                "[limits]\nmax = 3\n",
                "vehicle.toml", error))
      << error.to_string();
  const ConfigTable root = doc.root();
  constexpr std::string_view kAllowed[] = {"speed", "width", "enabled", "name", "count", "limits"};
  EXPECT_TRUE(root.check_keys(kAllowed, error));

  double speed = 0;
  EXPECT_TRUE(root.required_number("speed", 0.0, 2.0, speed, error));
  EXPECT_EQ(speed, 1.0);
  double width = 0;
  EXPECT_FALSE(root.required_number("width", 0.0, 0.5, width, error));
  EXPECT_EQ(error.reason, "must be in 0..0.5 (got 0.75)");
  EXPECT_EQ(error.line, 2);
  double absent = 9.5;
  EXPECT_TRUE(root.optional_number("absent", 0.0, 10.0, absent, error));
  EXPECT_EQ(absent, 9.5);

  bool enabled = false;
  EXPECT_TRUE(root.required_bool("enabled", enabled, error));
  EXPECT_TRUE(enabled);
  EXPECT_FALSE(root.required_bool("name", enabled, error));
  EXPECT_EQ(error.reason, "must be true or false (got string)");

  std::int64_t count = 0;
  EXPECT_TRUE(root.required_integer<std::int64_t>("count", 0, 10'000'000'000, count, error));
  EXPECT_EQ(count, 5'000'000'000);
  std::uint16_t small = 7;
  EXPECT_FALSE(root.optional_integer<std::uint16_t>("count", 0, 65535, small, error));
  EXPECT_EQ(small, 7);
  EXPECT_EQ(error.line, 5);

  ConfigTable limits;
  ASSERT_TRUE(root.required_table("limits", limits, error));
  EXPECT_EQ(limits.line(), 6);
  int max = 0;
  EXPECT_TRUE(limits.required_integer<int>("max", 1, 10, max, error));
  EXPECT_EQ(max, 3);
  EXPECT_FALSE(root.required_table("missing", limits, error));
  EXPECT_EQ(error.key, "missing");

  constexpr std::string_view kTooFew[] = {"speed"};
  EXPECT_FALSE(root.check_keys(kTooFew, error));
  EXPECT_EQ(error.key, "width");
  EXPECT_EQ(error.line, 2);
}

TEST(ConfigTable, DocumentSurvivesAMove) {
  ConfigDocument first;
  ConfigError error;
  ASSERT_TRUE(first.parse("a = 1\n", "moved.toml", error));
  ConfigDocument second = std::move(first);
  const ConfigTable root = second.root();
  EXPECT_EQ(root.file(), "moved.toml");
  EXPECT_EQ(second.source_name(), "moved.toml");
  int a = 0;
  EXPECT_TRUE(root.required_integer<int>("a", 0, 5, a, error));
  EXPECT_EQ(a, 1);
}

TEST(ConfigError, ToStringWithoutKey) {
  const ConfigError e{"f.toml", 3, 7, "", "unexpected character"};
  EXPECT_EQ(e.to_string(), "f.toml:3:7: unexpected character");
  const ConfigError k{"f.toml", 4, 1, "queue", "must be an integer (got string)"};
  EXPECT_EQ(k.to_string(), "f.toml:4:1: key 'queue': must be an integer (got string)");
}

}  // namespace
// The config reader against files that are not config files (issue 29 item 6).
TEST(ConfigDocument, AFifoIsRefusedWithoutBlocking) {
  test::TempDir dir;
  const std::string fifo = (dir.path() / "config.toml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto load = std::async(std::launch::async, [&] {
    ConfigDocument doc;
    ConfigError error;
    const bool ok = doc.load_file(fifo, error);
    return std::make_pair(ok, error.to_string());
  });
  if (load.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
    // It waits for a writer: give it one, so the test fails instead of hanging.
    const int writer = ::open(fifo.c_str(), O_WRONLY);
    ::close(writer);
    load.wait();
    FAIL() << "load_file blocked on a FIFO";
  }
  const auto [ok, text] = load.get();
  EXPECT_FALSE(ok);
  EXPECT_NE(text.find(fifo + ":0:0: not a regular file (a FIFO)"), std::string::npos) << text;
}

TEST(ConfigDocument, ADirectoryAndAHugeFileAreRefusedBeforeReading) {
  test::TempDir dir;
  ConfigDocument doc;
  ConfigError error;
  EXPECT_FALSE(doc.load_file(dir.path().string(), error));
  EXPECT_NE(error.reason.find("not a regular file (a directory)"), std::string::npos)
      << error.to_string();
  const std::string big = dir.write("big.toml", "# " + std::string(kMaxConfigFileBytes, 'x'));
  EXPECT_FALSE(doc.load_file(big, error));
  EXPECT_NE(
      error.reason.find("larger than the " + std::to_string(kMaxConfigFileBytes) + "-byte limit"),
      std::string::npos)
      << error.to_string();
}

TEST(ConfigDocument, AHugeKeyIsQuotedOnlyInPart) {
  const std::string key(1 << 20, 'k');
  ConfigDocument doc;
  ConfigError error;
  ASSERT_TRUE(doc.parse(key + " = 1\n", "big_key.toml", error)) << error.to_string();
  constexpr std::string_view kAllowed[] = {"speed"};
  ASSERT_FALSE(doc.root().check_keys(kAllowed, error));
  const std::string text = error.to_string();
  EXPECT_LT(text.size(), 300u) << text.size();
  EXPECT_NE(text.find("key '" + std::string(kMaxQuotedLength, 'k') + "...' (1048576 characters)"),
            std::string::npos)
      << text.substr(0, 200);
  // A short key is quoted in full, as before.
  EXPECT_EQ(traverse::rcs::quoted("speed"), "\"speed\"");
  EXPECT_EQ(traverse::rcs::quoted(key),
            "\"" + std::string(kMaxQuotedLength, 'k') + "...\" (1048576 characters)");
}

// Found by fuzz_config and fuzz_course: toml++ 3.3.0 reaches __builtin_unreachable() (undefined
// behaviour) when it asks whether some non-ASCII characters (U+00A1..U+0499, U+2CEE..U+30E7) are
// whitespace: where a key, a value's end or a line-ending backslash's trim is expected. Such text
// is refused before toml++ sees it, with its place; non-ASCII text inside strings and comments
// still reads.
TEST(ConfigDocument, NonAsciiWhereTomlExpectsWhitespaceIsRefusedWithItsPlace) {
  struct Case {
    std::string text;
    int line;
    int column;
  };
  const Case cases[] = {
      {" \xd1\xa0", 1, 2},                         // U+0460 before the first key
      {"a = 1 \xc2\xa7\n", 1, 7},                  // U+00A7 after a value
      {"[t]\nb = 2\n\xe3\x80\x81 = 1\n", 3, 1},    // U+3001 as a key
      {"s = \"\"\"\\\n  \xc2\xa7\"\"\"\n", 2, 3},  // U+00A7 after a line-ending backslash
      // fuzz-long's find: a quote inside a bare value opens no string, so U+0244 is outside one.
      {" s=1'979-05-2Tz07:3\xc9\x84"
       "979",
       1, 20},
      // fuzz-long's second find: '=' inside a bare value is no place for a value to start.
      {"e = 3:==\"=\xc2\xa7\"", 1, 11},
      // After a complete value, and inside a bare key, a quote opens nothing either.
      {"a = \"x\"\"\xc2\xa7\"\n", 1, 9},
      {"ab\"\xc2\xa7\" = 1\n", 1, 4},
      {"arr = [1 \"\xc2\xa7\"]\n", 1, 11},
  };
  for (const Case& c : cases) {
    ConfigDocument doc;
    ConfigError error;
    ASSERT_FALSE(doc.parse(c.text, "unicode.toml", error)) << c.text;
    EXPECT_EQ(error.line, c.line) << c.text;
    EXPECT_EQ(error.column, c.column) << c.text;
    EXPECT_NE(error.reason.find("non-ASCII"), std::string::npos) << error.to_string();
  }
  ConfigDocument doc;
  ConfigError error;
  const std::string fine =
      "# heading 10\xc2\xb0\nname = \"caf\xc3\xa9\" # \xc2\xa7\nlit = '\xd1\xa0'\n"
      "ml = \"\"\"\n\xc2\xa7 \\\"\"\" \xd1\xa0\"\"\"\nmll = \'\'\'\xc2\xa7\'\'\'\n"
      "arr = [\"a\", \"\xc3\xa9\",\n  '\xd1\xa0']\ninl = { k = \"\xc3\xa9\" }\n"
      "\"q\xc3\xa9\" = 1\nd.\"\xc3\xa9\" = 2\n"
      "nested = [[\"\xc3\xa9\", { k = '\xd1\xa0', \"\xc3\xa9\" = [\"\xc2\xa7\"] }],\n"
      "  # \xc2\xa7 a comment inside an array\n  \"\xd1\xa0\",\n]\n"
      "[\"t\xc3\xa9\".\"u\xc3\xa9\"]\nv = \"\xc3\xa9\"\n";
  ASSERT_TRUE(doc.parse(fine, "unicode.toml", error)) << error.to_string();
  std::string name;
  ASSERT_TRUE(doc.root().required_string("name", name, error));
  EXPECT_EQ(name, "caf\xc3\xa9");
  ASSERT_TRUE(doc.root().required_string("ml", name, error));
  EXPECT_EQ(name, "\xc2\xa7 \"\"\" \xd1\xa0");
}

}  // namespace traverse::rcs
