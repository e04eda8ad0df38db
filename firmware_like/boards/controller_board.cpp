#include "firmware_like/boards/controller_board.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "drivers/udp/bridge_link.hpp"
#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "firmware_like/msg/kernel_message_fields.hpp"
#include "firmware_like/msg/known_types.hpp"
#include "firmware_like/rcs/background_saver.hpp"
#include "firmware_like/rcs/saved_set.hpp"
#include "firmware_like/rcs/wire.hpp"
#include "mapping/cells/fusion_config.hpp"
#include "mapping/memory/map_memory.hpp"
#include "mapping/pose/pose_node.hpp"
#include "mapping/pose_estimation/pose_config.hpp"
#include "mapping/wm1/wm1_node.hpp"
#include "mapping/wm2/wm2_node.hpp"
#include "mapping/world_model/wm_config.hpp"
#include "perception/colour_model/colour_classifier.hpp"
#include "perception/colour_model/colour_model_config.hpp"
#include "perception/colour_model/model_set.hpp"
#include "perception/contact/contact_config.hpp"
#include "perception/obstacles/obstacle_config.hpp"
#include "perception/sp1/colour_stage.hpp"
#include "perception/sp1/rectify_stage.hpp"
#include "perception/sp1/sp1_node.hpp"
#include "perception/sp2/sp2_node.hpp"
#include "perception/spc/spc_node.hpp"
#include "perception/stereo/stereo_config.hpp"
#include "perception/terrain_learning/terrain_config.hpp"
#include "perception/terrain_learning/terrain_learner.hpp"
#include "planning/behaviours/behaviours_config.hpp"
#include "planning/bg0_comms/comms_node.hpp"
#include "planning/bg1_follower/follower_node.hpp"
#include "planning/bg2_operator/operator_link_node.hpp"
#include "planning/bg2_planner/planner_node.hpp"
#include "planning/bg2_supervisor/supervisor_node.hpp"
#include "planning/comms/comms_config.hpp"
#include "planning/cost_table/planner_config.hpp"
#include "planning/follower/follower_config.hpp"
#include "planning/mission/supervisor_config.hpp"
#include "planning/route/route_memory.hpp"

namespace traverse::boards {
namespace {

using planning::supervisor::ModuleId;

constexpr int kLayersEveryNCycles = 5;

constexpr const char* kEyeNames[kEyes] = {"sp1_left", "sp1_right"};
static_assert(kEyes == perception::kSp2Eyes);
constexpr const char* kEyeSuffix[kEyes] = {"left", "right"};

bool fail(std::string& error, const rcs::ConfigError& config_error) {
  error = config_error.to_string();
  return false;
}

std::string saved_path(const ControllerOptions& options, const char* file) {
  const std::string& dir = options.learning.state_dir;
  return dir.empty() ? std::string("maps/") + file : dir + "/" + file;
}

// Whether a saved file is there to load. The throwing std::filesystem::exists would end the
// program (std::terminate) on a symlink loop or a folder it may not search; such a file is
// reported in one line (into `warnings`) and treated as absent, like a damaged one.
bool saved_file_present(const std::string& path, const char* without,
                        std::vector<std::string>& warnings) {
  std::error_code ec;
  const bool present = std::filesystem::exists(path, ec);
  if (ec)
    warnings.push_back(path + ": cannot check: " + ec.message() + " (" + without + ")");
  return present && !ec;
}

// The field table of a kernel or catalog message by its type id (empty when none is described).
template <class... T>
std::span<const msg::FieldInfo> fields_by_id(std::uint16_t id, msg::TypeList<T...>) {
  std::span<const msg::FieldInfo> out;
  ((T::kTypeId == id ? (out = msg::fields<T>(), true) : false) || ...);
  return out;
}
std::span<const msg::FieldInfo> message_fields(std::uint16_t id) {
  const std::span<const msg::FieldInfo> kernel =
      fields_by_id(id, msg::TypeList<rcs::NodeCommand, rcs::NodeStatus, rcs::HierarchyStatus>{});
  return kernel.empty() ? fields_by_id(id, msg::CatalogTypes{}) : kernel;
}

}  // namespace

// The supervisor's operator commands as the operator link gives them (one writer, shared).
class ControllerBoard::OperatorCommands final : public planning::nodes::SupervisorCommands {
 public:
  explicit OperatorCommands(ControllerBoard& board) : board_(board) {}
  bool start() override {
    return board_.write_operator_command(rcs::CommandVerb::kStart, nullptr, false);
  }
  bool stop() override {
    return board_.write_operator_command(rcs::CommandVerb::kStop, nullptr, false);
  }
  bool set_goal(const msg::GoalArgs& goal) override {
    const rcs::NodeCommand c = msg::make_goal_command(0, goal);
    const std::int32_t args[4] = {c.args[0], c.args[1], c.args[2], c.args[3]};
    return board_.write_operator_command(msg::kSetGoal, &args, false);
  }

 private:
  ControllerBoard& board_;
};

ControllerBoard::ControllerBoard() = default;
ControllerBoard::~ControllerBoard() = default;

bool ControllerBoard::init(const ControllerOptions& options, const VehicleLinks& links,
                           std::string& error) {
  options_ = options;
  links_ = links;
  const std::string channels = options.channels.empty()
                                   ? options.config_dir + "/controller/channels.toml"
                                   : options.channels;
  rcs::ConfigError config_error;
  if (!rcs::load_channel_placement(channels, known_message_types(), placement_, config_error))
    return fail(error, config_error);
  if (options.share_channels && !rcs::share_channels(placement_, options.share_instance, error))
    return false;
  if (!store_.init(placement_, rcs::ShmRole::kCreate, &error))
    return false;
  if (!options.learning.state_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.learning.state_dir, ec);
    if (ec) {
      error = options.learning.state_dir + ": cannot create: " + ec.message();
      return false;
    }
    // Before anything learnt is read: all old or all new after a crash between a run's saves.
    const std::vector<rcs::SavedFileVersion> learned = learned_file_versions();
    learned_files_.clear();
    for (const rcs::SavedFileVersion& file : learned)
      learned_files_.push_back(file.name);
    std::string set_error;
    if (!rcs::restore_saved_set(options.learning.state_dir, learned_files_, load_warnings_,
                                set_error))
      load_warnings_.push_back(set_error + " (the learnt files are used as they are)");
    rcs::set_aside_other_versions(options.learning.state_dir, learned, load_warnings_);
  }
  return build_nodes(error) && bind_nodes(error) && add_to_executive(error);
}

