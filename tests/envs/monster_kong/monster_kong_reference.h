#pragma once
// A plain, one-env Monster Kong written for readability, in the shape of the reference Python
// game: every wall, ladder, fire, monster is a sprite with a float centre and a rectangle made
// from it; collisions scan the sprite lists in map order. It follows the frame semantics of
// docs/monster_kong.md step by step,
// including the episode draws (map, mirror, start, swap) and NextStep autoreset, and shares no
// code with the SoA kernel except the map parser and the counter RNG. The kernel must match it
// bit for bit.

#include <cstdint>
#include <vector>

#include "envs/monster_kong/kernel.h"
#include "envs/monster_kong/map_file.h"

namespace shoal::testing {

struct KongRect {
  int32_t left, top, width, height;
  bool overlaps(const KongRect& o) const {
    return left < o.left + o.width && o.left < left + width && top < o.top + o.height &&
           o.top < top + height;
  }
};

struct KongSprite {
  float cx, cy;
  int32_t width, height;
  KongRect rect() const {
    return {static_cast<int32_t>(cx) - width / 2, static_cast<int32_t>(cy) - height / 2, width,
            height};
  }
};

struct KongRefOutput {
  float x = 0, y = 0, speed = 0;
  bool jumping = false, on_ladder = false;
  uint32_t alive = 0;
  float reward = 0;
  bool terminated = false, truncated = false;
  int32_t cause = 0, map = 0;
};

struct KongRefConfig {
  std::vector<KongMap> maps;
  std::vector<double> weights;  // empty: uniform
  KongParams params;
  bool rpp = false, spr = false, fm = false;
  int32_t max_episode_steps = 2000;
};

class KongReference {
 public:
  explicit KongReference(const KongRefConfig& config) : config_(config) {}
  KongRefOutput reset(uint64_t seed);
  KongRefOutput step(int32_t action);
  // One frame of the current episode, without repeat or time limit (for traces).
  int32_t frame(int32_t action);

 private:
  void start_episode();
  KongRefOutput output() const;
  std::vector<const KongSprite*> colliding(const std::vector<KongSprite>& group,
                                           const KongRect& r) const;

  const KongRefConfig& config_;
  uint64_t seed_ = 0;
  uint32_t episode_ = 0;
  int32_t length_ = 0;
  int32_t frames_ = 0;  // frames played in this episode
  bool ended_ = false;

  // The episode's world.
  int32_t map_ = 0;
  std::vector<KongSprite> walls_, ladders_, fires_, monsters_;
  std::vector<bool> monster_alive_;
  KongSprite player_{}, princess_{};
  float speed_ = 0;
  bool jumping_ = false, on_ladder_ = false;
  float reward_ = 0;
  bool terminated_ = false, truncated_ = false;
  int32_t cause_ = 0;
};

}  // namespace shoal::testing
