#pragma once
// Monster Kong over a batch: the immutable model (layouts of every map of the set, physics
// constants, observation kind, randomization switches) and the SoA state columns, with the
// per-env reset and the chunk stepper that VectorEnv fuses into its block loop.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

#include "core/aligned_buffer.h"
#include "core/rng.h"
#include "core/step_result.h"
#include "envs/monster_kong/camera.h"
#include "envs/monster_kong/kernel.h"
#include "envs/monster_kong/lanes.h"
#include "envs/monster_kong/render.h"
#include "envs/monster_kong/symbolic.h"

namespace shoal {

enum class KongObs : uint8_t {
  Grid,      // uint8 (rows * cols + 2): live cell codes, then the player's cell row and column
  Symbolic,  // uint8 (rows * cols + 7): Grid's codes, then the player's state (see _symbolic.h)
  Pixels,    // uint8 (stack, S, S): grayscale frames, oldest first
  Rgb,       // uint8 (H, W, 3): the full screen of the current frame
};

struct MonsterKongModel {
  KongParams params;
  // Layout 2 m is map m as drawn, 2 m + 1 its mirror image (used when FM is on). With an
  // unlimited level range (make_level set) layout i is env i's own, and the layouts, their span
  // planes and backgrounds are mutable: env i's reset rewrites entry i, on the thread that steps
  // env i, and nothing else reads entry i.
  mutable std::vector<KongLayout> layouts;
  // (layouts) static S x S frames (Pixels with the whole-screen view; empty with the camera)
  mutable std::vector<std::vector<uint8_t>> backgrounds;
  std::vector<uint64_t> map_cdf;  // (maps) cumulative draw thresholds in [0, 2^32], last = 2^32
  int32_t rows = 0, cols = 0;     // every map of a set has this size
  int32_t level_start = -1;       // a level range: the id of map 0 (map k is level start + k)
  // An unlimited level range (envs/monster_kong/levels.h): writes level `id` (mirrored or not)
  // into a layout; each reset draws an id from [level_start, level_start + level_count).
  std::function<void(int64_t id, bool mirror, KongLayout& out)> make_level;
  int64_t level_count = 0;
  bool rpp = false, spr = false, fm = false;
  KongObs obs = KongObs::Pixels;
  int32_t frame_stack = 4;
  KongSampler sampler;         // Pixels only: over the screen, or the camera's window
  bool player_camera = false;  // Pixels: frames centred on the player (envs/monster_kong/camera.h)
  mutable KongSpanTable span;  // box lookups of the 16-lane frame (kong_span_table of the layouts)

  int32_t num_maps() const { return static_cast<int32_t>(map_cdf.size()); }
  std::size_t obs_row_bytes() const {
    switch (obs) {
      case KongObs::Grid:
        return static_cast<std::size_t>(rows) * cols + 2;
      case KongObs::Symbolic:
        return static_cast<std::size_t>(rows) * cols + kKongSymbolicTail;
      case KongObs::Pixels:
        return static_cast<std::size_t>(frame_stack) * sampler.size * sampler.size;
      case KongObs::Rgb:
        return static_cast<std::size_t>(kong_screen_width(cols)) * kong_screen_height(rows) * 3;
    }
    return 0;
  }
};

// The SoA state: one column per KongBody field (the lists in envs/monster_kong/kernel.h), the
// episode's layout, map and cause, the observations, and the Pixels history.
struct MonsterKongState {
  MonsterKongState(int64_t n, const MonsterKongModel& m)
      :
#define SHOAL_KONG_SIZE(type, name) name(n),
        SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_SIZE) SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_SIZE)
#undef SHOAL_KONG_SIZE
            layout(n),
        map(n),
        cause(n),
        level(n),
        mirror(n),
        row_bytes(m.obs_row_bytes()),
        obs(static_cast<std::size_t>(n) * row_bytes),
        history(m.obs == KongObs::Pixels ? m.frame_stack - 1 : 0),
        hist_left(static_cast<std::size_t>(n) * history),
        hist_top(static_cast<std::size_t>(n) * history),
        hist_alive(static_cast<std::size_t>(n) * history) {
  }
