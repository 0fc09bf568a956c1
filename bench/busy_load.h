#pragma once
// Competing busy processes for `shoal bench --load N`: the figure "2 threads beside one other
// busy process" as one command. Each child spins on a core until the BusyLoad is destroyed
// (or the parent dies: the children ask the kernel for SIGKILL then).

#include <sys/types.h>

#include <vector>

namespace shoal {

class BusyLoad {
 public:
  explicit BusyLoad(int processes);
  ~BusyLoad();
  BusyLoad(const BusyLoad&) = delete;
  BusyLoad& operator=(const BusyLoad&) = delete;

  int processes() const { return static_cast<int>(children_.size()); }

 private:
  void stop();
  std::vector<pid_t> children_;
};

}  // namespace shoal
