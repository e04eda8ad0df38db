// The real-time simulator's camera server in one process (DESIGN.md sections 5 and 8): the rig
// opened as traverse-sim opens it (smoke course, small images, no rig cameras), the server's
// render thread publishing both eyes, and ShmFrameSource reading them back. Known answers: each
// pair is bit for bit the renderer's image of the pose handed over, stamped with the sim time it
// was due at; pairs fall due at 0, 1/rate, 2/rate of sim time; one falling due while the renderer
// is busy is skipped and counted; close() ends the readers and removes the names; the physics
// side and the render thread allocate nothing per pair.
#include "sim/realtime/camera_server.hpp"

#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <memory>
#include <string>

#include "drivers/camera/shm_source.hpp"
#include "sim/rig/sim_rig.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::sim {
namespace {

namespace camera = drivers::camera;

constexpr rcs::Nanos kMs = rcs::kNanosPerMilli;

void sleep_ms(int ms) {
  timespec ts{0, static_cast<long>(ms) * 1000000L};
  ::nanosleep(&ts, nullptr);
}

class CameraServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SimRigOptions options;
    options.config_dir = std::string(TRAVERSE_SOURCE_DIR) + "/config";
    options.course = "smoke";
    options.camera_rate_hz = 0.0;  // as traverse-sim: the server renders, the rig never does
    options.image_width = 64;
    options.image_height = 48;
    rig_ = std::make_unique<SimRig>();
    std::string error;
    ASSERT_TRUE(rig_->open(options, error)) << error;
    prefix_ = "/traverse-test-camserver-" + std::to_string(::getpid()) + "-eye";
    ASSERT_TRUE(server_.open(rig_->renderer(), prefix_, 5.0, error)) << error;
    for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
      sources_[eye] = std::make_unique<camera::ShmFrameSource>(
          camera::ShmSourceConfig{prefix_ + std::to_string(eye), server_.format()});
      camera::OpenError open_error;
      ASSERT_TRUE(sources_[eye]->open(open_error)) << open_error.to_string();
      ASSERT_TRUE(rings_[eye].allocate(server_.format(), 2));
    }
    ASSERT_TRUE(expected_.allocate(server_.format(), 1));
  }

  // Waits (up to 10 s) until the render thread has published `count` pairs and is idle.
  bool wait_published(std::uint64_t count) {
    for (int i = 0; i < 1000; ++i) {
      if (server_.published() >= count && server_.idle())
        return server_.published() == count;
      sleep_ms(10);
    }
    return false;
  }

  // The renderer's own pair for `eye` at the rig's pose and `t` (the server is idle meanwhile:
  // one thread renders at a time).
  const camera::StereoFrame& reference(std::size_t eye, rcs::Nanos t) {
    const VehicleState& s = rig_->truth();
    const VehiclePose pose{s.x, s.y, s.z, s.yaw, s.pitch, s.roll};
    camera::StereoFrame& pair = expected_.slot(0);
    EXPECT_TRUE(rig_->renderer().render_into(pose, static_cast<double>(t) * 1e-9, eye, pair.left,
                                             pair.right, nullptr, nullptr));
    return pair;
  }

  static bool same_pixels(const camera::Image& a, const camera::Image& b) {
    return std::memcmp(a.data, b.data, static_cast<std::size_t>(a.stride) * a.height) == 0;
  }

  std::unique_ptr<SimRig> rig_;
  std::string prefix_;
  CameraServer server_;
  std::array<std::unique_ptr<camera::ShmFrameSource>, kEyeCount> sources_;
  std::array<camera::FrameRing, kEyeCount> rings_;
  camera::FrameRing expected_;
};