// The learnt files this board writes, so the ones one set holds (rcs/saved_set.hpp), with the
// kind and payload version each is written in.
std::vector<rcs::SavedFileVersion> ControllerBoard::learned_file_versions() const {
  std::vector<rcs::SavedFileVersion> files;
  if (runs_here("wm2"))
    files.push_back(
        {"wm2_memory.trvs", rcs::SavedKind::kMapMemory, mapping::memory::kMapMemoryPayloadVersion});
  if (runs_here("planner"))
    files.push_back({"route.trvs", rcs::SavedKind::kRoute, planning::route::kRoutePayloadVersion});
  for (std::size_t eye = 0; eye < kEyes; ++eye)
    if (options_.learning.colour && runs_here(eye == 0 ? "sp1_left" : "sp1_right"))
      files.push_back({std::string("color_models_") + kEyeSuffix[eye] + ".trvs",
                       rcs::SavedKind::kColourModels, perception::kColourModelsPayloadVersion});
  if (options_.learning.terrain && runs_here("sp2"))
    files.push_back({"terrain_models.trvs", rcs::SavedKind::kTerrainModels,
                     perception::kTerrainModelsPayloadVersion});
  return files;
}

bool ControllerBoard::commit_learned(std::string& error) {
  if (options_.learning.state_dir.empty())
    return true;
  return rcs::commit_saved_set(options_.learning.state_dir, learned_files_, error);
}

bool ControllerBoard::build_nodes(std::string& error) {
  const std::string& dir = options_.config_dir;
  rcs::ConfigError e;

  // BG2 supervisor first: it reads the mission's goal file, whose UTM zone the planner's
  // remembered route is checked against below.
  // A board without the supervisor or the planner needs no goal (an eye board).
  planning::nodes::SupervisorNodeConfig supervisor;
  if (!planning::supervisor::load_supervisor_config(dir + "/supervisor.toml", supervisor.supervisor,
                                                    e))
    return fail(error, e);
  planning::supervisor::MissionGoal goal;
  if (runs_here("supervisor") || runs_here("planner")) {
    auto node = std::make_unique<planning::nodes::SupervisorNode>(
        planning::supervisor::MissionGoal{}, supervisor);
    if (options_.goal_file.empty()) {
      error = "controller board: no goal file given";
      return false;
    }
    if (!node->load_goal(options_.goal_file, e))
      return fail(error, e);
    goal = node->goal();
    if (runs_here("supervisor"))
      supervisor_ = std::move(node);
  }

  // SP1, one node per eye, with the colour stage when colour learning is on.
  perception::StereoConfig stereo;
  perception::ObstacleConfig obstacles;
  perception::ColourModelConfig colour;
  if (!perception::load_stereo_config(dir + "/stereo.toml", stereo, e) ||
      !perception::load_obstacle_config(dir + "/obstacles.toml", obstacles, e) ||
      !perception::load_colour_model_config(dir + "/color_model.toml", colour, e))
    return fail(error, e);
  for (std::size_t eye = 0; eye < kEyes; ++eye) {
    drivers::camera::FrameSource* source = links_.cameras[eye];
    sp1_present_[eye] = options_.split.eyes_elsewhere[eye] && !runs_here(kEyeNames[eye]);
    if (source == nullptr || !runs_here(kEyeNames[eye]))
      continue;
    sp1_present_[eye] = true;
    const EyeGeometry& g = links_.eyes[eye];
    drivers::camera::OpenError open_error;
    if (!links_.cameras_open && !source->open(open_error)) {
      error = std::string(kEyeNames[eye]) + ": camera: " + open_error.to_string();
      return false;
    }
    perception::Sp1Config sp1;
    sp1.matcher = stereo.matcher;
    sp1.camera = g.camera;
    sp1.mount = g.mount;
    sp1.max_range_m = stereo.max_range_m;
    sp1.obstacles = obstacles;
    sp1.drop_stale_frames = links_.frames_on_executive_clock[eye];
    sp1.image_period =
        static_cast<rcs::Nanos>(stereo.image_period_s * static_cast<double>(rcs::kNanosPerSecond));
    sp1.pair_period = static_cast<rcs::Nanos>(
        std::llround(options_.record.pair_period_s * static_cast<double>(rcs::kNanosPerSecond)));
    perception::RectifyStage* rectify = links_.rectify[eye];
    if (rectify == nullptr) {
      rectify_[eye] = std::make_unique<perception::PassThroughRectifyStage>(g.width, g.height);
      rectify = rectify_[eye].get();
    }
    sp1_[eye] = std::make_unique<perception::Sp1Node>(kEyeNames[eye], sp1, *source, *rectify);
    if (!sp1_[eye]->ready()) {
      error = std::string(kEyeNames[eye]) + ": " + sp1_[eye]->why();
      return false;
    }
    if (options_.learning.colour) {
      perception::ColourModelConfig c = colour;
      c.camera.width = g.width;
      c.camera.height = g.height;
      c.camera.focal_px = g.camera.focal_px;
      c.camera.cx = g.camera.cx;
      c.camera.cy = g.camera.cy;
      c.camera.x_m = g.mount.x_m;
      c.camera.y_m = g.mount.y_m;
      c.camera.z_m = g.mount.z_m;
      c.camera.pitch_rad = g.mount.pitch_rad;
      c.camera.yaw_rad = g.mount.yaw_rad;
      colour_model_files_[eye] =
          saved_path(options_, (std::string("color_models_") + kEyeSuffix[eye] + ".trvs").c_str());
      c.saved_models = colour_model_files_[eye];
      classifiers_[eye] = std::make_unique<perception::ColourClassifier>(c);
      const perception::ModelLoadReport loaded =
          perception::load_configured_models(c, classifiers_[eye]->models());
      for (const std::string& message : loaded.messages)
        load_warnings_.push_back(message);
      colour_stages_[eye] = std::make_unique<perception::ClassifierColourStage>(*classifiers_[eye]);
    }
  }

  // SP2 terrain learning: its models come back from the last run like the colour models.
  perception::TerrainConfig terrain;
  if (!perception::load_terrain_config(dir + "/terrain_learning.toml", terrain, e))
    return fail(error, e);
  sp2_present_ = options_.learning.terrain && terrain.enabled;
  if (sp2_present_ && runs_here("sp2")) {
    sp2_ = std::make_unique<perception::Sp2Node>(terrain.params);
    terrain_model_file_ = saved_path(options_, "terrain_models.trvs");
    if (saved_file_present(terrain_model_file_, "learning terrain from nothing", load_warnings_)) {
      const rcs::SavedResult loaded =
          perception::load_terrain_models(terrain_model_file_, sp2_->learner().models());
      if (!loaded.ok())
        load_warnings_.push_back(std::string(loaded.what()) + " (learning terrain from nothing)");
    }
  }

  perception::ContactParams contact;
  if (!perception::load_contact_config(dir + "/contact.toml", contact, e))
    return fail(error, e);
  if (runs_here("spc"))
    spc_ = std::make_unique<perception::SpcNode>(contact);

  mapping::PoseNodeConfig pose;
  if (!mapping::load_pose_config(dir + "/pose.toml", pose.pose, e))
    return fail(error, e);
  if (runs_here("pose")) {
    pose_ = std::make_unique<mapping::PoseNode>(pose);
    pose_->set_ports(links_.imu_fd, links_.gps_fd);
  }

  mapping::wm::WorldModelConfig wm;
  mapping::cells::FusionParams fusion;
  if (!mapping::wm::load_world_model_config(dir + "/world_model.toml", wm, e) ||
      !mapping::cells::load_fusion_config(dir + "/mapping.toml", fusion, e))
    return fail(error, e);
  wm.memory.map_file = saved_path(options_, "wm2_memory.trvs");
  if (runs_here("wm1"))
    wm1_ = std::make_unique<mapping::wm::Wm1Node>(wm.wm1, mapping::wm::fusion_for(wm.wm1, fusion));
  if (runs_here("wm2"))
    wm2_ = std::make_unique<mapping::wm::Wm2Node>(wm.wm2, wm.memory,
                                                  mapping::wm::fusion_for(wm.wm2, fusion));

  planning::nodes::PlannerNodeConfig planner;
  if (!planning::cost_table::load_planner_config(dir + "/planner.toml", planner.cost_table, e))
    return fail(error, e);
  planner.route_file = saved_path(options_, "route.trvs");
  planner.checkpoint_period_s = wm.memory.checkpoint_period_s;
  if (runs_here("planner"))
    planner_ = std::make_unique<planning::nodes::PlannerNode>(planner);
  if (!build_operator_link(error))
    return false;
  saver_ = std::make_unique<rcs::BackgroundSaver>();
  if ((wm2_ && !wm2_->use_saver(*saver_)) || (planner_ && !planner_->use_saver(*saver_)) ||
      (operator_link_ && !operator_link_->use_saver(*saver_))) {
    error = "controller: the background saver has no slot left";
    return false;
  }
  if (!saver_->start(error))
    return false;
  if (planner_ && saved_file_present(planner.route_file, "planning without the remembered route",
                                     load_warnings_)) {
    const rcs::SavedResult loaded =
        planner_->load_route(planner.route_file, goal.utm_zone, goal.north);
    if (!loaded.ok())
      load_warnings_.push_back(std::string(loaded.what()) +
                               " (planning without the remembered route)");
  }

  planning::nodes::FollowerNodeConfig follower;
  if (!planning::follower::load_follower_config(dir + "/follower.toml", follower.follower, e) ||
      !planning::behaviours::load_behaviours_config(dir + "/behaviours.toml", follower.behaviours,
                                                    e))
    return fail(error, e);
  if (runs_here("follower"))
    follower_ = std::make_unique<planning::nodes::FollowerNode>(follower);

  planning::comms::CommsConfig comms;
  if (!planning::comms::load_comms_config(dir + "/comms.toml", comms, e))
    return fail(error, e);
  if (!runs_here("comms"))
    return true;
  comms_ = std::make_unique<planning::comms::CommsNode>(comms);
  dbc_ = std::make_unique<drivers::vehicle::Dbc>();
  signals_ = std::make_unique<drivers::vehicle::SignalMap>();
  if (!dbc_->load_file(dir + "/vehicle.dbc", e) ||
      !drivers::vehicle::load_signal_map(dir + "/vehicle_signals.toml", *dbc_, *signals_, e) ||
      !comms_->configure(*dbc_, *signals_, e))
    return fail(error, e);
  if (const int rc = comms_->socket().adopt(links_.can_fd); rc != 0) {
    error = std::string("comms: cannot use the CAN link: ") + std::strerror(rc);
    return false;
  }
  links_.can_fd = -1;  // the socket owns it now
  return true;
}

