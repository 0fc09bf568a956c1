#pragma once
// The committed golden parameter hashes of short deterministic learner runs
// (tests/learners/golden_hashes.json, docs/a3c.md and docs/world_model.md "What determinism
// covers"). The bits a learner trains to depend on its arithmetic and on the CPU's instruction
// set (-march=native picks the vector paths), so the file holds one set of hashes per build
// kind. A hash that differs from the committed one fails its test with what to do; a build
// kind with no hashes yet skips (there is nothing to compare with) and says how to record them.
// SHOAL_UPDATE_GOLDEN=1 rewrites this build kind's hashes instead of comparing.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "sweep/grid.h"

namespace shoal::testing {

inline const char* const kGoldenUpdateCommand =
    "SHOAL_UPDATE_GOLDEN=1 build/release/tests/shoal_tests --gtest_filter='GoldenHashes.*'";

// What determines the bits besides the source: the vector ISA the build targets (-march=native
// picks the AVX-512 or AVX2 kernels and the vector width of Eigen's products). Not the compiler
// nor the sanitizers: gcc 12 -O3 and clang 14 -O2 with ASan + UBSan gave the same four hashes
// on the dev container's Zen 4 (docs/a3c.md, "What determinism covers"), as IEEE arithmetic
// without contraction (-ffp-contract=off) and without fast-math must. A compiler that gives
// other bits is a finding: add it to the kind here, with its hashes, and say so in those docs.
inline std::string build_kind() {
#if defined(__AVX512F__)
  std::string kind = "avx512";
#elif defined(__AVX2__)
  std::string kind = "avx2";
#else
  std::string kind = "sse2";
#endif
#if defined(__FMA__)
  kind += " fma";
#endif
  return kind;
}

// FNV-1a of the parameters' bytes: the `params_hash` of the A3C sweep records.
inline std::string params_hash(std::span<const float> params) {
  return sweep::stable_hash(
      std::string(reinterpret_cast<const char*>(params.data()), params.size_bytes()));
}

inline bool updating_golden() {
  const char* v = std::getenv("SHOAL_UPDATE_GOLDEN");
  return v && std::string(v) == "1";
}

inline nlohmann::json read_golden() {
  std::ifstream in(SHOAL_GOLDEN_FILE);
  if (!in) return {{"hashes", nlohmann::json::object()}};
  return nlohmann::json::parse(in);
}

// Compares `got` with the committed hash of `name` for this build kind; `records` names the
// committed records whose bits depend on the case. With SHOAL_UPDATE_GOLDEN=1 it stores `got`
// instead (the file is rewritten whole, through a temporary file; run the test binary, not
// ctest -j, whose processes would race).
inline void check_golden(const std::string& name, const std::string& got,
                         const std::string& records) {
  nlohmann::json golden = read_golden();
  const std::string kind = build_kind();
  nlohmann::json& hashes = golden["hashes"][kind];
  if (!hashes.is_object()) hashes = nlohmann::json::object();  // a kind not recorded yet
  if (updating_golden()) {
    if (hashes.value(name, "") != got) {
      std::printf("[golden] %s (%s): %s -> %s\n", name.c_str(), kind.c_str(),
                  hashes.value(name, "none").c_str(), got.c_str());
      hashes[name] = got;
      const std::string tmp = std::string(SHOAL_GOLDEN_FILE) + ".tmp";
      std::ofstream(tmp) << golden.dump(2) << "\n";
      std::filesystem::rename(tmp, SHOAL_GOLDEN_FILE);
    }
    return;
  }
  if (!hashes.contains(name))
    GTEST_SKIP() << "no golden hash of '" << name << "' for the build kind '" << kind << "' in "
                 << SHOAL_GOLDEN_FILE << " (this run gives " << got
                 << "); record this kind's hashes with `" << kGoldenUpdateCommand
                 << "` (the same build twice first, to see that they repeat) and commit them";
  EXPECT_EQ(hashes.at(name).get<std::string>(), got)
      << "'" << name << "' trained to other parameters than the committed golden hash ("
      << SHOAL_GOLDEN_FILE << ", build kind '" << kind << "'): the learner's arithmetic (or an "
      << "env's dynamics) changed. If the change is intended, rewrite the hashes with `"
      << kGoldenUpdateCommand << "` and, in the same commit, redo the committed records that "
      << "depend on these bits (" << records << ") or say where they are cited that they are from "
      << "an older build (their timing.commit), as docs/perf_gate.md asks for a changed kernel "
      << "hash.";
}

}  // namespace shoal::testing
