#include "batch_envs/env_spec.h"

namespace shoal {

std::size_t dtype_size(DType dtype) {
  switch (dtype) {
    case DType::UInt8:
      return 1;
    case DType::Int32:
      return 4;
    case DType::Float32:
      return 4;
  }
  return 0;
}

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::UInt8:
      return "uint8";
    case DType::Int32:
      return "int32";
    case DType::Float32:
      return "float32";
  }
  return "?";
}

int64_t ArraySpec::row_elems() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

}  // namespace shoal
