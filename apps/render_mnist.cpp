// `shoal render MnistGame-v0 --out FILE.png`: a contact sheet of a few envs (rows) over a few
// steps (columns) under a random policy. The first column is the episode's goal image, the next
// the reset image, then one image per step; under each, the digit it shows and the action that
// led to it (index and op). A green frame marks the step that reached the goal.
#include <cstdio>
#include <string>
#include <vector>

#include "apps/render.h"
#include "batch_envs/registry.h"
#include "core/error.h"
#include "envs/mnist_game/env.h"
#include "io/bitmap_font.h"
#include "io/png.h"

namespace shoal::cli {
namespace {

constexpr int32_t kScale = 4;                    // image pixels per MNIST pixel
constexpr int32_t kImage = kMnistSide * kScale;  // 112
constexpr int32_t kFont = 2;                     // font pixels per glyph pixel
constexpr int32_t kLine = (kGlyphHeight + 2) * kFont;
constexpr int32_t kPad = 6;
constexpr int32_t kCellW = kImage + 2 * kPad;
constexpr int32_t kCellH = kImage + 2 * kPad + 2 * kLine;

const uint8_t kWhite[3] = {255, 255, 255};
const uint8_t kGray[3] = {150, 150, 150};
const uint8_t kGreen[3] = {60, 200, 60};
const uint8_t kBackground[3] = {30, 30, 40};

// One labelled cell at column col, row row of the sheet.
void draw_cell(Image& sheet, int32_t col, int32_t row, const uint8_t* pixels,
               const std::string& line1, const std::string& line2, bool frame) {
  const int32_t x0 = col * kCellW + kPad, y0 = row * kCellH + kPad;
  if (frame)
    for (int32_t y = y0 - 3; y < y0 + kImage + 3; ++y)
      for (int32_t x = x0 - 3; x < x0 + kImage + 3; ++x)
        for (int c = 0; c < 3; ++c) sheet.at(x, y)[c] = kGreen[c];
  for (int32_t y = 0; y < kImage; ++y)
    for (int32_t x = 0; x < kImage; ++x) {
      const uint8_t v = pixels[(y / kScale) * kMnistSide + x / kScale];
      for (int c = 0; c < 3; ++c) sheet.at(x0 + x, y0 + y)[c] = v;
    }
  draw_text(sheet, x0, y0 + kImage + kPad, line1, kWhite, kFont);
  draw_text(sheet, x0, y0 + kImage + kPad + kLine, line2, kGray, kFont);
}

}  // namespace

void render_mnist_game(const RenderArgs& args) {
  if (args.num_envs < 1 || args.num_envs > 64 || args.steps < 1 || args.steps > 64)
    throw InvalidArgument("MnistGame-v0 render: --num-envs " + std::to_string(args.num_envs) +
                          " and --steps " + std::to_string(args.steps) +
                          " must each be in [1, 64]");
  if (!args.actions.empty() || !args.map.empty() || args.gif)
    throw InvalidArgument(
        "MnistGame-v0 render draws a contact sheet under a random policy; --actions, --map and "
        "--gif are not supported for it");
  // Always pixels, whatever else the user's config says.
  MakeOptions options;
  options.num_envs = args.num_envs;
  options.config = args.config;
  options.config["obs"] = "pixels";
  auto env = make_env("MnistGame-v0", options);
  const auto ops = parse_mnist_ops(env->spec().config["ops"].get<std::string>());
  const auto n = env->num_envs();
  const int32_t cols = args.steps + 2;
  Image sheet(cols * kCellW, static_cast<int32_t>(n) * kCellH, 3);
  for (std::size_t k = 0; k < sheet.pixels.size(); k += 3)
    for (int c = 0; c < 3; ++c) sheet.pixels[k + c] = kBackground[c];

  auto row_pixels = [&](std::span<const std::byte> bytes, int64_t i) {
    return reinterpret_cast<const uint8_t*>(bytes.data()) + i * kMnistImageBytes;
  };
  // Goal and reset columns.
  env->reset(args.seed);
  for (int64_t i = 0; i < n; ++i) {
    draw_cell(sheet, 0, static_cast<int32_t>(i), row_pixels(env->output_bytes("goal"), i),
              "GOAL " + std::to_string(env->info("goal_digit")[i]), "", false);
    draw_cell(sheet, 1, static_cast<int32_t>(i), row_pixels(env->observation_bytes(), i),
              "DIGIT " + std::to_string(env->info("digit")[i]), "START", false);
  }
  // One column per step of a uniform random policy.
  std::vector<int32_t> actions(n);
  std::vector<uint8_t> ended(n, 0);
  for (int32_t t = 1; t <= args.steps; ++t) {
    for (int64_t i = 0; i < n; ++i) {
      CounterRng rng(args.seed + i, 0, static_cast<uint32_t>(t), RngStream::Policy);
      actions[i] = static_cast<int32_t>(rng.uniform_int(static_cast<uint32_t>(ops.size())));
    }
    env->step(actions);
    for (int64_t i = 0; i < n; ++i) {
      const bool reset = ended[i] != 0;  // NextStep: this step only reset the env
      const bool hit = env->terminated()[i] != 0;
      // (snprintf: gcc 12 warns falsely (-Wrestrict) on "literal" + std::string here.)
      char act[32] = "RESET";
      if (!reset)
        std::snprintf(act, sizeof(act), "A%d %s", actions[i], ops[actions[i]].text().c_str());
      draw_cell(sheet, t + 1, static_cast<int32_t>(i), row_pixels(env->observation_bytes(), i),
                "DIGIT " + std::to_string(env->info("digit")[i]),
                std::string(act) + (hit ? " R1" : ""), hit);
      ended[i] = env->terminated()[i] | env->truncated()[i];
    }
  }
  write_png(args.out, sheet);
}

}  // namespace shoal::cli
