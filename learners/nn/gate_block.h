#pragma once
// The parameters of one block of recurrent gates, registered the same way by the GRU and the
// LSTM: input weights (rows x in), recurrent weights (rows x hidden) and a bias (rows x 1).

#include <cstdint>
#include <string>

#include "learners/nn/tensor.h"

namespace shoal::nn {

struct GateBlock {
  TensorInfo wx, wh, b;
  // The weights' layout indices, which seed their initialisation.
  std::uint32_t wx_index = 0, wh_index = 0;
};

// Adds "<name>.<wx>", "<name>.<wh>" and "<name>.<b>" to the layout, in that order.
GateBlock add_gate_block(ParamLayout& layout, const std::string& name, const char* wx,
                         const char* wh, const char* b, std::int64_t rows, std::int64_t in,
                         std::int64_t hidden);

}  // namespace shoal::nn
