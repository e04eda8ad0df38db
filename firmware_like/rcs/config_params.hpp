// One definition per parameter (issue 25; DESIGN.md section 4; docs/config.md "Parameters"): a
// config struct's parameters are declared once, as descriptor rows, and one generic reader, the
// docs table and the shipped-file check all work from those rows. The idea is PX4's
// DEFINE_PARAMETERS metadata. Start-up code only (it uses std::string and std::vector).
//
// A row names the TOML key, the struct member, the unit, the range and a one-line meaning. The
// default is the member's initializer: it is read from a default-constructed struct, never
// written in a row. A section is a [table] whose rows act on one member of the config struct (or
// on the struct itself), so one row table serves every table of that type:
//
//   constexpr rcs::Param<SetConfig> kSetParams[] = {
//       rcs::param<&SetConfig::count>("count", "", 1, 95, "arcs in the set, odd"),
//       rcs::param<&SetConfig::speed_mps>("speed_mps", "m/s", 0.05, 5.0, "fastest arc"),
//       rcs::param<&SetConfig::turn>("turn", "also turn in place"),              // bool
//       rcs::param<&SetConfig::fit>("fit", kFitNames, "sub-pixel fit"),           // enum
//   };
//   bool check_set(const SetConfig& s, const Config&, const rcs::ConfigTable& t,
//                  rcs::ConfigError& error);   // a cross-field rule, run after the table is read
//   constexpr rcs::Section<Config> kConfigParams[] = {
//       rcs::section<&Config::normal, check_set>("trajectories", kSetParams),
//       rcs::section<&Config::corridor, check_set>("corridor", kSetParams),
//       rcs::section<Config>("limits", kLimitParams),  // rows on Config's own members
//       rcs::section<Config>("", kTopParams),          // keys at the top of the file
//   };
//   bool load_config(const std::string& path, Config& out, rcs::ConfigError& error) {
//     return rcs::load_params(path, kConfigParams, out, error);
//   }
//
// Reading keeps the rules every loader had: unknown keys are refused (listing the allowed ones),
// present keys are range checked, absent keys keep the value `out` already holds, and on any
// error `out` is untouched and `error` reads "file:line:column: key 'name': reason".
#pragma once

#include <charconv>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "firmware_like/rcs/config_file.hpp"