#define SHOAL_KONG_COLUMN(type, name) AlignedBuffer<type> name;  // (N)
  SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_COLUMN)
  SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_COLUMN)
#undef SHOAL_KONG_COLUMN
  AlignedBuffer<int32_t> layout;  // (N) index into model.layouts
  AlignedBuffer<int32_t> map;     // (N) info "map": the episode's map in the set
  AlignedBuffer<int32_t> cause;   // (N) info "cause": KongCause of the episode's end
  AlignedBuffer<int32_t> level;   // (N) info "level": the episode's level id, -1 for a map set
  AlignedBuffer<uint8_t> mirror;  // (N) the episode's map is mirrored (FM)
  std::size_t row_bytes;          // observation bytes per env
  AlignedBuffer<uint8_t> obs;     // (N x row_bytes) observations
  // Pixels: what the older frames of the stack show (oldest first), so that a step renders
  // the whole stack from the background instead of reading the old frames back from memory.
  int32_t history;                     // frame_stack - 1 (Pixels), else 0
  AlignedBuffer<int32_t> hist_left;    // (N x history) player box left of each older frame
  AlignedBuffer<int32_t> hist_top;     // (N x history) player box top
  AlignedBuffer<uint32_t> hist_alive;  // (N x history) monsters alive

  KongBody body(int64_t i) const {
    KongBody b;
#define SHOAL_KONG_LOAD(type, name) b.name = name[i];
    SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_LOAD)
    SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_LOAD)
#undef SHOAL_KONG_LOAD
    return b;
  }
  void set_body(int64_t i, const KongBody& b) {
#define SHOAL_KONG_STORE(type, name) name[i] = b.name;
    SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_STORE)
    SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_STORE)
#undef SHOAL_KONG_STORE
  }
};

// The cell a player centre is in, clamped to the map (rows may be left by falling).
// Clamping the pixel first is the same (floor division is monotonic) and leaves a division of a
// non-negative number, which the compiler turns into a multiply.
inline void kong_player_cell(const KongLayout& l, const KongBody& b, uint8_t& row, uint8_t& col) {
  const int32_t py = std::clamp(static_cast<int32_t>(b.y), 0, l.rows * kKongCell - 1);
  const int32_t px = std::clamp(static_cast<int32_t>(b.x), 0, l.cols * kKongCell - 1);
  row = static_cast<uint8_t>(py / kKongCell);
  col = static_cast<uint8_t>(px / kKongCell);
}

// A reset's pixel stack: the first frame (whole screen or player camera) in every slot. (Written
// inside kong_write_full_obs's switch it made GCC 12 report a false overflow in the grid loop.)
inline void kong_write_first_stack(const MonsterKongModel& m, const KongLayout& l, int32_t layout,
                                   const KongBody& b, uint8_t* row) {
  const std::size_t frame = static_cast<std::size_t>(m.sampler.size) * m.sampler.size;
  if (m.player_camera)
    kong_render_camera(l, m.params, m.sampler, b, b.alive, kong_box_origin(b.x, m.params.player_w),
                       kong_box_origin(b.y, m.params.player_h), row);
  else
    kong_render_gray(l, m.params, m.sampler, m.backgrounds[layout].data(), b, row);
  for (int32_t k = 1; k < m.frame_stack; ++k) std::memcpy(row + k * frame, row, frame);
}

// Writes the whole observation row of env state b (at reset, and for Rgb every step).
inline void kong_write_full_obs(const MonsterKongModel& m, const KongLayout& l, int32_t layout,
                                const KongBody& b, uint8_t* row) {
  switch (m.obs) {
    case KongObs::Grid:
    case KongObs::Symbolic: {
      // Static codes without the start markers, then the princess where it is this episode.
      const int32_t cells = l.rows * l.cols;
      for (int32_t c = 0; c < cells; ++c) {
        const uint8_t code = l.codes[c];
        row[c] = code == kKongPlayer || code == kKongPrincess ? uint8_t{kKongEmpty} : code;
      }
      for (std::size_t k = 0; k < l.monster_cells.size(); ++k)
        if (!((b.alive >> k) & 1u)) row[l.monster_cells[k]] = kKongEmpty;
      const int32_t pc = kong_cell_of(b.princess_top + m.params.princess_h / 2) * l.cols +
                         kong_cell_of(b.princess_left + m.params.princess_w / 2);
      if (pc >= 0 && pc < cells) row[pc] = kKongPrincess;
      if (m.obs == KongObs::Symbolic)
        kong_write_symbolic_tail(l, b, row + cells);
      else
        kong_player_cell(l, b, row[cells], row[cells + 1]);
      break;
    }
    case KongObs::Pixels:
      kong_write_first_stack(m, l, layout, b, row);
      break;
    case KongObs::Rgb:
      kong_render_rgb(l, m.params, b, row);
      break;
  }
}

