// The result store: atomic record files, leftovers of a killed write, corrupt records, the lock.
#include "sweep/store.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "sweep_test_util.h"
#include "test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

TEST(SweepStore, PutLoadAndResultsInRunOrder) {
  const auto dir = testing::scratch_dir();
  std::vector<SweepRun> runs(3);
  for (int i = 0; i < 3; ++i) {
    runs[i].index = i;
    runs[i].id = "id" + std::to_string(i);
  }
  {
    ResultStore store(dir.string());
    store.put({{"id", "id2"}, {"metrics", {{"y", 2}}}});
    store.put({{"id", "id0"}, {"metrics", {{"y", 0}}}});
    store.put({{"id", "id0"}, {"metrics", {{"y", 5}}}});  // replaces, never duplicates
    const auto records = store.load();
    ASSERT_EQ(records.size(), 2u);
    EXPECT_EQ(records.at("id0")["metrics"]["y"], 5);
    store.write_results(runs, records);
  }
  std::ifstream in(dir / "results.jsonl");
  std::string l0, l1, rest;
  std::getline(in, l0);
  std::getline(in, l1);
  EXPECT_FALSE(std::getline(in, rest));
  EXPECT_EQ(json::parse(l0)["index"], 0);
  EXPECT_EQ(json::parse(l1)["index"], 2);
}

TEST(SweepStore, InterruptedWriteLeftoversAreRemoved) {
  const auto dir = testing::scratch_dir();
  std::filesystem::create_directories(dir / "runs");
  // What a kill between open and rename leaves: a half-written temporary file.
  std::ofstream(dir / "runs" / "abc.json.tmp.4242") << "{\"id\": \"ab";
  ResultStore store(dir.string());
  EXPECT_TRUE(store.load().empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "runs" / "abc.json.tmp.4242"));
}

TEST(SweepStore, CorruptOrMisnamedRecordIsAFileError) {
  const auto dir = testing::scratch_dir();
  std::filesystem::create_directories(dir / "runs");
  std::ofstream(dir / "runs" / "abc.json") << "{\"id\": \"ab";
  {
    ResultStore store(dir.string());
    const auto msg = shoal::testing::error_message<FileError>([&] { store.load(); });
    EXPECT_NE(msg.find("abc.json: not a valid run record"), std::string::npos) << msg;
  }
  std::ofstream(dir / "runs" / "abc.json") << "{\"id\": \"xyz\"}";
  ResultStore store(dir.string());
  const auto msg = shoal::testing::error_message<FileError>([&] { store.load(); });
  EXPECT_NE(msg.find("does not match the file name abc"), std::string::npos) << msg;
}

TEST(SweepStore, SecondWriterIsRefused) {
  const auto dir = testing::scratch_dir();
  ResultStore first(dir.string());
  const auto msg =
      shoal::testing::error_message<FileError>([&] { ResultStore second(dir.string()); });
  EXPECT_NE(msg.find("another sweep is writing this folder"), std::string::npos) << msg;
}

}  // namespace
}  // namespace shoal::sweep
