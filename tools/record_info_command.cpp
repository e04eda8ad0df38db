#include "tools/record_info_command.hpp"

#include "firmware_like/msg/json_value.hpp"
#include "firmware_like/record/mcap_reader.hpp"

namespace traverse::tools {

int run_record_info_command(const std::string& path, std::ostream& out, std::ostream& err) {
  record::McapRecording r;
  const bool complete = record::read_mcap_file(path, r);
  if (!complete && r.problem.find("magic") != std::string::npos && r.messages.empty() &&
      r.channels.empty()) {
    err << "error: " << r.problem << "\n";
    return 1;
  }
  std::string json = "{\"complete\":";
  json += complete ? "true" : "false";
  json += ",\"problem\":";
  msg::append_json_string(json, r.problem);
  json += ",\"profile\":";
  msg::append_json_string(json, r.profile);
  json += ",\"chunks\":" + std::to_string(r.chunks) +
          ",\"messages\":" + std::to_string(r.messages.size()) +
          ",\"good_bytes\":" + std::to_string(r.good_bytes) + ",\"channels\":[";
  for (std::size_t i = 0; i < r.channels.size(); ++i) {
    const record::McapChannel& c = r.channels[i];
    const record::McapSchema* s = r.schema(c.schema_id);
    if (i > 0)
      json += ',';
    json += "{\"id\":" + std::to_string(c.id) + ",\"topic\":";
    msg::append_json_string(json, c.topic);
    json += ",\"schema\":";
    msg::append_json_string(json, s != nullptr ? s->name : "");
    json += ",\"count\":" + std::to_string(r.count(c.id)) + "}";
  }
  json += "]}\n";
  out << json;
  return complete ? 0 : 3;
}

}  // namespace traverse::tools