// An unlimited range: level `id` (mirrored or not) into env i's own layout, span planes and
// background.
inline void kong_build_env_level(const MonsterKongModel& m, int64_t i, int64_t id, bool mirror) {
  KongLayout& l = m.layouts[i];
  m.make_level(id, mirror, l);
  if (!m.span.empty()) kong_span_planes(m.span, static_cast<int32_t>(i), l);
  if (m.obs == KongObs::Pixels && !m.player_camera)
    kong_background_into(l, m.sampler, m.backgrounds[i].data());
}

// An unlimited range's reset: level start + floor(w0 * count / 2^32), mirrored by FM. Returns
// the level's index in the range.
inline int32_t kong_draw_level(const MonsterKongModel& m, int64_t i, uint32_t w0, bool mirror) {
  const auto k = static_cast<int64_t>((uint64_t{w0} * static_cast<uint64_t>(m.level_count)) >> 32);
  kong_build_env_level(m, i, m.level_start + k, mirror);
  return static_cast<int32_t>(k);
}

// Starts env i's episode: draws the map (or level), mirror, start cell and swap from its
// generator (one draw of four words), and sets every dynamic column and the whole observation
// row.
inline void monster_kong_reset(const MonsterKongModel& m, MonsterKongState& s, int64_t i,
                               CounterRng& rng) {
  const auto w = rng.next4();
  const bool mirror = m.fm && (w[1] & 1u);
  int32_t map = 0, layout = 0;
  if (m.make_level) {
    map = kong_draw_level(m, i, w[0], mirror);
    layout = static_cast<int32_t>(i);
  } else {
    // The first map whose threshold lies above the draw (the last threshold is 2^32).
    map = static_cast<int32_t>(
        std::upper_bound(m.map_cdf.begin(), m.map_cdf.end(), uint64_t{w[0]}) - m.map_cdf.begin());
    layout = 2 * map + (mirror ? 1 : 0);
  }
  const KongLayout& l = m.layouts[layout];
  int32_t start = l.player_cell, princess = l.princess_cell;
  if (m.rpp) {
    const auto n = static_cast<uint64_t>(l.start_cells.size());
    start = l.start_cells[(static_cast<uint64_t>(w[2]) * n) >> 32];
  }
  if (m.spr && (w[3] & 1u)) std::swap(start, princess);

  KongBody b;
  b.x = kong_cell_centre(start % l.cols);
  b.y = kong_cell_centre(start / l.cols);
  const std::size_t monsters = l.monster_cells.size();
  b.alive = monsters >= 32 ? ~0u : (1u << monsters) - 1u;
  b.princess_left = kong_box_origin(kong_cell_centre(princess % l.cols), m.params.princess_w);
  b.princess_top = kong_box_origin(kong_cell_centre(princess / l.cols), m.params.princess_h);
  s.set_body(i, b);
  s.layout[i] = layout;
  s.map[i] = map;
  s.level[i] = m.level_start < 0 ? -1 : m.level_start + map;
  s.mirror[i] = mirror;
  s.cause[i] = kKongRunning;
  kong_write_full_obs(m, l, layout, b, s.obs.data() + i * s.row_bytes);
  for (int32_t k = 0; k < s.history; ++k) {
    s.hist_left[i * s.history + k] = kong_box_origin(b.x, m.params.player_w);
    s.hist_top[i * s.history + k] = kong_box_origin(b.y, m.params.player_h);
    s.hist_alive[i * s.history + k] = b.alive;
  }
}

