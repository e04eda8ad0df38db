// The learnt files as one set (issue 29 item 2; DESIGN.md section 6; paper sections 4 and 5: the
// map memory, the route and the models kept from run to run). Each file is replaced atomically on
// its own (saved_file.hpp), but a run saves several at different times (the map and route at the
// goal by the background saver, the colour and terrain models at the end), so a crash between
// them left some files new and some old. Here a manifest, DIR/learned.set, written last, names
// the version (the saved-file header, which holds the payload's length and CRC) of every file of
// the committed set; before a run may overwrite them each file is hard-linked to NAME.prev. At the
// next start a file that is not the manifest's version is replaced by its .prev when that one is
// (the old set, whole again); a file the set did not have is set aside as NAME.uncommitted. So
// after any crash the controller starts from all old or all new, and says which.
// Start-up and shut-down code only: it reads, links, renames and syncs files.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace traverse::rcs {

constexpr const char* kSavedSetFile = "learned.set";
constexpr std::size_t kSavedSetMaxFiles = 8;
constexpr std::size_t kSavedSetMaxName = 63;  // a file name inside the folder, no '/'

// Start-up, before anything in `dir` is loaded: brings the files named in `names` back to the
// committed set (see above), then links each to NAME.prev. Without a manifest (a first run, or
// one from before sets) the files as they are become the committed set. Every file restored, set
// aside or not matching is one line in `warnings` naming it. False with `error` for a folder that
// cannot be used or a manifest that cannot be written (the run may go on: nothing was lost).
bool restore_saved_set(const std::string& dir, std::span<const std::string> names,
                       std::vector<std::string>& warnings, std::string& error);

// After a run's saves (all written, or failed and reported): the files as they are now become the
// committed set (the manifest, synced). False with `error` naming the manifest.
bool commit_saved_set(const std::string& dir, std::span<const std::string> names,
                      std::string& error);

// One file changed on purpose outside a run (a restarted vehicle adopting WM2's checkpoint as its
// map memory): the manifest's entry for `name` becomes the file as it is now, the rest stays.
// Nothing to do without a manifest. False with `error` naming the manifest.
bool accept_into_saved_set(const std::string& dir, const std::string& name, std::string& error);

}  // namespace traverse::rcs