namespace traverse::rcs {

// One parameter as the docs show it; `value` is written as it would be in the TOML file.
struct ParamDoc {
  std::string key;  // "table.key" (just "key" at the top level of the file)
  std::string unit;
  std::string range;
  std::string value;
  std::string meaning;
};

// One descriptor row over struct S. Make rows with rcs::param<&S::member>(...) below.
template <class S>
struct Param {
  std::string_view key;
  std::string_view unit;
  std::string_view meaning;
  double min_number = 0.0;  // floating-point members
  double max_number = 0.0;
  std::int64_t min_integer = 0;  // integer members, in the file's unit
  std::int64_t max_integer = 0;
  std::int64_t member_per_file_unit = 1;      // integer members: member = file value x this
  std::span<const std::string_view> choices;  // enum members: the names, in enum order
  bool (*read)(const Param&, const ConfigTable&, S&, ConfigError&) = nullptr;
  std::string (*value_text)(const Param&, const S&) = nullptr;
  std::string (*range_text)(const Param&) = nullptr;
};

// One [table] of the file (empty name: the top level) with the rows that fill it. Make sections
// with rcs::section<...>(...) below.
template <class Top>
struct Section {
  std::string_view name;
  const void* rows = nullptr;  // Param<Sub>[count]; typed again by the functions below
  std::size_t count = 0;
  bool (*read)(const Section&, const ConfigTable&, Top&, ConfigError&) = nullptr;
  void (*describe)(const Section&, const Top&, std::vector<ParamDoc>&) = nullptr;
  void (*keys)(const Section&, std::vector<std::string_view>&) = nullptr;
};

namespace params_detail {

template <class M>
struct MemberOf;
template <class S, class T>
struct MemberOf<T S::*> {
  using Struct = S;
  using Type = T;
};
template <auto Member>
using StructOf = typename MemberOf<decltype(Member)>::Struct;
template <auto Member>
using TypeOf = typename MemberOf<decltype(Member)>::Type;

template <class T>
concept Integer = std::is_integral_v<T> && !std::is_same_v<T, bool>;

// Never defined: a row whose range is empty, or does not fit its member, calls it while the
// constexpr row table is evaluated, so the mistake is a compile error, not a silent wrap.
void row_range_is_empty_or_does_not_fit_the_member();

template <class T>
constexpr bool fits(std::int64_t v, std::int64_t scale) {
  if (v < INT64_MIN / scale || v > INT64_MAX / scale)
    return false;
  const std::int64_t scaled = v * scale;
  if constexpr (std::is_signed_v<T>)
    return scaled >= std::numeric_limits<T>::min() && scaled <= std::numeric_limits<T>::max();
  else
    return scaled >= 0 && static_cast<std::uint64_t>(scaled) <= std::numeric_limits<T>::max();
}

std::string number_text(double v);        // shortest text that reads back as v
std::string number_text(float v);         // the same for a float member (0.8, not 0.800000011...)
std::string range_number_text(double v);  // as the range errors print it (%g)
std::string integer_range(std::int64_t min, std::int64_t max);
std::string choices_text(std::span<const std::string_view> choices);
std::string dotted(std::string_view section, std::string_view key);

template <auto Member>
bool read_number(const Param<StructOf<Member>>& p, const ConfigTable& t, StructOf<Member>& s,
                 ConfigError& error) {
  double v = static_cast<double>(s.*Member);
  if (!t.optional_number(p.key, p.min_number, p.max_number, v, error))
    return false;
  if (t.has(p.key))
    s.*Member = static_cast<TypeOf<Member>>(v);
  return true;
}

template <auto Member>
bool read_integer(const Param<StructOf<Member>>& p, const ConfigTable& t, StructOf<Member>& s,
                  ConfigError& error) {
  std::int64_t v = 0;
  if (!t.optional_integer<std::int64_t>(p.key, p.min_integer, p.max_integer, v, error))
    return false;
  if (t.has(p.key))
    s.*Member = static_cast<TypeOf<Member>>(v * p.member_per_file_unit);
  return true;
}

template <auto Member>
bool read_bool(const Param<StructOf<Member>>& p, const ConfigTable& t, StructOf<Member>& s,
               ConfigError& error) {
  return t.optional_bool(p.key, s.*Member, error);
}

template <auto Member>
bool read_string(const Param<StructOf<Member>>& p, const ConfigTable& t, StructOf<Member>& s,
                 ConfigError& error) {
  return t.optional_string(p.key, s.*Member, error);
}

template <auto Member>
bool read_choice(const Param<StructOf<Member>>& p, const ConfigTable& t, StructOf<Member>& s,
                 ConfigError& error) {
  std::size_t index = 0;
  if (!t.optional_choice(p.key, p.choices, index, error))
    return false;
  if (t.has(p.key))
    s.*Member = static_cast<TypeOf<Member>>(index);
  return true;
}

template <auto Member>
std::string number_value(const Param<StructOf<Member>>&, const StructOf<Member>& s) {
  return number_text(s.*Member);
}
template <auto Member>
std::string integer_value(const Param<StructOf<Member>>& p, const StructOf<Member>& s) {
  return std::to_string(static_cast<std::int64_t>(s.*Member) / p.member_per_file_unit);
}
template <auto Member>
std::string bool_value(const Param<StructOf<Member>>&, const StructOf<Member>& s) {
  return s.*Member ? "true" : "false";
}
template <auto Member>
std::string string_value(const Param<StructOf<Member>>&, const StructOf<Member>& s) {
  return rcs::quoted(s.*Member);
}
template <auto Member>
std::string choice_value(const Param<StructOf<Member>>& p, const StructOf<Member>& s) {
  const auto index = static_cast<std::size_t>(s.*Member);
  return index < p.choices.size() ? rcs::quoted(p.choices[index]) : "(not a choice)";
}

template <class S>
std::string number_range(const Param<S>& p) {
  return range_number_text(p.min_number) + ".." + range_number_text(p.max_number);
}
template <class S>
std::string integer_range_of(const Param<S>& p) {
  return integer_range(p.min_integer, p.max_integer);
}
template <class S>
std::string bool_range(const Param<S>&) {
  return "true, false";
}
template <class S>
std::string string_range(const Param<S>&) {
  return "text";
}
template <class S>
std::string choice_range(const Param<S>& p) {
  return choices_text(p.choices);
}

// The sub-struct a section's rows act on.
template <auto Member, class Top>
auto& sub_of(Top& top) {
  if constexpr (std::is_member_object_pointer_v<decltype(Member)>)
    return top.*Member;
  else
    return top;
}

template <class Top, class Sub, auto Member, auto Check>
bool read_section(const Section<Top>& section, const ConfigTable& table, Top& top,
                  ConfigError& error) {
  const auto* rows = static_cast<const Param<Sub>*>(section.rows);
  Sub& sub = sub_of<Member>(top);
  for (std::size_t i = 0; i < section.count; ++i) {
    if (!rows[i].read(rows[i], table, sub, error))
      return false;
  }
  if constexpr (!std::is_same_v<decltype(Check), std::nullptr_t>)
    return Check(static_cast<const Sub&>(sub), static_cast<const Top&>(top), table, error);
  return true;
}

template <class Top, class Sub, auto Member>
void describe_section(const Section<Top>& section, const Top& top, std::vector<ParamDoc>& out) {
  const auto* rows = static_cast<const Param<Sub>*>(section.rows);
  const Sub& sub = sub_of<Member>(top);
  for (std::size_t i = 0; i < section.count; ++i) {
    out.push_back(ParamDoc{dotted(section.name, rows[i].key), std::string(rows[i].unit),
                           rows[i].range_text(rows[i]), rows[i].value_text(rows[i], sub),
                           std::string(rows[i].meaning)});
  }
}

template <class Top, class Sub>
void section_keys(const Section<Top>& section, std::vector<std::string_view>& out) {
  const auto* rows = static_cast<const Param<Sub>*>(section.rows);
  for (std::size_t i = 0; i < section.count; ++i)
    out.push_back(rows[i].key);
}

// The identity "member" of a section whose rows act on the config struct itself.
struct Whole {};

}  // namespace params_detail

// ---- Rows ----

// A floating-point member: the file may write 1 for 1.0; NaN and values outside min..max fail.
template <auto Member>
requires std::floating_point<params_detail::TypeOf<Member>>
constexpr Param<params_detail::StructOf<Member>> param(std::string_view key, std::string_view unit,
                                                       double min, double max,
                                                       std::string_view meaning) {
  using S = params_detail::StructOf<Member>;
  if (!(min <= max))
    params_detail::row_range_is_empty_or_does_not_fit_the_member();
  Param<S> p{};
  p.key = key;
  p.unit = unit;
  p.meaning = meaning;
  p.min_number = min;
  p.max_number = max;
  p.read = &params_detail::read_number<Member>;
  p.value_text = &params_detail::number_value<Member>;
  p.range_text = &params_detail::number_range<S>;
  return p;
}

// An integer member (any width; unsigned 64-bit takes 0..INT64_MAX, TOML's integers being
// signed). min and max are in the file's unit; `member_per_file_unit` scales a file value into
// the member, e.g. kNanosPerMilli for a rcs::Nanos member written in milliseconds.
template <auto Member>
requires params_detail::Integer<params_detail::TypeOf<Member>>
constexpr Param<params_detail::StructOf<Member>> param(std::string_view key, std::string_view unit,
                                                       std::int64_t min, std::int64_t max,
                                                       std::string_view meaning,
                                                       std::int64_t member_per_file_unit = 1) {
  using S = params_detail::StructOf<Member>;
  using T = params_detail::TypeOf<Member>;
  if (min > max || member_per_file_unit < 1 || !params_detail::fits<T>(min, member_per_file_unit) ||
      !params_detail::fits<T>(max, member_per_file_unit)) {
    params_detail::row_range_is_empty_or_does_not_fit_the_member();
  }
  Param<S> p{};
  p.key = key;
  p.unit = unit;
  p.meaning = meaning;
  p.min_integer = min;
  p.max_integer = max;
  p.member_per_file_unit = member_per_file_unit;
  p.read = &params_detail::read_integer<Member>;
  p.value_text = &params_detail::integer_value<Member>;
  p.range_text = &params_detail::integer_range_of<S>;
  return p;
}

// A bool member (true or false), or a std::string member (any text).
template <auto Member>
requires std::same_as < params_detail::TypeOf<Member>,
bool > || std::same_as<params_detail::TypeOf<Member>,
                       std::string> constexpr Param<params_detail::StructOf<Member>>
          param(std::string_view key, std::string_view meaning) {
  using S = params_detail::StructOf<Member>;
  Param<S> p{};
  p.key = key;
  p.meaning = meaning;
  if constexpr (std::same_as<params_detail::TypeOf<Member>, bool>) {
    p.read = &params_detail::read_bool<Member>;
    p.value_text = &params_detail::bool_value<Member>;
    p.range_text = &params_detail::bool_range<S>;
  } else {
    p.read = &params_detail::read_string<Member>;
    p.value_text = &params_detail::string_value<Member>;
    p.range_text = &params_detail::string_range<S>;
  }
  return p;
}

// An enum (or index) member written as one of `choices`: choices[i] is the value i.
template <auto Member>
requires std::is_enum_v<params_detail::TypeOf<Member>> ||
    params_detail::Integer<params_detail::TypeOf<Member>>
constexpr Param<params_detail::StructOf<Member>> param(std::string_view key,
                                                       std::span<const std::string_view> choices,
                                                       std::string_view meaning) {
  using S = params_detail::StructOf<Member>;
  Param<S> p{};
  p.key = key;
  p.meaning = meaning;
  p.choices = choices;
  p.read = &params_detail::read_choice<Member>;
  p.value_text = &params_detail::choice_value<Member>;
  p.range_text = &params_detail::choice_range<S>;
  return p;
}

// ---- Sections ----

// A cross-field rule over a section's struct, run right after that section's keys were read (only
// when the section is in the file): set `error` with table.error_at(key, reason) and return false.
template <class Sub, class Top>
using ParamCheck = bool (*)(const Sub& section, const Top& config, const ConfigTable& table,
                            ConfigError& error);

// [name] fills member `Member` of the config struct with `rows`.
template <auto Member, auto Check = nullptr>
requires std::is_member_object_pointer_v<decltype(Member)>
constexpr Section<params_detail::StructOf<Member>> section(
    std::string_view name, std::span<const Param<params_detail::TypeOf<Member>>> rows) {
  using Top = params_detail::StructOf<Member>;
  using Sub = params_detail::TypeOf<Member>;
  static_assert(std::is_same_v<decltype(Check), std::nullptr_t> ||
                    std::is_convertible_v<decltype(Check), ParamCheck<Sub, Top>>,
                "the check must be bool(const Sub&, const Top&, const ConfigTable&, ConfigError&)");
  return Section<Top>{name,
                      rows.data(),
                      rows.size(),
                      &params_detail::read_section<Top, Sub, Member, Check>,
                      &params_detail::describe_section<Top, Sub, Member>,
                      &params_detail::section_keys<Top, Sub>};
}

// [name] fills members of the config struct itself (empty name: keys at the top of the file).
template <class Top, auto Check = nullptr>
constexpr Section<Top> section(std::string_view name, std::span<const Param<Top>> rows) {
  static_assert(std::is_same_v<decltype(Check), std::nullptr_t> ||
                    std::is_convertible_v<decltype(Check), ParamCheck<Top, Top>>,
                "the check must be bool(const Top&, const Top&, const ConfigTable&, ConfigError&)");
  return Section<Top>{name,
                      rows.data(),
                      rows.size(),
                      &params_detail::read_section<Top, Top, params_detail::Whole{}, Check>,
                      &params_detail::describe_section<Top, Top, params_detail::Whole{}>,
                      &params_detail::section_keys<Top, Top>};
}

// ---- The generic reader ----

// The keys allowed at the top of the file: top-level rows and section names, in table order.
template <class Top, std::size_t N>
std::vector<std::string_view> top_level_keys(std::span<const Section<Top>, N> sections) {
  std::vector<std::string_view> keys;
  for (const Section<Top>& s : sections) {
    if (s.name.empty())
      s.keys(s, keys);
    else
      keys.push_back(s.name);
  }
  return keys;
}

// Reads every section of `root` into `out` (see the top of this file for the rules).
template <class Top>
bool read_params(const ConfigTable& root,
                 std::type_identity_t<std::span<const Section<Top>>> sections, Top& out,
                 ConfigError& error) {
  if (!root.check_keys(top_level_keys(sections), error))
    return false;
  Top config = out;
  for (const Section<Top>& s : sections) {
    ConfigTable table = root;
    if (!s.name.empty()) {
      if (!root.has(s.name))
        continue;
      if (!root.required_table(s.name, table, error))
        return false;
      std::vector<std::string_view> keys;
      s.keys(s, keys);
      if (!table.check_keys(keys, error))
        return false;
    }
    if (!s.read(s, table, config, error))
      return false;
  }
  out = config;
  return true;
}

// The load/parse pair every loader's public functions forward to.
template <class Top>
bool load_params(const std::string& path,
                 std::type_identity_t<std::span<const Section<Top>>> sections, Top& out,
                 ConfigError& error) {
  ConfigDocument document;
  return document.load_file(path, error) && read_params(document.root(), sections, out, error);
}
template <class Top>
bool parse_params(std::string_view text, const std::string& source_name,
                  std::type_identity_t<std::span<const Section<Top>>> sections, Top& out,
                  ConfigError& error) {
  ConfigDocument document;
  return document.parse(text, source_name, error) &&
         read_params(document.root(), sections, out, error);
}

// ---- Docs and shipped files ----

// Every parameter with its value in `values` (a default-constructed struct gives the defaults).
template <class Top>
std::vector<ParamDoc> describe_params(std::type_identity_t<std::span<const Section<Top>>> sections,
                                      const Top& values) {
  std::vector<ParamDoc> docs;
  for (const Section<Top>& s : sections)
    s.describe(s, values, docs);
  return docs;
}

// "table.key" of every row, in table order: the keys a shipped TOML file must write.
template <class Top, std::size_t N>
std::vector<std::string> param_keys(std::span<const Section<Top>, N> sections) {
  std::vector<std::string> keys;
  for (const ParamDoc& d : describe_params(sections, Top{}))
    keys.push_back(d.key);
  return keys;
}

// The markdown table docs/config.md shows: key, unit, range, default (from Top{}), the value the
// shipped file sets (`shipped`) and the meaning.
std::string params_markdown(std::span<const ParamDoc> defaults, std::span<const ParamDoc> shipped);

// The rows' keys that `document` does not write, as "table.key".
std::vector<std::string> absent_keys(const ConfigTable& root, std::span<const ParamDoc> rows);

// The text between "<!-- params:NAME begin -->" and "<!-- params:NAME end -->" lines of a docs
// page, without the marker lines; false when the markers are missing.
bool marked_block(std::string_view page, std::string_view name, std::string& out);

// Everything wrong between a struct's rows, a TOML file and a docs page, one problem a line; empty
// when they agree: the file must load, write every row's key (unknown keys fail the load), and the
// page's block NAME must be params_markdown() of the defaults and the file's values.
template <class Top, std::size_t N>
std::string param_file_problems(std::span<const Section<Top>, N> sections, std::string_view toml,
                                const std::string& toml_name, std::string_view docs_page,
                                std::string_view block_name) {
  std::string problems;
  ConfigDocument document;
  ConfigError error;
  Top shipped{};
  if (!document.parse(toml, toml_name, error) ||
      !read_params(document.root(), sections, shipped, error)) {
    return error.to_string() + "\n";
  }
  const std::vector<ParamDoc> defaults = describe_params(sections, Top{});
  for (const std::string& key : absent_keys(document.root(), defaults))
    problems += toml_name + ": no value for parameter '" + key + "'\n";
  const std::string table = params_markdown(defaults, describe_params(sections, shipped));
  std::string block;
  const std::string markers = "<!-- params:" + std::string(block_name) + " begin/end -->";
  if (!marked_block(docs_page, block_name, block))
    problems += "docs: no " + markers + " block; it should hold:\n" + table;
  else if (block != table)
    problems += "docs: the " + markers + " block is not the rows' table; it should read:\n" + table;
  return problems;
}

}  // namespace traverse::rcs
