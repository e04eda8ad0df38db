// One start-up allocation cut into the matchers' buffers (DESIGN.md section 3: fixed memory sized
// at start-up): each piece starts on a 64-byte line, so SIMD loads never split a cache line.
#pragma once

#include <cstddef>
#include <cstdint>

namespace traverse::perception {

// The next `count` elements of T at `cursor`, which moves on to the next 64-byte boundary.
template <class T>
T* carve(std::uint8_t*& cursor, std::size_t count) {
  T* p = reinterpret_cast<T*>(cursor);
  cursor += (count * sizeof(T) + 63) / 64 * 64;
  return p;
}

}  // namespace traverse::perception
