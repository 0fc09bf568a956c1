#pragma once
// Procedural Monster Kong levels (docs/monster_kong.md, "Generated levels"): a family and its
// knobs turn a level id into a map, the same map for the same id on every machine.
//
// The generator builds levels that are solvable by construction: floors joined by two-wide
// ladders (the shipped maps' kind), hazards only where a jump clears them with room to take off
// and land, gaps only in upper floors and away from ladders. A breadth-first search over the real
// step function (level_solver.h) is the proof: kong_level (levels.h) runs it on every level it
// hands out, and the tests run it on thousands of ids per family.
//
// Randomness is Philox (core/rng.h) keyed by the level id under the family's own stream, with
// the attempt number as the counter's episode: the draws are integers only, so a level does not
// depend on the compiler, the CPU or the thread that makes it.

#include <cstdint>
#include <string>
#include <vector>

#include "envs/monster_kong/map_file.h"

namespace shoal {

// An inclusive range of a knob; a level draws its value uniformly from it.
struct KongKnob {
  int32_t lo = 0, hi = 0;
  bool operator==(const KongKnob&) const = default;
};

// What a family's levels look like. The defaults are the "target" family's; kong_family_knobs
// gives each family's own. Counts are per level except `ladders`, which is per pair of floors.
struct KongLevelKnobs {
  std::string family = "target";  // "target", "ladder", "fire" or "concepts"
  int32_t rows = 16, cols = 16;   // map size in cells, boundary included
  KongKnob floors{2, 4};          // floors, the bottom boundary included
  KongKnob ladders{1, 2};         // ladders joining two neighbouring floors
  KongKnob gaps{0, 2};            // holes (1-2 cells) in the upper floors
  KongKnob pits{0, 2};            // fires (1-2 cells) on the walking rows (jumped over)
  KongKnob monsters{1, 2};        // monsters on the walking rows (jumped over or stomped)
  bool operator==(const KongLevelKnobs&) const = default;
};

// The families and their defaults: "target" (2-4 floors, ladders, gaps, fire, monsters, one of
// them guarding the princess on the top floor, the start on the bottom floor), "ladder" (the
// curriculum's ladder concept: floors and several ladders, gaps, no fire or monsters) and "fire"
// (the fire concept: one floor with fire to jump, or two with fire-floored gaps, start and
// princess on the top floor, no ladders or monsters). "concepts" is the curriculum's mixture:
// even ids are "ladder" levels, odd ids "fire" levels, each with its family's default knobs
// (only the size is set). InvalidArgument for another name.
KongLevelKnobs kong_family_knobs(const std::string& family);
// The knobs a "concepts" level id is generated with.
KongLevelKnobs kong_concept_knobs(const KongLevelKnobs& k, uint64_t id);
const std::vector<std::string>& kong_level_families();

// The largest number of floors a map of `rows` rows holds (each floor needs three free rows).
int32_t kong_max_floors(int32_t rows);

// One attempt at level `id`: false when the draws leave no room for a hazard (the caller moves
// on to the next attempt). The knobs must be valid (kong_check_level_knobs, levels.h).
bool kong_generate_attempt(const KongLevelKnobs& k, uint64_t id, uint32_t attempt, KongMap& out);

// What a map holds, counted the way the generator's knobs count (for the distribution's
// histograms and the check that generated levels cover the shipped maps' features).
struct KongMapFeatures {
  int32_t floors = 0;    // rows that are mostly wall, the bottom boundary included
  int32_t ladders = 0;   // connected groups of ladder cells
  int32_t gaps = 0;      // runs of non-wall cells inside upper floors
  int32_t pits = 0;      // fire cells
  int32_t monsters = 0;  // monster cells
};
KongMapFeatures kong_map_features(const KongMap& map);

}  // namespace shoal
