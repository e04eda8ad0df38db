// See saved_set.hpp.
#include "firmware_like/rcs/saved_set.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "firmware_like/rcs/crc32c.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::rcs {
namespace {

constexpr std::uint16_t kSetPayloadVersion = 1;
// Per file: its name (NUL padded), whether the set has it, and its saved-file header.
constexpr std::size_t kEntryName = kSavedSetMaxName + 1;
constexpr std::size_t kEntryBytes = kEntryName + 4 + kSavedHeaderSize;
constexpr std::size_t kSetPayloadMax = 4 + kSavedSetMaxFiles * kEntryBytes;

using Header = std::array<std::byte, kSavedHeaderSize>;

struct Version {
  bool present = false;
  Header header{};
};

bool operator==(const Version& a, const Version& b) {
  return a.present == b.present && (!a.present || a.header == b.header);
}

// A file's version: absent, or its header (a file shorter than one reads as zeros past its end,
// matching no saved file). Opened non-blocking and checked to be a regular file first.
Version version_of(const std::string& path) {
  Version v;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    return v;
  struct stat st {};
  v.present = true;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    std::size_t got = 0;
    while (got < kSavedHeaderSize) {
      const ssize_t n = ::read(fd, v.header.data() + got, kSavedHeaderSize - got);
      if (n <= 0 && !(n < 0 && errno == EINTR))
        break;
      got += n > 0 ? static_cast<std::size_t>(n) : 0;
    }
  }
  ::close(fd);
  return v;
}

bool valid_names(std::span<const std::string> names, std::string& error) {
  if (names.size() > kSavedSetMaxFiles) {
    error = "saved set: more than " + std::to_string(kSavedSetMaxFiles) + " files";
    return false;
  }
  for (const std::string& name : names) {
    if (name.empty() || name.size() > kSavedSetMaxName || name.find('/') != std::string::npos) {
      error = "saved set: \"" + name + "\" is not a file name of 1 to 63 characters";
      return false;
    }
  }
  return true;
}

void sync_folder(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// NAME.prev: the version the coming run may replace, kept under a second name.
void link_previous(const std::string& path, std::vector<std::string>& warnings) {
  const std::string prev = path + ".prev";
  if (::unlink(prev.c_str()) != 0 && errno != ENOENT)
    warnings.push_back(prev + ": cannot remove: " + std::strerror(errno));
  if (::link(path.c_str(), prev.c_str()) != 0 && errno != ENOENT)
    warnings.push_back(path + ": cannot keep the previous version as " + prev + ": " +
                       std::strerror(errno) + " (a crash between the next saves may mix sets)");
}

// The manifest's payload, or false (missing, damaged, or entries that do not fit its size).
bool load_manifest(const std::string& manifest, std::array<std::byte, kSetPayloadMax>& payload,
                   std::uint32_t& count, SavedResult& loaded) {
  loaded = load_file(manifest, SavedKind::kSavedSet, kSetPayloadVersion, payload);
  count = loaded.ok() && loaded.payload_length >= 4 ? load_le32(payload.data()) : 0;
  return loaded.ok() && count <= kSavedSetMaxFiles &&
         loaded.payload_length == 4 + count * kEntryBytes;
}

std::string entry_name(const std::byte* entry) {
  const char* raw = reinterpret_cast<const char*>(entry);
  return std::string(raw, strnlen(raw, kEntryName));
}

// A readable header's versions when they are not this build's (kind as expected), else false.
bool other_version(const Version& v, const SavedFileVersion& expected, unsigned& format,
                   unsigned& payload) {
  if (!v.present || !std::equal(kSavedMagic.begin(), kSavedMagic.end(), v.header.begin(),
                                [](char m, std::byte b) { return static_cast<std::byte>(m) == b; }))
    return false;
  format = load_le16(&v.header[kSavedOffsetFormatVersion]);
  payload = 0;
  // Another header format may lay the rest out otherwise: nothing past the version is trusted.
  // Versions count up from 1, so one past kMaxPlausibleFormat is damage, not a version.
  constexpr unsigned kMaxPlausibleFormat = 255;
  if (format != kSavedFormatVersion)
    return format != 0 && format <= kMaxPlausibleFormat;
  const bool intact = load_le32(&v.header[kSavedOffsetHeaderCrc]) ==
                      crc32c_update(kCrc32cEmpty, v.header.data(), kSavedOffsetHeaderCrc);
  if (!intact || load_le16(&v.header[kSavedOffsetKind]) != static_cast<unsigned>(expected.kind))
    return false;
  payload = load_le16(&v.header[kSavedOffsetPayloadVersion]);
  return payload != expected.payload_version;
}

}  // namespace

void set_aside_other_versions(const std::string& dir, std::span<const SavedFileVersion> files,
                              std::vector<std::string>& warnings) {
  std::vector<std::string> set_aside;
  for (const SavedFileVersion& file : files) {
    const std::string path = dir + "/" + file.name;
    const Version v = version_of(path);
    unsigned format = 0;
    unsigned payload = 0;
    if (!other_version(v, file, format, payload))
      continue;
    const std::string versions = format == kSavedFormatVersion
                                     ? "payload version " + std::to_string(payload)
                                     : "header format " + std::to_string(format);
    const std::string aside =
        path + ".format" + std::to_string(format) + "-payload" + std::to_string(payload);
    const std::string reads = "this build reads format " + std::to_string(kSavedFormatVersion) +
                              ", payload " + std::to_string(file.payload_version);
    // The same file set aside before (a run stopped before it saved a new one): keep one copy.
    const bool already = version_of(aside) == v;
    if (already ? ::unlink(path.c_str()) != 0 : ::rename(path.c_str(), aside.c_str()) != 0) {
      warnings.push_back(path + ": " + to_string(file.kind) + " of another version (" + versions +
                         "; " + reads + ") cannot be set aside: " + std::strerror(errno) +
                         " (not loaded; this run's save may replace it)");
      continue;
    }
    set_aside.push_back(file.name);
    ::unlink((path + ".prev").c_str());
    warnings.push_back(path + ": " + to_string(file.kind) + " of another version (" + versions +
                       "; " + reads + "): set aside as " + aside +
                       ", not loaded and never overwritten");
  }
  if (set_aside.empty())
    return;
  sync_folder(dir);
  // One manifest update for every file set aside (each update is a load and a synced save).
  std::string error;
  if (!accept_into_saved_set(dir, set_aside, error))
    warnings.push_back(error + " (the set still names the files set aside)");
}

