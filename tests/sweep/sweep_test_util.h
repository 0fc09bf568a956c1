#pragma once
// Helpers of the sweep tests: scratch folders, a fast deterministic run kind, record files.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sweep/build_id.h"
#include "sweep/runner.h"

namespace shoal::sweep::testing {

// A fresh, empty folder for the current test.
inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() / "shoal_tests" /
                   (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Run kind "test_poly": metrics are a pure function of (a, b, seed); b = -1 throws. Registered
// once for all tests.
inline void register_test_runner() {
  static const bool done = [] {
    RunnerKind k;
    k.description = "test: y = a * seed + b";
    k.defaults = {{"a", 1.0}, {"b", 0}, {"label", "x"}};
    k.run = [](const nlohmann::json& p, uint64_t seed, const RunContext&) {
      if (p["b"].get<int64_t>() == -1) throw std::runtime_error("b = -1 is refused");
      RunOutput out;
      out.metrics["y"] = p["a"].get<double>() * static_cast<double>(seed) + p["b"].get<double>();
      out.metrics["nested"]["flag"] = seed % 2 == 0;
      out.timing["clock"] = 123.0;
      return out;
    };
    register_runner("test_poly", k);
    return true;
  }();
  (void)done;
}

// results.jsonl as records without their timing (the part a rerun need not reproduce).
inline std::vector<nlohmann::json> records_without_timing(const std::filesystem::path& dir) {
  std::vector<nlohmann::json> out;
  std::ifstream in(dir / "results.jsonl");
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("timing");
    out.push_back(j);
  }
  return out;
}

inline std::size_t count_record_files(const std::filesystem::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir / "runs", ec))
    n += e.path().extension() == ".json";
  return n;
}

// Whether this build marks records deterministic: one from a clean commit (CI's) does, one from a
// working tree with uncommitted changes (a developer's before committing) does not
// (sweep/build_id.h).
inline bool clean_build() { return unrebuildable_reason(build_commit()).empty(); }

// Expects the record of a run that is a function of its parameters and seed: "deterministic":
// true from a clean build; from another, false, with "run_deterministic": true and the reason.
inline void expect_deterministic_run(const nlohmann::json& record) {
  EXPECT_EQ(record.at("deterministic").get<bool>(), clean_build()) << record.dump();
  if (!clean_build()) {
    EXPECT_TRUE(record.at("run_deterministic").get<bool>()) << record.dump();
    EXPECT_EQ(record.at("unrebuildable"), unrebuildable_reason(build_commit()));
  }
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace shoal::sweep::testing
