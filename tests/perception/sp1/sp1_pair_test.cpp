// The SP1 node's raw pairs for the recorder (msg::CameraPair on sp1_*.pair; issue 28, "camera
// pairs are recorded"; docs/recording.md): a known BGR pair comes out byte for byte, left then
// right with nothing after them, with the source's sequence and stamp; at most one per pair
// period of cycle time, every grabbed pair numbered; a pair the source dropped is written as a
// drop without pixels; frames larger than a CameraPair holds are refused at binding, not cut;
// an unbound node writes nothing; and writing pairs allocates nothing.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "perception/sp1/sp1_node.hpp"
#include "tests/perception/sp1/synthetic_pair.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

using namespace synthetic;

// One SP1 node over `source`, started, with its pairs bound (unless `bind` is false); runs
// cycles kStep apart from t = 1 s.
class PairRig {
 public:
  PairRig(camera::FrameSource& source, int width, int height, rcs::Nanos period, bool bind = true)
      : rectify_(width, height), node_("sp1_left", config(period), source, rectify_) {
    node_.bind_command(commands_.reader());
    node_.bind(pose_.reader(), stereo_.writer(), negative_.writer());
    if (bind)
      bound_ = node_.bind_pair(pairs_.writer(), why_);
    reader_ = pairs_.reader();
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  }
  void cycle() {
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }
  // The newest pair, if one came since the last call.
  bool take(msg::CameraPair& out) { return reader_.read(out).is_new(); }
  Sp1Node& node() { return node_; }
  bool bound() const { return bound_; }
  const char* why() const { return why_; }
  std::uint64_t written() { return pairs_.core().generation(); }

