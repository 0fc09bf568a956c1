#include "envs/monster_kong/level_solver.h"

#include <algorithm>
#include <bit>

namespace shoal {
namespace {

// A state as 128 bits: the float bits of x, y and speed, the flags and the monsters alive.
struct Key {
  uint64_t a = 0, b = 0;
  bool operator==(const Key&) const = default;
};

Key key_of(const KongBody& s) {
  const uint64_t x = std::bit_cast<uint32_t>(s.x), y = std::bit_cast<uint32_t>(s.y);
  const uint64_t speed = std::bit_cast<uint32_t>(s.speed);
  const uint64_t flags = uint64_t{s.jumping} | uint64_t{s.on_ladder} << 1 | uint64_t{1} << 2;
  return {x | y << 32, speed | (flags | uint64_t{s.alive} << 3) << 32};
}

uint64_t hash_of(const Key& k) {
  uint64_t h = k.a * 0x9E3779B97F4A7C15ull ^ (k.b + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
  return h ^ (h >> 29);
}

// Open addressing with linear probing; a zero `b` word marks an empty slot (real keys have the
// bit 34 set).
class StateSet {
 public:
  explicit StateSet(std::size_t expected) {
    std::size_t cap = 1024;
    while (cap < 2 * expected) cap *= 2;
    slots_.assign(cap, Key{});
  }
  // True when k was not in the set (and inserts it).
  bool insert(const Key& k) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    return place(slots_, k);
  }

 private:
  bool place(std::vector<Key>& slots, const Key& k) {
    const std::size_t mask = slots.size() - 1;
    for (std::size_t i = hash_of(k) & mask;; i = (i + 1) & mask) {
      if (slots[i].b == 0) {
        slots[i] = k;
        ++size_;
        return true;
      }
      if (slots[i] == k) return false;
    }
  }
  void grow() {
    std::vector<Key> bigger(slots_.size() * 2, Key{});
    size_ = 0;
    for (const Key& k : slots_)
      if (k.b != 0) place(bigger, k);
    slots_.swap(bigger);
  }
  std::vector<Key> slots_;
  std::size_t size_ = 0;
};

}  // namespace

KongBody kong_start_body(const KongLayout& l, const KongParams& p) {
  KongBody b;
  b.x = kong_cell_centre(l.player_cell % l.cols);
  b.y = kong_cell_centre(l.player_cell / l.cols);
  b.alive = l.monster_cells.size() >= 32 ? ~0u : (1u << l.monster_cells.size()) - 1u;
  b.princess_left = kong_box_origin(kong_cell_centre(l.princess_cell % l.cols), p.princess_w);
  b.princess_top = kong_box_origin(kong_cell_centre(l.princess_cell / l.cols), p.princess_h);
  return b;
}

KongSolution kong_solve(const KongLayout& l, const KongParams& params,
                        const KongSolveLimits& limits) {
  KongParams p = params;
  p.max_frames = 0;
  struct Node {
    KongBody body;
    int32_t parent, action, depth;
  };
  std::vector<Node> nodes{{kong_start_body(l, p), -1, -1, 0}};
  nodes.reserve(4096);
  StateSet seen(4096);
  seen.insert(key_of(nodes[0].body));
  const float below = static_cast<float>((l.rows + 1) * kKongCell);
  KongSolution out;
  for (std::size_t head = 0; head < nodes.size() && nodes.size() < limits.max_states; ++head) {
    if (nodes[head].depth >= limits.max_steps) break;  // breadth first: all deeper ones too
    for (int32_t a = 0; a < kKongNumActions; ++a) {
      KongBody b = nodes[head].body;
      int32_t cause = kKongRunning;
      const StepResult r = kong_agent_step(l, p, b, a, cause);
      if (r.terminated && cause != kKongWin) continue;
      if (!r.terminated && b.y > below) continue;
      if (!seen.insert(key_of(b))) continue;
      nodes.push_back({b, static_cast<int32_t>(head), a, nodes[head].depth + 1});
      if (r.terminated) {
        out.solved = true;
        for (int32_t n = static_cast<int32_t>(nodes.size()) - 1; nodes[n].parent >= 0;
             n = nodes[n].parent)
          out.actions.push_back(nodes[n].action);
        std::reverse(out.actions.begin(), out.actions.end());
        out.states = nodes.size();
        return out;
      }
    }
  }
  out.states = nodes.size();
  return out;
}

}  // namespace shoal