// Every node that runs somewhere binds its channels here, under its own name (the store records
// who writes and reads what, for the bridges), but only a node built on this board is handed
// them. One board running everything binds exactly as before the split existed.
bool ControllerBoard::bind_nodes(std::string& error) {
  std::string* e = &error;
  // Command in and status out of a node; the supervisor gets the other ends.
  const auto bind_handshake = [&](rcs::Node* node, const std::string& name, bool supervised,
                                  ModuleId id) {
    rcs::ChannelReader<rcs::NodeCommand> command_in;
    rcs::ChannelWriter<rcs::NodeStatus> status_out;
    store_.set_binder(name);
    if (!store_.reader(name + ".command", command_in, e) ||
        !store_.writer(name + ".status", status_out, e))
      return false;
    if (node != nullptr) {
      node->bind_command(command_in);
      node->bind_status(status_out);
    }
    if (!supervised)
      return true;
    rcs::ChannelWriter<rcs::NodeCommand> command_out;
    rcs::ChannelReader<rcs::NodeStatus> status_in;
    store_.set_binder("supervisor");
    if (!store_.writer(name + ".command", command_out, e) ||
        !store_.reader(name + ".status", status_in, e))
      return false;
    if (supervisor_)
      supervisor_->bind_module(id, status_in, command_out);
    store_.set_binder(name);
    return true;
  };

  constexpr ModuleId kEyeIds[kEyes] = {ModuleId::kSp1Left, ModuleId::kSp1Right};
  for (std::size_t eye = 0; eye < kEyes; ++eye) {
    if (!sp1_present_[eye])
      continue;
    perception::Sp1Node* sp1 = sp1_[eye].get();
    const std::string name = kEyeNames[eye];
    rcs::ChannelReader<msg::LocalPose> pose;
    rcs::ChannelWriter<msg::CostCellBatch> stereo;
    rcs::ChannelWriter<msg::CostCellBatch> negative;
    rcs::ChannelWriter<msg::CostCellBatch> colour;
    if (!bind_handshake(sp1, name, true, kEyeIds[eye]) || !store_.reader("pose.local", pose, e))
      return false;
    // Without stereo the matcher's cells go nowhere (the node still reports its frames).
    if (options_.learning.stereo && (!store_.writer(name + ".stereo", stereo, e) ||
                                     !store_.writer(name + ".negative", negative, e)))
      return false;
    if (sp1)
      sp1->bind(pose, stereo, negative);
    if (store_.spec("pose.history") != nullptr) {
      rcs::ChannelReader<msg::PoseHistory> history;
      if (!store_.reader("pose.history", history, e))
        return false;
      if (sp1)
        sp1->bind_history(history);
    }
    // Labelled points for SP2 (read when SP2 runs): bound when the placement has them.
    if (store_.spec(name + ".points") != nullptr) {
      rcs::ChannelWriter<msg::LabelledPoints> points;
      if (!store_.writer(name + ".points", points, e))
        return false;
      if (sp1)
        sp1->bind_points(points);
    }
    // The operator's view of the eye (msg::CameraImage): bound when the placement has it.
    if (store_.spec(name + ".image") != nullptr) {
      rcs::ChannelWriter<msg::CameraImage> image;
      if (!store_.writer(name + ".image", image, e))
        return false;
      if (sp1)
        sp1->bind_image(image);
    }
    // The raw pairs for the recorder (docs/recording.md): bound when the placement has the
    // channel, handed to the node only while this board records it, so a run without recording
    // costs nothing.
    if (store_.spec(name + ".pair") != nullptr) {
      rcs::ChannelWriter<msg::CameraPair> pair;
      if (!store_.writer(name + ".pair", pair, e))
        return false;
      const std::vector<std::string>& recorded = options_.record.channels;
      const bool recording = !options_.record.path.empty() &&
                             (recorded.empty() || std::find(recorded.begin(), recorded.end(),
                                                            name + ".pair") != recorded.end());
      const char* why = nullptr;
      if (sp1 && recording && !sp1->bind_pair(pair, why)) {
        error = name + ".pair: " + why + "; leave it out of [record] channels to record without it";
        return false;
      }
    }
    // The colour stage runs wherever the eye does, when colour learning is on.
    if (options_.learning.colour) {
      if (!store_.writer(name + ".colour", colour, e))
        return false;
      if (sp1)
        sp1->bind_colour(colour_stages_[eye].get(), colour);
    }
  }

  if (sp2_present_) {
    // SP2 reads the labelled points only of the eyes on its own board: a frame's points (about
    // 393 KB) do not fit one datagram, so they never cross a board (docs/vehicle.md "The board
    // split", "Where SP2 runs").
    std::array<rcs::ChannelReader<msg::LabelledPoints>, kEyes> points;
    if (!options_.split.boards.empty()) {
      bool eye_beside = false;
      for (std::size_t eye = 0; eye < kEyes; ++eye)
        eye_beside =
            eye_beside || (sp1_present_[eye] && board_of(kEyeNames[eye]) == board_of("sp2"));
      if (!eye_beside) {
        error = "board split: sp2 runs on a board with no SP1 eye: its labelled points (" +
                std::to_string(sizeof(msg::LabelledPoints)) +
                " bytes a frame) do not fit one datagram (" +
                std::to_string(rcs::kWireMaxDatagram) +
                " bytes), so SP2 must run on an eye board (docs/vehicle.md \"Where SP2 runs\")";
        return false;
      }
    }
    store_.set_binder("sp2");
    for (std::size_t eye = 0; eye < kEyes; ++eye) {
      const std::string channel = std::string(kEyeNames[eye]) + ".points";
      if (sp1_present_[eye] && board_of(kEyeNames[eye]) == board_of("sp2") &&
          store_.spec(channel) != nullptr && !store_.reader(channel, points[eye], e))
        return false;
    }
    rcs::ChannelReader<msg::LocalPose> pose;
    rcs::ChannelReader<msg::CostCellBatch> bumps;
    rcs::ChannelWriter<msg::CostCellBatch> terrain;
    if (!bind_handshake(sp2_.get(), "sp2", true, ModuleId::kSp2) ||
        !store_.reader("pose.local", pose, e) || !store_.reader("spc.contact", bumps, e) ||
        !store_.writer("sp2.terrain", terrain, e))
      return false;
    if (sp2_)
      sp2_->bind(points, pose, bumps, terrain);
  }

  rcs::ChannelReader<msg::VehicleStatus> status_for_spc;
  rcs::ChannelReader<msg::LocalPose> pose_for_spc;
  rcs::ChannelWriter<msg::CostCellBatch> contact;
  if (!bind_handshake(spc_.get(), "spc", true, ModuleId::kSpContact) ||
      !store_.reader("vehicle.status", status_for_spc, e) ||
      !store_.reader("pose.local", pose_for_spc, e) || !store_.writer("spc.contact", contact, e))
    return false;
  if (spc_)
    spc_->bind(status_for_spc, pose_for_spc, contact);

  rcs::ChannelReader<msg::VehicleStatus> status_for_pose;
  rcs::ChannelWriter<msg::LocalPose> local;
  rcs::ChannelWriter<msg::GlobalPose> global;
  if (!bind_handshake(pose_.get(), "pose", true, ModuleId::kPose) ||
      !store_.reader("vehicle.status", status_for_pose, e) ||
      !store_.writer("pose.local", local, e) || !store_.writer("pose.global", global, e))
    return false;
  if (pose_)
    pose_->bind(status_for_pose, local, global);
  if (store_.spec("pose.history") != nullptr) {
    rcs::ChannelWriter<msg::PoseHistory> history;
    if (!store_.writer("pose.history", history, e))
      return false;
    if (pose_)
      pose_->bind_history(history);
  }

  // WM1 and WM2 read every cost cell channel.
  const auto add_inputs = [&](auto* wm) {
    for (std::size_t eye = 0; eye < kEyes; ++eye) {
      for (const char* source : {".stereo", ".negative", ".colour"}) {
        rcs::ChannelReader<msg::CostCellBatch> in;
        if (!store_.reader(std::string(kEyeNames[eye]) + source, in, e) ||
            (wm != nullptr && !wm->add_batch_input(in)))
          return false;
      }
    }
    rcs::ChannelReader<msg::CostCellBatch> in;
    if (sp2_present_ &&
        (!store_.reader("sp2.terrain", in, e) || (wm != nullptr && !wm->add_batch_input(in))))
      return false;
    return store_.reader("spc.contact", in, e) && (wm == nullptr || wm->add_batch_input(in));
  };
  rcs::ChannelReader<msg::LocalPose> pose_for_wm1;
  rcs::ChannelWriter<msg::LocalCostGrid> wm1_grid;
  rcs::ChannelWriter<msg::MapLayers> wm1_layers;
  if (!bind_handshake(wm1_.get(), "wm1", true, ModuleId::kWm1) ||
      !store_.reader("pose.local", pose_for_wm1, e) || !store_.writer("wm1.grid", wm1_grid, e) ||
      !store_.writer("wm1.layers", wm1_layers, e) || !add_inputs(wm1_.get()))
    return false;
  if (wm1_) {
    wm1_->bind(pose_for_wm1, wm1_grid);
    wm1_->bind_layers(wm1_layers, kLayersEveryNCycles);
  }
  // Confidence and elevation beside the layers, for the operator: bound when the placement has it.
  if (store_.spec("wm1.surface") != nullptr) {
    rcs::ChannelWriter<msg::MapSurface> surface;
    if (!store_.writer("wm1.surface", surface, e))
      return false;
    if (wm1_)
      wm1_->bind_surface(surface);
  }
  rcs::ChannelReader<msg::GlobalPose> pose_for_wm2;
  rcs::ChannelWriter<msg::PlannerGrid> wm2_grid;
  rcs::ChannelWriter<msg::MapLayers> wm2_layers;
  if (!bind_handshake(wm2_.get(), "wm2", true, ModuleId::kWm2) ||
      !store_.reader("pose.global", pose_for_wm2, e) || !store_.writer("wm2.grid", wm2_grid, e) ||
      !store_.writer("wm2.layers", wm2_layers, e) || !add_inputs(wm2_.get()))
    return false;
  if (wm2_) {
    wm2_->bind(pose_for_wm2, wm2_grid);
    wm2_->bind_layers(wm2_layers, kLayersEveryNCycles);
  }
  // Confidence and elevation beside the layers, for the operator: bound when the placement has it.
  if (store_.spec("wm2.surface") != nullptr) {
    rcs::ChannelWriter<msg::MapSurface> surface;
    if (!store_.writer("wm2.surface", surface, e))
      return false;
    if (wm2_)
      wm2_->bind_surface(surface);
  }

  rcs::ChannelReader<msg::PlannerGrid> planner_grid;
  rcs::ChannelReader<msg::GlobalPose> pose_for_planner;
  rcs::ChannelWriter<msg::WaypointList> waypoints;
  if (!bind_handshake(planner_.get(), "planner", true, ModuleId::kWaypoints) ||
      !store_.reader("wm2.grid", planner_grid, e) ||
      !store_.reader("pose.global", pose_for_planner, e) ||
      !store_.writer("waypoints", waypoints, e))
    return false;
  if (planner_)
    planner_->bind(planner_grid, pose_for_planner, waypoints);

  rcs::ChannelReader<msg::WaypointList> waypoints_in;
  rcs::ChannelReader<msg::LocalCostGrid> follower_grid;
  rcs::ChannelReader<msg::LocalPose> pose_for_follower;
  rcs::ChannelReader<msg::VehicleStatus> status_for_follower;
  rcs::ChannelWriter<msg::DriveCommand> drive;
  if (!bind_handshake(follower_.get(), "follower", true, ModuleId::kFollower) ||
      !store_.reader("waypoints", waypoints_in, e) ||
      !store_.reader("wm1.grid", follower_grid, e) ||
      !store_.reader("pose.local", pose_for_follower, e) ||
      !store_.reader("vehicle.status", status_for_follower, e) ||
      !store_.writer("drive.command", drive, e))
    return false;
  if (follower_)
    follower_->bind(waypoints_in, follower_grid, pose_for_follower, status_for_follower, drive);
  // BG1's perception rule: the eyes' status says when the last pair was processed.
  std::array<rcs::ChannelReader<rcs::NodeStatus>, kEyes> eye_status;
  for (std::size_t eye = 0; eye < kEyes; ++eye)
    if (sp1_present_[eye] &&
        !store_.reader(std::string(kEyeNames[eye]) + ".status", eye_status[eye], e))
      return false;
  if (follower_)
    follower_->bind_perception(eye_status[0], eye_status[1]);

  rcs::ChannelReader<msg::DriveCommand> drive_in;
  rcs::ChannelWriter<msg::VehicleStatus> vehicle_status;
  if (!bind_handshake(comms_.get(), "comms", true, ModuleId::kComms) ||
      !store_.reader("drive.command", drive_in, e) ||
      !store_.writer("vehicle.status", vehicle_status, e))
    return false;
  if (comms_)
    comms_->bind(drive_in, vehicle_status);

  // The operator's commands are written on the supervisor's board (the vehicle image's console).
  rcs::ChannelReader<msg::GlobalPose> pose_for_supervisor;
  if (!bind_handshake(supervisor_.get(), "supervisor", false, ModuleId::kComms) ||
      !store_.reader("pose.global", pose_for_supervisor, e) ||
      !store_.writer("supervisor.command", operator_command_, e))
    return false;
  if (supervisor_)
    supervisor_->bind_pose(pose_for_supervisor);
  if (!bind_operator_link(error))
    return false;
  store_.set_binder("");
  return build_bridges(error);
}

