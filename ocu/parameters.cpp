#include "ocu/parameters.hpp"

#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include <toml++/toml.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace traverse::ocu {
namespace {

using Json = nlohmann::json;

Json value_of(const toml::node& node) {
  if (const auto* v = node.as_integer())
    return v->get();
  if (const auto* v = node.as_floating_point())
    return v->get();
  if (const auto* v = node.as_boolean())
    return v->get();
  if (const auto* v = node.as_string())
    return v->get();
  if (const auto* a = node.as_array()) {
    Json list = Json::array();
    for (const toml::node& e : *a)
      list.push_back(value_of(e));
    return list;
  }
  if (const auto* t = node.as_table()) {
    Json object = Json::object();
    for (const auto& [key, value] : *t)
      object[std::string(key.str())] = value_of(value);
    return object;
  }
  // Dates and times: their TOML text.
  std::ostringstream text;
  node.visit([&](const auto& n) { text << n; });
  return text.str();
}

void flatten(const toml::table& table, const std::string& prefix,
             std::vector<ParameterValue>& out) {
  for (const auto& [key, node] : table) {
    const std::string name = prefix + std::string(key.str());
    if (const auto* sub = node.as_table()) {
      flatten(*sub, name + ".", out);
      continue;
    }
    if (const auto* array = node.as_array(); array != nullptr && array->is_array_of_tables()) {
      for (std::size_t i = 0; i < array->size(); ++i)
        flatten(*array->get(i)->as_table(), name + "[" + std::to_string(i) + "].", out);
      continue;
    }
    out.push_back(
        ParameterValue{name, value_of(node).dump(-1, ' ', false, Json::error_handler_t::replace)});
  }
}

}  // namespace

bool toml_parameters(const std::string& text, const std::string& prefix,
                     std::vector<ParameterValue>& out, std::string& error) {
  toml::parse_result result = toml::parse(text, prefix);
  if (!result) {
    std::ostringstream why;
    why << result.error().description() << " (line " << result.error().source().begin.line << ")";
    error = why.str();
    return false;
  }
  flatten(result.table(), "/" + prefix + "/", out);
  return true;
}

std::vector<ParameterValue> load_config_parameters(const std::string& config_dir,
                                                   std::vector<std::string>& warnings) {
  namespace fs = std::filesystem;
  std::vector<ParameterValue> out;
  std::vector<fs::path> files;
  std::error_code ec;
  for (const char* sub : {"", "controller"}) {
    const fs::path dir = fs::path(config_dir) / sub;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".toml" && it->is_regular_file(ec))
        files.push_back(it->path());
    }
    if (ec) {
      warnings.push_back(dir.string() + ": " + ec.message());
      ec.clear();
    }
  }
  for (const fs::path& file : files) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    std::string prefix = fs::relative(file, config_dir, ec).replace_extension().generic_string();
    if (ec)
      prefix = file.stem().string();
    std::string error;
    if (!toml_parameters(text.str(), prefix, out, error))
      warnings.push_back(file.string() + ": " + error);
  }
  std::sort(out.begin(), out.end(),
            [](const ParameterValue& a, const ParameterValue& b) { return a.name < b.name; });
  return out;
}

}  // namespace traverse::ocu
