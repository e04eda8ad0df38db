#include "firmware_like/msg/schema_text.hpp"

#include <string_view>

namespace traverse::msg {
namespace {

void append_json_string(std::string& out, std::string_view text) {
  out += '"';
  for (char c : text) {
    if (c == '"' || c == '\\')
      out += '\\';
    out += c;
  }
  out += '"';
}

const char* json_type(FieldKind kind) {
  switch (kind) {
    case FieldKind::kF32:
    case FieldKind::kF64:
      return "number";
    case FieldKind::kBool:
      return "boolean";
    case FieldKind::kChar:
      return "string";
    case FieldKind::kStruct:
      return "object";
    default:
      return "integer";
  }
}

void append_properties(std::string& out, std::span<const FieldInfo> rows);

// The schema of one element of a field (the whole field for a scalar).
void append_element(std::string& out, const FieldInfo& f) {
  out += "{\"type\":\"";
  out += json_type(f.kind);
  out += '"';
  if (f.kind == FieldKind::kStruct) {
    out += ",\"title\":";
    append_json_string(out, f.struct_name);
    out += ",\"properties\":";
    append_properties(out, f.struct_fields);
  }
  out += '}';
}

void append_field(std::string& out, const FieldInfo& f) {
  std::string description = f.meaning;
  if (*f.unit != '\0')
    description = description + " [" + f.unit + "]";
  if (f.kind == FieldKind::kChar) {
    out += "{\"type\":\"string\",\"maxLength\":" + std::to_string(f.count - 1);
  } else if (f.count > 1) {
    out += "{\"type\":\"array\",\"minItems\":" + std::to_string(f.count) +
           ",\"maxItems\":" + std::to_string(f.count) + ",\"items\":";
    append_element(out, f);
  } else {
    append_element(out, f);
    out.pop_back();  // reopen the element's object for the description
  }
  out += ",\"description\":";
  append_json_string(out, description);
  out += '}';
}

void append_properties(std::string& out, std::span<const FieldInfo> rows) {
  out += '{';
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0)
      out += ',';
    append_json_string(out, rows[i].name);
    out += ':';
    append_field(out, rows[i]);
  }
  out += '}';
}

void append_compact(std::string& out, std::string& done, const char* title,
                    std::span<const FieldInfo> rows, std::size_t size) {
  out += "struct ";
  out += title;
  out += ' ' + std::to_string(size) + '\n';
  for (const FieldInfo& f : rows) {
    out += "  " + std::to_string(f.offset) + ' ';
    out += f.kind == FieldKind::kStruct ? f.struct_name : to_string(f.kind);
    if (f.count > 1)
      out += '[' + std::to_string(f.count) + ']';
    out += ' ';
    out += f.name;
    if (f.is_enum)
      out += " (enum)";
    if (*f.unit != '\0') {
      out += " [";
      out += f.unit;
      out += ']';
    }
    out += ": ";
    out += f.meaning;
    out += '\n';
  }
  // Nested structs once each, after the struct that first uses them. `done` lists the names
  // already written, each between newlines.
  for (const FieldInfo& f : rows) {
    if (f.kind != FieldKind::kStruct)
      continue;
    if (done.find('\n' + std::string(f.struct_name) + '\n') != std::string::npos)
      continue;
    done += std::string(f.struct_name) + '\n';
    append_compact(out, done, f.struct_name, f.struct_fields, f.size / f.count);
  }
}

}  // namespace

std::string json_schema(const char* title, std::span<const FieldInfo> rows) {
  std::string out = "{\"title\":";
  append_json_string(out, title);
  out += ",\"type\":\"object\",\"properties\":";
  append_properties(out, rows);
  out += '}';
  return out;
}

std::string compact_schema(const char* title, std::span<const FieldInfo> rows, std::size_t size) {
  std::string out;
  std::string done = '\n' + std::string(title) + '\n';
  append_compact(out, done, title, rows, size);
  return out;
}

}  // namespace traverse::msg
