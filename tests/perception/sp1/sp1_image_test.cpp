// The SP1 node's image for the operator (msg::CameraImage on sp1_*.image; paper section 6, issue
// 27): a known left frame comes out pixel for pixel (BGR turned RGB, grey copied into r, g and
// b), at most once per image period of cycle time, a frame wider than 640 decimated by a whole
// factor, and publishing it allocates nothing.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "perception/sp1/sp1_node.hpp"
#include "tests/perception/sp1/synthetic_pair.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::perception {
namespace {

using namespace synthetic;

// One SP1 node over `source`, started, with its image bound; runs cycles kStep apart.
class ImageRig {
 public:
  ImageRig(camera::FrameSource& source, int width, int height, rcs::Nanos period)
      : rectify_(width, height), node_("sp1_left", config(period), source, rectify_) {
    node_.bind_command(commands_.reader());
    node_.bind(pose_.reader(), stereo_.writer(), negative_.writer());
    node_.bind_image(images_.writer());
    reader_ = images_.reader();
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  }
  void cycle() {
    node_.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }
  // The newest image, if one came since the last call.
  bool take(msg::CameraImage& out) { return reader_.read(out).is_new(); }
  Sp1Node& node() { return node_; }

 private:
  static Sp1Config config(rcs::Nanos period) {
    Sp1Config c = test_config();
    c.image_period = period;
    return c;
  }
  PassThroughRectifyStage rectify_;
  Sp1Node node_;
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> stereo_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CostCellBatch> negative_{rcs::ChannelMode::kQueued, 4};
  test::LocalChannel<msg::CameraImage> images_;
  rcs::ChannelReader<msg::CameraImage> reader_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST(Sp1Image, AColourFrameComesOutAsTheSamePixelsInRgb) {
  // (B, G, R) = (v / 4, v, v / 2) per pixel: three different channels, so a swap would show.
  PairSource source{render(false, true), render(true, true), /*bgr=*/true, /*tint=*/true};
  ImageRig rig(source, kWidth, kHeight, 200 * rcs::kNanosPerMilli);
  rig.cycle();
  auto image = std::make_unique<msg::CameraImage>();
  ASSERT_TRUE(rig.take(*image));
  EXPECT_EQ(image->width, kWidth);
  EXPECT_EQ(image->height, kHeight);
  EXPECT_EQ(image->decimation, 1);
  EXPECT_EQ(image->colour, 1);
  EXPECT_EQ(image->frame_sequence, 1u);
  EXPECT_EQ(image->generation, 1u);
  EXPECT_EQ(image->stamp_ns, 1 * rcs::kNanosPerSecond);
  const std::vector<std::uint8_t>& bgr = source.left_image();
  int wrong = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(kWidth) * kHeight; ++i) {
    wrong += image->pixels[3 * i] != bgr[3 * i + 2] || image->pixels[3 * i + 1] != bgr[3 * i + 1] ||
             image->pixels[3 * i + 2] != bgr[3 * i];
  }
  EXPECT_EQ(wrong, 0);
  int tinted = 0;  // the tint tells r from b wherever the scene is not black
  for (std::size_t i = 0; i < static_cast<std::size_t>(kWidth) * kHeight; ++i)
    tinted += image->pixels[3 * i] != image->pixels[3 * i + 2];
  EXPECT_GT(tinted, kWidth * kHeight / 2);
  EXPECT_EQ(rig.node().counters().images, 1u);
}

TEST(Sp1Image, AGreyFrameIsCopiedIntoEveryChannel) {
  PairSource source{render(false, true), render(true, true)};
  ImageRig rig(source, kWidth, kHeight, 200 * rcs::kNanosPerMilli);
  rig.cycle();
  auto image = std::make_unique<msg::CameraImage>();
  ASSERT_TRUE(rig.take(*image));
  EXPECT_EQ(image->colour, 0);
  const std::vector<std::uint8_t>& grey = source.left_image();
  int wrong = 0;
  for (std::size_t i = 0; i < grey.size(); ++i) {
    wrong += image->pixels[3 * i] != grey[i] || image->pixels[3 * i + 1] != grey[i] ||
             image->pixels[3 * i + 2] != grey[i];
  }
  EXPECT_EQ(wrong, 0);
}

TEST(Sp1Image, AtMostOneImagePerPeriodOfCycleTime) {
  PairSource source{render(false, true), render(true, true)};
  // Cycles every 0.2 s from t = 1.0 s; a 0.5 s period lets through t = 1.0, 1.6, 2.2 and 2.8.
  ImageRig rig(source, kWidth, kHeight, 500 * rcs::kNanosPerMilli);
  auto image = std::make_unique<msg::CameraImage>();
  std::vector<std::int64_t> stamps;
  for (int i = 0; i < 10; ++i) {
    rig.cycle();
    if (rig.take(*image))
      stamps.push_back(image->stamp_ns);
  }
  const std::vector<std::int64_t> want = {1'000'000'000, 1'600'000'000, 2'200'000'000,
                                          2'800'000'000};
  EXPECT_EQ(stamps, want);
  EXPECT_EQ(rig.node().counters().images, 4u);
  EXPECT_EQ(rig.node().counters().frames, 10u) << "the matcher still sees every frame";
  EXPECT_EQ(image->generation, 4u);
  EXPECT_EQ(image->frame_sequence, 10u) << "the frame of t = 2.8 s, the tenth";
}

// A wide grey frame with a known pattern: value (7 x + 13 y) mod 256 at column x, row y.
class PatternSource final : public camera::FrameSource {
 public:
  static constexpr int kW = 1300, kH = 500;
  PatternSource() : image_(static_cast<std::size_t>(kW) * kH) {
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        image_[static_cast<std::size_t>(y) * kW + x] = value(x, y);
  }
  static std::uint8_t value(int x, int y) { return static_cast<std::uint8_t>(7 * x + 13 * y); }
  bool open(camera::OpenError&) override { return true; }
  camera::GrabResult grab(camera::StereoFrame& out) override {
    camera::copy_into(image_.data(), kW, kW, kH, format_.format, out.left);
    camera::copy_into(image_.data(), kW, kW, kH, format_.format, out.right);
    out.sequence = ++sequence_;
    out.timestamp = static_cast<rcs::Nanos>(sequence_) * kStep;
    return {camera::GrabStatus::kFrame, camera::GrabError::kNone};
  }
  void close() override {}
  const camera::ImageFormat& format() const override { return format_; }
  const camera::FrameCounters& counters() const override { return counters_; }

 private:
  std::vector<std::uint8_t> image_;
  camera::ImageFormat format_{kW, kH, camera::PixelFormat::kGrey8};
  camera::FrameCounters counters_;
  std::uint64_t sequence_ = 0;
};

TEST(Sp1Image, AFrameWiderThan640IsDecimatedByAWholeFactor) {
  PatternSource source;
  ImageRig rig(source, PatternSource::kW, PatternSource::kH, 200 * rcs::kNanosPerMilli);
  ASSERT_TRUE(rig.node().ready()) << rig.node().why();
  rig.cycle();
  auto image = std::make_unique<msg::CameraImage>();
  ASSERT_TRUE(rig.take(*image));
  // ceil(1300 / 640) = 3 beats ceil(500 / 480) = 2: every third pixel, 434 x 167.
  EXPECT_EQ(image->decimation, 3);
  EXPECT_EQ(image->width, 434);
  EXPECT_EQ(image->height, 167);
  int wrong = 0;
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width; ++x) {
      const std::uint8_t* p = image->pixels + 3 * (static_cast<std::size_t>(y) * image->width + x);
      wrong += p[0] != PatternSource::value(3 * x, 3 * y) || p[1] != p[0] || p[2] != p[0];
    }
  EXPECT_EQ(wrong, 0);
}

TEST(Sp1Image, PublishingImagesAllocatesNothing) {
  PairSource source{render(false, true), render(true, true), true, true};
  ImageRig rig(source, kWidth, kHeight, 200 * rcs::kNanosPerMilli);
  EXPECT_EQ(test::allocations_in_steady_state(2, 8, [&] { rig.cycle(); }), 0u);
  EXPECT_EQ(rig.node().counters().images, 10u);
}

}  // namespace
}  // namespace traverse::perception
