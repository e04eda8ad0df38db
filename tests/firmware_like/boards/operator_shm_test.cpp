// What the operator station reads, the way it reads it (docs/vehicle.md "Shared memory for the
// operator station"; issue 27): the shipped controller placement, shared by rcs::share_channels as
// the vehicle image shares it, carries the SP1 node's camera image and WM1's layers and surface to
// a second ChannelStore that attaches (ShmRole::kAttach) with the same rule, as traverse-ocu does.
// The nodes' cycles allocate nothing with the shared channels bound.
#include <gtest/gtest.h>
#include <unistd.h>

#include <memory>
#include <string>

#include "firmware_like/msg/known_types.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "mapping/wm1/wm1_node.hpp"
#include "perception/sp1/sp1_node.hpp"
#include "tests/perception/sp1/synthetic_pair.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::boards {
namespace {

const std::string kPlacement =
    std::string(TRAVERSE_SOURCE_DIR) + "/config/controller/channels.toml";

// The shipped placement through the one rule, under this test's own instance.
rcs::ChannelPlacement shared_placement(const std::string& instance) {
  rcs::ChannelPlacement placement;
  rcs::ConfigError config_error;
  EXPECT_TRUE(
      rcs::load_channel_placement(kPlacement, known_message_types(), placement, config_error))
      << config_error.to_string();
  std::string error;
  EXPECT_TRUE(rcs::share_channels(placement, instance, error)) << error;
  return placement;
}

class OperatorShm : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    ASSERT_TRUE(vehicle_.init(shared_placement(instance_), rcs::ShmRole::kCreate, &error)) << error;
    // The nodes bound to the channels the controller board binds them to.
    rcs::ChannelWriter<msg::LocalCostGrid> grid;
    rcs::ChannelWriter<msg::MapLayers> layers;
    rcs::ChannelWriter<msg::MapSurface> surface;
    rcs::ChannelReader<msg::LocalPose> pose_in;
    rcs::ChannelReader<msg::CostCellBatch> stereo_in;
    ASSERT_TRUE(vehicle_.writer("wm1.grid", grid, &error) &&
                vehicle_.writer("wm1.layers", layers, &error) &&
                vehicle_.writer("wm1.surface", surface, &error) &&
                vehicle_.reader("pose.local", pose_in, &error) &&
                vehicle_.reader("sp1_left.stereo", stereo_in, &error))
        << error;
    wm1_ = std::make_unique<mapping::wm::Wm1Node>(mapping::wm::WmCommonConfig{},
                                                  mapping::cells::FusionParams{});
    wm1_->bind(pose_in, grid);
    wm1_->bind_layers(layers, 1);
    wm1_->bind_surface(surface);
    ASSERT_TRUE(wm1_->add_batch_input(stereo_in));

