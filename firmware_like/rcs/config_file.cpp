#include "firmware_like/rcs/config_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include <toml++/toml.h>

namespace traverse::rcs {
namespace {

const toml::table& empty_table() {
  static const toml::table kEmpty;
  return kEmpty;
}

const std::string& empty_string() {
  static const std::string kEmpty;
  return kEmpty;
}

int to_int(toml::source_index i) {
  return static_cast<int>(i);
}

const char* type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "floating-point number";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string join(std::span<const std::string_view> items, bool quote) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0)
      out += ", ";
    out += quote ? quoted(items[i]) : std::string(items[i]);
  }
  return out;
}

std::string format_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

}  // namespace

namespace {

// At most kMaxQuotedLength characters of `s`; a longer text ends in "..." and, after the closing
// quote, its length, so a 1 MB key does not become a 1 MB message.
std::string bounded_quote(std::string_view s, char quote) {
  std::string q(1, quote);
  q += s.substr(0, kMaxQuotedLength);
  if (s.size() > kMaxQuotedLength) {
    q += "...";
    q += quote;
    q += " (" + std::to_string(s.size()) + " characters)";
    return q;
  }
  q += quote;
  return q;
}

}  // namespace

std::string quoted(std::string_view s) {
  return bounded_quote(s, '"');
}

std::string ConfigError::to_string() const {
  std::string out = file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  if (!key.empty())
    out += "key " + bounded_quote(key, '\'') + ": ";
  out += reason;
  return out;
}

// ---- ConfigDocument ----

struct ConfigDocument::Impl {
  toml::table table;
  std::string source_name;
};

ConfigDocument::ConfigDocument() = default;
ConfigDocument::~ConfigDocument() = default;
ConfigDocument::ConfigDocument(ConfigDocument&&) noexcept = default;
ConfigDocument& ConfigDocument::operator=(ConfigDocument&&) noexcept = default;

namespace {

// "N-byte limit for <what>", for the size refusals.
std::string size_limit(std::size_t max_bytes, std::string_view what) {
  return std::to_string(max_bytes) + "-byte limit for " +
         std::string(what.empty() ? "a config file" : what);
}

// Opens `path` for reading without blocking and checks it is a regular file of at most
// `max_bytes`; the descriptor (the caller closes it) or -1 with `error` at line 0.
int open_regular_file(const std::string& path, std::size_t max_bytes, std::string_view what,
                      ConfigError& error) {
  auto fail = [&](std::string reason) {
    error = ConfigError{path, 0, 0, "", std::move(reason)};
    return -1;
  };
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer forever. What is not
  // a regular file, or is larger than max_bytes, is refused before anything is read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    return fail(std::string("cannot open file (") + std::strerror(errno) + ")");
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    const int stat_errno = errno;
    ::close(fd);
    return fail(std::string("cannot read file (") + std::strerror(stat_errno) + ")");
  }
  if (!S_ISREG(info.st_mode)) {
    ::close(fd);
    const char* kind = S_ISDIR(info.st_mode)    ? "a directory"
                       : S_ISFIFO(info.st_mode) ? "a FIFO"
                       : S_ISCHR(info.st_mode)  ? "a character device"
                       : S_ISBLK(info.st_mode)  ? "a block device"
                       : S_ISSOCK(info.st_mode) ? "a socket"
                                                : "not a file";
    return fail(std::string("not a regular file (") + kind + ")");
  }
  if (static_cast<std::uint64_t>(info.st_size) > max_bytes) {
    ::close(fd);
    return fail("file of " + std::to_string(info.st_size) + " bytes is larger than the " +
                size_limit(max_bytes, what));
  }
  return fd;
}

}  // namespace

bool check_regular_file(const std::string& path, std::size_t max_bytes, std::string_view what,
                        ConfigError& error) {
  const int fd = open_regular_file(path, max_bytes, what, error);
  if (fd < 0)
    return false;
  ::close(fd);
  return true;
}

