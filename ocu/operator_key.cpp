#include "ocu/operator_key.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "firmware_like/rcs/config_file.hpp"

namespace traverse::ocu {
namespace {

bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  return -1;
}

}  // namespace

std::string key_file_text(const OperatorKey& key) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (const std::uint8_t b : key.key) {
    hex += kHex[b >> 4];
    hex += kHex[b & 15];
  }
  return "# Traverse operator key (docs/security.md). Keep it secret: anyone with it commands the "
         "vehicle.\nkey_id = " +
         std::to_string(key.key_id) + "\nkey = \"" + hex + "\"\n";
}

bool write_new_key_file(const std::string& path, std::uint32_t key_id, bool replace,
                        OperatorKey& out, std::string& error) {
  if (key_id == 0) {
    error = "--key-id must be 1..4294967295";
    return false;
  }
  if (sodium_init() < 0) {
    error = "libsodium failed to initialise";
    return false;
  }
  out.key_id = key_id;
  randombytes_buf(out.key.data(), out.key.size());
  const std::string text = key_file_text(out);
  // O_EXCL: never over a key someone relies on; a replacement goes through a temporary file.
  const std::string target = replace ? path + ".new" : path;
  const int fd = ::open(target.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    error = target + ": " + std::strerror(errno) +
            (errno == EEXIST && !replace ? " (keygen never overwrites a key; --force replaces it)"
                                         : "");
    return false;
  }
  // The umask could only have narrowed 0600; make it exact anyway.
  const bool ok = ::fchmod(fd, 0600) == 0 && write_all(fd, text) && ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(target.c_str());
    error = target + ": " + std::strerror(saved);
    return false;
  }
  if (replace && ::rename(target.c_str(), path.c_str()) != 0) {
    error = path + ": " + std::strerror(errno);
    ::unlink(target.c_str());
    return false;
  }
  return true;
}

bool read_key_file(const std::string& path, OperatorKey& out, std::string& error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = path + ":0: " + std::strerror(errno);
    return false;
  }
  if ((st.st_mode & 077) != 0) {
    error = path + ":0: readable or writable by group or others (chmod 600 it)";
    return false;
  }
  rcs::ConfigDocument doc;
  rcs::ConfigError e;
  if (!doc.load_file(path, e)) {
    error = e.to_string();
    return false;
  }
  const rcs::ConfigTable root = doc.root();
  constexpr std::string_view kKeys[] = {"key_id", "key"};
  std::string hex;
  std::int64_t id = 0;
  if (!root.check_keys(kKeys, e) ||
      !root.required_integer<std::int64_t>("key_id", 1, 4294967295LL, id, e) ||
      !root.required_string("key", hex, e)) {
    error = e.to_string();
    return false;
  }
  if (hex.size() != 2 * kOperatorKeyBytes) {
    error = root.error_at("key", "must be 64 lowercase hex digits").to_string();
    return false;
  }
  for (std::size_t i = 0; i < kOperatorKeyBytes; ++i) {
    const int hi = hex_digit(hex[2 * i]);
    const int lo = hex_digit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      error = root.error_at("key", "must be 64 lowercase hex digits").to_string();
      return false;
    }
    out.key[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  out.key_id = static_cast<std::uint32_t>(id);
  return true;
}

}  // namespace traverse::ocu
