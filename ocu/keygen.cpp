#include "ocu/keygen.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "firmware_like/rcs/operator_key.hpp"

namespace traverse::ocu {

bool keygen(const std::string& path, std::uint32_t key_id, bool replace, rcs::WireKey& out,
            std::string& error) {
  if (!replace && ::access(path.c_str(), F_OK) == 0) {
    error = path + ": exists (keygen never overwrites a key; --force replaces it)";
    return false;
  }
  const std::string target = replace ? path + ".new" : path;
  if (replace)
    ::unlink(target.c_str());  // a replacement left half-made by an earlier keygen
  if (!rcs::write_operator_key(target, key_id, out, error))
    return false;
  if (replace && std::rename(target.c_str(), path.c_str()) != 0) {
    error = path + ": " + std::strerror(errno);
    ::unlink(target.c_str());
    return false;
  }
  rcs::WireKey back;
  rcs::ConfigError read_error;
  if (!rcs::load_operator_key(path, back, read_error) || back.id != out.id ||
      back.bytes != out.bytes) {
    error = path + ": does not read back: " + read_error.to_string();
    return false;
  }
  return true;
}

}  // namespace traverse::ocu
