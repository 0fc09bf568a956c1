#include "bench/busy_load.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/error.h"

namespace shoal {

BusyLoad::BusyLoad(int processes) {
  if (processes < 0)
    throw InvalidArgument("load = " + std::to_string(processes) + ", expected >= 0");
  for (int i = 0; i < processes; ++i) {
    const pid_t pid = fork();
    if (pid < 0) {
      const int err = errno;
      stop();
      throw Error("load: fork failed: " + std::string(std::strerror(err)));
    }
    if (pid == 0) {
      // The child touches nothing of the parent's (no allocation, no OpenMP): it spins.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      volatile unsigned long spin = 0;
      for (;;) spin = spin + 1;
    }
    children_.push_back(pid);
  }
}

BusyLoad::~BusyLoad() { stop(); }

void BusyLoad::stop() {
  for (pid_t pid : children_) kill(pid, SIGKILL);
  for (pid_t pid : children_) waitpid(pid, nullptr, 0);
  children_.clear();
}

}  // namespace shoal