 private:
  static Sp1Config config(rcs::Nanos period) {
    Sp1Config c = test_config();
    c.pair_period = period;
    return c;
  }
  PassThroughRectifyStage rectify_;
  Sp1Node node_;
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> stereo_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CameraPair> pairs_;
  rcs::ChannelReader<msg::CameraPair> reader_;
  bool bound_ = false;
  const char* why_ = nullptr;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

// The same tinted scene as the operator's image test, so the two eyes and three channels differ.
PairSource tinted_pair() {
  return PairSource{render(false, true), render(true, true), /*bgr=*/true, /*tint=*/true};
}

TEST(Sp1Pair, AColourPairComesOutByteForByteLeftThenRight) {
  PairSource source = tinted_pair();
  const std::vector<std::uint8_t> right = [] {
    PairSource again = tinted_pair();
    camera::FrameRing ring;
    EXPECT_TRUE(ring.allocate(again.format(), 1));
    camera::StereoFrame& f = ring.next();
    again.grab(f);
    return std::vector<std::uint8_t>(f.right.data, f.right.data + again.format().bytes());
  }();
  PairRig rig(source, kWidth, kHeight, 0);
  ASSERT_TRUE(rig.bound()) << rig.why();
  rig.cycle();
  auto pair = std::make_unique<msg::CameraPair>();
  ASSERT_TRUE(rig.take(*pair));
  EXPECT_EQ(pair->width, kWidth);
  EXPECT_EQ(pair->height, kHeight);
  EXPECT_EQ(pair->channels, 3);
  EXPECT_EQ(pair->dropped, 0);
  EXPECT_EQ(pair->pair_number, 1u);
  EXPECT_EQ(pair->frame_sequence, 1u);
  EXPECT_EQ(pair->frame_stamp_ns, kStep) << "the source's stamp, not the cycle's";
  EXPECT_EQ(pair->stamp_ns, 1 * rcs::kNanosPerSecond);
  const std::size_t image = static_cast<std::size_t>(kWidth) * kHeight * 3;
  const std::vector<std::uint8_t>& left = source.left_image();
  ASSERT_EQ(left.size(), image);
  ASSERT_EQ(right.size(), image);
  EXPECT_NE(left, right) << "the eyes differ, so a swap would show";
  EXPECT_EQ(std::memcmp(pair->pixels, left.data(), image), 0);
  EXPECT_EQ(std::memcmp(pair->pixels + image, right.data(), image), 0);
  std::size_t tail = 0;  // after the two images: zero, which the recorder's encoding leaves out
  for (std::size_t i = 2 * image; i < sizeof(pair->pixels); ++i)
    tail += pair->pixels[i] != 0;
  EXPECT_EQ(tail, 0u);
  EXPECT_EQ(rig.node().counters().frames, 1u) << "the pair was processed as well";
}

TEST(Sp1Pair, AtMostOnePairPerPeriodAndEveryGrabbedPairNumbered) {
  PairSource source = tinted_pair();
  // Cycles every 0.2 s from t = 1.0 s; a 0.5 s period lets through t = 1.0, 1.6, 2.2 and 2.8.
  PairRig rig(source, kWidth, kHeight, 500 * rcs::kNanosPerMilli);
  auto pair = std::make_unique<msg::CameraPair>();
  std::vector<std::int64_t> stamps;
  std::vector<std::uint64_t> numbers;
  for (int i = 0; i < 10; ++i) {
    rig.cycle();
    if (rig.take(*pair)) {
      stamps.push_back(pair->stamp_ns);
      numbers.push_back(pair->pair_number);
    }
  }
  EXPECT_EQ(stamps, (std::vector<std::int64_t>{1'000'000'000, 1'600'000'000, 2'200'000'000,
                                               2'800'000'000}));
  EXPECT_EQ(numbers, (std::vector<std::uint64_t>{1, 4, 7, 10})) << "a gap: pairs left out";
  EXPECT_EQ(rig.node().counters().pairs_grabbed, 10u);
  EXPECT_EQ(rig.node().counters().pairs_written, 4u);
  EXPECT_EQ(rig.node().counters().pairs_thinned, 6u);
  EXPECT_EQ(rig.node().counters().frames, 10u) << "SP1 still processes every pair";
}

TEST(Sp1Pair, ADroppedPairIsWrittenAsADropWithoutPixels) {
  PairSource source = tinted_pair();
  PairRig rig(source, kWidth, kHeight, 0);
  auto pair = std::make_unique<msg::CameraPair>();
  rig.cycle();
  ASSERT_TRUE(rig.take(*pair));
  EXPECT_EQ(pair->dropped, 0);
  source.fail_next();
  rig.cycle();
  ASSERT_TRUE(rig.take(*pair));
  EXPECT_EQ(pair->dropped, 1);
  EXPECT_EQ(pair->grab_error, static_cast<std::uint8_t>(camera::GrabError::kRead));
  EXPECT_EQ(pair->pair_number, 2u);
  EXPECT_EQ(pair->stamp_ns, 1 * rcs::kNanosPerSecond + kStep);
  std::size_t nonzero = 0;  // the first pair's pixels are cleared, not left behind
  for (const std::uint8_t b : pair->pixels)
    nonzero += b != 0;
  EXPECT_EQ(nonzero, 0u);
  rig.cycle();
  ASSERT_TRUE(rig.take(*pair));
  EXPECT_EQ(pair->dropped, 0);
  EXPECT_EQ(pair->pair_number, 3u);
  EXPECT_EQ(pair->frame_sequence, 3u);
  EXPECT_EQ(std::memcmp(pair->pixels, source.left_image().data(), source.left_image().size()), 0);
  EXPECT_EQ(rig.node().counters().bad_frames, 1u);
}

// A grey pair wider than a CameraPair holds (641 > 640 columns).
class WideSource final : public camera::FrameSource {
 public:
  bool open(camera::OpenError&) override { return true; }
  camera::GrabResult grab(camera::StereoFrame& out) override {
    std::memset(out.left.data, 100, format_.bytes());
    std::memset(out.right.data, 100, format_.bytes());
    out.sequence = ++sequence_;
    return {camera::GrabStatus::kFrame, camera::GrabError::kNone};
  }
  void close() override {}
  const camera::ImageFormat& format() const override { return format_; }
  const camera::FrameCounters& counters() const override { return counters_; }

 private:
  camera::ImageFormat format_{msg::kCameraPairMaxWidth + 1, 240, camera::PixelFormat::kGrey8};
  camera::FrameCounters counters_;
  std::uint64_t sequence_ = 0;
};

TEST(Sp1Pair, FramesLargerThanAPairHoldsAreRefusedAtBindingNotCut) {
  WideSource source;
  PairRig rig(source, msg::kCameraPairMaxWidth + 1, 240, 0);
  ASSERT_TRUE(rig.node().ready()) << rig.node().why();
  EXPECT_FALSE(rig.bound());
  ASSERT_NE(rig.why(), nullptr);
  EXPECT_NE(std::string(rig.why()).find("640 x 480"), std::string::npos) << rig.why();
  rig.cycle();
  EXPECT_EQ(rig.written(), 0u);
  EXPECT_EQ(rig.node().counters().pairs_grabbed, 0u);
}

TEST(Sp1Pair, AnUnboundNodeWritesNoPair) {
  PairSource source = tinted_pair();
  PairRig rig(source, kWidth, kHeight, 0, /*bind=*/false);
  for (int i = 0; i < 3; ++i)
    rig.cycle();
  EXPECT_EQ(rig.written(), 0u);
  EXPECT_EQ(rig.node().last_pair(), nullptr) << "no buffer taken either";
  EXPECT_EQ(rig.node().counters().pairs_grabbed, 0u);
  EXPECT_EQ(rig.node().counters().frames, 3u);
}

TEST(Sp1Pair, WritingPairsAllocatesNothing) {
  PairSource source = tinted_pair();
  PairRig rig(source, kWidth, kHeight, 0);
  EXPECT_EQ(test::allocations_in_steady_state(2, 8, [&] { rig.cycle(); }), 0u);
  EXPECT_EQ(rig.node().counters().pairs_written, 10u);
}

}  // namespace
}  // namespace traverse::perception
