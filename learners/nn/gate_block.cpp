#include "learners/nn/gate_block.h"

namespace shoal::nn {

GateBlock add_gate_block(ParamLayout& layout, const std::string& name, const char* wx,
                         const char* wh, const char* b, std::int64_t rows, std::int64_t in,
                         std::int64_t hidden) {
  GateBlock g;
  g.wx_index = static_cast<std::uint32_t>(layout.add(name + "." + wx, rows, in));
  g.wh_index = static_cast<std::uint32_t>(layout.add(name + "." + wh, rows, hidden));
  g.wx = layout.tensor(g.wx_index);
  g.wh = layout.tensor(g.wh_index);
  g.b = layout.tensor(layout.add(name + "." + b, rows, 1));
  return g;
}

}  // namespace shoal::nn