// What a pixel frame's static picture depends on: the layout, the princess box and the monsters
// alive. Layout -1 matches no frame.
struct KongStaticKey {
  int32_t layout = -1, princess_left = 0, princess_top = 0;
  uint32_t alive = 0;
  bool operator==(const KongStaticKey&) const = default;
};

// The step of a chunk: loads row i into a KongBody, runs the frames, stores it back and updates
// the observation (Grid, Symbolic: only the bytes that changed; Pixels: the whole stack, see
// write_stack). The constants are copied and the columns held as raw pointers, so that the stores
// into byte columns (which may alias anything) do not force the compiler to reload them.
class MonsterKongStepper {
 public:
  MonsterKongStepper(const MonsterKongModel& m, MonsterKongState& s)
      : m_(m),
        p_(m.params),
        layouts_(m.layouts.data()),
        small_(kong_small_box(m.params)),
        lanes_(kKongHasLanes && small_ && !m.span.empty()),
        obs_kind_(m.obs),
#define SHOAL_KONG_POINTER(type, name) name##_(s.name.data()),
        SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_POINTER) SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_POINTER)
#undef SHOAL_KONG_POINTER
            layout_(s.layout.data()),
        cause_(s.cause.data()),
        obs_(s.obs.data()),
        row_bytes_(s.row_bytes),
        history_(s.history),
        hist_left_(s.hist_left.data()),
        hist_top_(s.hist_top.data()),
        hist_alive_(s.hist_alive.data()),
        scratch_(m.obs == KongObs::Pixels ? s.row_bytes : 0),
        static_(m.obs == KongObs::Pixels ? static_cast<std::size_t>(m.sampler.size) * m.sampler.size
                                         : 0),
        slot_key_(m.obs == KongObs::Pixels ? s.history + 1 : 0),
        slot_box_(slot_key_.size()) {
  }

  // Streaming stores are weakly ordered: fence them before another thread reads the rows.
  ~MonsterKongStepper() { stream_fence(); }
  MonsterKongStepper(const MonsterKongStepper&) = delete;
  MonsterKongStepper& operator=(const MonsterKongStepper&) = delete;

  // step_number: the episode's step being taken, 1 for its first (for the frame limit).
  [[gnu::always_inline]] StepResult step(int64_t i, int32_t action, int32_t step_number) const {
    const int32_t frames_before = (step_number - 1) * p_.action_repeat;
    return small_ ? step_t<true>(i, action, frames_before)
                  : step_t<false>(i, action, frames_before);
  }

  // Steps envs [begin, end) with the results step() gives, bit for bit: env i takes
  // actions[i] as its episode's step steps_before[i] + 1, and out[i - begin] is its result.
  // With AVX-512 (and a box of at most one cell) the frames run 16 envs at a time (uses_lanes);
  // otherwise env by env.
  bool uses_lanes() const { return lanes_; }
  void step_block(int64_t begin, int64_t end, const int32_t* actions, const int32_t* steps_before,
                  StepResult* out) const {
    if (!lanes_) {
      for (int64_t i = begin; i < end; ++i)
        out[i - begin] = step(i, actions[i], steps_before[i] + 1);
      return;
    }
    for (int64_t g = begin; g < end; g += 16)
      step_lanes(g, static_cast<int32_t>(std::min<int64_t>(16, end - g)), actions, steps_before,
                 out + (g - begin));
  }

 private:
  template <bool kSmall>
  [[gnu::always_inline]] StepResult step_t(int64_t i, int32_t action, int32_t frames_before) const {
    const int32_t layout = layout_[i];
    const KongLayout& l = layouts_[layout];
    KongBody b;
#define SHOAL_KONG_LOAD(type, name) b.name = name##_[i];
    SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_LOAD)
    SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_LOAD)
#undef SHOAL_KONG_LOAD
    const uint32_t alive_before = b.alive;
    int32_t cause = kKongRunning;
    const StepResult r = kong_agent_step_t<kSmall>(l, p_, b, action, cause, frames_before);
    // Only the step fields change; the episode fields are not written back.
