// `traverse-ocu keygen` (contract section 2, docs/security.md "The key file"): a new operator key
// file by the vehicle's own writer and reader (firmware_like/rcs/operator_key.hpp), so the station
// can never write a file the vehicle would not read. Start-up code.
#pragma once

#include <cstdint>
#include <string>

#include "firmware_like/rcs/wire.hpp"

namespace traverse::ocu {

// Writes a new key with id `key_id` to `path` (mode 0600) and reads it back. An existing file is
// kept unless `replace`; a replacement is written beside it and renamed over it, so a reader
// never sees half a key.
bool keygen(const std::string& path, std::uint32_t key_id, bool replace, rcs::WireKey& out,
            std::string& error);

}  // namespace traverse::ocu