bool ControllerBoard::build_operator_link(std::string& error) {
  const OperatorLinkOptions& o = options_.operator_link;
  if (!o.enabled)
    return true;
  if (!runs_here("comms") || !runs_here("supervisor")) {
    error = "operator link: needs comms and the supervisor on this board";
    return false;
  }
  planning::nodes::OperatorLinkConfig config;
  config.listen = o.listen;
  config.gate.control_lease_s = o.control_lease_s;
  config.gate.stop_on_link_loss_s = o.stop_on_link_loss_s;
  config.gate.behaviour_count = static_cast<int>(planning::behaviours::kBehaviourCount);
  config.counter_file = saved_path(options_, "operator_counter.trvs");
  operator_link_ =
      std::make_unique<planning::nodes::OperatorLinkNode>(o.key, config, known_message_types());
  return operator_link_->open(error);
}

// The link writes operator.state (read by comms and the follower) and operator.link; it knows
// every channel by name for write_buffer and is the writer of the ones listed as writable.
bool ControllerBoard::bind_operator_link(std::string& error) {
  if (!operator_link_)
    return true;
  std::string* e = &error;
  rcs::ChannelWriter<msg::OperatorState> state;
  rcs::ChannelWriter<msg::OperatorLinkStatus> link;
  rcs::ChannelReader<msg::OperatorState> for_comms;
  rcs::ChannelReader<msg::OperatorState> for_follower;
  // On a board split the link is the supervisor board's operator interface: recorded under the
  // supervisor's name, so the bridges know the board its channels are written on.
  store_.set_binder(options_.split.boards.empty() ? "operator" : "supervisor");
  if (!store_.writer("operator.state", state, e) || !store_.writer("operator.link", link, e))
    return false;
  store_.set_binder("comms");
  if (!store_.reader("operator.state", for_comms, e))
    return false;
  store_.set_binder("follower");
  if (!store_.reader("operator.state", for_follower, e))
    return false;
  if (comms_)
    comms_->bind_operator(for_comms);
  if (follower_)
    follower_->bind_operator(for_follower);
  const std::vector<std::string>& writable = options_.operator_link.writable;
  for (const std::string& name : writable) {
    if (store_.spec(name) == nullptr) {
      error = "operator.writable: no channel named " + name;
      return false;
    }
  }
  for (std::size_t i = 0; i < store_.channel_count(); ++i) {
    const std::string& name = store_.spec_at(i).name;
    rcs::ChannelCore& core = store_.core_at(i);
    const bool listed = std::find(writable.begin(), writable.end(), name) != writable.end();
    if (listed && !store_.use(i).writer.empty()) {
      error = "operator.writable: channel " + name + " is written by " + store_.use(i).writer +
              " (a channel has one writer; the operator may write only channels no node writes)";
      return false;
    }
    if (name.size() >= msg::kOperatorChannelChars)
      continue;  // cannot be named in a command
    if (!operator_link_->add_channel(name, core.type_id(), message_fields(core.type_id()),
                                     listed ? &core : nullptr)) {
      error = "operator link: cannot add channel " + name + " (too many channels or writable ones)";
      return false;
    }
  }
  operator_commands_ = std::make_unique<OperatorCommands>(*this);
  operator_link_->bind(state, link, operator_commands_.get());
  return true;
}

