#include "firmware_like/rcs/channel_config.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include <toml++/toml.h>

#include "firmware_like/rcs/endpoint.hpp"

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

std::string quoted(std::string_view s) {
  std::string q = "\"";
  q += s;
  q += '"';
  return q;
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

std::string ConfigError::to_string() const {
  std::string out = file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  if (!key.empty())
    out += "key '" + key + "': ";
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

bool ConfigDocument::load_file(const std::string& path, ConfigError& error) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    error =
        ConfigError{path, 0, 0, "", std::string("cannot open file (") + std::strerror(errno) + ")"};
    return false;
  }
  std::string text;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file)) > 0)
    text.append(buffer, n);
  const bool failed = std::ferror(file) != 0;
  const int read_errno = errno;
  std::fclose(file);
  if (failed) {
    error = ConfigError{path, 0, 0, "",
                        std::string("cannot read file (") + std::strerror(read_errno) + ")"};
    return false;
  }
  return parse(text, path, error);
}

bool ConfigDocument::parse(std::string_view text, const std::string& source_name,
                           ConfigError& error) {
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

// ---- the channel placement file ----

namespace {

constexpr std::string_view kTopLevelKeys[] = {"channel"};
constexpr std::string_view kChannelKeys[] = {"name",  "type",    "mode",
                                             "queue", "storage", "endpoint"};
constexpr std::string_view kModes[] = {"latest", "queued"};        // ChannelMode order
constexpr std::string_view kStorages[] = {"local", "shm", "udp"};  // ChannelStorage order
// POSIX allows NAME_MAX (255) characters including the leading '/'.
constexpr std::size_t kMaxShmNameLength = 255;

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.';
}
bool is_alnum(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
}

bool valid_channel_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxChannelNameLength)
    return false;
  for (char c : name) {
    if (!is_name_char(c))
      return false;
  }
  return true;
}

bool valid_shm_name(std::string_view name) {
  if (name.size() < 2 || name.size() > kMaxShmNameLength || name[0] != '/')
    return false;
  for (char c : name.substr(1)) {
    if (!is_alnum(c) && c != '_' && c != '.' && c != '-')
      return false;
  }
  return true;
}

// The UDP driver's own rule (rcs/endpoint.hpp): numeric IPv4 or localhost, no DNS, and a port a
// peer can be reached at (1..65535). A hostname here would pass start-up checks and then fail to
// open in the bridge, so it is refused with the placement's file and line instead.
bool valid_udp_endpoint(std::string_view endpoint) {
  return valid_udp_peer_endpoint(endpoint);
}

std::string known_type_list(std::span<const MessageTypeInfo> types) {
  if (types.empty())
    return "this program knows no message types";
  std::string out = "known: ";
  for (std::size_t i = 0; i < types.size(); ++i) {
    if (i > 0)
      out += ", ";
    out += types[i].name;
  }
  return out;
}

