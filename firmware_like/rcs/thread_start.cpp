// See thread_start.hpp.
#include "firmware_like/rcs/thread_start.hpp"

#include <semaphore.h>

#include <cerrno>

namespace traverse::rcs {

// Initial-exec: the flag lives in the executable's static TLS block, so the allocation counter
// reading it inside malloc never makes the dynamic linker allocate a TLS block (which would
// recurse into malloc).
__attribute__((tls_model("initial-exec"))) thread_local bool g_helper_thread = false;

void mark_helper_thread() {
  g_helper_thread = true;
}

namespace {

struct Launch {
  void* (*entry)(void*) = nullptr;
  void* arg = nullptr;
  sem_t started;
};

void* launch_entry(void* launch_ptr) {
  auto* launch = static_cast<Launch*>(launch_ptr);
  // Copied out first: the launch lives on the starter's stack and is gone once it is posted.
  void* (*entry)(void*) = launch->entry;
  void* arg = launch->arg;
  sem_post(&launch->started);
  return entry(arg);
}

}  // namespace

int start_thread_and_wait(pthread_t& thread, const pthread_attr_t* attr, void* (*entry)(void*),
                          void* arg) {
  Launch launch;
  launch.entry = entry;
  launch.arg = arg;
  if (sem_init(&launch.started, 0, 0) != 0)
    return errno;
  const int rc = pthread_create(&thread, attr, &launch_entry, &launch);
  if (rc == 0) {
    while (sem_wait(&launch.started) != 0 && errno == EINTR) {
    }
  }
  // glibc's sem_post touches nothing after waking the waiter, so destroying it here is safe.
  sem_destroy(&launch.started);
  return rc;
}

}  // namespace traverse::rcs
