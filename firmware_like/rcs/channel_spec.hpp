// One channel as the placement file describes it (DESIGN.md section 4; the role of NML's buffer
// lines, paper section 2.1): which message type it carries, how it is read, where it lives.
// Filled at start-up by the config loader; the channel store creates the channels from it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace traverse::rcs {

enum class ChannelMode : std::uint8_t {
  kLatest,  // a reader always sees the newest message
  kQueued,  // a ring of slots; a reader sees every message unless it falls more than a ring behind
};

enum class ChannelStorage : std::uint8_t {
  kLocal,  // static in-process memory
  kShm,    // a POSIX shared-memory segment that other processes attach to by name
  kUdp,    // local storage, carried to another board by a UDP bridge
};

struct ChannelSpec {
  std::string name;
  std::string type_name;
  std::uint16_t type_id = 0;
  std::uint32_t message_size = 0;
  ChannelMode mode = ChannelMode::kLatest;
  std::uint32_t slots = 1;  // queue length as configured
  ChannelStorage storage = ChannelStorage::kLocal;
  std::string endpoint;  // shm segment name ("/traverse.x") or UDP "host:port"; empty for local
  int line = 0;          // where it was declared, for messages at start-up
};

struct ChannelPlacement {
  std::string source_file;
  std::vector<ChannelSpec> channels;
};

}  // namespace traverse::rcs
