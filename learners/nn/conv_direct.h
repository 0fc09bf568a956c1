#pragma once
// Conv2d's layer computed straight from the image: no im2col matrix, no GEMM packing.
//
// Each sample is first copied into a zero-padded image, so that every kernel tap of every output
// pixel is inside it and the loops need no bounds checks. Then:
// - forward: a block of output pixels, consecutive in row-major order (it may go on into the next
//   row), keeps out_channels accumulators each in registers while the (ky, kx, c) taps stream
//   past; the weight's column for one tap is out_channels contiguous floats, loaded once for the
//   whole block;
// - weight gradient: a block of consecutive taps in (ky, kx, c) order (it may span kernel rows)
//   keeps their out_channels-wide gradient columns in registers over all output pixels of a
//   sample;
// - input gradient: the weight transposed per tap (in_channels fastest) is multiplied by each
//   pixel's output gradient and added into the padded gradient image, which is then cropped. A
//   block of pixels of one output row takes one to four taps at a time, so that a short block
//   still runs enough independent fma chains.
// Blocks are at most 6 pixels or 6 taps with AVX-512 (channels a multiple of 16), 2 pixels or 3
// taps with AVX2, split as evenly as possible (14 pixels go as 5 5 4).
// With im2col the conv encoder kept 255 KB of patch matrices per sample for backward; this keeps
// nothing beyond the layer's input.
//
// Every output element is summed in one fixed order, whatever the batch: forward starts from the
// bias and adds the taps in (ky, kx, c) order; the weight gradient adds one sample's pixels in
// row-major order into an accumulator started at zero, then that into the gradient, sample by
// sample. Neither depends on the blocks. The input gradient sums each (pixel, tap) product over
// out_channels from zero and adds it into the padded image: output rows top to bottom, each
// row's pixels in blocks of its own (split as above), a block's taps in (ky, kx) order, a tap's
// pixels left to right; its bits thus depend on the block size, i.e. on the ISA (tests/learners/
// golden_hashes.json keeps one set per ISA). tests/learners/nn/conv_direct_test.cpp checks the
// forward and weight-gradient recipes bit for bit, and the input gradient against the im2col
// path and finite differences.

#include <cstdint>
#include <vector>

#include "learners/nn/conv2d.h"
#include "learners/nn/tensor.h"

namespace shoal::nn {

// The buffers of one layer's direct kernels, reused from call to call (one per layer and thread).
struct ConvScratch {
  std::vector<float> padded;   // one zero-padded input image; its border stays zero
  std::vector<float> dpadded;  // the gradient of the padded image
  std::vector<float> wt;       // the weight per tap as (out_channels x in_channels), c fastest
  std::vector<float> wt_of;    // the weight that wt was transposed from
};

// Whether conv's shape suits the direct kernels: out_channels a multiple of 8 and at most 32, and
// for the input gradient in_channels a multiple of 8 and at most 32.
bool direct_conv_fits(const Conv2d& conv, bool input_gradient);

// y = conv(x) as Conv2d::forward computes it (x is in.size() x B; y out.size() x B, resized).
// InvalidArgument for a wrong input size or a shape direct_conv_fits rejects.
void conv_forward_direct(const Conv2d& conv, const float* params, const ConstRef& x, Matrix& y,
                         ConvScratch& scratch);

// Conv2d::backward from the layer's input x instead of its im2col matrix: accumulates dW and db
// into grads; when dx is not null writes the input gradient (in.size() x B, resized).
void conv_backward_direct(const Conv2d& conv, const float* params, const ConstRef& x,
                          const ConstRef& dy, float* grads, Matrix* dx, ConvScratch& scratch);

}  // namespace shoal::nn
