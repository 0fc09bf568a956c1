#include "envs/monster_kong/monster_kong_reference.h"

#include <algorithm>
#include <cmath>

#include "core/rng.h"

namespace shoal::testing {
namespace {

float centre(int32_t cell) { return cell * 15.0f + 7.5f; }

}  // namespace

KongRefOutput KongReference::reset(uint64_t seed) {
  seed_ = seed;
  episode_ = 0;
  start_episode();
  return output();
}

void KongReference::start_episode() {
  // The four draws of an episode: map, mirror, start cell, swap.
  CounterRng rng(seed_, episode_, 0);
  const auto w = rng.next4();
  const auto& maps = config_.maps;
  std::vector<double> weights = config_.weights;
  if (weights.empty()) weights.assign(maps.size(), 1.0);
  double total = 0;
  for (double v : weights) total += v;
  map_ = static_cast<int32_t>(maps.size()) - 1;
  double acc = 0;
  for (std::size_t k = 0; k + 1 < maps.size(); ++k) {
    acc += weights[k];
    const auto threshold = static_cast<uint64_t>(std::llround(acc / total * 4294967296.0));
    if (w[0] < threshold) {
      map_ = static_cast<int32_t>(k);
      break;
    }
  }
  const KongMap& map = maps[map_];
  const bool mirror = config_.fm && (w[1] & 1u);
  const auto code_at = [&](int32_t r, int32_t c) {
    return map.at(r, mirror ? map.cols - 1 - c : c);
  };

  // Sprites in row-major order, as the reference game builds its groups.
  walls_.clear();
  ladders_.clear();
  fires_.clear();
  monsters_.clear();
  int32_t start_r = 0, start_c = 0, princess_r = 0, princess_c = 0;
  for (int32_t r = 0; r < map.rows; ++r)
    for (int32_t c = 0; c < map.cols; ++c) {
      const uint8_t code = code_at(r, c);
      const KongSprite tile{centre(c), centre(r), 15, 15};
      if (code == 1 || code == 9 || (code >= 4 && code <= 7)) walls_.push_back(tile);
      if (code == 2) ladders_.push_back(tile);
      if (code == 12) fires_.push_back(tile);
      if (code == 11) monsters_.push_back(tile);
      if (code == 21) start_r = r, start_c = c;
      if (code == 20) princess_r = r, princess_c = c;
    }
  monster_alive_.assign(monsters_.size(), true);

  // RPP: a uniform pick among the start and the free floor cells of its row.
  if (config_.rpp) {
    std::vector<int32_t> candidates;
    for (int32_t c = 0; c < map.cols; ++c) {
      const uint8_t code = code_at(start_r, c);
      const bool free = code == 0 || code == 21;
      const uint8_t under = start_r + 1 < map.rows ? code_at(start_r + 1, c) : 0;
      const bool floor = under == 1 || under == 9 || (under >= 4 && under <= 7);
      if (c == start_c || (free && floor)) candidates.push_back(c);
    }
    start_c = candidates[(static_cast<uint64_t>(w[2]) * candidates.size()) >> 32];
  }
  if (config_.spr && (w[3] & 1u)) {
    std::swap(start_r, princess_r);
    std::swap(start_c, princess_c);
  }
  const auto& p = config_.params;
  player_ = {centre(start_c), centre(start_r), p.player_w, p.player_h};
  princess_ = {centre(princess_c), centre(princess_r), p.princess_w, p.princess_h};
  speed_ = 0;
  jumping_ = on_ladder_ = false;
  length_ = 0;
  frames_ = 0;
  ended_ = false;
  reward_ = 0;
  terminated_ = truncated_ = false;
  cause_ = 0;
}

std::vector<const KongSprite*> KongReference::colliding(const std::vector<KongSprite>& group,
                                                        const KongRect& r) const {
  std::vector<const KongSprite*> out;
  for (const auto& s : group)
    if (s.rect().overlaps(r)) out.push_back(&s);
  return out;
}

int32_t KongReference::frame(int32_t action) {
  const auto& p = config_.params;
  const auto shifted = [&](int32_t dy) {
    KongRect r = player_.rect();
    r.top += dy;
    return r;
  };

  // 1. What lies 2 px below and above.
  const auto ladders_below = colliding(ladders_, shifted(p.probe_px));
  const auto walls_below = colliding(walls_, shifted(p.probe_px));
  const auto walls_above = colliding(walls_, shifted(-p.probe_px));

  // 2. Ladder check.
  if (!ladders_below.empty() && walls_below.empty()) {
    for (const KongSprite* ladder : ladders_below) {
      if (ladder->cy >= player_.cy) {
        on_ladder_ = true;
        jumping_ = false;
        if (!walls_above.empty()) player_.cy += p.ladder_push;
      }
    }
  } else {
    on_ladder_ = false;
  }

  // 3. The key press.
  if (action == kKongLeft || action == kKongRight) {
    const float dx = action == kKongLeft ? -p.move_speed : p.move_speed;
    player_.cx += dx;
    if (!colliding(walls_, player_.rect()).empty()) player_.cx -= dx;
  }
  const bool touching_ladder = !colliding(ladders_, player_.rect()).empty();
  if (((action == kKongJump && !on_ladder_) || (action == kKongUp && touching_ladder)) &&
      !jumping_ && !walls_below.empty()) {
    jumping_ = true;
    speed_ = p.jump_speed;
  }
  if (action == kKongUp && on_ladder_) {
    player_.cy -= p.climb_speed;
    if (colliding(ladders_, player_.rect()).empty() || !colliding(walls_, player_.rect()).empty())
      player_.cy += p.climb_speed;
  }
  if (action == kKongDown && on_ladder_) player_.cy += p.climb_speed;

  // 4. Gravity, off ladders: the fall start (nothing 2 px below where the action left the
  // player), then in the same frame the airborne update.
  if (!on_ladder_) {
    if (!jumping_ && colliding(walls_, shifted(p.probe_px)).empty() &&
        colliding(ladders_, shifted(p.probe_px)).empty()) {
      jumping_ = true;
      speed_ = 0;
    }
    if (jumping_) {
      const auto hit = colliding(walls_, player_.rect());
      if (!hit.empty()) {
        if (hit[0]->cy > player_.cy) {
          jumping_ = false;
          player_.cy = hit[0]->cy - p.land_offset;
        } else if (hit[0]->cy < player_.cy) {
          speed_ = 0;
          player_.cy = hit[0]->cy + p.land_offset;
        }
      }
      if (jumping_) {
        player_.cy -= speed_;
        speed_ -= p.gravity;
        if (speed_ < -p.max_fall_speed) speed_ = -p.max_fall_speed;
      }
    }
  }

  // 5. Fire, monsters, princess.
  const KongRect me = player_.rect();
  if (!colliding(fires_, me).empty()) return kKongBurnt;
  for (std::size_t k = 0; k < monsters_.size(); ++k) {
    if (!monster_alive_[k] || !monsters_[k].rect().overlaps(me)) continue;
    if (player_.cy + p.stomp_margin < monsters_[k].cy)
      monster_alive_[k] = false;
    else
      return kKongCaught;
  }
  if (princess_.rect().overlaps(me)) return kKongWin;
  return kKongRunning;
}

KongRefOutput KongReference::step(int32_t action) {
  // NextStep autoreset: the step after an episode's end only starts the next one.
  if (ended_) {
    ++episode_;
    start_episode();
    return output();
  }
  const auto& p = config_.params;
  reward_ = 0;
  terminated_ = false;
  bool out_of_frames = false;
  for (int32_t f = 0; f < p.action_repeat; ++f) {
    const int32_t c = frame(action);
    ++frames_;
    out_of_frames = p.max_frames > 0 && frames_ >= p.max_frames;
    if (c != kKongRunning) {
      cause_ = c;
      reward_ += c == kKongWin ? p.win_reward : p.death_reward;
      terminated_ = true;
      break;
    }
    if (out_of_frames) break;
  }
  ++length_;
  truncated_ = length_ >= config_.max_episode_steps || out_of_frames;
  ended_ = terminated_ || truncated_;
  return output();
}

KongRefOutput KongReference::output() const {
  KongRefOutput o;
  o.x = player_.cx;
  o.y = player_.cy;
  o.speed = speed_;
  o.jumping = jumping_;
  o.on_ladder = on_ladder_;
  for (std::size_t k = 0; k < monster_alive_.size(); ++k)
    if (monster_alive_[k]) o.alive |= 1u << k;
  o.reward = reward_;
  o.terminated = terminated_;
  o.truncated = truncated_;
  o.cause = cause_;
  o.map = map_;
  return o;
}

}  // namespace shoal::testing
