// The controller board: the whole two-level 4D/RCS hierarchy of DESIGN.md section 1 (paper
// sections 2 and 3) in one process, composed at start-up from config/: both SP1 eyes, SPc, POSE,
// WM1, WM2, the BG2 supervisor and planner (waypoint generator + A*), the BG1 follower with its
// behaviours and the BG0 comms interface, over the channels placed by
// config/controller/channels.toml, run by the executive in rate groups. The vehicle is reached
// only through file descriptors and frame sources handed in (a CAN socket, the GPS and IMU serial
// ports, the cameras), so the same board drives the real vehicle or the simulator.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/camera/frame_source.hpp"
#include "firmware_like/boards/rate_group_table.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/executive.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "firmware_like/rcs/saved_set.hpp"
#include "firmware_like/rcs/wire.hpp"
#include "firmware_like/record/recorder.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::drivers::can {
class CanSocket;
}
namespace traverse::drivers::udp {
class BridgeLink;
}
namespace traverse::rcs {
class BackgroundSaver;
}
namespace traverse::drivers::vehicle {
class Dbc;
class SignalMap;
}  // namespace traverse::drivers::vehicle
namespace traverse::perception {
class Sp1Node;
class Sp2Node;
class SpcNode;
class ColourClassifier;
class ClassifierColourStage;
class PassThroughRectifyStage;
class RectifyStage;
}  // namespace traverse::perception
namespace traverse::mapping {
class PoseNode;
}
namespace traverse::mapping::wm {
class Wm1Node;
class Wm2Node;
}  // namespace traverse::mapping::wm
namespace traverse::planning::nodes {
class PlannerNode;
class FollowerNode;
class SupervisorNode;
}  // namespace traverse::planning::nodes
namespace traverse::planning::comms {
class CommsNode;
}
namespace traverse::planning::nodes {
class OperatorLinkNode;
}

