// The simulated camera rig's descriptor rows against config/sim_cameras.toml and docs/config.md:
// the shipped file loads and writes every parameter (an unknown key fails the load), and the docs
// block is exactly the table the rows render (defaults and shipped values). The vehicle's
// parameters have no file of their own (sim/vehicle/vehicle_params.cpp reads two of comms.toml's).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/camera/camera_rig.hpp"

#include "tests/support/shipped_params.hpp"

namespace traverse::sim {
namespace {

TEST(SimParams, CameraRigFileAndDocsMatchTheRows) {
  const std::string found = test::shipped_file_problems(camera_rig_params(), "sim_cameras");
  EXPECT_TRUE(found.empty()) << found;
}

// The docs' default column comes from CameraRigConfig{}: it must be the rig a left-out key gets.
TEST(SimParams, TheStructsDefaultsAreTheDefaultRig) {
  const std::vector<rcs::ParamDoc> from_struct =
      rcs::describe_params(camera_rig_params(), CameraRigConfig{});
  const std::vector<rcs::ParamDoc> from_rig =
      rcs::describe_params(camera_rig_params(), default_camera_rig());
  ASSERT_EQ(from_struct.size(), from_rig.size());
  for (std::size_t i = 0; i < from_rig.size(); ++i)
    EXPECT_EQ(from_struct[i].value, from_rig[i].value) << from_rig[i].key;
  EXPECT_EQ(from_rig[3 + 2 + 1 + 4].key, "left_eye.pitch_deg");
  EXPECT_EQ(from_rig[3 + 2 + 1 + 4].value, "12.0");
  EXPECT_EQ(from_rig[3 + 2 + 1 + 7 + 5].key, "right_eye.yaw_deg");
  EXPECT_EQ(from_rig[3 + 2 + 1 + 7 + 5].value, "35.0");
}

}  // namespace
}  // namespace traverse::sim
