// The colour classifier (paper section 3.1.2) on simulator frames with known ground truth: the
// vehicle drives along a course, each eye's left camera is rendered (sim/camera) and classified
// as SP1's colour stage does (ground models from the trapezoid, learning while moving straight),
// and each pixel's ground / not-ground decision is compared with the renderer's label: ground
// materials are ground; trunks, canopy, bushes, rocks, fences and the sky are not. Accuracy per
// course is printed and asserted (docs/color-model.md has the figures).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "drivers/camera/frame.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "perception/colour_model/colour_classifier.hpp"
#include "perception/colour_model/colour_model_config.hpp"
#include "sim/camera/camera_rig.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/course/course.hpp"
#include "sim/world/world_builder.hpp"

namespace traverse::perception {
namespace {

constexpr int kWidth = 128;  // the classifier's own 128 x 96: one block per pixel
constexpr int kHeight = 96;
constexpr double kStepM = 0.8;  // 5 Hz at 4 m/s: fewer renders for the same stretch
constexpr int kWarmUp = 3;      // frames before the models have settled are not scored
constexpr int kFrames = 20;     // 16 m of each course

bool is_ground(sim::PixelLabel label) {
  return static_cast<int>(label) < static_cast<int>(sim::PixelLabel::kTrunk);
}

// The colour stage's camera for the rig's eye: the left camera's pinhole and mount.
GroundCamera ground_camera(const sim::CameraRig& rig, std::size_t eye) {
  const sim::EyeMount& m = rig.config().eyes[eye];
  GroundCamera c;
  c.width = rig.width();
  c.height = rig.height();
  c.focal_px = rig.focal_px();
  c.cx = rig.cx();
  c.cy = rig.cy();
  c.x_m = m.x_m;
  c.y_m = m.y_m;
  c.z_m = m.z_m;
  c.pitch_rad = m.pitch_rad;
  c.yaw_rad = m.yaw_rad;
  return c;
}

struct Score {
  long pixels = 0;
  long correct = 0;
  long ground = 0;            // truth ground pixels
  long ground_correct = 0;    // ... classified ground
  long obstacle = 0;          // truth trunk, canopy, bush, rock or fence
  long obstacle_correct = 0;  // ... classified not ground
  long path = 0;              // truth lime or mulch path
  long path_correct = 0;      // ... classified ground
  double accuracy() const { return ratio(correct, pixels); }
  static double ratio(long a, long b) {
    return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
  }
};

// Drives `frames` steps of kStepM from the course start along its start heading (the first leg
// of each course is clear of objects) and scores every frame after kWarmUp.
Score run_course(const std::string& name, int frames) {
  sim::Course course;
  rcs::ConfigError error;
  EXPECT_TRUE(
      sim::load_course(TRAVERSE_SOURCE_DIR "/config/courses/" + name + ".toml", course, error))
      << error.to_string();
  auto world = std::make_unique<sim::World>();
  sim::build_world(course.world, *world);
  sim::CameraRigConfig rc = sim::default_camera_rig();
  rc.width = kWidth;
  rc.height = kHeight;
  const sim::CameraRig rig(rc);
  sim::StereoRenderer renderer;
  std::string why;
  EXPECT_TRUE(renderer.open(*world, rig, why)) << why;

  ColourModelConfig config;
  EXPECT_TRUE(
      load_colour_model_config(TRAVERSE_SOURCE_DIR "/config/color_model.toml", config, error))
      << error.to_string();
  config.saved_models.clear();
  // The start-up margin below the horizon is in full-image rows (50 of 480): the same share here.
  config.horizon_margin_px = config.horizon_margin_px * kHeight / config.camera.height;
  std::vector<std::unique_ptr<ColourClassifier>> classifiers;
  for (std::size_t eye = 0; eye < sim::kEyeCount; ++eye) {
    ColourModelConfig c = config;
    c.camera = ground_camera(rig, eye);
    classifiers.push_back(std::make_unique<ColourClassifier>(c));
    const ModelLoadReport loaded = load_configured_models(c, classifiers.back()->models());
    EXPECT_EQ(loaded.priors_loaded, 3);
  }

  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(kWidth) * kHeight * 3);
  drivers::camera::Image image{pixels.data(), kWidth, kHeight, kWidth * 3,
                               drivers::camera::PixelFormat::kBgr8};
  sim::CameraTruth truth;
  truth.depth.resize(static_cast<std::size_t>(kWidth) * kHeight);
  truth.label.resize(static_cast<std::size_t>(kWidth) * kHeight);
  auto batch = std::make_unique<msg::CostCellBatch>();
  Score score;
  const double c = std::cos(course.start_yaw_rad), s = std::sin(course.start_yaw_rad);
  for (int f = 0; f < frames; ++f) {
    sim::VehiclePose pose;
    pose.x = course.start_x + c * kStepM * f;
    pose.y = course.start_y + s * kStepM * f;
    pose.yaw = course.start_yaw_rad;
    pose.z = world->height(pose.x, pose.y);
    // Attitude from the terrain under the wheels, as the vehicle model has it.
    pose.pitch = std::atan2(world->height(pose.x + 0.4 * c, pose.y + 0.4 * s) -
                                world->height(pose.x - 0.4 * c, pose.y - 0.4 * s),
                            0.8);
    pose.roll = std::atan2(world->height(pose.x - 0.25 * s, pose.y + 0.25 * c) -
                               world->height(pose.x + 0.25 * s, pose.y - 0.25 * c),
                           0.5);
    msg::LocalPose local;
    local.stamp_ns = f * 200'000'000LL;
    local.x_m = pose.x;
    local.y_m = pose.y;
    local.yaw_rad = pose.yaw;
    local.speed_mps = kStepM * 5.0;
    local.pitch_rad = pose.pitch;
    local.roll_rad = pose.roll;
    local.valid = 1;
    for (std::size_t eye = 0; eye < sim::kEyeCount; ++eye) {
      renderer.render_camera(pose, 0.2 * f, eye, sim::kLeftCamera, image, &truth);
      ColourClassifier& cls = *classifiers[eye];
      const ColourFrameReport report =
          cls.process(BgrView{pixels.data(), kWidth, kHeight, kWidth * 3}, local, false,
                      local.stamp_ns, *batch);
      EXPECT_TRUE(report.ok);
      if (f < kWarmUp)
        continue;
      const float threshold = cls.config().background_threshold;
      for (int v = 0; v < kHeight; ++v) {
        for (int u = 0; u < kWidth; ++u) {
          const bool truth_ground = is_ground(truth.label_at(u, v, kWidth));
          const bool ground =
              cls.probabilities()[static_cast<std::size_t>(v * kReducedWidth + u)] >= threshold;
          ++score.pixels;
          score.correct += ground == truth_ground;
          if (truth_ground) {
            ++score.ground;
            score.ground_correct += ground;
            const sim::PixelLabel l = truth.label_at(u, v, kWidth);
            if (l == sim::PixelLabel::kLimePath || l == sim::PixelLabel::kMulchPath) {
              ++score.path;
              score.path_correct += ground;
            }
          } else if (truth.label_at(u, v, kWidth) != sim::PixelLabel::kSky) {
            ++score.obstacle;
            score.obstacle_correct += !ground;
          }
        }
      }
    }
  }
  std::printf(
      "colour accuracy %s: %.2f %% of %ld pixels (%d frames x 2 eyes, %dx%d); ground %.2f %% of "
      "%ld (path %.2f %% of %ld), objects %.2f %% of %ld, models %d + %d\n",
      name.c_str(), 100.0 * score.accuracy(), score.pixels, frames - kWarmUp, kWidth, kHeight,
      100.0 * Score::ratio(score.ground_correct, score.ground), score.ground,
      100.0 * Score::ratio(score.path_correct, score.path), score.path,
      100.0 * Score::ratio(score.obstacle_correct, score.obstacle), score.obstacle,
      classifiers[0]->models().ground_count, classifiers[1]->models().ground_count);
  return score;
}

// Measured (17 scored frames x 2 eyes): 94.0 %, ground 95.7 %, objects 79.2 % (dark bark and
// foliage share R-G bins with shaded grass). The bounds leave 4 to 7 points of margin.
TEST(ColourSimAccuracy, OpenField) {
  const Score s = run_course("open_field", kFrames);
  EXPECT_GT(s.accuracy(), 0.90);
  EXPECT_GT(Score::ratio(s.ground_correct, s.ground), 0.92);
  EXPECT_GT(Score::ratio(s.obstacle_correct, s.obstacle), 0.72);
}

// Measured: 75.9 %. The path and the bushes are right (path 96.3 %, objects 99.98 %), but the
// short grass between the bushes is traversable ground of a colour the vehicle never learns on the
// path and close to the bushes' green, so it comes out background (ground 52.8 %). That is the
// path-following behaviour the paper wants; the bound keeps it from getting worse.
TEST(ColourSimAccuracy, LimePath) {
  const Score s = run_course("lime_path", kFrames);
  EXPECT_GT(s.accuracy(), 0.72);
  EXPECT_GT(Score::ratio(s.path_correct, s.path), 0.92);
  EXPECT_GT(Score::ratio(s.obstacle_correct, s.obstacle), 0.97);
}

}  // namespace
}  // namespace traverse::perception