namespace traverse::boards {

constexpr std::size_t kEyes = 2;

// One eye's rectified left camera and where it sits on the vehicle (from its calibration).
struct EyeGeometry {
  int width = 0;
  int height = 0;
  perception::CameraModel camera;
  perception::MountingPose mount;
};

// The vehicle as the board sees it. The board adopts the fds (closes them); the frame sources
// and rectification stages must outlive it. A null camera leaves that eye out; a null stage
// means the eye's frames come rectified (the simulator's pinhole cameras in lockstep).
struct VehicleLinks {
  int can_fd = -1;
  int gps_fd = -1;
  int imu_fd = -1;
  std::array<drivers::camera::FrameSource*, kEyes> cameras{};
  std::array<perception::RectifyStage*, kEyes> rectify{};
  std::array<EyeGeometry, kEyes> eyes;
  bool cameras_open = false;  // the caller opened them (and reported its own errors)
  // Per eye: the source stamps frames on the executive's clock at exposure (SP1 then drops a
  // frame too old for the pose history instead of placing it with the latest pose).
  std::array<bool, kEyes> frames_on_executive_clock{};
};

// What the controller learns (the --baseline switch turns colour off and the runner wipes the
// state folder before every baseline run, so nothing is remembered between them).
struct LearningOptions {
  bool stereo = true;     // stereo obstacles (false: colour and contact only)
  bool colour = true;     // colour-model ground classification (section 3.1.2)
  bool terrain = true;    // SP2 terrain learning (section 3.2), when config/terrain_learning.toml
                          // enables it
  std::string state_dir;  // saved WM2 map, route, colour and terrain models: loaded at start-up
                          // when present, saved at the goal ("": maps/ under the working directory)
};

// The board split (paper section 2: one board per eye and a planning board; docs/vehicle.md "The
// board split"): which board runs which node and where each board listens. Every process gets the
// whole split and builds only its own board's nodes; a channel whose writer and reader run on
// different boards is carried by a UDP bridge (drivers/udp/bridge_link.hpp) made at start-up.
struct BoardSpec {
  std::string name;                // "eye0", "planner"...
  std::string address;             // "a.b.c.d:port": where it listens and sends from
  std::vector<std::string> nodes;  // kBoardNodeNames, each on exactly one board
};
struct BoardSplit {
  std::string board;  // this process's board; "" (and no boards): every node here, no bridges
  std::vector<BoardSpec> boards;
  // The eyes the vehicle has whose SP1 runs on another board (this board opens no camera for
  // them, but binds their channels so that the bridges know who reads what).
  std::array<bool, kEyes> eyes_elsewhere{};
  // The bridge rate group: at every producer's rate (POSE's 50 Hz), released just after the
  // 50 Hz group so that each new pose is sent once, and above it in priority.
  double bridge_hz = 50.0;
  rcs::Nanos bridge_offset = rcs::kNanosPerMilli;
  int bridge_priority = 45;
  // A channel with nothing new for this long sends its last message again, so a board that
  // starts late (or restarts) still gets the supervisor's last command and every latest value.
  rcs::Nanos bridge_repeat = rcs::kNanosPerSecond;
  // The split's key (id 0: none, plain datagrams, for tests on a loopback only; the vehicle image
  // always sets one) and this board's counter epoch (rcs::next_counter_epoch): every datagram
  // between boards then carries the authentication trailer (docs/security.md).
  rcs::WireKey bridge_key{};
  std::uint32_t bridge_counter_epoch = 0;
};

// The operator link (the vehicle file's [operator]; docs/security.md): authenticated operator
// commands by UDP, checked by the operator gate, run just before BG0 comms in its rate group. Off
// unless enabled: the lockstep runner has none. Needs comms and the supervisor on this board.
struct OperatorLinkOptions {
  bool enabled = false;
  rcs::WireKey key;
  std::string listen = "127.0.0.1:47200";
  double control_lease_s = 10.0;
  double stop_on_link_loss_s = 0.0;
  // Channels write_buffer may change: each must have no other writer (the link becomes it).
  std::vector<std::string> writable;
};

// Replay (`traverse replay`, tools/replay_command.hpp; docs/recording.md): only `nodes` run;
// in every other node's place in its rate group runs what stand_in gives for it (the recorded
// messages it wrote, or nothing for null), so each replayed node reads what it read when
// recorded. before_group and after_group, when set, run first and last in every group.
struct ReplayHooks {
  std::vector<std::string> nodes;  // empty: no replay
  std::function<rcs::Periodic*(const std::string& node)> stand_in;
  rcs::Periodic* before_group = nullptr;
  rcs::Periodic* after_group = nullptr;
};

struct ControllerOptions {
  std::string config_dir = "config";
  std::string channels;  // "": config_dir/controller/channels.toml
  // Which node runs in which rate group, at what priority and on which CPU (rate_group_table.hpp).
  std::string rate_groups;  // "": config_dir/controller/rate_groups.toml
  // The mission's goal file (docs/supervisor.md), read at start-up by the BG2 supervisor as on
  // the vehicle; the lockstep runner writes the course's goal as one. Required.
  std::string goal_file;
  LearningOptions learning;
  BoardSplit split;
  // The operator station's view (docs/vehicle.md "Shared memory for the operator station"): every
  // channel of the placement in shared memory by rcs::share_channels, with this instance name
  // ("" none). Off in the lockstep runner, whose channels stay local.
  bool share_channels = false;
  std::string share_instance;
  OperatorLinkOptions operator_link;
  // The channel recorder (docs/recording.md): record.path "" is off. Run in a rate group of its
  // own at the fastest group's rate, half a period after it, below every other group.
  record::RecorderOptions record;
  // Lockstep: the recorder runs last in every rate group instead of in a group of its own, so
  // each message's log time is the release of the cycle that wrote it (what replay needs).
  bool record_after_every_group = false;
  ReplayHooks replay;
};

// Counts the runner reports, read after a lockstep step (the board's nodes are not shared).
struct ControllerSnapshot {
  std::uint8_t mission_state = 0;  // supervisor::MissionState
  double mission_elapsed_s = 0.0;
  std::uint8_t behaviour = 0;         // behaviours::Behaviour
  std::uint32_t deadline_misses = 0;  // over every node so far
  std::uint64_t sp1_frames = 0;
  const char* plan = "";         // the planner's last outcome
  const char* no_path_why = "";  // with "no path": A*'s status ("start blocked", "unreachable")
  const char* follower = "";     // why the follower stops, or "driving"
  // The follower's last choice: why the vehicle drives as fast as it does.
  float arc_speed_mps = 0.0f;    // commanded, after the speed factor
  float speed_factor = 1.0f;     // from the chosen arc's mean footprint cost
  float arc_mean_cost = 0.0f;    // over the footprint, unknown priced
  float arc_clearance_m = 0.0f;  // smallest side gap to an obstacle (capped)
  float goal_point_m = 0.0f;     // the follower's goal point: distance from the vehicle...
  float goal_point_rad = 0.0f;   // ...and bearing off its heading (0 when it has none)
};

class ControllerBoard {
 public:
  ControllerBoard();
  ~ControllerBoard();
  ControllerBoard(const ControllerBoard&) = delete;
  ControllerBoard& operator=(const ControllerBoard&) = delete;

