#include "batch_envs/autoreset.h"

#include "core/error.h"

namespace shoal {

const char* autoreset_name(AutoresetMode mode) {
  switch (mode) {
    case AutoresetMode::NextStep:
      return "NextStep";
    case AutoresetMode::SameStep:
      return "SameStep";
    case AutoresetMode::Disabled:
      return "Disabled";
  }
  return "?";
}

AutoresetMode parse_autoreset(const std::string& name) {
  if (name == "NextStep" || name == "next_step" || name == "nextstep")
    return AutoresetMode::NextStep;
  if (name == "SameStep" || name == "same_step" || name == "samestep")
    return AutoresetMode::SameStep;
  if (name == "Disabled" || name == "disabled") return AutoresetMode::Disabled;
  throw InvalidArgument("autoreset mode '" + name + "', expected NextStep, SameStep or Disabled");
}

}  // namespace shoal
