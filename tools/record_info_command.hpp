// `traverse record-info FILE.mcap` (docs/recording.md): what our reader
// (firmware_like/record/mcap_reader.hpp) finds in a recording, as one JSON object: whether it is
// complete, why not, its chunks, and each channel with its schema and message count. A cut or
// damaged file is read up to its last whole chunk, as replay reads it. Host tool.
#pragma once

#include <ostream>
#include <string>

namespace traverse::tools {

// 0 when the file is complete, 3 when it was read only up to a damage or cut (the JSON says
// where and why), 1 when it is no MCAP file at all.
int run_record_info_command(const std::string& path, std::ostream& out, std::ostream& err);

}  // namespace traverse::tools
