// The operator key file (docs/security.md, "The key file"; DESIGN.md section 4: commands from the
// OCU carry an HMAC under a pre-shared key): a small TOML file holding a key id and 32 random
// bytes in hex, readable by its owner alone. The vehicle image reads it at start-up; the operator
// station's `traverse-ocu keygen` writes it with write_operator_key and reads it back with
// load_operator_key. Start-up code only (std::string, may allocate).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_file.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::rcs {

// A key file is a few lines; anything larger is refused before it is read.
constexpr std::size_t kMaxOperatorKeyFileBytes = 4096;
constexpr std::int64_t kMaxOperatorKeyId = 0xFFFFFFFFll;

// Reads `path` into `out`. Refused, with file:line in `error`: a file that group or others may
// read, write or run (mode & 077, checked before it is read, at line 0), a file that cannot be
// read or is not a regular file, TOML syntax, keys other than key_id and key, key_id missing or
// outside 1..2^32-1, key missing or not exactly 64 lowercase hex digits.
bool load_operator_key(const std::string& path, WireKey& out, ConfigError& error);

// The file's text for `key` (the comment line, key_id, key), as write_operator_key writes it.
std::string operator_key_text(const WireKey& key);

// Creates `path` with a new key of id `key_id` (32 bytes from libsodium's randombytes_buf), mode
// 0600 whatever the umask: written to a temporary file beside it, synced, then linked into place
// (link fails when `path` exists, so an existing key is never overwritten, and nobody ever sees
// a half-written file), and the folder synced. False with a one-line reason in `error`: key_id
// outside 1..2^32-1, the file exists, the folder cannot be written, libsodium cannot start.
bool write_operator_key(const std::string& path, std::uint32_t key_id, WireKey& written,
                        std::string& error);

}  // namespace traverse::rcs
