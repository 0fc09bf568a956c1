#include "envs/monster_kong/level_generator.h"

#include <algorithm>

#include "core/error.h"
#include "core/rng.h"

namespace shoal {
namespace {

// Each family draws from its own stream, so ids of two families give unrelated levels.
uint64_t family_salt(const std::string& family) {
  if (family == "target") return 0x7A26'E7F1'0000'0000ull;
  if (family == "ladder") return 0x1ADD'E200'0000'0000ull;
  return 0xF12E'0000'0000'0000ull;
}

// A floor every 4 rows: 3 free rows above each floor leave a jump (28 px high) room to clear
// a fire cell (15 px) under the next floor; with 2 the head hits that floor first.
constexpr int32_t kFloorSpacing = 4;

// One attempt's working state: the map, the floor rows, and per walking row the columns that
// must stay clear (ladder ends, start, princess, hazards and their take-off cells).
class Builder {
 public:
  Builder(const KongLevelKnobs& k, uint64_t id, uint32_t attempt, KongMap& out)
      : k_(k),
        rng_(id ^ family_salt(k.family), attempt, 0, RngStream::Level),
        map_(out),
        rows_(k.rows),
        cols_(k.cols) {}

  bool build();

 private:
  int32_t draw(const KongKnob& r) {
    return r.lo + static_cast<int32_t>(rng_.uniform_int(static_cast<uint32_t>(r.hi - r.lo + 1)));
  }
  uint8_t& at(int32_t r, int32_t c) { return map_.codes[r * cols_ + c]; }
  int32_t walk_row(int32_t floor) const { return floor_row_[floor] - 1; }
  bool busy(int32_t floor, int32_t c) const {
    return c < 0 || c >= cols_ || busy_[floor * cols_ + c];
  }
  void reserve(int32_t floor, int32_t c0, int32_t c1) {
    for (int32_t c = std::max(0, c0); c <= std::min(cols_ - 1, c1); ++c)
      busy_[floor * cols_ + c] = 1;
  }
  // A uniformly drawn element of the candidates, or -1 when there are none.
  int32_t pick(const std::vector<int32_t>& candidates) {
    if (candidates.empty()) return -1;
    return candidates[rng_.uniform_int(static_cast<uint32_t>(candidates.size()))];
  }

  void lay_floors();
  bool lay_ladders();
  bool place_start_and_princess();
  bool place_guard();
  bool place_gaps(int32_t n);
  bool place_hazards(int32_t n, uint8_t code);

