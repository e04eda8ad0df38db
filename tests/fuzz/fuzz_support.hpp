// What the loader fuzzers in tests/fuzz share (tests/fuzz/README.md): the check that aborts (so
// libFuzzer saves the input that broke a rule), a scratch file for loaders that only read paths,
// and the saved-file framing that lets mutations of a payload get past its checksums.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/crc32c.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::fuzz {

// A broken rule: print it and abort, so libFuzzer keeps the input as a crash file.
[[noreturn]] inline void broken(const char* rule, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: rule broken: %s\n", file, line, rule);
  std::abort();
}

#define TRAVERSE_FUZZ_REQUIRE(condition) \
  ((condition) ? (void)0 : ::traverse::fuzz::broken(#condition, __FILE__, __LINE__))

// A file in /dev/shm (memory, so fsync is cheap) or TMPDIR, unique to this process, that the
// loaders read. Removed at exit.
class ScratchFile {
 public:
  explicit ScratchFile(std::string_view stem) {
    const char* dir = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : std::getenv("TMPDIR");
    path_ = std::string(dir != nullptr ? dir : "/tmp") + "/traverse_" + std::string(stem) + "_" +
            std::to_string(::getpid()) + ".trvs";
  }
  ~ScratchFile() {
    ::unlink(path_.c_str());
    ::unlink((path_ + ".tmp").c_str());
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& path() const { return path_; }

  // Replaces the file's content; a failure to write the scratch file is the machine's, not the
  // loader's, so it aborts too.
  void write(std::span<const std::uint8_t> bytes) const { write_to(path_, bytes); }

  static void write_to(const std::string& path, std::span<const std::uint8_t> bytes) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    TRAVERSE_FUZZ_REQUIRE(fd >= 0);
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      TRAVERSE_FUZZ_REQUIRE(n > 0);
      done += static_cast<std::size_t>(n);
    }
    ::close(fd);
  }

 private:
  std::string path_;
};

// A refused saved file names the file and says why ("PATH: reason").
inline void require_named_refusal(const rcs::SavedResult& r, std::string_view path) {
  TRAVERSE_FUZZ_REQUIRE(!r.ok());
  const std::string_view message(r.what());
  TRAVERSE_FUZZ_REQUIRE(message.size() > path.size() + 2);
  TRAVERSE_FUZZ_REQUIRE(message.substr(0, path.size()) == path);
  TRAVERSE_FUZZ_REQUIRE(message.substr(path.size(), 2) == ": ");
}

// The input as a saved file whose header is taken from its first 24 bytes (kind and versions as
// the fuzzer made them) but whose payload length and both checksums are made to match the rest:
// so mutations of the payload reach the typed reader instead of stopping at the payload CRC.
// Inputs shorter than a header get a header of `kind`, version `payload_version`.
inline std::string framed(std::span<const std::uint8_t> data, rcs::SavedKind kind,
                          std::uint16_t payload_version) {
  auto kind_field = static_cast<std::uint16_t>(kind);
  std::uint16_t version_field = payload_version;
  std::span<const std::uint8_t> payload = data;
  if (data.size() >= rcs::kSavedHeaderSize) {
    kind_field = static_cast<std::uint16_t>(data[rcs::kSavedOffsetKind] |
                                            data[rcs::kSavedOffsetKind + 1] << 8);
    version_field = static_cast<std::uint16_t>(data[rcs::kSavedOffsetPayloadVersion] |
                                               data[rcs::kSavedOffsetPayloadVersion + 1] << 8);
    payload = data.subspan(rcs::kSavedHeaderSize);
  }
  const auto bytes = std::as_bytes(payload);
  const auto header = rcs::make_header(static_cast<rcs::SavedKind>(kind_field), version_field,
                                       static_cast<std::uint32_t>(payload.size()),
                                       rcs::crc32c_update(rcs::kCrc32cEmpty, bytes));
  std::string file(reinterpret_cast<const char*>(header.data()), header.size());
  file.append(reinterpret_cast<const char*>(payload.data()), payload.size());
  return file;
}

inline std::span<const std::uint8_t> as_span(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace traverse::fuzz