  // Start-up: reads every config file, creates the channels, builds and binds every node, loads
  // what the last run saved (when learning.remember). `error` names the file and the line.
  bool init(const ControllerOptions& options, const VehicleLinks& links, std::string& error);

  // Lockstep: the runner's clock drives the executive; start() also sends the operator's start
  // command to the supervisor.
  // `send_start` false: the board waits idle until command_start(), as on the vehicle.
  void start_lockstep(rcs::Nanos start_time, bool send_start = true);
  void run_until(rcs::Nanos end_time) { executive_->run_lockstep_until(end_time); }

  // Real time (the vehicle image): one thread per rate group on `clock`. The board starts idle
  // (the supervisor waits, BG0 holds the wheels at zero) until command_start().
  bool start_real_time(rcs::Clock& clock, const rcs::Executive::RealTimeOptions& options,
                       std::string* warnings);
  // The operator's commands to the BG2 supervisor (one writer: the caller's thread). Start begins
  // the mission; stop ends it with the vehicle stopped (supervisor "stopped").
  void command_start();
  void command_stop();
  // The channel command_start() and command_stop() write ("supervisor.command", recorded as the
  // supervisor's for the board split): replay feeds it as an input. Null without a supervisor.
  const rcs::ChannelCore* operator_command_channel() const { return operator_command_.core(); }
  // Async-signal-safe; then join() waits for the group threads.
  void request_stop() { executive_->request_stop(); }
  void join() { executive_->join(); }
  const rcs::Executive& executive() const { return *executive_; }
  // BG0's CAN socket, for the vehicle image's reopen hook (start-up only: the comms node owns it);
  // null when BG0 runs on another board.
  drivers::can::CanSocket* can_socket();
  // Whether `node` (a kBoardNodeNames name) runs on this board.
  bool runs_here(std::string_view node) const;
  // The board's UDP bridges (null when it runs every node): read after join() for the report.
  const drivers::udp::BridgeLink* bridges() const { return bridges_.get(); }

  // After the mission: saves the colour and terrain models (the supervisor has already had WM2 save
  // its map and the planner its route when the goal was reached). Start-up/shut-down code, may
  // allocate.
  bool save_learned(std::string& error);
  // After save_learned (and flush_saves): the learnt files as they are now become the committed
  // set (rcs/saved_set.hpp), so that a crash in the next run's saves leaves these whole. Not
  // called for a run cut short. False with `error` naming the manifest.
  bool commit_learned(std::string& error);
  // End of a run or shut-down: waits (at most `timeout`) until the background saver has written
  // every save and checkpoint handed to it, so the next run reads the files complete. False on
  // timeout.
  bool flush_saves(rcs::Nanos timeout);
  // Everything learnt that was refused or not saved (issue 29 item 2: nothing lost silently), one
  // line each naming the file, the reason and what the run does without it: the start-up loads
  // (colour models and priors, terrain models, route, WM2's map memory, its placement), then,
  // after flush_saves, WM2's and the route's failed or withheld saves and checkpoints. The runner
  // prints them and puts them in report.json; the vehicle image prints them at shut-down.
  // Shut-down code, may allocate.
  std::vector<std::string> learning_warnings() const;

  ControllerSnapshot snapshot() const;
  bool mission_finished() const;
  const rcs::ChannelStore& store() const { return store_; }
  rcs::ChannelStore& store() { return store_; }
  // One line per node: cycles, mean and max compute time, deadline misses.
  std::string timing_summary() const;
  // Ends the recording (its last chunk, summary and footer) once the cycles have stopped (after
  // join() in real time); null when there is none. Shut-down code.
  const record::Recorder* finish_recording();