#define SHOAL_KONG_STORE(type, name) name##_[i] = b.name;
    SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_STORE)
#undef SHOAL_KONG_STORE
    if (r.terminated) cause_[i] = cause;
    write_obs(i, layout, b, alive_before);
    return r;
  }

  // The frames of n <= 16 envs from env g on as lanes (kong_frame_lanes, the rare lanes by the
  // scalar frame), each for its own number of frames; kong_agent_step_t's results per env.
  void step_lanes(int64_t g, int32_t n, const int32_t* actions, const int32_t* steps_before,
                  StepResult* out) const {
    static_assert(sizeof(KongBody::jumping) == 1 && sizeof(KongBody::on_ladder) == 1);
    KongLanes s;
    int32_t layout[16], frames[16], cause[16], end_frame[16];
    bool last[16];
    // One loop per column, so that each is a few vector loads; absent lanes get valid lookups
    // (layout 0) and no frames.
#define SHOAL_KONG_LOAD(type, name) \
  for (int32_t k = 0; k < n; ++k) s.name[k] = name##_[g + k];
    SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_LOAD)
    SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_LOAD)
#undef SHOAL_KONG_LOAD
    for (int32_t k = n; k < 16; ++k) {
      s.set_body(k, KongBody{});
      s.princess_left[k] = s.princess_top[k] = 0;
    }
    int32_t most = 0;
    for (int32_t k = 0; k < 16; ++k) {
      const bool present = k < n;
      layout[k] = present ? layout_[g + k] : 0;
      s.base[k] = m_.span.layout_base(layout[k]);
      s.action[k] = present ? actions[g + k] : 0;
      cause[k] = kKongRunning;
      end_frame[k] = 0;
      // The frame limit as kong_agent_step_t applies it.
      const int32_t frames_before = present ? steps_before[g + k] * p_.action_repeat : 0;
      last[k] = present && p_.max_frames > 0 && p_.max_frames - frames_before <= p_.action_repeat;
      frames[k] = !present ? 0 : last[k] ? p_.max_frames - frames_before : p_.action_repeat;
      most = std::max(most, frames[k]);
    }
    uint32_t alive_before[16];
    std::memcpy(alive_before, s.alive, sizeof(alive_before));

    for (int32_t f = 0; f < most; ++f) {
      uint16_t active = 0;
      for (int32_t k = 0; k < n; ++k)
        if (f < frames[k] && cause[k] == kKongRunning) active |= static_cast<uint16_t>(1u << k);
      if (active == 0) break;
#if defined(__AVX512F__)
      const uint16_t rare = kong_frame_lanes(m_.span, p_, m_.rows, m_.cols, s, active, cause);
#else
      const uint16_t rare = active;
#endif
      for (uint32_t r = rare; r != 0; r &= r - 1) {
        const int32_t k = __builtin_ctz(r);
        KongBody b = s.body(k);
        cause[k] = kong_frame_t<true>(layouts_[layout[k]], p_, b, s.action[k]);
        s.set_body(k, b);
      }
      for (uint32_t a = active; a != 0; a &= a - 1) {
        const int32_t k = __builtin_ctz(a);
        if (cause[k] != kKongRunning) end_frame[k] = f;
      }
    }

    for (int32_t k = 0; k < n; ++k) {
      const bool ended = cause[k] != kKongRunning;
      out[k] = ended ? StepResult{0.0f + (cause[k] == kKongWin ? p_.win_reward : p_.death_reward),
                                  true, last[k] && end_frame[k] + 1 == frames[k]}
                     : StepResult{0.0f, false, last[k]};
    }
#define SHOAL_KONG_STORE(type, name) \
  for (int32_t k = 0; k < n; ++k) name##_[g + k] = static_cast<type>(s.name[k]);
    SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_STORE)
