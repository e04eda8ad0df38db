// The recorder's schemas and message encoding (issue 28 item 2; DESIGN.md section 9: "Recordings
// are MCAP files with the same schemas"): one schema per kernel or catalog message type, its text
// generated from the catalog's field metadata (firmware_like/msg/field_info.hpp) by
// msg::compact_schema, and the message itself as its bytes, which that text describes field by
// field (offset, type, count, name). docs/recording.md gives the encoding and a decoder in a few
// lines of JavaScript.
//
// The encoding "traverse.struct": the message struct's bytes as they are in memory on every
// Traverse target (little-endian, the compiler's padding included), with the trailing zero bytes
// left out: a reader puts them back up to the size on the schema's first line. A 393 KB
// LabelledPoints message with 2000 points in use is 48 KB before compression.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "firmware_like/msg/field_info.hpp"

namespace traverse::record {

struct RecordedType {
  std::uint16_t id;
  const char* type_name;  // as config files and the wire name it
  std::uint32_t size;
  std::span<const msg::FieldInfo> fields;
};

// Every kernel and catalog type, by id (null when the id is none of them).
const RecordedType* find_recorded_type(std::uint16_t id);
std::span<const RecordedType> recorded_types();

// The schema record's text (msg::compact_schema): "struct <name> <size>", a line per field,
// then each nested struct once. Start-up code.
std::string schema_text(const RecordedType& type);

// Bytes of `message` that the encoding keeps: up to and including its last nonzero byte.
// Cycle path: no allocation.
std::size_t encoded_size(std::span<const std::byte> message);

}  // namespace traverse::record