bool read_small_file(const std::string& path, std::size_t max_bytes, std::string_view what,
                     std::string& text, ConfigError& error) {
  const int fd = open_regular_file(path, max_bytes, what, error);
  if (fd < 0)
    return false;
  struct stat info {};
  if (::fstat(fd, &info) == 0)
    text.reserve(static_cast<std::size_t>(info.st_size));
  text.clear();
  char buffer[4096];
  while (text.size() <= max_bytes) {
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n == 0)
      break;
    if (n < 0) {
      if (errno == EINTR)
        continue;
      const int read_errno = errno;
      ::close(fd);
      error = ConfigError{path, 0, 0, "",
                          std::string("cannot read file (") + std::strerror(read_errno) + ")"};
      return false;
    }
    text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (text.size() > max_bytes) {  // it grew while being read
    error = ConfigError{path, 0, 0, "", "file is larger than the " + size_limit(max_bytes, what)};
    return false;
  }
  return true;
}

bool ConfigDocument::load_file(const std::string& path, ConfigError& error) {
  std::string text;
  if (!read_small_file(path, kMaxConfigFileBytes, "a config file", text, error))
    return false;
  return parse(text, path, error);
}

namespace {

// toml++ 3.3.0 reaches __builtin_unreachable() (undefined behaviour) when it asks whether some
// non-ASCII characters (U+00A1..U+0499, U+2CEE..U+30E7) are whitespace (marzer/tomlplusplus#190,
// fixed upstream after 3.3.0). It asks wherever whitespace may come: outside strings and comments,
// and right after a backslash in a multi-line basic string (a line-ending backslash trims what
// follows). Outside strings and comments no non-ASCII character is valid TOML 1.0 anyway, so text
// with one there is refused with its place before toml++ sees it; so is one right after a
// multi-line string's backslash or its trimmed whitespace, a corner no config of ours needs.
// Columns count characters, as toml++'s do.
//
// Where a string is is TOML's grammar, so this tokenizes as TOML does: a quote opens a string
// only where a key part may start (a line's start, after '.' or a header's '[', or after '{' or
// ',' in an inline table) or a value may start (after '=', or after '[' or ',' in an array).
// Anywhere else (inside a bare value such as `1'979` or `3:=="`, or after a complete value) toml++
// reads no string, so neither does this. When unsure it takes a quote for no string: that only
// refuses a non-ASCII character in text toml++ refuses anyway.
class TomlStringScanner {
 public:
  TomlStringScanner(std::string_view text, const std::string& source_name)
      : text_(text), source_name_(source_name) {}

  // True with `error` set when a non-ASCII character is where toml++ would ask about whitespace.
  bool refuse(ConfigError& error) {
    for (i_ = 0; i_ < text_.size(); ++i_) {
      const auto byte = static_cast<unsigned char>(text_[i_]);
      if ((byte & 0xC0) != 0x80)
        ++column_;  // not a UTF-8 continuation byte: a new character
      if (byte >= 0x80 && !in_string()) {
        error = ConfigError{source_name_, line_, column_, "",
                            in_ == In::kTrim
                                ? "non-ASCII character after a multi-line string's backslash"
                                : "non-ASCII character outside a string or comment"};
        return true;
      }
      step(byte);
      if (nested_too_deep_) {
        error = ConfigError{
            source_name_, line_, column_, "",
            "arrays or inline tables nested deeper than " + std::to_string(kMaxNesting)};
        return true;
      }
      if (byte == '\n') {
        ++line_;
        column_ = 0;
      }
    }
    return false;
  }

 private:
  // kKey: where a key may start (or goes on); kValue: where a value may start; kBare: inside a
  // bare value (number, date, boolean, or garbage); kAfter: after a complete value.
  enum class In {
    kKey,
    kValue,
    kBare,
    kAfter,
    kComment,
    kBasic,
    kLiteral,
    kMultiBasic,
    kMultiLiteral,
    kTrim
  };
  static constexpr int kMaxNesting = 256;  // toml++'s own limit on nested arrays and tables

