// See allocation_counter.hpp. The counter is a relaxed atomic: counting must itself never
// allocate or lock, and every thread's allocations count.
#include "firmware_like/rcs/allocation_counter.hpp"

#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace traverse::rcs {
// thread_start.cpp: the flag mark_helper_thread sets.
extern __attribute__((tls_model("initial-exec"))) thread_local bool g_helper_thread;
}  // namespace traverse::rcs

namespace {
std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_helper_allocations{0};
inline void count_one() {
  // The helper count first: control_allocation_count() reads it first, so it never goes negative.
  if (traverse::rcs::g_helper_thread)
    g_helper_allocations.fetch_add(1, std::memory_order_relaxed);
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace traverse::rcs {
std::uint64_t allocation_count() {
  return g_allocations.load(std::memory_order_relaxed);
}
std::uint64_t helper_allocation_count() {
  return g_helper_allocations.load(std::memory_order_relaxed);
}
}  // namespace traverse::rcs

// GCC says so with __SANITIZE_*__, clang with __has_feature.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define TRAVERSE_UNDER_SANITIZER 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TRAVERSE_UNDER_SANITIZER 1
#endif

#if defined(TRAVERSE_UNDER_SANITIZER)

// Part of the sanitizer runtime's public interface; GCC ships no header for it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t) {
  count_one();
}
void on_free(const volatile void*) {}
// Installed before main() runs; the sanitizer calls it for malloc and operator new alike.
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace

extern "C" std::size_t __sanitizer_get_current_allocated_bytes();

namespace traverse::rcs {
std::uint64_t heap_bytes_in_use() {
  return __sanitizer_get_current_allocated_bytes();
}
}  // namespace traverse::rcs

#else

namespace traverse::rcs {
std::uint64_t heap_bytes_in_use() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<std::uint64_t>(info.uordblks) + static_cast<std::uint64_t>(info.hblkhd);
}
}  // namespace traverse::rcs

// glibc's allocator under its internal names: the replacements forward here, so memory from
// any of them can be freed by any other.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);

void* malloc(std::size_t size) {
  count_one();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count_one();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count_one();
  return __libc_realloc(p, size);
}
void free(void* p) {
  __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
void* valloc(std::size_t size) {
  count_one();
  return __libc_valloc(size);
}
void* pvalloc(std::size_t size) {
  count_one();
  return __libc_pvalloc(size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0)
    return EINVAL;
  count_one();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr)
    return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"

namespace {
void* checked_new(std::size_t size) {
  count_one();
  void* p = __libc_malloc(size == 0 ? 1 : size);
  if (p == nullptr)
    throw std::bad_alloc();
  return p;
}
void* checked_new_aligned(std::size_t size, std::align_val_t alignment) {
  count_one();
  void* p = __libc_memalign(static_cast<std::size_t>(alignment), size == 0 ? 1 : size);
  if (p == nullptr)
    throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) {
  return checked_new(size);
}
void* operator new[](std::size_t size) {
  return checked_new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count_one();
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  count_one();
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t a) {
  return checked_new_aligned(size, a);
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return checked_new_aligned(size, a);
}
void operator delete(void* p) noexcept {
  __libc_free(p);
}
void operator delete[](void* p) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  __libc_free(p);
}

#endif