int ControllerBoard::board_of(std::string_view node) const {
  const std::vector<BoardSpec>& boards = options_.split.boards;
  for (std::size_t b = 0; b < boards.size(); ++b)
    if (std::find(boards[b].nodes.begin(), boards[b].nodes.end(), node) != boards[b].nodes.end())
      return static_cast<int>(b);
  return -1;
}

bool ControllerBoard::runs_here(std::string_view node) const {
  const BoardSplit& split = options_.split;
  if (split.boards.empty())
    return true;
  const int b = board_of(node);
  return b >= 0 && split.boards[static_cast<std::size_t>(b)].name == split.board;
}

// Every channel whose writer runs here and a reader on another board gets a sender to that board;
// every channel read here and written on another board gets a receiver that accepts it from that
// board's address alone. The channel id on the wire is the channel's place in the placement file,
// which every board reads. A channel too large for one datagram that would cross is refused here,
// naming it.
bool ControllerBoard::build_bridges(std::string& error) {
  const BoardSplit& split = options_.split;
  if (split.boards.empty())
    return true;
  int here = -1;
  for (std::size_t b = 0; b < split.boards.size(); ++b)
    if (split.boards[b].name == split.board)
      here = static_cast<int>(b);
  if (here < 0) {
    error = "board split: no board named " + split.board;
    return false;
  }
  const auto endpoint = [&](int b, drivers::udp::UdpEndpoint& out) {
    const BoardSpec& board = split.boards[static_cast<std::size_t>(b)];
    if (drivers::udp::parse_endpoint(board.address, out) && out.port != 0)
      return true;
    error = "board " + board.name + ": address " + board.address + " is not a.b.c.d:port";
    return false;
  };
  drivers::udp::UdpEndpoint local;
  if (!endpoint(here, local))
    return false;
  bridges_ = std::make_unique<drivers::udp::BridgeLink>();
  if (!bridges_->open(local, error)) {
    error = "board " + split.board + ": " + error;
    return false;
  }
  if (store_.channel_count() > 0xFFFF) {
    error = "board split: more channels than a wire channel id holds";
    return false;
  }
  for (std::size_t i = 0; i < store_.channel_count(); ++i) {
    const rcs::ChannelStore::ChannelUse& use = store_.use(i);
    if (use.writer.empty())
      continue;
    const int writer = board_of(use.writer);
    const std::string& name = store_.spec_at(i).name;
    for (const std::string& node : use.readers) {
      if (writer < 0 || board_of(node) < 0) {
        error = "board split: node " + (writer < 0 ? use.writer : node) +
                " is on no board (channel " + name + ")";
        return false;
      }
    }
    const auto id = static_cast<std::uint16_t>(i);
    std::vector<int> sent_to;
    bool received = false;
    for (const std::string& reader_node : use.readers) {
      const int reader = board_of(reader_node);
      if (writer == here && reader != here &&
          std::find(sent_to.begin(), sent_to.end(), reader) == sent_to.end()) {
        drivers::udp::BridgeSenderConfig config;
        config.channel_id = id;
        config.repeat_after = split.bridge_repeat;
        config.key = split.bridge_key.id != 0 ? &split.bridge_key : nullptr;
        config.counter_epoch = split.bridge_counter_epoch;
        if (!endpoint(reader, config.destination) ||
            !bridges_->add_sender(name, store_.core_at(i), config, error)) {
          error = "board " + split.board + ": " + error + " (written by " + use.writer +
                  ", read by " + reader_node + " on board " +
                  split.boards[static_cast<std::size_t>(reader)].name + ")";
          return false;
        }
        sent_to.push_back(reader);
      }
      if (reader == here && writer != here && !received) {
        drivers::udp::BridgeReceiverConfig config;
        config.channel_id = id;
        config.known_types = known_message_types();
        if (split.bridge_key.id != 0)
          config.keys = std::span<const rcs::WireKey>(&split.bridge_key, 1);
        if (!endpoint(writer, config.expected_peer) ||
            !bridges_->add_receiver(name, store_.core_at(i), config, error))
          return false;
        received = true;
      }
    }
  }
  return true;
}

