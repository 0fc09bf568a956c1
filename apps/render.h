#pragma once
// `shoal render ENV ...`: pictures of an env, one renderer per env id. A renderer is a plain
// function registered in render_table() (cmd_render.cpp).

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal::cli {

struct RenderArgs {
  std::string env;                                   // env id
  std::string out;                                   // output file (PNG unless the env says)
  nlohmann::json config = nlohmann::json::object();  // env config overrides (--config JSON)
  std::string map;                                   // map file, for envs that have maps
  std::string actions;                               // action script, e.g. "right*7,jump"
  int64_t num_envs = 4;                              // rows of a contact sheet
  int32_t steps = 6;                                 // columns of a contact sheet
  uint64_t seed = 0;
  bool gif = false;  // whole episode as numbered frames
};

using Renderer = std::function<void(const RenderArgs&)>;

// Renderers (one file each).
void render_monster_kong(const RenderArgs& args);

// env id -> renderer; envs add their entry in cmd_render.cpp.
const std::map<std::string, Renderer>& render_table();

// The renderers, one file each (render_<env>.cpp).
void render_mnist_game(const RenderArgs& args);  // MnistGame-v0: contact sheet

}  // namespace shoal::cli