  bool in_string() const {
    return in_ == In::kComment || in_ == In::kBasic || in_ == In::kLiteral ||
           in_ == In::kMultiBasic || in_ == In::kMultiLiteral;
  }
  bool at(std::size_t i, char c) const { return i < text_.size() && text_[i] == c; }
  bool in_array() const { return depth_ > 0 && nesting_[depth_ - 1] == '['; }
  bool in_inline_table() const { return depth_ > 0 && nesting_[depth_ - 1] == '{'; }
  void push(char opener) {
    if (depth_ == kMaxNesting)
      nested_too_deep_ = true;
    else
      nesting_[depth_++] = opener;
  }

  // A quote where a key or value may start: the string and where the scan goes after it.
  void open_string(unsigned char quote, In after) {
    const bool multi = at(i_ + 1, static_cast<char>(quote)) && at(i_ + 2, static_cast<char>(quote));
    in_ = quote == '"' ? (multi ? In::kMultiBasic : In::kBasic)
                       : (multi ? In::kMultiLiteral : In::kLiteral);
    i_ += multi ? 2 : 0;
    column_ += multi ? 2 : 0;
    after_string_ = after;
  }
  // A newline outside strings: a new key-value line, unless an array goes on over lines.
  In after_newline() {
    key_part_may_start_ = true;
    return in_array() ? In::kValue : In::kKey;
  }

  void step(unsigned char byte) {
    switch (in_) {
      case In::kKey:
        if (byte == '\n') {
          in_ = after_newline();
        } else if (byte == '#') {
          in_ = In::kComment;
        } else if ((byte == '"' || byte == '\'') && key_part_may_start_) {
          open_string(byte, In::kKey);
          key_part_may_start_ = false;
        } else if (byte == '=') {
          in_ = In::kValue;
        } else if (byte == '}' && in_inline_table()) {
          --depth_;  // `{}` or a trailing comma
          in_ = In::kAfter;
        } else if (byte == '.' || byte == '[') {
          key_part_may_start_ = true;  // a dotted key's next part, or a table header's first
        } else if (byte != ' ' && byte != '\t' && byte != '\r' && byte != ']') {
          key_part_may_start_ = false;  // inside a bare key: a quote here is no string
        }
        break;
      case In::kValue:
        if (byte == '\n') {
          in_ = after_newline();
        } else if (byte == '#') {
          in_ = In::kComment;
        } else if (byte == '"' || byte == '\'') {
          open_string(byte, In::kAfter);
        } else if (byte == '[') {
          push('[');
        } else if (byte == '{') {
          push('{');
          in_ = In::kKey;
          key_part_may_start_ = true;
        } else if (byte == ']' && in_array()) {
          --depth_;  // `[]` or a trailing comma
          in_ = In::kAfter;
        } else if (byte != ' ' && byte != '\t' && byte != '\r') {
          in_ = In::kBare;
        }
        break;
      case In::kBare:
      case In::kAfter:
        after_value(byte);
        break;
      case In::kComment:
        if (byte == '\n')
          in_ = after_newline();
        break;
      case In::kBasic:
      case In::kLiteral:
        if (byte == '\\' && in_ == In::kBasic) {
          if (i_ + 1 < text_.size() && static_cast<unsigned char>(text_[i_ + 1]) < 0x80) {
            ++i_;
            ++column_;
          }
        } else if (byte == '\n') {
          in_ = after_newline();  // an unterminated string: toml++ refuses the line
        } else if (byte == (in_ == In::kBasic ? '"' : '\'')) {
          in_ = after_string_;
        }
        break;
      case In::kTrim:
        if (byte == ' ' || byte == '\t' || byte == '\r' || byte == '\n')
          break;
        in_ = In::kMultiBasic;
        [[fallthrough]];
      case In::kMultiBasic:
      case In::kMultiLiteral:
        multi_line_string(byte);
        break;
    }
  }

