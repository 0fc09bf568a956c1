// `shoal render ENV --out FILE.png [...]`: dispatches to the env's renderer.
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/render.h"
#include "core/error.h"

namespace shoal::cli {

const std::map<std::string, Renderer>& render_table() {
  // One line per env that can draw itself.
  static const std::map<std::string, Renderer> table = {
      {"MnistGame-v0", render_mnist_game},
      {"MonsterKong-v0", render_monster_kong},
  };
  return table;
}

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto config_text = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("render", "Draw an env's observations or frames to an image");
  cmd->add_option("env", args->env, "Env id")->required();
  cmd->add_option("--out", args->out, "Output image file")->required();
  cmd->add_option("--config", *config_text, "Env config overrides as a JSON object");
  cmd->add_option("--map", args->map, "Map file (envs with maps)");
  cmd->add_option("--actions", args->actions, "Action script, e.g. \"right*7,jump,right*8\"");
  cmd->add_option("--num-envs", args->num_envs, "Envs shown")->capture_default_str();
  cmd->add_option("--steps", args->steps, "Steps shown per env")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Reset seed")->capture_default_str();
  cmd->add_flag("--gif", args->gif, "Write the whole episode (numbered frames)");
  cmd->callback([args, config_text] {
    if (!config_text->empty()) args->config = parse_json_option("--config", *config_text);
    const auto& table = render_table();
    auto it = table.find(args->env);
    if (it == table.end()) {
      std::string ids;
      for (const auto& [id, r] : table) ids += (ids.empty() ? "" : ", ") + id;
      throw InvalidArgument("no renderer for env '" + args->env +
                            "'; renderers: " + (ids.empty() ? "none yet" : ids));
    }
    it->second(*args);
    std::cout << "wrote " << args->out << "\n";
  });
}

}  // namespace shoal::cli
