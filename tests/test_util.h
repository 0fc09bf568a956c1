#pragma once
// Small helpers shared by the tests.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace shoal::testing {

// Writes text to a fresh file under the test temp dir and returns its path.
inline std::string write_temp_file(const std::string& name, const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() / "shoal_tests" /
                   (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Runs f and returns the message of the exception of type E it must throw.
template <class E, class F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return {};
}

}  // namespace shoal::testing
