#pragma once
// Colour transfer functions shared by import (8-bit vertex colours) and rendering (textures).

namespace genzi {

// sRGB transfer function (IEC 61966-2-1), decoding: an encoded value in [0, 1] -> linear.
float srgb_to_linear(float encoded);

}  // namespace genzi