bool ControllerBoard::add_to_executive(std::string& error) {
  const std::string path = options_.rate_groups.empty()
                               ? options_.config_dir + "/controller/rate_groups.toml"
                               : options_.rate_groups;
  rcs::ConfigError e;
  if (!rate_groups_.load(path, e))
    return fail(error, e);
  // By the names of rate_group_table.hpp; a node this configuration (or this board of a split)
  // leaves out is not run, and a group with no node here has no thread.
  rcs::Periodic* const nodes[] = {comms_.get(),    pose_.get(),    spc_.get(),       wm1_.get(),
                                  follower_.get(), sp1_[0].get(),  sp1_[1].get(),    sp2_.get(),
                                  wm2_.get(),      planner_.get(), supervisor_.get()};
  static_assert(std::size(nodes) == std::size(kBoardNodeNames));
  const auto node_of = [&](const std::string& name) {
    const std::size_t i = static_cast<std::size_t>(
        std::find(std::begin(kBoardNodeNames), std::end(kBoardNodeNames), name) -
        std::begin(kBoardNodeNames));
    return nodes[i];
  };
  const std::vector<RateGroupRow>& rows = rate_groups_.rows();
  const std::span<const rcs::RateGroupSpec> specs = rate_groups_.specs();
  std::vector<std::size_t> groups;  // the rows kept, in order
  for (std::size_t g = 0; g < rows.size(); ++g) {
    const bool any = std::any_of(rows[g].nodes.begin(), rows[g].nodes.end(),
                                 [&](const std::string& n) { return node_of(n) != nullptr; });
    if (any || options_.split.boards.empty()) {
      groups.push_back(g);
      group_specs_.push_back(specs[g]);
    }
  }
  if (bridges_) {
    // The bridges in a group of their own (docs/vehicle.md "The board split").
    struct BridgeNode final : rcs::Periodic {
      explicit BridgeNode(drivers::udp::BridgeLink& link) : link_(link) {}
      const char* name() const override { return "bridge"; }
      void run_cycle(const rcs::CycleContext& context) override { link_.cycle(context.now); }
      drivers::udp::BridgeLink& link_;
    };
    bridge_node_ = std::make_unique<BridgeNode>(*bridges_);
    rcs::RateGroupSpec bridge{};
    bridge.name = "bridge";
    bridge.period = static_cast<rcs::Nanos>(static_cast<double>(rcs::kNanosPerSecond) /
                                            options_.split.bridge_hz);
    bridge.offset = options_.split.bridge_offset;
    bridge.priority = options_.split.bridge_priority;
    group_specs_.push_back(bridge);
  }
  if (!options_.record.path.empty()) {
    recorder_ = std::make_unique<record::Recorder>();
    if (!recorder_->init(store_, options_.record, error))
      return false;
  }
  if (recorder_ && !options_.record_after_every_group) {
    // At the fastest group's rate, so that no latest-value channel is written twice between two
    // of its reads; half a period after that group, so each release of the others is recorded
    // in the next recorder cycle; the lowest priority, as it serves no deadline.
    rcs::RateGroupSpec fastest = group_specs_.front();
    for (const rcs::RateGroupSpec& g : group_specs_) {
      if (g.period * fastest.period_divisor < fastest.period * g.period_divisor)
        fastest = g;
    }
    rcs::RateGroupSpec spec{};
    spec.name = "record";
    spec.period = fastest.period;
    spec.period_divisor = fastest.period_divisor;
    spec.offset = fastest.offset + fastest.period / fastest.period_divisor / 2;
    spec.priority = 1;
    group_specs_.push_back(spec);
  }
  executive_ = std::make_unique<rcs::Executive>(group_specs_);
  if (!executive_->valid()) {
    error = path + ": the executive refused the rate-group table" +
            (group_specs_.size() > rcs::Executive::kMaxGroups
                 ? " (more than " + std::to_string(rcs::Executive::kMaxGroups) +
                       " groups with the bridge group)"
                 : "");
    return false;
  }
  const ReplayHooks& replay = options_.replay;
  const bool replaying = !replay.nodes.empty();
  const auto add_or_fail = [&](std::size_t k, rcs::Periodic* member, const char* what) {
    if (member == nullptr || executive_->add(k, *member))
      return true;
    error = path + ": rate group " + rows[groups[k]].name + " refused " + what;
    return false;
  };
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const std::size_t g = groups[k];
    if (replaying && !add_or_fail(k, replay.before_group, "the replay's feeder"))
      return false;
    for (const std::string& name : rows[g].nodes) {
      if (replaying &&
          std::find(replay.nodes.begin(), replay.nodes.end(), name) == replay.nodes.end()) {
        if (replay.stand_in && !add_or_fail(k, replay.stand_in(name), "a replay stand-in"))
          return false;
        continue;
      }
      rcs::Periodic* node = node_of(name);
      // The operator link just before comms, in its group: an e-stop received in a cycle is
      // obeyed by comms in that same cycle.
      if (name == "comms" && operator_link_ && node != nullptr &&
          !executive_->add(k, *operator_link_)) {
        error = path + ": rate group " + rows[g].name + " refused the operator link";
        return false;
      }
      if (node != nullptr && !executive_->add(k, *node)) {
        error = path + ": rate group " + rows[g].name + " refused node " + name;
        return false;
      }
    }
    if (replaying && !add_or_fail(k, replay.after_group, "the replay's checker"))
      return false;
    if (recorder_ && options_.record_after_every_group &&
        !add_or_fail(k, recorder_.get(), "the recorder"))
      return false;
  }
  if (bridge_node_ && !executive_->add(groups.size(), *bridge_node_)) {
    error = "the bridge rate group refused its node";
    return false;
  }
  if (recorder_ && !options_.record_after_every_group &&
      !executive_->add(group_specs_.size() - 1, *recorder_)) {
    error = "the record rate group refused the recorder";
    return false;
  }
  return true;
}

