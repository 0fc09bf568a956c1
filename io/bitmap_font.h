#pragma once
// A tiny built-in 5x7 bitmap font for labels in rendered pictures (digits, + - * : = . / and
// the capital letters), so that contact sheets need no font library.

#include <cstdint>
#include <string_view>

#include "io/png.h"

namespace shoal {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7;

// Width in pixels of text drawn at `scale` (glyph + 1 px gap per character).
int32_t text_width(std::string_view text, int32_t scale = 1);

// Draws text with its top-left corner at (x, y), each font pixel a scale x scale block of
// `color` (one value per channel of img; gray images use color[0]). Lower-case letters are drawn
// as capitals; characters without a glyph are drawn as a hollow box. Pixels outside img are
// clipped.
void draw_text(Image& img, int32_t x, int32_t y, std::string_view text, const uint8_t* color,
               int32_t scale = 1);

}  // namespace shoal