  const KongLevelKnobs& k_;
  CounterRng rng_;
  KongMap& map_;
  int32_t rows_, cols_;
  int32_t floors_ = 0;
  std::vector<int32_t> floor_row_;         // (floors) row of floor f; 0 is the bottom boundary
  std::vector<uint8_t> busy_;              // (floors x cols) walking-row columns kept clear
  std::vector<std::vector<int32_t>> lad_;  // (floors) ladder columns (left cell) up to floor f
  int32_t princess_col_ = 0, princess_floor_ = 0;
};

void Builder::lay_floors() {
  map_.rows = rows_;
  map_.cols = cols_;
  map_.codes.assign(static_cast<std::size_t>(rows_) * cols_, kKongEmpty);
  map_.line.assign(rows_, 0);
  for (int32_t r = 0; r < rows_; ++r)
    for (int32_t c = 0; c < cols_; ++c)
      if (r == 0 || c == 0 || r == rows_ - 1 || c == cols_ - 1) at(r, c) = kKongBoundary;
  floors_ = std::min(draw(k_.floors), kong_max_floors(rows_));
  // A fire level's floors stand at any of the heights they fit (its bottom floor is then a
  // platform above empty rows).
  const int32_t raise = k_.family == "fire"
                            ? static_cast<int32_t>(rng_.uniform_int(
                                  static_cast<uint32_t>(kong_max_floors(rows_) - floors_ + 1)))
                            : 0;
  for (int32_t f = 0; f < floors_; ++f) {
    floor_row_.push_back(rows_ - 1 - kFloorSpacing * (f + raise));
    if (floor_row_[f] != rows_ - 1)
      for (int32_t c = 1; c < cols_ - 1; ++c) at(floor_row_[f], c) = kKongWall;
  }
  busy_.assign(static_cast<std::size_t>(floors_) * cols_, 0);
  lad_.assign(floors_, {});
}

// Ladders up to floor f stand on floor f - 1 and reach one cell above floor f (as in the
// shipped maps), two cells wide. Ladders of neighbouring floors share a walking row, so their
// columns (and one column either side) must not meet.
bool Builder::lay_ladders() {
  for (int32_t f = 1; f < floors_; ++f) {
    const int32_t n = draw(k_.ladders);
    for (int32_t j = 0; j < n; ++j) {
      std::vector<int32_t> candidates;
      for (int32_t c = 1; c + 1 < cols_ - 1; ++c) {
        bool ok = true;
        for (int32_t cc = c - 1; cc <= c + 2 && ok; ++cc) ok = !busy(f, cc) && !busy(f - 1, cc);
        if (ok) candidates.push_back(c);
      }
      const int32_t c = pick(candidates);
      if (c < 0) return false;
      lad_[f].push_back(c);
      for (int32_t r = walk_row(f); r <= walk_row(f - 1); ++r)
        at(r, c) = at(r, c + 1) = kKongLadder;
      reserve(f, c - 1, c + 2);
      reserve(f - 1, c - 1, c + 2);
    }
  }
  return true;
}

// Target and ladder levels: the start on the bottom floor, the princess on the top one. Fire
// levels: both on the top floor, at opposite ends (the fire concept maps' layout).
bool Builder::place_start_and_princess() {
  const int32_t top = floors_ - 1;
  int32_t start_floor = 0, start_col = -1;
  if (k_.family == "fire") {
    // Start and princess within the outer quarters, on opposite sides.
    const int32_t quarter = std::max(1, (cols_ - 2) / 4);
    const bool left = rng_.uniform_int(2) == 0;
    const int32_t s = 1 + static_cast<int32_t>(rng_.uniform_int(quarter));
    const int32_t p = 1 + static_cast<int32_t>(rng_.uniform_int(quarter));
    start_floor = top;
    start_col = left ? s : cols_ - 1 - s;
    princess_col_ = left ? cols_ - 1 - p : p;
    if (busy(top, start_col) || busy(top, princess_col_)) return false;
  } else {
    std::vector<int32_t> starts, ends;
    for (int32_t c = 1; c < cols_ - 1; ++c) {
      if (!busy(0, c)) starts.push_back(c);
      if (!busy(top, c)) ends.push_back(c);
    }
    start_col = pick(starts);
    princess_col_ = pick(ends);
    if (start_col < 0 || princess_col_ < 0) return false;
  }
  princess_floor_ = top;
  at(walk_row(start_floor), start_col) = kKongPlayer;
  at(walk_row(top), princess_col_) = kKongPrincess;
  reserve(start_floor, start_col - 1, start_col + 1);
  reserve(top, princess_col_ - 1, princess_col_ + 1);
  return true;
}

// The target map's signature: a monster two cells in front of the princess, on the side the
// nearest ladder up to her floor arrives from (either side when she has no ladder).
bool Builder::place_guard() {
  const int32_t top = floors_ - 1;
  int32_t side = rng_.uniform_int(2) == 0 ? -1 : 1;
  int32_t best = cols_;
  for (int32_t c : lad_[top])
    for (int32_t cc : {c, c + 1})
      if (std::abs(cc - princess_col_) < best) {
        best = std::abs(cc - princess_col_);
        side = cc < princess_col_ ? -1 : 1;
      }
  // The other side when that one has no room (a wall or a ladder end there).
  for (const int32_t s : {side, -side}) {
    const int32_t c = princess_col_ + 2 * s;
    if (c < 2 || c > cols_ - 3 || busy(top, c) || busy(top, c + s)) continue;
    at(walk_row(top), c) = kKongMonster;
    reserve(top, c - 2, c + 2);
    return true;
  }
  return false;
}

// Holes of 1-2 cells in upper floors, a cell clear of any ladder, with a clear walking row
// above them (room to jump across). In fire levels the floor under a hole is fire.
bool Builder::place_gaps(int32_t n) {
  for (int32_t j = 0; j < n; ++j) {
    const int32_t width = 1 + static_cast<int32_t>(rng_.uniform_int(2));
    std::vector<int32_t> candidates;  // floor * cols + first column
    for (int32_t f = 1; f < floors_; ++f) {
      if (k_.family == "fire" && f != floors_ - 1) continue;  // only the floor played on
      for (int32_t c = 2; c + width - 1 <= cols_ - 3; ++c) {
        bool ok = true;
        for (int32_t cc = c - 1; cc <= c + width && ok; ++cc)
          ok = at(floor_row_[f], cc) == kKongWall && !busy(f, cc) && !busy(f - 1, cc);
        if (ok) candidates.push_back(f * cols_ + c);
      }
    }
    const int32_t pick_at = pick(candidates);
    if (pick_at < 0) return false;
    const int32_t f = pick_at / cols_, c = pick_at % cols_;
    for (int32_t cc = c; cc < c + width; ++cc) at(floor_row_[f], cc) = kKongEmpty;
    // Fire levels: a bed of fire under the hole, reaching up to a cell past each side.
    if (k_.family == "fire") {
      const int32_t from = c - static_cast<int32_t>(rng_.uniform_int(2));
      const int32_t to = c + width - 1 + static_cast<int32_t>(rng_.uniform_int(2));
      for (int32_t cc = std::max(1, from); cc <= std::min(cols_ - 2, to); ++cc)
        if (at(walk_row(f - 1), cc) == kKongEmpty) at(walk_row(f - 1), cc) = kKongFire;
    }
    reserve(f, c - 1, c + width);
    reserve(f - 1, c - 1, c + width);
  }
  return true;
}

// Fire (one or two cells wide) or single monsters on walking rows, standing on floor, with a
// clear cell on each side and two between hazards. Fire needs two free rows above its own (a floor
// under a full map's top boundary has one).
bool Builder::place_hazards(int32_t n, uint8_t code) {
  for (int32_t j = 0; j < n; ++j) {
    const int32_t width = code == kKongFire ? 1 + static_cast<int32_t>(rng_.uniform_int(2)) : 1;
    std::vector<int32_t> candidates;  // floor * cols + first column
    for (int32_t f = 0; f < floors_; ++f) {
      if (k_.family == "fire" && f != floors_ - 1) continue;
      const int32_t w = walk_row(f);
      if (code == kKongFire && f == floors_ - 1 && w - 1 < kFloorSpacing - 2) continue;
      for (int32_t c = 2; c + width - 1 <= cols_ - 3; ++c) {
        bool ok = true;
        for (int32_t cc = c - 1; cc <= c + width && ok; ++cc) ok = !busy(f, cc);
        for (int32_t cc = c; cc < c + width && ok; ++cc)
          ok = at(w, cc) == kKongEmpty && kong_is_wall_code(at(w + 1, cc));
        if (ok) candidates.push_back(f * cols_ + c);
      }
    }
    const int32_t pick_at = pick(candidates);
    if (pick_at < 0) return false;
    const int32_t f = pick_at / cols_, c = pick_at % cols_;
    for (int32_t cc = c; cc < c + width; ++cc) at(walk_row(f), cc) = code;
    // Two clear cells between neighbouring hazards: with one, a jump held for 4 frames a step
    // often cannot land between them.
    reserve(f, c - 2, c + width + 1);
  }
  return true;
}

bool Builder::build() {
  lay_floors();
  if (!lay_ladders() || !place_start_and_princess()) return false;
  int32_t monsters = draw(k_.monsters);
  if (k_.family == "target" && monsters > 0) {
    if (!place_guard()) return false;
    --monsters;
  }
  const int32_t gaps = floors_ > 1 ? draw(k_.gaps) : 0;
  return place_gaps(gaps) && place_hazards(draw(k_.pits), kKongFire) &&
         place_hazards(monsters, kKongMonster);
}

}  // namespace

KongLevelKnobs kong_family_knobs(const std::string& family) {
  KongLevelKnobs k;
  k.family = family;
  if (family == "target") return k;
  if (family == "ladder") {
    k.floors = {2, 4};
    k.ladders = {1, 3};
    k.gaps = {0, 2};
    k.pits = {0, 0};
    k.monsters = {0, 0};
    return k;
  }
  if (family == "fire") {
    k.floors = {1, 3};
    k.ladders = {0, 0};
    k.gaps = {0, 2};
    k.pits = {1, 4};
    k.monsters = {0, 0};
    return k;
  }
  if (family == "concepts") {
    k = kong_family_knobs("ladder");
    k.family = family;
    return k;
  }
  throw InvalidArgument("Monster Kong level family '" + family +
                        "' must be one of \"target\", \"ladder\", \"fire\", \"concepts\"");
}

const std::vector<std::string>& kong_level_families() {
  static const std::vector<std::string> names = {"target", "ladder", "fire"};
  return names;
}

int32_t kong_max_floors(int32_t rows) { return rows / kFloorSpacing; }

KongLevelKnobs kong_concept_knobs(const KongLevelKnobs& k, uint64_t id) {
  KongLevelKnobs sub = kong_family_knobs(id % 2 == 0 ? "ladder" : "fire");
  sub.rows = k.rows;
  sub.cols = k.cols;
  return sub;
}

bool kong_generate_attempt(const KongLevelKnobs& k, uint64_t id, uint32_t attempt, KongMap& out) {
  if (k.family == "concepts") {
    const bool done = kong_generate_attempt(kong_concept_knobs(k, id), id, attempt, out);
    out.source = "concepts level " + std::to_string(id);
    return done;
  }
  out.source = k.family + " level " + std::to_string(id);
  Builder b(k, id, attempt, out);
  return b.build();
}

KongMapFeatures kong_map_features(const KongMap& m) {
  KongMapFeatures f;
  const auto code = [&](int32_t r, int32_t c) { return m.at(r, c); };
  for (int32_t r = 1; r < m.rows; ++r) {
    int32_t walls = 0;
    for (int32_t c = 1; c < m.cols - 1; ++c) walls += kong_is_wall_code(code(r, c)) ? 1 : 0;
    if (3 * walls < m.cols - 2) continue;
    ++f.floors;
    if (r == m.rows - 1) continue;
    // Gaps: runs of cells in the floor row that are neither wall nor ladder.
    bool in_gap = false;
    for (int32_t c = 1; c < m.cols - 1; ++c) {
      const bool hole = !kong_is_wall_code(code(r, c)) && code(r, c) != kKongLadder;
      if (hole && !in_gap) ++f.gaps;
      in_gap = hole;
    }
  }
  // Ladders: 4-connected groups of ladder cells.
  std::vector<uint8_t> seen(m.codes.size(), 0);
  std::vector<int32_t> stack;
  for (int32_t i = 0; i < m.rows * m.cols; ++i) {
    if (m.codes[i] == kKongFire) ++f.pits;
    if (m.codes[i] == kKongMonster) ++f.monsters;
    if (m.codes[i] != kKongLadder || seen[i]) continue;
    ++f.ladders;
    stack.assign(1, i);
    seen[i] = 1;
    while (!stack.empty()) {
      const int32_t cell = stack.back();
      stack.pop_back();
      const int32_t r = cell / m.cols, c = cell % m.cols;
      const int32_t next[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const auto& n : next) {
        if (n[0] < 0 || n[1] < 0 || n[0] >= m.rows || n[1] >= m.cols) continue;
        const int32_t j = n[0] * m.cols + n[1];
        if (m.codes[j] == kKongLadder && !seen[j]) {
          seen[j] = 1;
          stack.push_back(j);
        }
      }
    }
  }
  return f;
}

}  // namespace shoal
