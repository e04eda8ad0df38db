// Descriptor rows the perception config files need beyond rcs::param (issue 25; docs/config.md
// "Parameters: one definition each"): keys the file must write, angles written in degrees for a
// member in radians, members of a nested struct, and a sub-table read through its own rows. They
// fill the same rcs::Param fields, so the generic reader, the docs table and the shipped-file
// check treat them as any other row. Start-up code only.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_like/rcs/config_params.hpp"

namespace traverse::perception::config_rows {

// Radians per degree: an angle row's member = file value x this.
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

namespace detail {

template <auto First, auto... Rest>
constexpr auto& member_at(auto& s) {
  if constexpr (sizeof...(Rest) == 0)
    return s.*First;
  else
    return member_at<Rest...>(s.*First);
}

// The struct a member path starts from.
template <auto... Path>
struct PathStart;
template <auto First, auto... Rest>
struct PathStart<First, Rest...> {
  using Type = rcs::params_detail::StructOf<First>;
};
template <auto... Path>
using StructOf = typename PathStart<Path...>::Type;

// The file's value is member / Scale. Present or not, the member is written back as value x
// Scale, as the loaders always did: an absent angle goes through the same degree round trip as
// before the rows (for Scale 1 the write is exact).
template <bool Required, double Scale, auto... Path>
bool read_number(const rcs::Param<StructOf<Path...>>& p, const rcs::ConfigTable& t,
                 StructOf<Path...>& s, rcs::ConfigError& error) {
  auto& member = member_at<Path...>(s);
  using T = std::remove_reference_t<decltype(member)>;
  double v = static_cast<double>(member) / Scale;
  const bool ok = Required ? t.required_number(p.key, p.min_number, p.max_number, v, error)
                           : t.optional_number(p.key, p.min_number, p.max_number, v, error);
  if (!ok)
    return false;
  member = static_cast<T>(v * Scale);
  return true;
}

// A scaled value is shown to 12 digits: 15 degrees read into radians and back is
// 14.999999999999998, which is not what the file says.
template <double Scale, auto... Path>
std::string number_value(const rcs::Param<StructOf<Path...>>&, const StructOf<Path...>& s) {
  const double v = static_cast<double>(member_at<Path...>(s)) / Scale;
  if constexpr (Scale == 1.0) {
    return rcs::params_detail::number_text(v);
  } else {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.12g", v);
    return rcs::params_detail::number_text(std::strtod(buffer, nullptr));
  }
}

template <auto Member>
bool read_required_integer(const rcs::Param<StructOf<Member>>& p, const rcs::ConfigTable& t,
                           StructOf<Member>& s, rcs::ConfigError& error) {
  std::int64_t v = 0;
  if (!t.required_integer<std::int64_t>(p.key, p.min_integer, p.max_integer, v, error))
    return false;
  s.*Member = static_cast<rcs::params_detail::TypeOf<Member>>(v);
  return true;
}

template <auto Member>
bool read_required_string(const rcs::Param<StructOf<Member>>& p, const rcs::ConfigTable& t,
                          StructOf<Member>& s, rcs::ConfigError& error) {
  return t.required_string(p.key, s.*Member, error);
}

template <class S>
std::string required_number_range(const rcs::Param<S>& p) {
  return rcs::params_detail::number_range(p) + ", required";
}
template <class S>
std::string required_integer_range(const rcs::Param<S>& p) {
  return rcs::params_detail::integer_range_of(p) + ", required";
}
template <class S>
std::string required_text_range(const rcs::Param<S>&) {
  return "text, required";
}

template <class S>
constexpr rcs::Param<S> number_row(std::string_view key, std::string_view unit, double min,
                                   double max, std::string_view meaning) {
  if (!(min <= max))
    rcs::params_detail::row_range_is_empty_or_does_not_fit_the_member();
  rcs::Param<S> p{};
  p.key = key;
  p.unit = unit;
  p.meaning = meaning;
  p.min_number = min;
  p.max_number = max;
  return p;
}

}  // namespace detail

// A floating-point member reached through Path (one member, or a struct member and then its
// member), optional, its file value = member / Scale.
template <double Scale, auto... Path>
constexpr rcs::Param<detail::StructOf<Path...>> scaled(std::string_view key, std::string_view unit,
                                                       double min, double max,
                                                       std::string_view meaning) {
  auto p = detail::number_row<detail::StructOf<Path...>>(key, unit, min, max, meaning);
  p.read = &detail::read_number<false, Scale, Path...>;
  p.value_text = &detail::number_value<Scale, Path...>;
  p.range_text = &rcs::params_detail::number_range<detail::StructOf<Path...>>;
  return p;
}

// A floating-point member of a nested struct: rows over S reach S::outer.inner.
template <auto... Path>
constexpr rcs::Param<detail::StructOf<Path...>> nested(std::string_view key, std::string_view unit,
                                                       double min, double max,
                                                       std::string_view meaning) {
  return scaled<1.0, Path...>(key, unit, min, max, meaning);
}

// An angle: degrees in the file, radians in the member.
template <auto Member>
constexpr rcs::Param<detail::StructOf<Member>> degrees(std::string_view key, double min, double max,
                                                       std::string_view meaning) {
  return scaled<kRadPerDeg, Member>(key, "deg", min, max, meaning);
}

// A floating-point member the file must write (Scale as above).
template <auto Member, double Scale = 1.0>
constexpr rcs::Param<detail::StructOf<Member>> required(std::string_view key, std::string_view unit,
                                                        double min, double max,
                                                        std::string_view meaning) {
  auto p = detail::number_row<detail::StructOf<Member>>(key, unit, min, max, meaning);
  p.read = &detail::read_number<true, Scale, Member>;
  p.value_text = &detail::number_value<Scale, Member>;
  p.range_text = &detail::required_number_range<detail::StructOf<Member>>;
  return p;
}

// An integer member the file must write (no scaling).
template <auto Member>
requires rcs::params_detail::Integer<rcs::params_detail::TypeOf<Member>>
constexpr rcs::Param<detail::StructOf<Member>> required_integer(std::string_view key,
                                                                std::string_view unit,
                                                                std::int64_t min, std::int64_t max,
                                                                std::string_view meaning) {
  auto p = rcs::param<Member>(key, unit, min, max, meaning);
  p.read = &detail::read_required_integer<Member>;
  p.range_text = &detail::required_integer_range<detail::StructOf<Member>>;
  return p;
}

// A std::string member the file must write.
template <auto Member>
constexpr rcs::Param<detail::StructOf<Member>> required_text(std::string_view key,
                                                             std::string_view meaning) {
  auto p = rcs::param<Member>(key, meaning);
  p.read = &detail::read_required_string<Member>;
  p.range_text = &detail::required_text_range<detail::StructOf<Member>>;
  return p;
}

}  // namespace traverse::perception::config_rows
