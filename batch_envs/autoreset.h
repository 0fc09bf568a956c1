#pragma once
// Autoreset modes, with Gymnasium 1.x semantics.

#include <string>

namespace shoal {

enum class AutoresetMode {
  // The terminal step returns the terminal obs with its real reward and flags; on the next
  // step that env resets, its action is ignored, reward 0 and both flags false.
  NextStep,
  // The env resets inside its terminal step: obs is the reset obs, the terminal obs goes to
  // final_observation with final_mask set.
  SameStep,
  // The caller resets finished envs with a mask; stepping a finished env is an error.
  Disabled,
};

const char* autoreset_name(AutoresetMode mode);
// "NextStep" | "SameStep" | "Disabled" (also lower case / snake case); InvalidArgument otherwise.
AutoresetMode parse_autoreset(const std::string& name);

}  // namespace shoal