bool read_placement(const ConfigDocument& document, std::span<const MessageTypeInfo> types,
                    ChannelPlacement& out, ConfigError& error) {
  const ConfigTable root = document.root();
  if (!root.check_keys(kTopLevelKeys, error))
    return false;
  std::vector<ConfigTable> tables;
  if (!root.table_array("channel", tables, error))
    return false;

  ChannelPlacement placement;
  placement.source_file = document.source_name();
  std::vector<int> name_lines;  // parallel to placement.channels, for duplicate messages
  for (const ConfigTable& table : tables) {
    if (!table.check_keys(kChannelKeys, error))
      return false;
    ChannelSpec spec;
    spec.line = table.line();

    if (!table.required_string("name", spec.name, error))
      return false;
    if (!valid_channel_name(spec.name)) {
      error =
          table.error_at("name", "must be 1.." + std::to_string(kMaxChannelNameLength) +
                                     " characters of [a-z0-9_.] (got " + quoted(spec.name) + ")");
      return false;
    }
    for (std::size_t i = 0; i < placement.channels.size(); ++i) {
      if (placement.channels[i].name == spec.name) {
        error = table.error_at("name", "duplicate channel name " + quoted(spec.name) +
                                           " (first declared at line " +
                                           std::to_string(name_lines[i]) + ")");
        return false;
      }
    }

    if (!table.required_string("type", spec.type_name, error))
      return false;
    const MessageTypeInfo* type = nullptr;
    for (const MessageTypeInfo& info : types) {
      if (spec.type_name == info.name) {
        type = &info;
        break;
      }
    }
    if (type == nullptr) {
      error = table.error_at("type", "unknown message type " + quoted(spec.type_name) + " (" +
                                         known_type_list(types) + ")");
      return false;
    }
    spec.type_id = type->id;
    spec.message_size = type->size;

    std::size_t mode = 0;
    if (!table.required_choice("mode", kModes, mode, error))
      return false;
    spec.mode = static_cast<ChannelMode>(mode);

    if (spec.mode == ChannelMode::kQueued && !table.has("queue")) {
      error = table.error_at("queue", "missing required key (a queued channel needs its length)");
      return false;
    }
    spec.slots = kDefaultLatestSlots;
    if (!table.optional_integer<std::uint32_t>("queue", 1, kMaxChannelSlots, spec.slots, error)) {
      return false;
    }

    std::size_t storage = 0;
    if (!table.required_choice("storage", kStorages, storage, error))
      return false;
    spec.storage = static_cast<ChannelStorage>(storage);

    if (spec.storage == ChannelStorage::kLocal) {
      if (table.has("endpoint")) {
        error = table.error_at("endpoint", "not allowed for storage \"local\"");
        return false;
      }
    } else {
      const char* storage_name = spec.storage == ChannelStorage::kShm ? "shm" : "udp";
      if (!table.has("endpoint")) {
        error = table.error_at("endpoint", std::string("missing required key (storage ") +
                                               quoted(storage_name) + " needs an endpoint)");
        return false;
      }
      if (!table.required_string("endpoint", spec.endpoint, error))
        return false;
      if (spec.storage == ChannelStorage::kShm && !valid_shm_name(spec.endpoint)) {
        error = table.error_at("endpoint",
                               "shm segment name must be '/' then 1..254 characters of "
                               "[A-Za-z0-9_.-] (got " +
                                   quoted(spec.endpoint) + ")");
        return false;
      }
      if (spec.storage == ChannelStorage::kUdp && !valid_udp_endpoint(spec.endpoint)) {
        error = table.error_at(
            "endpoint",
            "udp endpoint must be \"a.b.c.d:port\" or \"localhost:port\" with port 1..65535 (got " +
                quoted(spec.endpoint) + ")");
        return false;
      }
      // Two channels in one segment would overwrite each other; udp endpoints may be shared
      // (the datagram header says which channel).
      for (std::size_t i = 0; spec.storage == ChannelStorage::kShm && i < placement.channels.size();
           ++i) {
        const ChannelSpec& other = placement.channels[i];
        if (other.storage == ChannelStorage::kShm && other.endpoint == spec.endpoint) {
          error = table.error_at("endpoint", "shm segment " + quoted(spec.endpoint) +
                                                 " already used by channel " + quoted(other.name) +
                                                 " (line " + std::to_string(other.line) + ")");
          return false;
        }
      }
    }
    name_lines.push_back(table.line_of("name"));
    placement.channels.push_back(std::move(spec));
  }
  out = std::move(placement);
  return true;
}

}  // namespace

bool load_channel_placement(const std::string& path, std::span<const MessageTypeInfo> types,
                            ChannelPlacement& out, ConfigError& error) {
  ConfigDocument document;
  if (!document.load_file(path, error))
    return false;
  return read_placement(document, types, out, error);
}

bool parse_channel_placement(std::string_view text, const std::string& source_name,
                             std::span<const MessageTypeInfo> types, ChannelPlacement& out,
                             ConfigError& error) {
  ConfigDocument document;
  if (!document.parse(text, source_name, error))
    return false;
  return read_placement(document, types, out, error);
}

}  // namespace traverse::rcs
