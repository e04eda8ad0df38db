// Character classes for the text protocols at the vehicle boundary (NMEA, candump logs, DBC):
// locale-free and constexpr, unlike <cctype>, so parsers behave the same on every board.
#pragma once

namespace traverse::rcs {

constexpr bool is_decimal_digit(char c) {
  return c >= '0' && c <= '9';
}

// 0..15 for a hexadecimal digit of either case, -1 for anything else.
constexpr int hex_digit_value(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  return -1;
}

}  // namespace traverse::rcs
