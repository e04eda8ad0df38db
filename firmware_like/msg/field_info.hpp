// Field metadata of the message catalog: for each message struct, a constexpr table of its fields
// (name, element type, offset, size, count, unit, meaning) declared beside the struct, so the
// operator station can emit JSON schemas for Foxglove and the recorder MCAP schemas from the one
// definition (DESIGN.md sections 4 and 9; paper section 6: the OCU shows "any channel's fields").
// Offsets come from offsetof and types from decltype through TRAVERSE_MSG_FIELD, so a table cannot
// disagree with its struct; check_layout proves every byte is described (a field added without a
// row leaves a gap that is not alignment padding), and each header static_asserts it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>

namespace traverse::msg {

// The element type of a field, as a schema names it.
enum class FieldKind : std::uint8_t {
  kU8,
  kI8,
  kU16,
  kI16,
  kU32,
  kI32,
  kU64,
  kI64,
  kF32,
  kF64,
  kBool,
  kChar,    // a char array is a zero-terminated string of at most count - 1 characters
  kStruct,  // a nested described struct: struct_name and struct_fields
};

struct FieldInfo {
  const char* name;
  FieldKind kind;        // of one element
  bool is_enum;          // an enumeration stored as `kind` (its values are named in `meaning`)
  std::uint32_t offset;  // bytes from the start of the struct (offsetof)
  std::uint32_t size;    // bytes of the whole field
  std::uint32_t count;   // elements: 1 for a scalar, the product of the extents for an array
  std::uint32_t align;   // alignment of one element, to tell padding from an undescribed field
  const char* unit;      // "" when the value has none (counts, flags, ids)
  const char* meaning;
  const char* struct_name;                   // kStruct only, else nullptr
  std::span<const FieldInfo> struct_fields;  // kStruct only
};

// Specialised beside each described struct with `kName` (the schema's title) and `kFields` (one
// TRAVERSE_MSG_FIELD row per member, in declaration order).
template <class T>
struct MessageFields;

template <class T>
concept Described = requires {
  { MessageFields<T>::kName } -> std::convertible_to<const char*>;
  std::span<const FieldInfo>(MessageFields<T>::kFields);
};

template <Described T>
constexpr std::span<const FieldInfo> fields() {
  return MessageFields<T>::kFields;
}

template <Described T>
constexpr const char* described_name() {
  return MessageFields<T>::kName;
}

template <class E>
constexpr FieldKind field_kind_of() {
  if constexpr (std::is_enum_v<E>) {
    return field_kind_of<std::underlying_type_t<E>>();
  } else if constexpr (Described<E>) {
    return FieldKind::kStruct;
  } else if constexpr (std::is_same_v<E, bool>) {
    return FieldKind::kBool;
  } else if constexpr (std::is_same_v<E, char>) {
    return FieldKind::kChar;
  } else if constexpr (std::is_same_v<E, float>) {
    return FieldKind::kF32;
  } else if constexpr (std::is_same_v<E, double>) {
    return FieldKind::kF64;
  } else {
    static_assert(std::is_integral_v<E> && sizeof(E) <= 8, "a message field must be a plain type");
    constexpr bool s = std::is_signed_v<E>;
    if constexpr (sizeof(E) == 1)
      return s ? FieldKind::kI8 : FieldKind::kU8;
    else if constexpr (sizeof(E) == 2)
      return s ? FieldKind::kI16 : FieldKind::kU16;
    else if constexpr (sizeof(E) == 4)
      return s ? FieldKind::kI32 : FieldKind::kU32;
    else
      return s ? FieldKind::kI64 : FieldKind::kU64;
  }
}

// One row of a table, from the member's declared type. Use TRAVERSE_MSG_FIELD, which supplies the
// name and offset from the member itself.
template <class Member>
constexpr FieldInfo describe_field(const char* name, std::size_t offset, const char* unit,
                                   const char* meaning) {
  using Element = std::remove_cv_t<std::remove_all_extents_t<Member>>;
  FieldInfo f{};
  f.name = name;
  f.kind = field_kind_of<Element>();
  f.is_enum = std::is_enum_v<Element>;
  f.offset = static_cast<std::uint32_t>(offset);
  f.size = static_cast<std::uint32_t>(sizeof(Member));
  f.count = static_cast<std::uint32_t>(sizeof(Member) / sizeof(Element));
  f.align = static_cast<std::uint32_t>(alignof(Element));
  f.unit = unit;
  f.meaning = meaning;
  f.struct_name = nullptr;
  if constexpr (Described<Element>) {
    f.struct_name = MessageFields<Element>::kName;
    f.struct_fields = MessageFields<Element>::kFields;
  }
  return f;
}

// offsetof needs the member's name as a token, hence a macro.
#define TRAVERSE_MSG_FIELD(Struct, member, unit, meaning)                                      \
  ::traverse::msg::describe_field<decltype(Struct::member)>(#member, offsetof(Struct, member), \
                                                            unit, meaning)

// The short type names of compact schemas (and of docs/messages.md).
constexpr const char* to_string(FieldKind kind) {
  switch (kind) {
    case FieldKind::kU8:
      return "u8";
    case FieldKind::kI8:
      return "i8";
    case FieldKind::kU16:
      return "u16";
    case FieldKind::kI16:
      return "i16";
    case FieldKind::kU32:
      return "u32";
    case FieldKind::kI32:
      return "i32";
    case FieldKind::kU64:
      return "u64";
    case FieldKind::kI64:
      return "i64";
    case FieldKind::kF32:
      return "f32";
    case FieldKind::kF64:
      return "f64";
    case FieldKind::kBool:
      return "bool";
    case FieldKind::kChar:
      return "char";
    case FieldKind::kStruct:
      return "struct";
  }
  return "?";
}

enum class LayoutError : std::uint8_t {
  kNone = 0,
  kNoFields,
  kOutOfOrder,   // a row's offset is below the previous row's
  kOverlap,      // a row starts inside the previous one
  kOutside,      // a row ends past sizeof
  kUndescribed,  // bytes before a row, or at the end, that alignment does not explain
  kDuplicateName,
};

struct LayoutCheck {
  LayoutError error = LayoutError::kNone;
  std::size_t field = 0;  // the row at fault (the row count for a gap at the end)
};

constexpr std::size_t align_up(std::size_t n, std::size_t align) {
  return (n + align - 1) / align * align;
}

// Every byte of a struct of `size` bytes and alignment `align` belongs to a row, or is the padding
// the compiler puts before a row to align it or at the end to round the size up to `align`.
constexpr LayoutCheck check_layout(std::span<const FieldInfo> rows, std::size_t size,
                                   std::size_t align) {
  if (rows.empty())
    return {LayoutError::kNoFields, 0};
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].offset < rows[i - 1].offset)
      return {LayoutError::kOutOfOrder, i};
  }
  std::size_t end = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const FieldInfo& f = rows[i];
    if (f.offset < end)
      return {LayoutError::kOverlap, i};
    if (f.offset != align_up(end, f.align))
      return {LayoutError::kUndescribed, i};
    if (f.offset + f.size > size)
      return {LayoutError::kOutside, i};
    for (std::size_t j = 0; j < i; ++j) {
      if (std::string_view(rows[j].name) == std::string_view(f.name))
        return {LayoutError::kDuplicateName, i};
    }
    end = f.offset + f.size;
  }
  if (size != align_up(end, align))
    return {LayoutError::kUndescribed, rows.size()};
  return {};
}

template <Described T>
constexpr LayoutCheck check_layout() {
  return check_layout(fields<T>(), sizeof(T), alignof(T));
}

template <Described T>
constexpr bool layout_complete() {
  return check_layout<T>().error == LayoutError::kNone;
}

// The bytes of `size` no row covers: the compiler's alignment padding once check_layout passes.
constexpr std::size_t padding_bytes(std::span<const FieldInfo> rows, std::size_t size) {
  std::size_t described = 0;
  for (const FieldInfo& f : rows)
    described += f.size;
  return size - described;
}

}  // namespace traverse::msg
