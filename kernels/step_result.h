#pragma once

namespace shoal {

// What an env's step kernel returns for one env; the runner adds time limits and statistics.
struct StepResult {
  float reward;
  bool terminated;
};

}  // namespace shoal