const record::Recorder* ControllerBoard::finish_recording() {
  if (!recorder_)
    return nullptr;
  recorder_->stop();
  return recorder_.get();
}

void ControllerBoard::start_lockstep(rcs::Nanos start_time, bool send_start) {
  std::string error;
  if (recorder_ && !recorder_->start(error))
    std::fprintf(stderr, "warning: %s (not recording)\n", error.c_str());
  executive_->start_lockstep(clock_, start_time);
  if (send_start)
    command_start();
}

bool ControllerBoard::start_real_time(rcs::Clock& clock,
                                      const rcs::Executive::RealTimeOptions& options,
                                      std::string* warnings) {
  std::string error;
  if (recorder_ && !recorder_->start(error, &clock) && warnings != nullptr)
    *warnings += error + " (not recording)\n";
  return executive_->start_real_time(clock, options, warnings);
}

bool ControllerBoard::write_operator_command(rcs::CommandVerb verb, const std::int32_t (*args)[4],
                                             bool wait) {
  while (operator_command_busy_.test_and_set(std::memory_order_acquire)) {
    if (!wait)
      return false;
  }
  rcs::NodeCommand command{++operator_serial_, verb, 0, {}};
  if (args != nullptr)
    std::copy(std::begin(*args), std::end(*args), std::begin(command.args));
  operator_command_.write(command);
  operator_command_busy_.clear(std::memory_order_release);
  return true;
}