TEST_F(CameraServerTest, PublishesBothEyesAsRenderedStampedWithTheSimTime) {
  EXPECT_EQ(server_.format(), (camera::ImageFormat{64, 48, camera::PixelFormat::kBgr8}));
  EXPECT_EQ(server_.segment(1), prefix_ + "1");
  for (std::size_t eye = 0; eye < kEyeCount; ++eye)
    EXPECT_EQ(sources_[eye]->grab(rings_[eye].next()).status, camera::GrabStatus::kNone);

  rig_->step(0);
  server_.step(0, rig_->truth());
  ASSERT_TRUE(wait_published(1));
  std::array<const camera::StereoFrame*, kEyeCount> first{};
  for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
    camera::StereoFrame& out = rings_[eye].next();
    first[eye] = &out;
    ASSERT_EQ(sources_[eye]->grab(out).status, camera::GrabStatus::kFrame);
    EXPECT_EQ(out.sequence, 0u);
    EXPECT_EQ(out.timestamp, 0);
    const camera::StereoFrame& want = reference(eye, 0);
    EXPECT_TRUE(same_pixels(out.left, want.left)) << "eye " << eye;
    EXPECT_TRUE(same_pixels(out.right, want.right)) << "eye " << eye;
  }
  // The eyes look different ways: the pairs differ (so the comparison above can fail).
  EXPECT_FALSE(same_pixels(first[0]->left, first[1]->left));

  // Nothing is due until 200 ms of sim time.
  for (rcs::Nanos t = 10 * kMs; t < 200 * kMs; t += 10 * kMs)
    server_.step(t, rig_->truth());
  sleep_ms(50);
  EXPECT_EQ(server_.published(), 1u);
  EXPECT_EQ(sources_[0]->grab(rings_[0].next()).status, camera::GrabStatus::kNone);

  // A step late past a due time still stamps the step's own time; the grid stays at 200 ms.
  server_.step(230 * kMs, rig_->truth());
  ASSERT_TRUE(wait_published(2));
  camera::StereoFrame& second = rings_[1].next();
  ASSERT_EQ(sources_[1]->grab(second).status, camera::GrabStatus::kFrame);
  EXPECT_EQ(second.sequence, 1u);
  EXPECT_EQ(second.timestamp, 230 * kMs);
  EXPECT_TRUE(same_pixels(second.left, reference(1, 230 * kMs).left));
  server_.step(390 * kMs, rig_->truth());  // not due: the next is at 400 ms
  sleep_ms(20);
  EXPECT_EQ(server_.published(), 2u);
  EXPECT_EQ(server_.skipped(), 0u);
}

TEST_F(CameraServerTest, APairDueWhileTheRendererIsBusyIsSkipped) {
  server_.step(0, rig_->truth());
  server_.step(200 * kMs, rig_->truth());  // microseconds later: still rendering the first
  EXPECT_EQ(server_.skipped(), 1u);
  ASSERT_TRUE(wait_published(1));
  server_.step(400 * kMs, rig_->truth());
  ASSERT_TRUE(wait_published(2));
  camera::StereoFrame& out = rings_[0].next();
  ASSERT_EQ(sources_[0]->grab(out).status, camera::GrabStatus::kFrame);
  EXPECT_EQ(out.sequence, 1u);  // the writer's numbers have no gap: the pair was never rendered
  EXPECT_EQ(out.timestamp, 400 * kMs);
  EXPECT_EQ(sources_[0]->skipped(), 1u);  // pair 0, published but never grabbed here
}

