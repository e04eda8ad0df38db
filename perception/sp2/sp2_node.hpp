// The SP2 terrain-learning node (paper section 3.2; DESIGN.md section 1): reads both eyes'
// labelled points, the local pose and SPc's contact cells (bumper hits), runs TerrainLearner, and
// publishes the traversability cells that changed (source terrain learning) for WM1 and WM2.
// DESIGN.md gives SP2 3 Hz; the board runs it in the 5 Hz group with SP1, whose frames it
// consumes (one per eye per cycle). The learner is taken in the constructor; a cycle allocates
// nothing. Like the WM nodes it keeps working after a map verb: only kStop halts it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "firmware_like/msg/command_verbs.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/perception_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "perception/terrain_learning/terrain_learner.hpp"

namespace traverse::perception {

constexpr std::size_t kSp2Eyes = 2;

struct Sp2Counters {
  std::uint64_t cycles = 0;  // cycles with a pose
  std::uint64_t frames = 0;  // labelled-point messages learned from (or skipped while turning)
  std::uint64_t frames_missed = 0;   // overwritten before SP2 read them
  std::uint64_t bumps = 0;           // lethal contact cells read
  std::uint64_t contact_missed = 0;  // contact batches overwritten before SP2 read them
  std::uint64_t batches = 0;
  std::uint64_t cells = 0;
};

class Sp2Node : public rcs::Node {
 public:
  // `params` must pass check_terrain_params.
  explicit Sp2Node(const TerrainLearnerParams& params, const char* name = "sp2");

  // Points of either eye may be left unbound (an eye without a camera).
  void bind(std::array<rcs::ChannelReader<msg::LabelledPoints>, kSp2Eyes> points,
            rcs::ChannelReader<msg::LocalPose> pose, rcs::ChannelReader<msg::CostCellBatch> contact,
            rcs::ChannelWriter<msg::CostCellBatch> terrain);

  TerrainLearner& learner() { return learner_; }
  const TerrainLearner& learner() const { return learner_; }
  const Sp2Counters& counters() const { return counters_; }

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& command) override;
  rcs::NodeState execute(const rcs::CycleContext&) override { return rcs::NodeState::kExec; }
  void always(const rcs::CycleContext& context) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  TerrainLearner learner_;
  std::array<rcs::ChannelReader<msg::LabelledPoints>, kSp2Eyes> points_in_;
  rcs::ChannelReader<msg::LocalPose> pose_in_;
  rcs::ChannelReader<msg::CostCellBatch> contact_in_;
  rcs::ChannelWriter<msg::CostCellBatch> terrain_out_;
  std::unique_ptr<msg::LabelledPoints> points_;  // 384 KiB: taken at start-up
  std::unique_ptr<msg::CostCellBatch> contact_;
  std::unique_ptr<msg::CostCellBatch> terrain_;
  msg::LocalPose pose_;
  bool have_pose_ = false;
  bool running_ = false;
  Sp2Counters counters_;
};

}  // namespace traverse::perception
