// A described message's bytes as a JSON value, field by field from its field table
// (firmware_like/msg/field_info.hpp), matching the JSON Schema json_schema() gives for the same
// table: the operator station's Foxglove channels send it (DESIGN.md section 9; paper section 6:
// "any channel's fields"), and the recorder can write it beside the same schema. Host and start-up
// code only: it builds std::string and allocates.
//
// Integers are written exactly (a u64 above 2^53 stays exact in the text; a JavaScript reader
// that needs it exact must read the digits, not Number). Floats are written in the shortest form
// that reads back to the same value; NaN and infinities, which JSON cannot spell, are written as
// null (as JavaScript's JSON.stringify writes them). Char arrays are strings up to the first zero
// byte, with control characters and bytes above 0x7E escaped as \u00XX, so the output is ASCII
// and always valid JSON whatever the bytes. Enums are their numbers, bools true/false, nested
// structs objects, arrays fixed-length arrays in memory order (a multi-dimensional array is one
// flat array, as its schema says).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

// Appends the JSON object of one struct laid out as `rows` describe, read from `bytes`, which
// must hold every row (rows[i].offset + rows[i].size <= bytes.size()); returns false, appending
// nothing, when it does not.
bool append_json_value(std::string& out, std::span<const FieldInfo> rows,
                       std::span<const std::byte> bytes);

// The same as a new string; empty when `bytes` is too short for `rows`.
std::string json_value(std::span<const FieldInfo> rows, std::span<const std::byte> bytes);

template <Described T>
std::string json_value(const T& message) {
  return json_value(fields<T>(), std::as_bytes(std::span<const T, 1>(&message, 1)));
}

// `text` as a JSON string literal, quotes included, escaped as above (shared with the schemas'
// users, so every string the station writes is escaped one way).
void append_json_string(std::string& out, std::string_view text);

}  // namespace traverse::msg