bool accept_into_saved_set(const std::string& dir, const std::string& name, std::string& error) {
  return accept_into_saved_set(dir, std::span(&name, 1), error);
}

bool accept_into_saved_set(const std::string& dir, std::span<const std::string> names,
                           std::string& error) {
  const std::string manifest = dir + "/" + kSavedSetFile;
  std::array<std::byte, kSetPayloadMax> payload{};
  std::uint32_t count = 0;
  SavedResult loaded;
  if (!load_manifest(manifest, payload, count, loaded))
    return true;  // no set yet: the next start makes one of the files as they are
  for (std::uint32_t i = 0; i < count; ++i) {
    std::byte* entry = payload.data() + 4 + i * kEntryBytes;
    const std::string name = entry_name(entry);
    if (std::find(names.begin(), names.end(), name) == names.end())
      continue;
    const Version v = version_of(dir + "/" + name);
    entry[kEntryName] = v.present ? std::byte{1} : std::byte{0};
    std::memcpy(entry + kEntryName + 4, v.header.data(), kSavedHeaderSize);
  }
  const SavedResult saved = save_file(manifest, SavedKind::kSavedSet, kSetPayloadVersion,
                                      std::span(payload).first(4 + count * kEntryBytes));
  if (!saved.ok()) {
    error = saved.what();
    return false;
  }
  return true;
}

bool commit_saved_set(const std::string& dir, std::span<const std::string> names,
                      std::string& error) {
  if (!valid_names(names, error))
    return false;
  std::array<std::byte, kSetPayloadMax> payload{};
  store_le32(payload.data(), static_cast<std::uint32_t>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::byte* entry = payload.data() + 4 + i * kEntryBytes;
    std::memcpy(entry, names[i].data(), names[i].size());
    const Version v = version_of(dir + "/" + names[i]);
    entry[kEntryName] = v.present ? std::byte{1} : std::byte{0};
    std::memcpy(entry + kEntryName + 4, v.header.data(), kSavedHeaderSize);
  }
  const std::string path = dir + "/" + kSavedSetFile;
  const SavedResult saved = save_file(path, SavedKind::kSavedSet, kSetPayloadVersion,
                                      std::span(payload).first(4 + names.size() * kEntryBytes));
  if (!saved.ok()) {
    error = saved.what();
    return false;
  }
  return true;
}

bool restore_saved_set(const std::string& dir, std::span<const std::string> names,
                       std::vector<std::string>& warnings, std::string& error) {
  if (!valid_names(names, error))
    return false;
  const std::string manifest = dir + "/" + kSavedSetFile;
  std::array<std::byte, kSetPayloadMax> payload{};
  const SavedResult loaded = load_file(manifest, SavedKind::kSavedSet, kSetPayloadVersion, payload);
  std::uint32_t count = loaded.ok() && loaded.payload_length >= 4 ? load_le32(payload.data()) : 0;
  const bool usable =
      loaded.ok() && count <= kSavedSetMaxFiles && loaded.payload_length == 4 + count * kEntryBytes;
  if (!usable) {
    if (loaded.error != SavedError::kMissing)
      warnings.push_back(
          std::string(loaded.ok() ? manifest + ": entries do not fit its size" : loaded.what()) +
          " (the files as they are become the set)");
    if (!commit_saved_set(dir, names, error))
      return false;
    count = 0;
  }
  bool renamed = false;
  for (std::uint32_t i = 0; usable && i < count; ++i) {
    const std::byte* entry = payload.data() + 4 + i * kEntryBytes;
    const std::string name = entry_name(entry);
    if (std::find(names.begin(), names.end(), name) == names.end())
      continue;  // a file this configuration does not save
    Version committed;
    committed.present = entry[kEntryName] == std::byte{1};
    std::memcpy(committed.header.data(), entry + kEntryName + 4, kSavedHeaderSize);
    const std::string path = dir + "/" + name;
    const Version now = version_of(path);
    if (now == committed)
      continue;
    if (!committed.present) {
      const std::string aside = path + ".uncommitted";
      if (::rename(path.c_str(), aside.c_str()) == 0) {
        warnings.push_back(path +
                           ": not in the last committed set (a run stopped between its "
                           "saves): set aside as " +
                           aside);
        renamed = true;
      } else {
        warnings.push_back(path + ": not in the last committed set, and cannot be set aside: " +
                           std::strerror(errno) + " (used as it is)");
      }
      continue;
    }
    const std::string prev = path + ".prev";
    if (version_of(prev) == committed && ::rename(prev.c_str(), path.c_str()) == 0) {
      warnings.push_back(path + ": restored the last committed set's version from " + prev +
                         " (a run stopped between its saves)");
      renamed = true;
    } else {
      warnings.push_back(path + ": neither it nor " + prev +
                         " is the last committed set's version (used as it is)");
    }
  }
  if (renamed)
    sync_folder(dir);
  for (const std::string& name : names)
    link_previous(dir + "/" + name, warnings);
  return true;
}

}  // namespace traverse::rcs
