// See thread_start.hpp.
#include "firmware_like/rcs/thread_start.hpp"

#include <semaphore.h>

#include <cerrno>

namespace traverse::rcs {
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
