// `shoal trace MonsterKong-v0 --map FILE --actions SCRIPT --out FILE.json`: replays an action
// script one action per frame (no repeat) and writes one JSON record per frame.
#include <fstream>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "batch_envs/action_script.h"
#include "core/error.h"
#include "envs/monster_kong/inspect.h"

namespace shoal::cli {
namespace {

struct TraceArgs {
  std::string env, map, actions, out, config;
  uint64_t seed = 0;
};

void run_trace(const TraceArgs& args) {
  if (args.env != "MonsterKong-v0")
    throw InvalidArgument("trace supports MonsterKong-v0 only, got '" + args.env + "'");
  const nlohmann::json config =
      args.config.empty() ? nlohmann::json::object() : parse_json_option("--config", args.config);
  auto env = make_kong_replay(args.map, config, args.seed);
  const auto actions = parse_action_script(env->spec(), args.actions);

  nlohmann::json records = nlohmann::json::array();
  for (std::size_t t = 0; t < actions.size(); ++t) {
    env->step(std::vector<int32_t>{actions[t]});
    const bool terminated = env->terminated()[0], truncated = env->truncated()[0];
    const char* cause = terminated ? kong_cause_name(env->info("cause")[0]) : nullptr;
    if (cause == nullptr && truncated) cause = "time limit";
    nlohmann::json record = {{"frame", t + 1}, {"action", env->spec().action_names[actions[t]]}};
    record.update(kong_physics_record(*env, 0));
    record.update({{"reward", env->reward()[0]},
                   {"terminated", terminated},
                   {"truncated", truncated},
                   {"cause", cause ? nlohmann::json(cause) : nlohmann::json(nullptr)}});
    records.push_back(std::move(record));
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