  // After a value or inside a bare one: what ends it, and what may come next.
  void after_value(unsigned char byte) {
    if (byte == '\n') {
      in_ = after_newline();
    } else if (byte == '#') {
      in_ = In::kComment;
    } else if (byte == ',' && (in_array() || in_inline_table())) {
      in_ = in_array() ? In::kValue : In::kKey;
      key_part_may_start_ = true;
    } else if ((byte == ']' && in_array()) || (byte == '}' && in_inline_table())) {
      --depth_;
      in_ = In::kAfter;
    } else if (byte == ' ' || byte == '\t' || byte == '\r') {
      in_ = In::kAfter;
    } else {
      in_ = In::kBare;  // a quote here opens no string to toml++
    }
  }

  void multi_line_string(unsigned char byte) {
    const char quote = in_ == In::kMultiBasic ? '"' : '\'';
    if (byte == '\\' && in_ == In::kMultiBasic) {
      if (i_ + 1 < text_.size() &&
          (static_cast<unsigned char>(text_[i_ + 1]) >= 0x80 || text_[i_ + 1] == ' ' ||
           text_[i_ + 1] == '\t' || text_[i_ + 1] == '\r' || text_[i_ + 1] == '\n')) {
        in_ = In::kTrim;
      } else if (i_ + 1 < text_.size()) {
        ++i_;
        ++column_;
      }
    } else if (byte == static_cast<unsigned char>(quote) && at(i_ + 1, quote) &&
               at(i_ + 2, quote)) {
      // The closing delimiter; up to two more quotes before it belong to the string.
      std::size_t end = i_ + 2;
      while (end + 1 < text_.size() && end < i_ + 4 && text_[end + 1] == quote)
        ++end;
      column_ += static_cast<int>(end - i_);
      i_ = end;
      in_ = after_string_;
    }
  }

  std::string_view text_;
  const std::string& source_name_;
  std::size_t i_ = 0;
  int line_ = 1;
  int column_ = 0;
  In in_ = In::kKey;
  In after_string_ = In::kAfter;
  std::array<char, kMaxNesting> nesting_{};
  int depth_ = 0;
  bool nested_too_deep_ = false;
  bool key_part_may_start_ = true;
};

bool refuse_non_ascii_where_whitespace_is_asked(std::string_view text,
                                                const std::string& source_name,
                                                ConfigError& error) {
  TomlStringScanner scanner(text, source_name);
  return scanner.refuse(error);
}

}  // namespace

bool ConfigDocument::parse(std::string_view text, const std::string& source_name,
                           ConfigError& error) {
  if (refuse_non_ascii_where_whitespace_is_asked(text, source_name, error))
    return false;
  toml::parse_result result = toml::parse(text, source_name);
  if (!result) {
    const toml::parse_error& e = result.error();
    error = ConfigError{source_name, to_int(e.source().begin.line), to_int(e.source().begin.column),
                        "", std::string(e.description())};
    return false;
  }
  auto impl = std::make_unique<Impl>();
  impl->table = std::move(result).table();
  impl->source_name = source_name;
  impl_ = std::move(impl);
  return true;
}

ConfigTable ConfigDocument::root() const {
  if (!impl_)
    return ConfigTable{};
  return ConfigTable(&impl_->table, &impl_->source_name);
}

const std::string& ConfigDocument::source_name() const {
  return impl_ ? impl_->source_name : empty_string();
}

// ---- ConfigTable ----

namespace {

const toml::table& table_of(const void* p) {
  return p != nullptr ? *static_cast<const toml::table*>(p) : empty_table();
}

// The value of `key`, or null when absent. An absent required key sets `error` and `ok` false;
// an absent optional key leaves `ok` true, so callers end with `if (!node) return ok;`.
const toml::node* find_value(const ConfigTable& table, const void* p, std::string_view key,
                             bool required, bool& ok, ConfigError& error) {
  const toml::node* node = table_of(p).get(key);
  ok = node != nullptr || !required;
  if (!ok)
    error = table.error_at(key, "missing required key");
  return node;
}

}  // namespace