#undef SHOAL_KONG_STORE
    for (int32_t k = 0; k < n; ++k) {
      if (cause[k] != kKongRunning) cause_[g + k] = cause[k];
      write_obs(g + k, layout[k], s.body(k), alive_before[k]);
    }
  }

  // Updates env i's observation after its step (Grid, Symbolic: only the bytes that changed;
  // Pixels: the whole stack, see write_stack).
  void write_obs(int64_t i, int32_t layout, const KongBody& b, uint32_t alive_before) const {
    const KongLayout& l = layouts_[layout];
    uint8_t* row = obs_ + i * row_bytes_;
    switch (obs_kind_) {
      case KongObs::Grid:
      case KongObs::Symbolic: {
        for (uint32_t gone = alive_before & ~b.alive; gone != 0; gone &= gone - 1)
          row[l.monster_cells[__builtin_ctz(gone)]] = kKongEmpty;
        const int32_t cells = l.rows * l.cols;
        if (obs_kind_ == KongObs::Symbolic)
          kong_write_symbolic_tail(l, b, row + cells);
        else
          kong_player_cell(l, b, row[cells], row[cells + 1]);
        break;
      }
      case KongObs::Pixels:
        write_stack(i, l, layout, b, row);
        break;
      case KongObs::Rgb:
        kong_render_rgb(l, p_, b, row);
        break;
    }
  }

  // Pixels: composes every frame of the stack in a scratch buffer (older frames from the
  // history, the newest from b), shifts the history, and copies the stack out with streaming
  // stores. The row is only written, never read: a memmove of the old frames would read and
  // write them and pull the row into the cache first.
  //
  // The scratch outlives the env: each slot keeps the static picture (background, monsters,
  // princess) it was drawn with and the player box drawn on it. When the next env's frame has
  // the same static picture (envs on one map nearly always do), the old box is undone from a
  // copy of that picture and the new one drawn: a few dozen bytes instead of a whole frame.
  void write_stack(int64_t i, const KongLayout& l, int32_t layout, const KongBody& b,
                   uint8_t* row) const {
    if (m_.player_camera) {
      write_camera_stack(i, l, b, row);
      return;
    }
    const KongSampler& sampler = m_.sampler;
    const std::size_t frame = static_cast<std::size_t>(sampler.size) * sampler.size;
    const int32_t h = history_;
    uint8_t* out = scratch_.data();
    int32_t* left = hist_left_ + i * h;
    int32_t* top = hist_top_ + i * h;
    uint32_t* alive = hist_alive_ + i * h;
    const uint8_t* background = m_.backgrounds[layout].data();
    const KongStaticKey now{layout, b.princess_left, b.princess_top, b.alive};
    if (!(static_key_ == now)) {
      kong_render_gray_at(l, p_, sampler, background, b, 0, 0, static_.data(), false);
      static_key_ = now;
    }
    // The pages of the row two envs on get translated while this one is composed and streamed
    // (see prefetch_pages): at 64k envs that took two threads from about 0.55 of the copy
    // bandwidth to about 0.9.
    prefetch_pages(reinterpret_cast<std::uintptr_t>(row) + 2 * row_bytes_, row_bytes_);
    // Each frame is streamed out as soon as it is final (the whole lines it completes), so that
    // the streaming stores drain while the next frame is composed instead of in one burst of
    // 110 lines that stalls the core.
    std::size_t streamed = 0;
    const auto stream_final = [&](std::size_t final_bytes) {
      const auto at = reinterpret_cast<std::uintptr_t>(row);
      const std::uintptr_t line_end = (at + final_bytes) & ~std::uintptr_t{63};
      std::size_t to = line_end > at ? line_end - at : 0;
      if (final_bytes == row_bytes_) to = final_bytes;
      if (to > streamed) {
        stream_copy(row + streamed, out + streamed, to - streamed);
        streamed = to;
      }
    };
    const int32_t player_left = kong_box_origin(b.x, p_.player_w);
    const int32_t player_top = kong_box_origin(b.y, p_.player_h);
    for (int32_t k = 0; k <= h; ++k) {
      uint8_t* slot = out + k * frame;
      KongStaticKey want = now;
      if (k < h) want.alive = alive[k];
      if (want == now && slot_key_[k] == want) {
        sampler.copy(slot, static_.data(), slot_box_[k]);
      } else if (want == now) {
        std::memcpy(slot, static_.data(), frame);
      } else {
        // An older frame from before a monster died: drawn whole.
        KongBody old = b;
        old.alive = want.alive;
        kong_render_gray_at(l, p_, sampler, background, old, 0, 0, slot, false);
      }
      slot_key_[k] = want;
      slot_box_[k] = k < h ? sampler.span(left[k], top[k], p_.player_w, p_.player_h)
                           : sampler.span(player_left, player_top, p_.player_w, p_.player_h);
      sampler.fill(slot, slot_box_[k], kKongGrayPlayer);
      stream_final((k + 1) * frame);
    }
    shift_history(i, b, player_left, player_top);
  }

  // Pixels with the player camera: every frame of the stack drawn whole, centred where the
  // player was (no static picture to keep: the background moves with the player), then the
  // stack streamed out and the history shifted.
  void write_camera_stack(int64_t i, const KongLayout& l, const KongBody& b, uint8_t* row) const {
    const KongSampler& sampler = m_.sampler;
    const std::size_t frame = static_cast<std::size_t>(sampler.size) * sampler.size;
    const int32_t h = history_;
    const int32_t* left = hist_left_ + i * h;
    const int32_t* top = hist_top_ + i * h;
    const uint32_t* alive = hist_alive_ + i * h;
    const int32_t player_left = kong_box_origin(b.x, p_.player_w);
    const int32_t player_top = kong_box_origin(b.y, p_.player_h);
    uint8_t* out = scratch_.data();
    for (int32_t k = 0; k < h; ++k)
      kong_render_camera(l, p_, sampler, b, alive[k], left[k], top[k], out + k * frame);
    kong_render_camera(l, p_, sampler, b, b.alive, player_left, player_top, out + h * frame);
    stream_copy(row, out, row_bytes_);
    shift_history(i, b, player_left, player_top);
  }

  // The history moves one frame on: the newest frame's player box and monsters join it.
  void shift_history(int64_t i, const KongBody& b, int32_t player_left, int32_t player_top) const {
    const int32_t h = history_;
    int32_t* left = hist_left_ + i * h;
    int32_t* top = hist_top_ + i * h;
    uint32_t* alive = hist_alive_ + i * h;
    // The default stack (h = 3) is spelled out, since the compiler turns the general loop into
    // three library calls to move 8 bytes each (in a timed A/B the two were within the noise;
    // this way executes fewer instructions).
    if (h == 3) {
      left[0] = left[1];
      left[1] = left[2];
      top[0] = top[1];
      top[1] = top[2];
      alive[0] = alive[1];
      alive[1] = alive[2];
    } else {
      for (int32_t k = 0; k + 1 < h; ++k) {
        left[k] = left[k + 1];
        top[k] = top[k + 1];
        alive[k] = alive[k + 1];
      }
    }
    if (h > 0) {
      left[h - 1] = player_left;
      top[h - 1] = player_top;
      alive[h - 1] = b.alive;
    }
  }

  const MonsterKongModel& m_;
  const KongParams p_;
  const KongLayout* layouts_;
  bool small_;
  bool lanes_;  // step_block runs 16-lane frames
  KongObs obs_kind_;
#define SHOAL_KONG_STEP_POINTER(type, name) type* name##_;
#define SHOAL_KONG_EPISODE_POINTER(type, name) const type* name##_;
  SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_STEP_POINTER)
  SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_EPISODE_POINTER)
#undef SHOAL_KONG_STEP_POINTER
#undef SHOAL_KONG_EPISODE_POINTER
  const int32_t* layout_;
  int32_t* cause_;
  uint8_t* obs_;
  std::size_t row_bytes_;
  int32_t history_;
  int32_t *hist_left_, *hist_top_;
  uint32_t* hist_alive_;
  // Pixels (see write_stack): one stack, composed before the copy out; the static picture of
  // key static_key_; what each slot of the stack holds.
  mutable std::vector<uint8_t> scratch_, static_;
  mutable KongStaticKey static_key_;
  mutable std::vector<KongStaticKey> slot_key_;
  mutable std::vector<KongSampler::Span> slot_box_;
};

}  // namespace shoal
