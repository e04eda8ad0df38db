// The copy primitives of a sequence lock (DESIGN.md section 4: channels, and the shared-memory
// camera frames of drivers/camera): word-sized atomic stores and loads, so that a reader racing
// the writer is no data race in the C++ model (whether the words belong together is the sequence
// counter's business), and the two fences around them. One implementation for every seqlock.
#pragma once

#include <cstddef>
#include <cstdint>

namespace traverse::rcs {

// Stores `bytes` from `src` into whole words at `dst`; a last partial word is zero-padded.
// Allocation-free.
void store_words(std::uintptr_t* dst, const void* src, std::size_t bytes);
// Loads `words` whole words from `src` into `dst`. Allocation-free.
void load_words(std::uintptr_t* dst, const std::uintptr_t* src, std::size_t words);

// The writer, after making the sequence odd and before the payload stores.
void fence_after_sequence_odd();
// The reader, after the payload loads and before it re-reads the sequence.
void fence_before_sequence_check();

}  // namespace traverse::rcs