int ConfigTable::line() const {
  return to_int(table_of(table_).source().begin.line);
}
int ConfigTable::column() const {
  return to_int(table_of(table_).source().begin.column);
}
const std::string& ConfigTable::file() const {
  return file_ != nullptr ? *file_ : empty_string();
}

bool ConfigTable::has(std::string_view key) const {
  return table_of(table_).contains(key);
}

int ConfigTable::line_of(std::string_view key) const {
  const toml::node* node = table_of(table_).get(key);
  return node != nullptr ? to_int(node->source().begin.line) : line();
}

ConfigError ConfigTable::error_at(std::string_view key, std::string reason) const {
  const toml::node* node = table_of(table_).get(key);
  const toml::source_region& where = node != nullptr ? node->source() : table_of(table_).source();
  return ConfigError{file(), to_int(where.begin.line), to_int(where.begin.column), std::string(key),
                     std::move(reason)};
}

bool ConfigTable::check_keys(std::span<const std::string_view> allowed, ConfigError& error) const {
  // toml::table iterates in key order; report the unknown key that comes first in the file.
  const toml::key* first = nullptr;
  for (auto&& [key, value] : table_of(table_)) {
    bool known = false;
    for (std::string_view a : allowed)
      known = known || key.str() == a;
    if (known)
      continue;
    const auto& at = key.source().begin;
    if (first == nullptr || at.line < first->source().begin.line ||
        (at.line == first->source().begin.line && at.column < first->source().begin.column)) {
      first = &key;
    }
  }
  if (first == nullptr)
    return true;
  error =
      ConfigError{file(), to_int(first->source().begin.line), to_int(first->source().begin.column),
                  std::string(first->str()), "unknown key (allowed: " + join(allowed, false) + ")"};
  return false;
}

bool ConfigTable::string(std::string_view key, bool required, std::string& out,
                         ConfigError& error) const {
  bool ok = true;
  const toml::node* node = find_value(*this, table_, key, required, ok, error);
  if (node == nullptr)
    return ok;
  const auto* value = node->as_string();
  if (value == nullptr) {
    error = error_at(key, std::string("must be a string (got ") + type_name(*node) + ")");
    return false;
  }
  out = value->get();
  return true;
}

bool ConfigTable::required_string(std::string_view key, std::string& out,
                                  ConfigError& error) const {
  return string(key, true, out, error);
}
bool ConfigTable::optional_string(std::string_view key, std::string& out,
                                  ConfigError& error) const {
  return string(key, false, out, error);
}

bool ConfigTable::integer(std::string_view key, bool required, std::int64_t min, std::int64_t max,
                          std::int64_t& out, ConfigError& error) const {
  bool ok = true;
  const toml::node* node = find_value(*this, table_, key, required, ok, error);
  if (node == nullptr)
    return ok;
  const auto* value = node->as_integer();
  if (value == nullptr) {
    error = error_at(key, std::string("must be an integer (got ") + type_name(*node) + ")");
    return false;
  }
  const std::int64_t v = value->get();
  if (v < min || v > max) {
    error = error_at(key, "must be in " + std::to_string(min) + ".." + std::to_string(max) +
                              " (got " + std::to_string(v) + ")");
    return false;
  }
  out = v;
  return true;
}

bool ConfigTable::number(std::string_view key, bool required, double min, double max, double& out,
                         ConfigError& error) const {
  bool ok = true;
  const toml::node* node = find_value(*this, table_, key, required, ok, error);
  if (node == nullptr)
    return ok;
  double v = 0.0;
  if (const auto* f = node->as_floating_point()) {
    v = f->get();
  } else if (const auto* i = node->as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    error = error_at(key, std::string("must be a number (got ") + type_name(*node) + ")");
    return false;
  }
  // Written so that NaN fails the range check too.
  if (!(v >= min && v <= max)) {
    error = error_at(key, "must be in " + format_number(min) + ".." + format_number(max) +
                              " (got " + format_number(v) + ")");
    return false;
  }
  out = v;
  return true;
}

