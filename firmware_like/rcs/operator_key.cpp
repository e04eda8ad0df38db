#include "firmware_like/rcs/operator_key.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace traverse::rcs {
namespace {

constexpr std::string_view kKeyFileKeys[] = {"key_id", "key"};
constexpr char kHexDigits[] = "0123456789abcdef";

int hex_value(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  return -1;  // upper case too: one spelling per key, so a file compares by eye
}

std::string errno_text(int e) {
  return std::strerror(e);
}

std::string folder_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos)
    return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

bool load_operator_key(const std::string& path, WireKey& out, ConfigError& error) {
  // The mode first: a key others could read is no longer secret, so it is refused even if right.
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    error = ConfigError{path, 0, 0, "", "cannot open key file (" + errno_text(errno) + ")"};
    return false;
  }
  if (S_ISREG(info.st_mode) && (info.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(info.st_mode & 07777));
    error = ConfigError{path, 0, 0, "",
                        std::string("key file has mode ") + mode +
                            ": group and others must have no access (chmod 600)"};
    return false;
  }
  std::string text;
  if (!read_small_file(path, kMaxOperatorKeyFileBytes, "a key file", text, error))
    return false;
  ConfigDocument document;
  if (!document.parse(text, path, error))
    return false;
  sodium_memzero(text.data(), text.size());
  const ConfigTable root = document.root();
  if (!root.check_keys(kKeyFileKeys, error))
    return false;
  std::int64_t id = 0;
  if (!root.required_integer<std::int64_t>("key_id", 1, kMaxOperatorKeyId, id, error))
    return false;
  std::string hex;
  if (!root.required_string("key", hex, error))
    return false;
  if (hex.size() != 2 * kWireKeyBytes) {
    error = root.error_at("key", "must be " + std::to_string(2 * kWireKeyBytes) +
                                     " lowercase hex digits (32 bytes), not " +
                                     std::to_string(hex.size()) + " characters");
    return false;
  }
  WireKey key;
  key.id = static_cast<std::uint32_t>(id);
  for (std::size_t i = 0; i < kWireKeyBytes; ++i) {
    const int hi = hex_value(hex[2 * i]), lo = hex_value(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      // Built by appending: GCC 12's -Wrestrict misfires on "literal" + std::string&& for armhf.
      std::string why = "character ";
      why += std::to_string(2 * i + (hi < 0 ? 1 : 2));
      why += " is not a lowercase hex digit";
      error = root.error_at("key", why);
      sodium_memzero(hex.data(), hex.size());
      return false;
    }
    key.bytes[i] = static_cast<std::byte>(hi * 16 + lo);
  }
  sodium_memzero(hex.data(), hex.size());
  out = key;
  return true;
}

std::string operator_key_text(const WireKey& key) {
  std::string text =
      "# Traverse operator key (docs/security.md). Keep it secret: anyone with it commands the "
      "vehicle.\n";
  text += "key_id = " + std::to_string(key.id) + "\n";
  text += "key = \"";
  for (std::byte b : key.bytes) {
    const auto v = static_cast<unsigned>(b);
    text += kHexDigits[v >> 4];
    text += kHexDigits[v & 0xFu];
  }
  text += "\"\n";
  return text;
}

bool write_operator_key(const std::string& path, std::uint32_t key_id, WireKey& written,
                        std::string& error) {
  if (key_id == 0) {
    error = path + ": key_id must be in 1..4294967295";
    return false;
  }
  if (sodium_init() < 0) {
    error = path + ": libsodium cannot start (no random source)";
    return false;
  }
  struct stat existing {};
  if (::lstat(path.c_str(), &existing) == 0) {
    error = path + ": exists; a key is never overwritten (remove it first to replace it)";
    return false;
  }
  WireKey key;
  key.id = key_id;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  std::string text = operator_key_text(key);

  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    error = temporary + ": cannot create (" + errno_text(errno) + ")";
    sodium_memzero(text.data(), text.size());
    return false;
  }
  const auto fail_with = [&](const std::string& why) {
    const int e = errno;
    ::close(fd);
    ::unlink(temporary.c_str());
    sodium_memzero(text.data(), text.size());
    error = why + " (" + errno_text(e) + ")";
    return false;
  };
  // The umask may only remove bits, but a mode set explicitly is what the reader checks.
  if (::fchmod(fd, 0600) != 0)
    return fail_with(temporary + ": cannot set mode 0600");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return fail_with(temporary + ": cannot write");
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0)
    return fail_with(temporary + ": cannot sync");
  if (::link(temporary.c_str(), path.c_str()) != 0)
    return fail_with(errno == EEXIST ? path + ": exists; a key is never overwritten"
                                     : path + ": cannot create");
  ::close(fd);
  ::unlink(temporary.c_str());
  sodium_memzero(text.data(), text.size());
  const std::string folder = folder_of(path);
  if (const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  written = key;
  return true;
}

}  // namespace traverse::rcs
