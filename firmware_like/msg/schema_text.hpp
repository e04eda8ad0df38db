// Schemas of described message structs (firmware_like/msg/field_info.hpp) as text: a JSON Schema
// for the operator station's Foxglove channels and the recorder's MCAP schema records (DESIGN.md
// section 9: "Recordings are MCAP files with the same schemas"), and a compact one-line-per-field
// text for logs and docs. Start-up and host code only: it builds std::string.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

// A JSON Schema object (no whitespace, fields in declaration order): numbers and integers by
// kind, char arrays as strings, other arrays as fixed-length arrays, nested structs as objects;
// the unit is appended to the description in brackets.
std::string json_schema(const char* title, std::span<const FieldInfo> rows);

// "struct <name> <size>" and one line per field: offset, type[count], name, [unit], meaning;
// each nested struct follows once, the same way.
std::string compact_schema(const char* title, std::span<const FieldInfo> rows, std::size_t size);

template <Described T>
std::string json_schema() {
  return json_schema(described_name<T>(), fields<T>());
}

template <Described T>
std::string compact_schema() {
  return compact_schema(described_name<T>(), fields<T>(), sizeof(T));
}

}  // namespace traverse::msg
