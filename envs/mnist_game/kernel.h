#pragma once
// MNIST game step kernel (docs/mnist_game.md): a hidden digit 0-9, each action an arithmetic
// op mod 10, and every step a fresh random MNIST image of the new digit.
//
// The op list is compiled into a (digit, action) -> digit table; the data set into image ids
// grouped by label, so that drawing an image of digit d is one uniform_int over d's range. Both
// live in the immutable model; the image pool is shared (one load per process for a given file).
// The observation mode is a template parameter, so that the index and digit modes carry no pixel
// columns and their step stays branch-free, while the pixels mode adds one 784-byte copy.

#include <array>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/aligned_buffer.h"
#include "core/rng.h"
#include "core/step_result.h"
#include "envs/mnist_game/image_pool.h"

namespace shoal {

struct MnistGameModel {
  std::shared_ptr<const MnistImagePool> pool;
  int32_t num_actions = 0;
  AlignedBuffer<int32_t> next;  // (10 x num_actions) digit reached by action a from digit d
  // (10 x num_actions) the step's packed lookup: bits 0-3 the next digit n, bits 4-31 the first
  // index of n's images in pool->ids_by_digit, bits 32-63 their count. One gather per step
  // instead of three; built by mnist_pack_step_table.
  AlignedBuffer<uint64_t> step_table;
  std::vector<int32_t> targets;  // goal digits; each episode draws one of them
  float goal_reward = 1.0f;      // reward of the step that reaches the goal
};

// The int32 state columns, each declared once and expanded into the state (the info keys of
// MnistGameEnv read them by name).
#define SHOAL_MNIST_FIELDS(X)                                \
  X(digit)      /* hidden state 0-9 */                       \
  X(goal)       /* this episode's target digit */            \
  X(image)      /* pool id of the image shown for `digit` */ \
  X(goal_image) /* pool id of the goal image */

template <MnistObs Obs>
struct MnistGameState {
  static constexpr bool kPixels = Obs == MnistObs::Pixels;
  explicit MnistGameState(int64_t n)
      :
#define SHOAL_MNIST_SIZE(name) name(n),
        SHOAL_MNIST_FIELDS(SHOAL_MNIST_SIZE)
#undef SHOAL_MNIST_SIZE
            pixels(kPixels ? n * kMnistImageBytes : 0),
        goal_pixels(kPixels ? n * kMnistImageBytes : 0) {
  }
#define SHOAL_MNIST_COLUMN(name) AlignedBuffer<int32_t> name;  // (N)
  SHOAL_MNIST_FIELDS(SHOAL_MNIST_COLUMN)
#undef SHOAL_MNIST_COLUMN
  AlignedBuffer<uint8_t> pixels;       // (N x 28 x 28) pixels mode only: the shown image
  AlignedBuffer<uint8_t> goal_pixels;  // (N x 28 x 28) pixels mode only: the goal image
};

// A uniformly drawn image id of digit d (one draw of rng).
inline int32_t mnist_draw_image(const int32_t* ids_by_digit, const int32_t* digit_begin, int32_t d,
                                CounterRng& rng) {
  const int32_t b = digit_begin[d];
  const auto n = static_cast<uint32_t>(digit_begin[d + 1] - b);
  return ids_by_digit[b + static_cast<int32_t>(rng.uniform_int(n))];
}

// Fills model.step_table from model.next and the pool. Precondition: the pool has fewer than
// 2^28 images and every digit has one.
inline void mnist_pack_step_table(MnistGameModel& model) {
  const auto& begin = model.pool->digit_begin;
  model.step_table = AlignedBuffer<uint64_t>(model.next.size());
  for (std::size_t k = 0; k < model.next.size(); ++k) {
    const int32_t n = model.next[k];
    model.step_table[k] = static_cast<uint64_t>(n) | static_cast<uint64_t>(begin[n]) << 4 |
                          static_cast<uint64_t>(begin[n + 1] - begin[n]) << 32;
  }
}

// A new episode for env i. Draws at (episode, step 0): 0 the goal among the targets, 1 the start
// digit uniform over the 9 digits other than the goal, 2 the start image, 3 the goal image.
template <MnistObs Obs>
void mnist_game_reset(const MnistGameModel& model, MnistGameState<Obs>& state, int64_t i,
                      CounterRng& rng) {
  const MnistImagePool& pool = *model.pool;
  const int32_t* ids = pool.ids_by_digit.data();
  const int32_t* begin = pool.digit_begin.data();
  const int32_t goal = model.targets[rng.uniform_int(static_cast<uint32_t>(model.targets.size()))];
  const int32_t start = (goal + 1 + static_cast<int32_t>(rng.uniform_int(9))) % kMnistDigits;
  state.goal[i] = goal;
  state.digit[i] = start;
  state.image[i] = mnist_draw_image(ids, begin, start, rng);
  state.goal_image[i] = mnist_draw_image(ids, begin, goal, rng);
  if constexpr (Obs == MnistObs::Pixels) {
    std::memcpy(state.pixels.data() + i * kMnistImageBytes,
                pool.pixels.data() + int64_t{state.image[i]} * kMnistImageBytes, kMnistImageBytes);
    std::memcpy(state.goal_pixels.data() + i * kMnistImageBytes,
                pool.pixels.data() + int64_t{state.goal_image[i]} * kMnistImageBytes,
                kMnistImageBytes);
  }
}

// The step of a chunk of the batch, holding raw column pointers (see FishMazeStepper). One step:
// a table lookup for the new digit, one draw (draw 0 at the step's counter) for its image, and in
// pixels mode the copy of that image into the observation row. The draw is the same as
// mnist_draw_image's, read from the packed table.
template <MnistObs Obs>
class MnistGameStepper {
 public:
  MnistGameStepper(const MnistGameModel& model, MnistGameState<Obs>& state)
      : table_(model.step_table.data()),
        num_actions_(model.num_actions),
        ids_(model.pool->ids_by_digit.data()),
        pool_pixels_(model.pool->pixels.data()),
        goal_reward_(model.goal_reward),
        digit_(state.digit.data()),
        goal_(state.goal.data()),
        image_(state.image.data()),
        pixels_(state.pixels.data()) {}

  // Precondition: 0 <= action < num_actions (checked at the API boundary). Safe on a terminal
  // state (every digit has a successor and at least one image).
  StepResult step(int64_t i, int32_t action, CounterRng& rng) const {
    const uint64_t t = table_[digit_[i] * num_actions_ + action];
    const auto d = static_cast<int32_t>(t & 0xF);
    const auto first = static_cast<int32_t>((t >> 4) & 0xFFFFFFF);
    const auto id =
        ids_[first + static_cast<int32_t>(rng.uniform_int(static_cast<uint32_t>(t >> 32)))];
    digit_[i] = d;
    image_[i] = id;
    if constexpr (Obs == MnistObs::Pixels)
      std::memcpy(pixels_ + i * kMnistImageBytes, pool_pixels_ + int64_t{id} * kMnistImageBytes,
                  kMnistImageBytes);
    const bool hit = d == goal_[i];
    return {hit ? goal_reward_ : 0.0f, hit};
  }

 private:
  const uint64_t* table_;
  int32_t num_actions_;
  const int32_t* ids_;
  const uint8_t* pool_pixels_;
  float goal_reward_;
  int32_t* digit_;
  const int32_t* goal_;
  int32_t* image_;
  uint8_t* pixels_;
};

}  // namespace shoal
