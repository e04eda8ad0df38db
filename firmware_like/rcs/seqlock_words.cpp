#include "firmware_like/rcs/seqlock_words.hpp"

#include <atomic>
#include <cstring>

namespace traverse::rcs {
namespace {

constexpr std::size_t kWord = sizeof(std::uintptr_t);

// ThreadSanitizer does not model standalone fences (GCC warns with -Wtsan), so under TSan the
// payload words carry the ordering themselves (release stores, acquire loads): equally correct,
// slower on ARM, free on x86. Plain builds use relaxed words between two fences.
#if defined(__SANITIZE_THREAD__)
constexpr bool kPayloadOrdered = true;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
constexpr bool kPayloadOrdered = true;
#else
constexpr bool kPayloadOrdered = false;
#endif
#else
constexpr bool kPayloadOrdered = false;
#endif

constexpr std::memory_order kPayloadStore =
    kPayloadOrdered ? std::memory_order_release : std::memory_order_relaxed;
constexpr std::memory_order kPayloadLoad =
    kPayloadOrdered ? std::memory_order_acquire : std::memory_order_relaxed;

}  // namespace

void store_words(std::uintptr_t* dst, const void* src, std::size_t bytes) {
  const auto* from = static_cast<const unsigned char*>(src);
  const std::size_t full = bytes / kWord;
  std::size_t i = 0;
  // Four words a step: the atomic accesses cannot be vectorised, but loop overhead can go.
  for (; i + 4 <= full; i += 4) {
    std::uintptr_t w[4];
    std::memcpy(w, from + i * kWord, sizeof(w));
    std::atomic_ref<std::uintptr_t>(dst[i]).store(w[0], kPayloadStore);
    std::atomic_ref<std::uintptr_t>(dst[i + 1]).store(w[1], kPayloadStore);
    std::atomic_ref<std::uintptr_t>(dst[i + 2]).store(w[2], kPayloadStore);
    std::atomic_ref<std::uintptr_t>(dst[i + 3]).store(w[3], kPayloadStore);
  }
  for (; i < full; ++i) {
    std::uintptr_t word;
    std::memcpy(&word, from + i * kWord, kWord);
    std::atomic_ref<std::uintptr_t>(dst[i]).store(word, kPayloadStore);
  }
  if (const std::size_t tail = bytes % kWord; tail != 0) {
    std::uintptr_t word = 0;
    std::memcpy(&word, from + full * kWord, tail);
    std::atomic_ref<std::uintptr_t>(dst[full]).store(word, kPayloadStore);
  }
}

void load_words(std::uintptr_t* dst, const std::uintptr_t* src, std::size_t words) {
  // atomic_ref needs a non-const object; the words are only loaded.
  auto* from = const_cast<std::uintptr_t*>(src);
  std::size_t i = 0;
  for (; i + 4 <= words; i += 4) {
    dst[i] = std::atomic_ref<std::uintptr_t>(from[i]).load(kPayloadLoad);
    dst[i + 1] = std::atomic_ref<std::uintptr_t>(from[i + 1]).load(kPayloadLoad);
    dst[i + 2] = std::atomic_ref<std::uintptr_t>(from[i + 2]).load(kPayloadLoad);
    dst[i + 3] = std::atomic_ref<std::uintptr_t>(from[i + 3]).load(kPayloadLoad);
  }
  for (; i < words; ++i)
    dst[i] = std::atomic_ref<std::uintptr_t>(from[i]).load(kPayloadLoad);
}

void fence_after_sequence_odd() {
  if constexpr (!kPayloadOrdered)
    std::atomic_thread_fence(std::memory_order_release);
}

void fence_before_sequence_check() {
  if constexpr (!kPayloadOrdered)
    std::atomic_thread_fence(std::memory_order_acquire);
}

}  // namespace traverse::rcs
