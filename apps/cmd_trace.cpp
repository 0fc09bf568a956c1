// `shoal trace MonsterKong-v0 --map FILE --actions SCRIPT --out FILE.json`: replays an action
// script one action per frame (no repeat) and writes one JSON record per frame.
#include <fstream>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/monster_kong_cli.h"
#include "batch_envs/monster_kong_env.h"
#include "batch_envs/vector_env.h"
#include "kernels/error.h"

namespace shoal::cli {
namespace {

struct TraceArgs {
  std::string env, map, actions, out, config;
  uint64_t seed = 0;
};

const char* cause_name(int32_t cause, bool truncated) {
  switch (cause) {
    case kKongWin:
      return "win";
    case kKongBurnt:
      return "fire";
    case kKongCaught:
      return "monster";
    default:
      return truncated ? "time limit" : nullptr;
  }
}

void run_trace(const TraceArgs& args) {
  if (args.env != "MonsterKong-v0")
    throw InvalidArgument("trace supports MonsterKong-v0 only, got '" + args.env + "'");
  const nlohmann::json config =
      args.config.empty() ? nlohmann::json::object() : parse_json_option("--config", args.config);
  auto env = make_kong_replay(args.map, config, args.seed);
  const auto& venv = dynamic_cast<const VectorEnv<MonsterKongEnv>&>(*env);
  const auto& p = venv.model().params;
  const auto actions = parse_kong_actions(args.actions);
  static const char* kNames[kKongNumActions] = {"left", "right", "jump", "up", "down", "stay"};

  nlohmann::json records = nlohmann::json::array();
  for (std::size_t t = 0; t < actions.size(); ++t) {
    env->step(std::vector<int32_t>{actions[t]});
    const auto& s = venv.state();
    const bool terminated = env->terminated()[0], truncated = env->truncated()[0];
    const char* cause = cause_name(terminated ? env->info("cause")[0] : 0, truncated);
    records.push_back({{"frame", t + 1},
                       {"action", kNames[actions[t]]},
                       {"x", kong_box_origin(s.x[0], p.player_w)},
                       {"y", kong_box_origin(s.y[0], p.player_h)},
                       {"cx", s.x[0]},
                       {"cy", s.y[0]},
                       {"vy", s.speed[0]},
                       {"jumping", s.jumping[0] != 0},
                       {"on_ladder", s.on_ladder[0] != 0},
                       {"reward", env->reward()[0]},
                       {"terminated", terminated},
                       {"truncated", truncated},
                       {"cause", cause ? nlohmann::json(cause) : nlohmann::json(nullptr)}});
    if (terminated || truncated) break;
  }
  std::ofstream out(args.out);
  if (!out) throw FileError(args.out + ": cannot open file for writing");
  out << records.dump(1) << "\n";
  std::cout << "wrote " << records.size() << " frames to " << args.out << "\n";
}

}  // namespace

void add_trace_command(CLI::App& app) {
  auto args = std::make_shared<TraceArgs>();
  auto* cmd = app.add_subcommand("trace", "Replay an action script frame by frame to JSON");
  cmd->add_option("env", args->env, "Env id (MonsterKong-v0)")->required();
  cmd->add_option("--map", args->map,
                  "Map file or shipped map name (or a level range's first level: --config "
                  "'{\"levels\": {\"family\": \"target\", \"start\": 7}}')");
  cmd->add_option("--actions", args->actions, "Action script, e.g. \"right*7,jump,right*8\"")
      ->required();
  cmd->add_option("--out", args->out, "Output JSON file")->required();
  cmd->add_option("--config", args->config, "Env config overrides as a JSON object");
  cmd->add_option("--seed", args->seed, "Reset seed (matters with rpp/spr/fm)")
      ->capture_default_str();
  cmd->callback([args] { run_trace(*args); });
}

}  // namespace shoal::cli
