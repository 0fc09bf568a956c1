#pragma once

namespace shoal {

// What an env's step kernel returns for one env; the runner adds time limits and statistics.
struct StepResult {
  float reward;
  bool terminated;
  bool truncated = false;  // the env's own time limit (the runner adds max_episode_steps)
};

}  // namespace shoal
