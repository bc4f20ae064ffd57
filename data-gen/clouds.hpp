// Point clouds for the cloud layout's tests and benchmarks (issue 9), under data-gen's contract
// (README.md): the same parameters and seed give the same floats on every IEEE-754 platform (only
// +, -, *, /, sqrt, floor, the polynomial sincos_turns and the xoshiro256** PRNG; no atan2).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uvc::datagen {

enum class Shape { sphere, torus, ground, cylinder };
// By their command-line names ("sphere", "torus", "ground", "cylinder"); throws std::invalid_argument.
Shape parse_shape(const std::string& name);
const std::vector<std::string>& shape_names();

struct ScanParams {
  uint64_t count = 100000;
  std::vector<Shape> shapes = {Shape::torus, Shape::sphere, Shape::ground};
  double noise = 2e-4;      // position noise, standard deviation per coordinate (Irwin-Hall, 4 uniforms)
  double az_step = 1e-3;    // the scanner's azimuth bins, in pseudo-angle units (4 per turn)
  bool surfels = false;     // add a radius per point and a colour
};

struct ScanCloud {
  std::vector<float> positions, normals;  // 3 per point, in scanner order
  std::vector<float> radius;              // surfels: a disc radius per point
  std::vector<uint8_t> rgb;               // surfels: 3 per point
};

// Points sampled uniformly (by area) on analytic shapes with their exact normals (before the
// noise), in the order a spinning scanner at (0.3, -2.5, 1.2) would record them: by azimuth bin,
// then elevation. Shapes: a sphere (radius 0.35 at (1.2, 0.3, 0.35)), a torus (0.6 / 0.2 at
// (0, 0, 0.4)), a wavy ground z = 0.03 sin(3x) cos(2y) over [-1.5, 2] x [-1.2, 1.5], a cylinder
// (radius 0.25, height 0.8 at (-0.9, 0.6)). Throws std::invalid_argument for bad parameters.
ScanCloud scan_cloud(uint64_t seed, const ScanParams& params);

}  // namespace uvc::datagen
