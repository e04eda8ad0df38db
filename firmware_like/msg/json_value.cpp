#include "firmware_like/msg/json_value.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace traverse::msg {
namespace {

template <class T>
T load(const std::byte* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

template <class T>
void append_number(std::string& out, T value) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) {
      out += "null";
      return;
    }
  }
  char buffer[32];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, r.ptr);
}

void append_element(std::string& out, const FieldInfo& f, const std::byte* p);

void append_object(std::string& out, std::span<const FieldInfo> rows, const std::byte* base);

// One element of `f` at `p` (one of its `count`).
void append_element(std::string& out, const FieldInfo& f, const std::byte* p) {
  switch (f.kind) {
    case FieldKind::kU8:
      return append_number(out, load<std::uint8_t>(p));
    case FieldKind::kI8:
      return append_number(out, load<std::int8_t>(p));
    case FieldKind::kU16:
      return append_number(out, load<std::uint16_t>(p));
    case FieldKind::kI16:
      return append_number(out, load<std::int16_t>(p));
    case FieldKind::kU32:
      return append_number(out, load<std::uint32_t>(p));
    case FieldKind::kI32:
      return append_number(out, load<std::int32_t>(p));
    case FieldKind::kU64:
      return append_number(out, load<std::uint64_t>(p));
    case FieldKind::kI64:
      return append_number(out, load<std::int64_t>(p));
    case FieldKind::kF32:
      return append_number(out, load<float>(p));
    case FieldKind::kF64:
      return append_number(out, load<double>(p));
    case FieldKind::kBool:
      // Any nonzero byte is true, as the compiler reads a bool it did not write itself.
      out += std::to_integer<unsigned>(*p) != 0 ? "true" : "false";
      return;
    case FieldKind::kChar:
      return;  // handled whole by append_field
    case FieldKind::kStruct:
      return append_object(out, f.struct_fields, p);
  }
}

void append_field(std::string& out, const FieldInfo& f, const std::byte* base) {
  const std::byte* p = base + f.offset;
  if (f.kind == FieldKind::kChar) {
    // Up to the first zero, and never the last byte: the schema's maxLength is count - 1.
    const std::size_t limit = f.count > 0 ? f.count - 1 : 0;
    std::size_t length = 0;
    while (length < limit && std::to_integer<unsigned>(p[length]) != 0)
      ++length;
    append_json_string(out, std::string_view(reinterpret_cast<const char*>(p), length));
    return;
  }
  if (f.count == 1) {
    append_element(out, f, p);
    return;
  }
  const std::size_t stride = f.size / f.count;
  out += '[';
  for (std::size_t i = 0; i < f.count; ++i) {
    if (i > 0)
      out += ',';
    append_element(out, f, p + i * stride);
  }
  out += ']';
}

void append_object(std::string& out, std::span<const FieldInfo> rows, const std::byte* base) {
  out += '{';
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0)
      out += ',';
    append_json_string(out, rows[i].name);
    out += ':';
    append_field(out, rows[i], base);
  }
  out += '}';
}

}  // namespace

void append_json_string(std::string& out, std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  out += '"';
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u > 0x7E) {
      out += "\\u00";
      out += kHex[u >> 4];
      out += kHex[u & 0x0F];
    } else {
      out += c;
    }
  }
  out += '"';
}

bool append_json_value(std::string& out, std::span<const FieldInfo> rows,
                       std::span<const std::byte> bytes) {
  for (const FieldInfo& f : rows) {
    if (static_cast<std::size_t>(f.offset) + f.size > bytes.size())
      return false;
  }
  append_object(out, rows, bytes.data());
  return true;
}

std::string json_value(std::span<const FieldInfo> rows, std::span<const std::byte> bytes) {
  std::string out;
  if (!append_json_value(out, rows, bytes))
    out.clear();
  return out;
}

}  // namespace traverse::msg
