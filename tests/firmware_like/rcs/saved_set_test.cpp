// The learnt files as one set (issue 29 item 2): after a crash between a run's saves every file
// is back at the committed set's version (restored from NAME.prev), a file the set did not have
// is set aside, each said in a warning naming it; a clean commit changes nothing at the next
// start; a first start makes the files as they are the set; a file adopted on purpose (WM2's
// checkpoint after a restart) joins the set; a file of another version (an older or a newer
// build's) is set aside under its versions, never loaded and never overwritten.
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

TEST_F(SavedSet, FilesOfAnotherVersionAreSetAsideNamedAndNeverOverwritten) {
  // This build reads routes of payload 1 and maps of payload 1 (as kNames' kinds below).
  const std::vector<SavedFileVersion> files = {{"wm2_memory.trvs", SavedKind::kRoute, 1},
                                               {"route.trvs", SavedKind::kRoute, 1},
                                               {"color_models_left.trvs", SavedKind::kRoute, 1}};
  // An older build's route (payload 0), a newer build's map file (header format 2), and a
  // colour-model file of this version: only the first two are set aside.
  const std::string old_route = "route of payload 0";
  ASSERT_TRUE(save_file((dir.path() / "route.trvs").string(), SavedKind::kRoute, 0,
                        std::as_bytes(std::span(old_route)))
                  .ok());
  std::string newer = test::read_text((dir.path() / "wm2_memory.trvs").string());
  newer[kSavedOffsetFormatVersion] = 2;
  dir.write("wm2_memory.trvs", newer);
  save(dir, "color_models_left.trvs", "colours 1");
  ASSERT_TRUE(commit_saved_set(d, kNames, error)) << error;
  ASSERT_TRUE(restore_saved_set(d, kNames, warnings, error)) << error;
  ASSERT_TRUE(warnings.empty()) << joined(warnings);

  set_aside_other_versions(d, files, warnings);
  const std::string said = joined(warnings);
  ASSERT_EQ(warnings.size(), 2u) << said;
  EXPECT_NE(said.find(d +
                      "/wm2_memory.trvs: route of another version (header format 2; this "
                      "build reads format 1, payload 1): set aside as " +
                      d + "/wm2_memory.trvs.format2-payload0, not loaded and never overwritten"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find(d +
                      "/route.trvs: route of another version (payload version 0; this build "
                      "reads format 1, payload 1): set aside as " +
                      d + "/route.trvs.format1-payload0"),
            std::string::npos)
      << said;
  EXPECT_FALSE(fs::exists(dir.path() / "route.trvs"));
  EXPECT_FALSE(fs::exists(dir.path() / "route.trvs.prev"));
  EXPECT_EQ(payload_of(dir, "route.trvs.format1-payload0"), old_route);
  EXPECT_EQ(test::read_text((dir.path() / "wm2_memory.trvs.format2-payload0").string()), newer);
  EXPECT_EQ(payload_of(dir, "color_models_left.trvs"), "colours 1");

  // This run saves a new route; it dies before its commit. The set no longer names the old
  // route, so the new one is set aside as uncommitted, and the old one stays where it was put.
  save(dir, "route.trvs", "route of payload 1");
  warnings.clear();
  ASSERT_TRUE(restore_saved_set(d, kNames, warnings, error)) << error;
  set_aside_other_versions(d, files, warnings);
  EXPECT_EQ(payload_of(dir, "route.trvs.uncommitted"), "route of payload 1") << joined(warnings);
  EXPECT_EQ(payload_of(dir, "route.trvs.format1-payload0"), old_route);
  // A damaged file is not another version: left to its loader, which refuses and reports it.
  dir.write("color_models_left.trvs", "TRVS damaged header, not a version");
  warnings.clear();
  set_aside_other_versions(d, files, warnings);
  EXPECT_TRUE(warnings.empty()) << joined(warnings);
  EXPECT_TRUE(fs::exists(dir.path() / "color_models_left.trvs"));
}

}  // namespace
}  // namespace traverse::rcs