bool ConfigTable::required_number(std::string_view key, double min, double max, double& out,
                                  ConfigError& error) const {
  return number(key, true, min, max, out, error);
}
bool ConfigTable::optional_number(std::string_view key, double min, double max, double& out,
                                  ConfigError& error) const {
  return number(key, false, min, max, out, error);
}

bool ConfigTable::boolean(std::string_view key, bool required, bool& out,
                          ConfigError& error) const {
  bool ok = true;
  const toml::node* node = find_value(*this, table_, key, required, ok, error);
  if (node == nullptr)
    return ok;
  const auto* value = node->as_boolean();
  if (value == nullptr) {
    error = error_at(key, std::string("must be true or false (got ") + type_name(*node) + ")");
    return false;
  }
  out = value->get();
  return true;
}

bool ConfigTable::required_bool(std::string_view key, bool& out, ConfigError& error) const {
  return boolean(key, true, out, error);
}
bool ConfigTable::optional_bool(std::string_view key, bool& out, ConfigError& error) const {
  return boolean(key, false, out, error);
}

bool ConfigTable::choice(std::string_view key, bool required,
                         std::span<const std::string_view> choices, std::size_t& index,
                         ConfigError& error) const {
  std::string text;
  if (!has(key) && !required)
    return true;
  if (!string(key, true, text, error))
    return false;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (choices[i] == text) {
      index = i;
      return true;
    }
  }
  error = error_at(key, "must be one of " + join(choices, true) + " (got " + quoted(text) + ")");
  return false;
}

bool ConfigTable::required_choice(std::string_view key, std::span<const std::string_view> choices,
                                  std::size_t& index, ConfigError& error) const {
  return choice(key, true, choices, index, error);
}
bool ConfigTable::optional_choice(std::string_view key, std::span<const std::string_view> choices,
                                  std::size_t& index, ConfigError& error) const {
  return choice(key, false, choices, index, error);
}

bool ConfigTable::table_array(std::string_view key, std::vector<ConfigTable>& out,
                              ConfigError& error) const {
  out.clear();
  const toml::node* node = table_of(table_).get(key);
  if (node == nullptr)
    return true;
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    // An empty inline array is harmless; anything else is a mistake.
    if (array != nullptr && array->empty())
      return true;
    error = error_at(key, "must be an array of tables, written [[" + std::string(key) + "]] (got " +
                              type_name(*node) + ")");
    return false;
  }
  for (const toml::node& element : *array)
    out.push_back(ConfigTable(element.as_table(), file_));
  return true;
}

bool ConfigTable::string_array(std::string_view key, bool required, std::vector<std::string>& out,
                               ConfigError& error) const {
  out.clear();
  bool ok = true;
  const toml::node* node = find_value(*this, table_, key, required, ok, error);
  if (node == nullptr)
    return ok;
  const toml::array* array = node->as_array();
  if (array == nullptr) {
    error =
        error_at(key, std::string("must be an array of strings (got ") + type_name(*node) + ")");
    return false;
  }
  for (const toml::node& element : *array) {
    const auto* value = element.as_string();
    if (value == nullptr) {
      error = error_at(key, std::string("must be an array of strings (an element is ") +
                                type_name(element) + ")");
      return false;
    }
    out.push_back(value->get());
  }
  return true;
}

bool ConfigTable::required_table(std::string_view key, ConfigTable& out, ConfigError& error) const {
  const toml::node* node = table_of(table_).get(key);
  if (node == nullptr) {
    error = error_at(key, "missing required table [" + std::string(key) + "]");
    return false;
  }
  const toml::table* table = node->as_table();
  if (table == nullptr) {
    error = error_at(key, std::string("must be a table (got ") + type_name(*node) + ")");
    return false;
  }
  out = ConfigTable(table, file_);
  return true;
}

}  // namespace traverse::rcs