// traverse-sim's camera faults (docs/faults.md): a frozen eye 0 sends its last pixels again with
// the new stamp while eye 1 shows the new pose; cameras-lost publishes nothing and counts it.
TEST_F(CameraServerTest, AFrozenEyeRepeatsItsPixelsAndLostCamerasPublishNothing) {
  VehicleState here = rig_->truth();
  server_.step(0, here);
  ASSERT_TRUE(wait_published(1));
  camera::StereoFrame& first0 = rings_[0].next();
  camera::StereoFrame& first1 = rings_[1].next();
  ASSERT_EQ(sources_[0]->grab(first0).status, camera::GrabStatus::kFrame);
  ASSERT_EQ(sources_[1]->grab(first1).status, camera::GrabStatus::kFrame);
  // The ring has two slots per eye: keep eye 0's first left image for the last comparison.
  const std::string first0_left(
      reinterpret_cast<const char*>(first0.left.data),
      static_cast<std::size_t>(first0.left.stride) * static_cast<std::size_t>(first0.left.height));

  VehicleState moved = here;
  moved.x += 3.0;
  moved.yaw += 0.5;
  server_.set_faults(true, false);
  server_.step(200 * kMs, moved);
  ASSERT_TRUE(wait_published(2));
  camera::StereoFrame& frozen0 = rings_[0].next();
  camera::StereoFrame& live1 = rings_[1].next();
  ASSERT_EQ(sources_[0]->grab(frozen0).status, camera::GrabStatus::kFrame);
  ASSERT_EQ(sources_[1]->grab(live1).status, camera::GrabStatus::kFrame);
  EXPECT_EQ(frozen0.timestamp, 200 * kMs);
  EXPECT_EQ(frozen0.sequence, 1u);
  EXPECT_TRUE(same_pixels(frozen0.left, first0.left));
  EXPECT_TRUE(same_pixels(frozen0.right, first0.right));
  EXPECT_FALSE(same_pixels(live1.left, first1.left));  // the other eye saw the move

  server_.set_faults(false, true);
  server_.step(400 * kMs, moved);
  server_.step(600 * kMs, moved);
  sleep_ms(50);
  EXPECT_EQ(server_.published(), 2u);
  EXPECT_EQ(server_.withheld(), 2u);
  EXPECT_EQ(sources_[0]->grab(rings_[0].next()).status, camera::GrabStatus::kNone);

  server_.set_faults(false, false);
  server_.step(800 * kMs, moved);
  ASSERT_TRUE(wait_published(3));
  camera::StereoFrame& back0 = rings_[0].next();
  ASSERT_EQ(sources_[0]->grab(back0).status, camera::GrabStatus::kFrame);
  EXPECT_EQ(back0.timestamp, 800 * kMs);
  // Rendered again, at the new pose.
  EXPECT_NE(std::string(reinterpret_cast<const char*>(back0.left.data), first0_left.size()),
            first0_left);
}

TEST_F(CameraServerTest, CloseEndsTheReadersAndRemovesTheNames) {
  server_.step(0, rig_->truth());
  ASSERT_TRUE(wait_published(1));
  // A second server on the same names while this one is alive is refused, naming the segment.
  CameraServer second;
  std::string error;
  EXPECT_FALSE(second.open(rig_->renderer(), prefix_, 5.0, error));
  EXPECT_NE(error.find(prefix_ + "0"), std::string::npos) << error;
  EXPECT_NE(error.find("in use"), std::string::npos) << error;

  server_.close();
  EXPECT_FALSE(server_.is_open());
  for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
    camera::StereoFrame& out = rings_[eye].next();
    EXPECT_EQ(sources_[eye]->grab(out).status, camera::GrabStatus::kFrame);
    EXPECT_EQ(sources_[eye]->grab(out).status, camera::GrabStatus::kEnd);
    camera::ShmFrameSource late(camera::ShmSourceConfig{prefix_ + std::to_string(eye), {}});
    camera::OpenError open_error;
    EXPECT_FALSE(late.open(open_error));
  }
}

// Per pair: the physics side's hand-over, the render thread's two renders and publishes, and the
// reader's grabs allocate nothing (the counter counts every thread).
TEST_F(CameraServerTest, ServingPairsDoesNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());
  std::uint64_t pairs = 0;
  int frames = 0;
  const auto allocations = test::allocations_in_steady_state(2, 8, [&] {
    server_.step(static_cast<rcs::Nanos>(pairs) * 200 * kMs, rig_->truth());
    ++pairs;
    while (server_.published() < pairs || !server_.idle())
      sleep_ms(2);
    for (std::size_t eye = 0; eye < kEyeCount; ++eye)
      frames += sources_[eye]->grab(rings_[eye].next()).status == camera::GrabStatus::kFrame;
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(pairs, 10u);
  EXPECT_EQ(frames, 20);
  EXPECT_EQ(server_.skipped(), 0u);
}

}  // namespace
}  // namespace traverse::sim