void ControllerBoard::command_start() {
  if (!supervisor_)
    return;  // the operator talks to the supervisor's board
  write_operator_command(rcs::CommandVerb::kStart, nullptr, true);
}

void ControllerBoard::command_stop() {
  if (!supervisor_)
    return;
  write_operator_command(rcs::CommandVerb::kStop, nullptr, true);
}

drivers::can::CanSocket* ControllerBoard::can_socket() {
  return comms_ ? &comms_->socket() : nullptr;
}

bool ControllerBoard::mission_finished() const {
  return supervisor_ && supervisor_->finished();
}

ControllerSnapshot ControllerBoard::snapshot() const {
  ControllerSnapshot s;
  // The lockstep runner's view: one board with every node (a split board has no such snapshot).
  if (!supervisor_ || !follower_ || !planner_ || !pose_)
    return s;
  s.mission_state = static_cast<std::uint8_t>(supervisor_->mission_state());
  s.mission_elapsed_s = supervisor_->elapsed_s();
  s.behaviour = static_cast<std::uint8_t>(follower_->behaviour_status().current);
  s.plan = planning::nodes::to_string(planner_->last_outcome());
  if (planner_->last_outcome() == planning::nodes::PlanOutcome::kNoPath)
    s.no_path_why = planning::astar::to_string(planner_->last_search().status);
  s.follower = follower_->stop_reason() == planning::nodes::StopReason::kNone
                   ? "driving"
                   : planning::nodes::to_string(follower_->stop_reason());
  const planning::follower::FollowerResult& arc = follower_->last_follower();
  s.arc_speed_mps = static_cast<float>(arc.speed_mps);
  s.speed_factor = static_cast<float>(arc.speed_factor);
  s.arc_mean_cost = static_cast<float>(arc.score.mean_cost);
  s.arc_clearance_m = static_cast<float>(arc.score.clearance_m);
  if (const planning::follower::GoalPoint& goal = follower_->last_goal(); goal.valid) {
    const msg::LocalPose& pose = pose_->last_local();
    const double dx = goal.point.x - pose.x_m, dy = goal.point.y - pose.y_m;
    s.goal_point_m = static_cast<float>(std::hypot(dx, dy));
    s.goal_point_rad =
        static_cast<float>(std::remainder(std::atan2(dy, dx) - pose.yaw_rad, 2.0 * M_PI));
  }
  const rcs::Periodic* nodes[] = {comms_.get(),    pose_.get(),   spc_.get(),     wm1_.get(),
                                  follower_.get(), wm2_.get(),    planner_.get(), supervisor_.get(),
                                  sp1_[0].get(),   sp1_[1].get(), sp2_.get()};
  for (const rcs::Periodic* node : nodes)
    if (node != nullptr)
      s.deadline_misses += node->stats().deadline_misses;
  for (const auto& sp1 : sp1_) {
    if (sp1)
      s.sp1_frames += sp1->counters().frames;
  }
  return s;
}

bool ControllerBoard::save_learned(std::string& error) {
  bool ok = true;
  for (std::size_t eye = 0; eye < kEyes; ++eye) {
    if (!classifiers_[eye])
      continue;
    const rcs::SavedResult saved =
        perception::save_model_set(colour_model_files_[eye], classifiers_[eye]->models());
    if (!saved.ok()) {
      error += std::string(saved.what()) + "\n";
      ok = false;
    }
  }
  if (sp2_) {
    const rcs::SavedResult saved =
        perception::save_terrain_models(terrain_model_file_, sp2_->learner().models());
    if (!saved.ok()) {
      error += std::string(saved.what()) + "\n";
      ok = false;
    }
  }
  return ok;
}

bool ControllerBoard::flush_saves(rcs::Nanos timeout) {
  return saver_ == nullptr || saver_->flush(timeout);
}

std::vector<std::string> ControllerBoard::learning_warnings() const {
  std::vector<std::string> out = load_warnings_;
  if (wm2_) {
    const auto& wm = *wm2_;
    const rcs::SavedResult& remembered = wm.remembered_load();
    if (!remembered.ok() && remembered.error != rcs::SavedError::kMissing)
      out.push_back(std::string(remembered.what()) + " (the map memory starts empty)");
    const rcs::SavedResult& used = wm.last_load();
    // The a priori map's refusal, or the remembered map found to be of another place.
    if (!used.ok() && used.error != rcs::SavedError::kMissing &&
        std::string_view(used.what()) != remembered.what())
      out.push_back(used.what());
    if (wm.counters().save_failures > 0)
      out.push_back(std::string("map memory not saved: ") + wm.last_save().what());
    if (wm.counters().saves_withheld > 0)
      out.push_back("map memory not saved: the remembered file is of another place and is kept");
    if (wm.counters().checkpoint_failures > 0)
      out.push_back(std::to_string(wm.counters().checkpoint_failures) +
                    " map memory checkpoint(s) not written: " + wm.last_checkpoint().what());
  }
  if (planner_) {
    if (planner_->counters().save_failures > 0)
      out.push_back(std::string("route not saved: ") + planner_->last_save().what());
    if (planner_->counters().checkpoint_failures > 0)
      out.push_back(std::to_string(planner_->counters().checkpoint_failures) +
                    " route checkpoint(s) not written: " + planner_->last_checkpoint().what());
  }
  return out;
}

std::string ControllerBoard::timing_summary() const {
  std::string out;
  const rcs::Node* nodes[] = {comms_.get(),    pose_.get(),    spc_.get(),       wm1_.get(),
                              follower_.get(), sp1_[0].get(),  sp1_[1].get(),    sp2_.get(),
                              wm2_.get(),      planner_.get(), supervisor_.get()};
  char line[160];
  std::snprintf(line, sizeof line, "%-12s %8s %10s %10s %8s\n", "node", "cycles", "mean_us",
                "max_us", "misses");
  out += line;
  for (const rcs::Node* node : nodes) {
    if (node == nullptr)
      continue;
    const rcs::CycleStats& st = node->stats();
    std::snprintf(line, sizeof line, "%-12s %8llu %10.1f %10.1f %8u\n", node->name(),
                  static_cast<unsigned long long>(st.cycles), static_cast<double>(st.mean()) / 1e3,
                  static_cast<double>(st.max) / 1e3, st.deadline_misses);
    out += line;
  }
  return out;
}

}  // namespace traverse::boards
