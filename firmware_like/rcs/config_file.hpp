// The TOML config file reader every loader of ours shares (DESIGN.md section 4; docs/config.md):
// a parsed document, its tables with range-checked getters, and errors that name the file, the
// line, the column and the key. toml++ stays inside config_file.cpp. Start-up code only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace traverse::rcs {

// A config file is a small text file: anything larger is refused before it is read.
constexpr std::size_t kMaxConfigFileBytes = 4u << 20;
// Error messages quote at most this many characters of a key or value, then "...".
constexpr std::size_t kMaxQuotedLength = 64;

// Why start-up stopped: the place in the file and the key, so the operator can fix it at once.
struct ConfigError {
  std::string file;
  int line = 0;  // 0 when the file could not be read at all
  int column = 0;
  std::string key;  // empty for errors that are not about one key (syntax, missing file)
  std::string reason;
  // "file:line:column: key 'x': reason" (the key part only when there is a key).
  std::string to_string() const;
};

class ConfigTable;

// A parsed TOML file. toml++ stays inside channel_config.cpp (it is heavy to compile), so other
// config loaders read tables only through ConfigTable.
class ConfigDocument {
 public:
  ConfigDocument();
  ~ConfigDocument();
  ConfigDocument(ConfigDocument&&) noexcept;
  ConfigDocument& operator=(ConfigDocument&&) noexcept;

  // A missing or unreadable file is an error at line 0, and so is anything but a regular file
  // (opened without blocking, so a FIFO cannot hang start-up) or one over kMaxConfigFileBytes.
  bool load_file(const std::string& path, ConfigError& error);
  // Syntax errors carry toml++'s line and column.
  bool parse(std::string_view text, const std::string& source_name, ConfigError& error);

  // Valid after a successful load or parse, while this document lives.
  ConfigTable root() const;
  const std::string& source_name() const;

 private:
  struct Impl;  // owns the toml::table and the source name, at addresses that survive a move
  std::unique_ptr<Impl> impl_;
};

// One TOML table of a parsed document, with the checks every config loader needs. Each call
// returns false and fills `error` (with the line of the offending key or value) on a mistake.
// Optional getters leave `out` untouched when the key is absent, so it can hold the default.
class ConfigTable {
 public:
  ConfigTable() = default;

  // Where the table starts (for [[x]] tables: the header line).
  int line() const;
  int column() const;
  const std::string& file() const;

  bool has(std::string_view key) const;

  // Fails on the first key that is not in `allowed`, listing the allowed ones.
  bool check_keys(std::span<const std::string_view> allowed, ConfigError& error) const;

  bool required_string(std::string_view key, std::string& out, ConfigError& error) const;
  bool optional_string(std::string_view key, std::string& out, ConfigError& error) const;

  // Integers of any integral type up to 32 bits, or int64; range checked in the file's terms.
  template <class T>
  bool required_integer(std::string_view key, std::type_identity_t<T> min,
                        std::type_identity_t<T> max, T& out, ConfigError& error) const {
    return integer_as(key, true, min, max, out, error);
  }
  template <class T>
  bool optional_integer(std::string_view key, std::type_identity_t<T> min,
                        std::type_identity_t<T> max, T& out, ConfigError& error) const {
    return integer_as(key, false, min, max, out, error);
  }

  // Floating-point values; an integer in the file is accepted (speed = 1 means 1.0).
  bool required_number(std::string_view key, double min, double max, double& out,
                       ConfigError& error) const;
  bool optional_number(std::string_view key, double min, double max, double& out,
                       ConfigError& error) const;

  bool required_bool(std::string_view key, bool& out, ConfigError& error) const;
  bool optional_bool(std::string_view key, bool& out, ConfigError& error) const;

  // A string that must be one of `choices`; `index` is the position of the match.
  bool required_choice(std::string_view key, std::span<const std::string_view> choices,
                       std::size_t& index, ConfigError& error) const;
  bool optional_choice(std::string_view key, std::span<const std::string_view> choices,
                       std::size_t& index, ConfigError& error) const;

  // An array of tables ([[key]] sections); absent means none.
  bool table_array(std::string_view key, std::vector<ConfigTable>& out, ConfigError& error) const;
  // An array of strings (["a", "b"]); absent: empty when not required.
  bool string_array(std::string_view key, bool required, std::vector<std::string>& out,
                    ConfigError& error) const;
  // A sub-table ([key] section).
  bool required_table(std::string_view key, ConfigTable& out, ConfigError& error) const;

  // An error placed at `key`'s value (or at this table when the key is absent), for checks
  // the getters cannot make, such as cross-field rules.
  ConfigError error_at(std::string_view key, std::string reason) const;
  // Line of `key`'s value, or of this table when the key is absent.
  int line_of(std::string_view key) const;

 private:
  friend class ConfigDocument;
  ConfigTable(const void* table, const std::string* file) : table_(table), file_(file) {}

  bool integer(std::string_view key, bool required, std::int64_t min, std::int64_t max,
               std::int64_t& out, ConfigError& error) const;
  bool string(std::string_view key, bool required, std::string& out, ConfigError& error) const;
  bool number(std::string_view key, bool required, double min, double max, double& out,
              ConfigError& error) const;
  bool boolean(std::string_view key, bool required, bool& out, ConfigError& error) const;
  bool choice(std::string_view key, bool required, std::span<const std::string_view> choices,
              std::size_t& index, ConfigError& error) const;

  template <class T>
  bool integer_as(std::string_view key, bool required, T min, T max, T& out,
                  ConfigError& error) const {
    static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
    static_assert(sizeof(T) < sizeof(std::int64_t) || std::is_signed_v<T>,
                  "64-bit unsigned values do not fit TOML's int64 integers");
    std::int64_t value = 0;
    const bool present = has(key);
    if (!integer(key, required, static_cast<std::int64_t>(min), static_cast<std::int64_t>(max),
                 value, error)) {
      return false;
    }
    if (present)
      out = static_cast<T>(value);
    return true;
  }

  const void* table_ = nullptr;  // a toml::table owned by the ConfigDocument
  const std::string* file_ = nullptr;
};

// Reads a small text file whole, the way load_file does, for other start-up readers (the stereo
// calibration): opened without blocking, so a FIFO cannot hang start-up; anything but a regular
// file, or one over `max_bytes`, is refused before it is read. Errors are at line 0; `what` names
// the kind of file in the size error ("a config file" when empty).
bool read_small_file(const std::string& path, std::size_t max_bytes, std::string_view what,
                     std::string& text, ConfigError& error);

// The same checks without the read, for files a library opens itself (OpenCV's image decoders and
// FileStorage): a FIFO, a device, a directory or an oversized file is refused before it can hang
// or exhaust the reader.
bool check_regular_file(const std::string& path, std::size_t max_bytes, std::string_view what,
                        ConfigError& error);

// The text in double quotes, for error messages; past kMaxQuotedLength characters, that prefix,
// "..." and the full length.
std::string quoted(std::string_view s);

}  // namespace traverse::rcs
