// Steps an installed shoal's fish maze and checks that episodes end; then, when the package was
// installed with the default MNIST set, checks that MnistGame-v0 loads it from the installed
// share dir (argv[1] is the install prefix), ahead of the build tree, and steps it.
#include <batch_envs/registry.h>
#include <io/mnist_files.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

int fish_maze() {
  shoal::MakeOptions options;
  options.num_envs = 64;
  auto env = shoal::make_env("FishMaze-v0", options);
  env->reset(uint64_t{1});
  std::vector<int32_t> actions(64, 1);
  int ended = 0;
  for (int t = 0; t < 1100; ++t) {
    for (int i = 0; i < 64; ++i) actions[i] = (t * 7 + i) % 4;
    env->step(actions);
    for (int i = 0; i < 64; ++i) ended += env->truncated()[i] | env->terminated()[i];
  }
  std::printf("consumer: %d episodes ended\n", ended);
  return ended >= 64 ? 0 : 1;
}

int mnist_game(const std::string& prefix) {
  const std::filesystem::path installed = std::filesystem::path(prefix) / "share/shoal/mnist";
  if (!std::filesystem::is_directory(installed)) {
    // Only a package installed before scripts/fetch_mnist.sh ran lacks it; CI must not.
    std::printf("consumer: no MNIST set installed under %s\n", installed.c_str());
    return std::getenv("CI") != nullptr ? 1 : 0;
  }
  const shoal::MnistPaths paths = shoal::find_mnist("", "train");
  const std::string want = std::filesystem::canonical(installed).string();
  const std::string got = std::filesystem::canonical(paths.images).parent_path().string();
  if (got != want) {
    std::printf("consumer: MNIST found in %s, expected the installed %s\n", got.c_str(),
                want.c_str());
    return 1;
  }
  shoal::MakeOptions options;
  options.num_envs = 8;
  auto env = shoal::make_env("MnistGame-v0", options);
  env->reset(uint64_t{3});
  std::vector<int32_t> actions(8, 1);
  for (int t = 0; t < 50; ++t) env->step(actions);
  std::printf("consumer: MnistGame-v0 stepped with the installed set %s\n", got.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (fish_maze() != 0) return 1;
  return argc > 1 ? mnist_game(argv[1]) : 0;
}
