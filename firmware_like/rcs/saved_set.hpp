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

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "firmware_like/rcs/saved_file.hpp"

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
// The same for several files, in one manifest update.
bool accept_into_saved_set(const std::string& dir, std::span<const std::string> names,
                           std::string& error);

// What this build writes under a learnt file's name: the kind and payload layout it reads back.
struct SavedFileVersion {
  std::string name;
  SavedKind kind;
  std::uint16_t payload_version;
};

// Start-up, after restore_saved_set: a file of `files` written by another version of Traverse (an
// older build's, or a newer one's after a downgrade: another header format or payload layout)
// cannot be read here, and this run's save would replace it. It is renamed NAME.formatF-payloadP
// (its versions), taken out of the committed set, and named in one line of `warnings`: set aside,
// never loaded, never overwritten. A file of an older version is where a migration would read
// from; none exists yet (every format is at version 1). Damaged files and files of another kind
// are left to their loaders, which refuse and report them.
void set_aside_other_versions(const std::string& dir, std::span<const SavedFileVersion> files,
                              std::vector<std::string>& warnings);

}  // namespace traverse::rcs