    rcs::ChannelWriter<msg::CostCellBatch> sp1_stereo, sp1_negative;
    rcs::ChannelWriter<msg::CameraImage> image;
    rcs::ChannelReader<msg::LocalPose> sp1_pose;
    ASSERT_TRUE(vehicle_.writer("sp1_left.stereo", sp1_stereo, &error) &&
                vehicle_.writer("sp1_left.negative", sp1_negative, &error) &&
                vehicle_.writer("sp1_left.image", image, &error) &&
                vehicle_.reader("pose.local", sp1_pose, &error))
        << error;
    sp1_.bind(sp1_pose, sp1_stereo, sp1_negative);
    sp1_.bind_image(image);
    ASSERT_TRUE(vehicle_.writer("pose.local", pose_out_, &error)) << error;
    ASSERT_TRUE(vehicle_.writer("wm1.command", wm1_command_, &error) &&
                vehicle_.writer("sp1_left.command", sp1_command_, &error))
        << error;
    rcs::ChannelReader<rcs::NodeCommand> wm1_commands, sp1_commands;
    ASSERT_TRUE(vehicle_.reader("wm1.command", wm1_commands, &error) &&
                vehicle_.reader("sp1_left.command", sp1_commands, &error))
        << error;
    wm1_->bind_command(wm1_commands);
    sp1_.bind_command(sp1_commands);
    wm1_command_.write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    sp1_command_.write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  }

  // One 5 Hz cycle of SP1, then WM1, as the rate groups order them.
  void cycle() {
    msg::LocalPose pose;
    pose.stamp_ns = now_;
    pose.x_m = 0.1;
    pose.y_m = 0.1;
    pose.valid = 1;
    pose_out_.write(pose);
    const rcs::CycleContext context{now_, perception::synthetic::kStep,
                                    now_ + perception::synthetic::kStep, cycle_++};
    sp1_.run_cycle(context);
    wm1_->run_cycle(context);
    now_ += perception::synthetic::kStep;
  }

  std::string instance_ = "operator-shm-test-" + std::to_string(getpid());
  rcs::ChannelStore vehicle_;
  perception::synthetic::PairSource source_{perception::synthetic::render(false, true),
                                            perception::synthetic::render(true, true),
                                            /*bgr=*/true, /*tint=*/true};
  perception::PassThroughRectifyStage rectify_{perception::synthetic::kWidth,
                                               perception::synthetic::kHeight};
  perception::Sp1Node sp1_{"sp1_left", perception::synthetic::test_config(), source_, rectify_};
  std::unique_ptr<mapping::wm::Wm1Node> wm1_;
  rcs::ChannelWriter<msg::LocalPose> pose_out_;
  rcs::ChannelWriter<rcs::NodeCommand> wm1_command_, sp1_command_;
  rcs::Nanos now_ = rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST_F(OperatorShm, ASecondStoreReadsTheCameraImageAndTheMapLayersTheNodesWrote) {
  ASSERT_TRUE(sp1_.ready()) << sp1_.why();
  cycle();
  cycle();

  // The operator station's side: its own store, the same file, the same rule, attached.
  rcs::ChannelStore ocu;
  std::string error;
  ASSERT_TRUE(ocu.init(shared_placement(instance_), rcs::ShmRole::kAttach, &error)) << error;
  EXPECT_EQ(ocu.local_bytes(), 0u) << "every channel of the shipped placement is shared";
  EXPECT_EQ(ocu.shm_bytes(), vehicle_.shm_bytes());
  rcs::ChannelReader<msg::CameraImage> image_in;
  rcs::ChannelReader<msg::MapLayers> layers_in;
  rcs::ChannelReader<msg::MapSurface> surface_in;
  ASSERT_TRUE(ocu.reader("sp1_left.image", image_in, &error) &&
              ocu.reader("wm1.layers", layers_in, &error) &&
              ocu.reader("wm1.surface", surface_in, &error))
      << error;

  auto image = std::make_unique<msg::CameraImage>();
  ASSERT_TRUE(image_in.read(*image).is_new());
  EXPECT_EQ(image->width, perception::synthetic::kWidth);
  EXPECT_EQ(image->height, perception::synthetic::kHeight);
  EXPECT_EQ(image->generation, 2u);  // the default 0.2 s period: one image per 5 Hz frame
  EXPECT_EQ(image->frame_sequence, 2u);
  const std::vector<std::uint8_t>& bgr = source_.left_image();
  int wrong = 0;
  for (std::size_t i = 0; i < bgr.size() / 3; ++i)
    wrong += image->pixels[3 * i] != bgr[3 * i + 2] || image->pixels[3 * i + 2] != bgr[3 * i];
  EXPECT_EQ(wrong, 0);

  // The layers and the surface of WM1's last cycle, which took SP1's stereo cells of the box.
  auto layers = std::make_unique<msg::MapLayers>();
  auto surface = std::make_unique<msg::MapSurface>();
  ASSERT_TRUE(layers_in.read(*layers).is_new());
  ASSERT_TRUE(surface_in.read(*surface).is_new());
  EXPECT_EQ(surface->generation, layers->generation);
  EXPECT_EQ(layers->generation, 2u);
  EXPECT_EQ(surface->level, msg::MapLevel::kWm1);
  // Every cell with a stereo cost in the layers has a confidence in the surface, and no other
  // source but contact (the footprint under the vehicle) has any.
  const int stereo = msg::map_layer_of(msg::CostSource::kStereo);
  const int contact = msg::map_layer_of(msg::CostSource::kContact);
  int stereo_cells = 0, mismatched = 0, with_elevation = 0;
  for (std::size_t i = 0; i < std::size(surface->confidence); ++i) {
    const bool known = layers->cells[stereo][i] != mapping::kCostUnknown ||
                       layers->cells[contact][i] != mapping::kCostUnknown;
    stereo_cells += layers->cells[stereo][i] != mapping::kCostUnknown;
    mismatched += known != (surface->confidence[i] > 0);
    with_elevation += surface->elevation_cm[i] != msg::kElevationUnknown;
  }
  EXPECT_GT(stereo_cells, 100);
  EXPECT_EQ(mismatched, 0);
  EXPECT_GT(with_elevation, 100) << "SP1's ground cells carry their heights";
}

TEST_F(OperatorShm, TheNodesCyclesAllocateNothingWithTheSharedChannels) {
  ASSERT_TRUE(test::allocation_counting_active());
  EXPECT_EQ(test::allocations_in_steady_state(2, 6, [&] { cycle(); }), 0u);
  EXPECT_EQ(sp1_.counters().images, 8u);
  EXPECT_GT(wm1_->counters().batches, 0u);
}

}  // namespace
}  // namespace traverse::boards