  const mapping::wm::Wm1Node& wm1() const { return *wm1_; }
  const mapping::wm::Wm2Node& wm2() const { return *wm2_; }
  const planning::nodes::PlannerNode& planner() const { return *planner_; }
  const planning::nodes::FollowerNode& follower() const { return *follower_; }
  const planning::nodes::SupervisorNode& supervisor() const { return *supervisor_; }
  const mapping::PoseNode& pose() const { return *pose_; }
  const perception::Sp1Node* sp1(std::size_t eye) const { return sp1_[eye].get(); }
  const perception::Sp2Node* sp2() const { return sp2_.get(); }  // null when SP2 is off
  // Null unless options.operator_link.enabled.
  const planning::nodes::OperatorLinkNode* operator_link() const { return operator_link_.get(); }

 private:
  bool build_nodes(std::string& error);
  bool bind_nodes(std::string& error);
  bool add_to_executive(std::string& error);
  bool build_bridges(std::string& error);
  int board_of(std::string_view node) const;  // index in options_.split.boards, or -1
  bool build_operator_link(std::string& error);
  bool bind_operator_link(std::string& error);
  // The one writer of "supervisor.command" is shared by the caller's thread (command_start,
  // command_stop) and the operator link's cycle: a try-lock, so the cycle never waits (it tries
  // again next cycle) while the caller's thread spins the few nanoseconds of a write.
  bool write_operator_command(rcs::CommandVerb verb, const std::int32_t (*args)[4], bool wait);
  class OperatorCommands;

  ControllerOptions options_;
  VehicleLinks links_;
  rcs::ChannelPlacement placement_;
  rcs::ChannelStore store_;
  std::unique_ptr<drivers::vehicle::Dbc> dbc_;
  std::unique_ptr<drivers::vehicle::SignalMap> signals_;

  std::array<std::unique_ptr<perception::PassThroughRectifyStage>, kEyes> rectify_;
  std::array<std::unique_ptr<perception::ColourClassifier>, kEyes> classifiers_;
  std::array<std::unique_ptr<perception::ClassifierColourStage>, kEyes> colour_stages_;
  std::array<std::string, kEyes> colour_model_files_;
  std::array<std::unique_ptr<perception::Sp1Node>, kEyes> sp1_;
  std::unique_ptr<perception::Sp2Node> sp2_;
  // Whether each node runs somewhere (on this board or another): its channels are bound either
  // way, so that the store records who writes and reads each one.
  std::array<bool, kEyes> sp1_present_{};
  bool sp2_present_ = false;
  std::string terrain_model_file_;
  std::vector<std::string> load_warnings_;  // start-up's, for learning_warnings()
  std::vector<std::string> learned_files_;  // the files of one committed set
  std::vector<rcs::SavedFileVersion> learned_file_versions() const;
  std::unique_ptr<perception::SpcNode> spc_;
  std::unique_ptr<mapping::PoseNode> pose_;
  std::unique_ptr<mapping::wm::Wm1Node> wm1_;
  std::unique_ptr<mapping::wm::Wm2Node> wm2_;
  std::unique_ptr<planning::nodes::PlannerNode> planner_;
  std::unique_ptr<planning::nodes::FollowerNode> follower_;
  std::unique_ptr<planning::nodes::SupervisorNode> supervisor_;
  std::unique_ptr<planning::comms::CommsNode> comms_;

  rcs::ChannelWriter<rcs::NodeCommand> operator_command_;
  std::uint32_t operator_serial_ = 0;
  std::atomic_flag operator_command_busy_ = ATOMIC_FLAG_INIT;
  std::unique_ptr<OperatorCommands> operator_commands_;
  std::unique_ptr<planning::nodes::OperatorLinkNode> operator_link_;
  rcs::VirtualClock clock_;
  // WM2's and the planner's saves and checkpoints, written outside every rate group (stopped,
  // after a bounded flush, before the nodes go, but after the executive's threads have).
  std::unique_ptr<rcs::BackgroundSaver> saver_;
  RateGroupTable rate_groups_;
  std::unique_ptr<drivers::udp::BridgeLink> bridges_;
  std::unique_ptr<rcs::Periodic> bridge_node_;
  std::vector<rcs::RateGroupSpec> group_specs_;  // this board's groups (those with nodes here)
  // Before the executive: its group threads stop before the recorder's writer drains.
  std::unique_ptr<record::Recorder> recorder_;
  // Built from rate_groups_ by init(); declared last, so its threads are joined first.
  std::unique_ptr<rcs::Executive> executive_;
};

}  // namespace traverse::boards
