// The operator key file (contract section 2, docs/security.md): the pre-shared key every
// operator command's MAC is made with. `traverse-ocu keygen` writes it (32 random bytes from
// libsodium, mode 0600, never over an existing file unless asked); the station reads it only to
// check a viewer when viewing needs the key. Start-up code.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace traverse::ocu {

inline constexpr std::size_t kOperatorKeyBytes = 32;

struct OperatorKey {
  std::uint32_t key_id = 0;
  std::array<std::uint8_t, kOperatorKeyBytes> key{};
};

// The file's text for `key` (the format of contract section 2).
std::string key_file_text(const OperatorKey& key);

// A new random key with id `key_id` (1..2^32-1) written to `path` with mode 0600. Refuses an
// existing file unless `replace`; a replaced file is written beside it and renamed over it, so a
// reader never sees half a key.
bool write_new_key_file(const std::string& path, std::uint32_t key_id, bool replace,
                        OperatorKey& out, std::string& error);

// Reads a key file, refusing (with file:line) one that group or others may read or write, a
// missing or malformed key, or a key_id outside 1..2^32-1.
bool read_key_file(const std::string& path, OperatorKey& out, std::string& error);

}  // namespace traverse::ocu
