// The learnt files as one set (issue 29 item 2): after a crash between a run's saves every file
// is back at the committed set's version (restored from NAME.prev), a file the set did not have
// is set aside, each said in a warning naming it; a clean commit changes nothing at the next
// start; a first start makes the files as they are the set; a file adopted on purpose (WM2's
// checkpoint after a restart) joins the set.
#include "firmware_like/rcs/saved_set.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "firmware_like/rcs/saved_file.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::rcs {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kNames = {"wm2_memory.trvs", "route.trvs", "color_models_left.trvs"};

void save(const test::TempDir& dir, const std::string& name, const std::string& text) {
  const SavedResult r =
      save_file((dir.path() / name).string(), SavedKind::kRoute, 1, std::as_bytes(std::span(text)));
  ASSERT_TRUE(r.ok()) << r.what();
}

std::string payload_of(const test::TempDir& dir, const std::string& name) {
  const std::string text = test::read_text((dir.path() / name).string());
  return text.size() > kSavedHeaderSize ? text.substr(kSavedHeaderSize) : "";
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines)
    out += l + "\n";
  return out;
}

// A folder with a first map saved and a first start made (the files as they are: the set).
class SavedSet : public ::testing::Test {
 protected:
  void SetUp() override {
    save(dir, "wm2_memory.trvs", "map 1");
    ASSERT_TRUE(restore_saved_set(d, kNames, warnings, error)) << error;
    EXPECT_TRUE(warnings.empty()) << joined(warnings);
    EXPECT_TRUE(fs::exists(dir.path() / kSavedSetFile));
  }
  test::TempDir dir;
  const std::string d = dir.path().string();
  std::vector<std::string> warnings;
  std::string error;
};

TEST_F(SavedSet, ACrashBetweenTheSavesLeavesTheOldSetWhole) {
  // Run 2 saves the map, a first route and colour model, then dies before its commit.
  save(dir, "wm2_memory.trvs", "map 2");
  save(dir, "route.trvs", "route 2");
  save(dir, "color_models_left.trvs", "colours 2");
  ASSERT_TRUE(restore_saved_set(d, kNames, warnings, error)) << error;
  EXPECT_EQ(payload_of(dir, "wm2_memory.trvs"), "map 1");
  EXPECT_FALSE(fs::exists(dir.path() / "route.trvs"));
  EXPECT_FALSE(fs::exists(dir.path() / "color_models_left.trvs"));
  EXPECT_EQ(test::read_text((dir.path() / "color_models_left.trvs.uncommitted").string())
                .substr(kSavedHeaderSize),
            "colours 2");
  const std::string said = joined(warnings);
  EXPECT_NE(said.find(d + "/wm2_memory.trvs: restored the last committed set's version from " + d +
                      "/wm2_memory.trvs.prev"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find(d + "/color_models_left.trvs: not in the last committed set"),
            std::string::npos)
      << said;
  EXPECT_EQ(warnings.size(), 3u) << said;
}

TEST_F(SavedSet, ACommittedRunIsTheNewSetAndTheNextStartChangesNothing) {
  save(dir, "wm2_memory.trvs", "map 2");
  save(dir, "route.trvs", "route 2");
  ASSERT_TRUE(commit_saved_set(d, kNames, error)) << error;
  ASSERT_TRUE(restore_saved_set(d, kNames, warnings, error)) << error;
  EXPECT_TRUE(warnings.empty()) << joined(warnings);
  EXPECT_EQ(payload_of(dir, "wm2_memory.trvs"), "map 2");
  EXPECT_EQ(payload_of(dir, "route.trvs"), "route 2");
  // The previous versions are kept for the coming run's saves.
  EXPECT_EQ(payload_of(dir, "wm2_memory.trvs.prev"), "map 2");
}

TEST_F(SavedSet, AFileAdoptedOnPurposeJoinsTheSetAndADamagedManifestIsSaid) {
  save(dir, "wm2_memory.trvs", "checkpointed map");
  ASSERT_TRUE(accept_into_saved_set(d, "wm2_memory.trvs", error)) << error;
  ASSERT_TRUE(restore_saved_set(d, kNames, warnings, error)) << error;
  EXPECT_TRUE(warnings.empty()) << joined(warnings);
  EXPECT_EQ(payload_of(dir, "wm2_memory.trvs"), "checkpointed map");
  // A damaged manifest: said, and the files as they are become the set.
  dir.write(kSavedSetFile, "not a manifest");
  ASSERT_TRUE(restore_saved_set(d, kNames, warnings, error)) << error;
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find(kSavedSetFile), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("the files as they are become the set"), std::string::npos);
  EXPECT_EQ(payload_of(dir, "wm2_memory.trvs"), "checkpointed map");
  // Names that are no file names are refused.
  const std::vector<std::string> bad = {"../escape"};
  EXPECT_FALSE(commit_saved_set(d, bad, error));
  EXPECT_NE(error.find("../escape"), std::string::npos) << error;
}

}  // namespace
}  // namespace traverse::rcs
