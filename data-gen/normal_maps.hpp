// Normal maps for the image codec's tests and benchmarks, under data-gen's contract (README.md):
// the same parameters and seed give the same values on every IEEE-754 platform (only +, -, *, /,
// sqrt, floor, the polynomial sincos_turns and the xoshiro256** PRNG; no libm exp or tanh).
#pragma once

#include <cstdint>
#include <vector>

namespace uvc::datagen {

// A tangent-space map from a procedural height field: waves at several scales, round bumps
// (rivets), cracks (narrow grooves along random lines), then 8-bit quantization with optional
// grain: v = round((n + 1) / 2 * 255 + g), g a zero-mean noise of standard deviation
// grain_steps (Irwin-Hall: a sum of 4 uniforms), clamped to 0..255.
struct TangentMap {
  uint32_t width = 512, height = 512;
  double strength = 1.0;     // slope scale of the height field (0: flat)
  uint32_t bumps = 40;       // rivets
  uint32_t cracks = 6;
  double grain_steps = 0.0;  // noise in 8-bit steps
};
// width * height * 3 values (R, G, B; n = 2 v / 255 - 1), rows from the top. Throws
// std::invalid_argument for a zero or too large size or a negative parameter.
std::vector<uint8_t> tangent_map(uint64_t seed, const TangentMap& params);

// A world-space normal pass of an analytic scene seen by an orthographic camera looking down -z:
// a tilted floor in the lower part, spheres and a cylinder standing on it, background (no
// surface) elsewhere. Normals point towards the viewer's side of each surface.
struct RenderPass {
  uint32_t width = 640, height = 360;
  uint32_t spheres = 7;
};
struct RenderPassImage {
  std::vector<float> xyz;     // 3 per pixel; (0, 0, 0) on the background
  std::vector<uint8_t> mask;  // 1 where a surface is hit
};
RenderPassImage render_pass(uint64_t seed, const RenderPass& params);

}  // namespace uvc::datagen
