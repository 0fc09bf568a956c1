// Steps an installed shoal's fish maze and checks that episodes end.
#include <batch_envs/registry.h>

#include <cstdio>
#include <vector>

int main() {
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
