// uvc-datagen's generators: seeded, platform-independent sets of 3D unit vectors for tests and
// benchmarks. The contract (data-gen/README.md): the same generator, parameters and seed give the
// same floats, bit for bit, on every IEEE-754 platform. To keep it, everything here uses only
// +, -, *, /, sqrt, floor, nextafter and ldexp (all exact or correctly rounded by IEEE 754 / C
// Annex F), a PRNG defined here, and sampling written out by hand: no libm sin/cos/atan2 (not
// correctly rounded, so they differ between C libraries) and no std:: distributions (their
// algorithms differ between standard libraries).
//
// Every generator returns count * 3 floats (x, y, z per vector) and throws std::invalid_argument
// for parameters it rejects.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::datagen {

// The most vectors one call produces (12 GB of output); more is rejected as a likely mistake.
constexpr uint64_t kMaxCount = 1000000000ull;

// SplitMix64 (Steele, Lea, Flood 2014): advances state by the golden gamma and returns its mix.
uint64_t splitmix64(uint64_t& state);

// xoshiro256** 1.0 (Blackman, Vigna 2018), seeded with four successive splitmix64 outputs of the
// seed.
class Rng {
 public:
  explicit Rng(uint64_t seed);
  // A given xoshiro256** state (not all zero), e.g. to check against the reference outputs.
  static Rng from_state(const uint64_t state[4]);
  uint64_t next();
  // Uniform in [0, 1): the top 53 bits of next() times 2^-53.
  double uniform();

 private:
  uint64_t s_[4];
};

// sin and cos of the angle 2*pi*turns, from polynomials (see README.md): deterministic, within a
// few ulps of the true values, and exact at multiples of a quarter turn (0, +-1, and +0 not -0).
void sincos_turns(double turns, double& s, double& c);
// The same for an angle in radians; |radians| <= pi/4 skips the turns conversion.
void sincos_rad(double radians, double& s, double& c);

// N uniform random unit vectors: z = 2u - 1, phi = 2 pi u', x, y = sqrt(1 - z^2) (cos, sin) phi.
std::vector<float> uniform(uint64_t seed, uint64_t count);

struct Camera {
  uint32_t width = 0, height = 0;
  double fov_deg = 60.0;  // vertical field of view, in (0, 180)
  bool jitter = false;    // a random point in each pixel instead of its centre
};
// One primary ray per pixel, row-major from the top-left, of a pinhole camera at the origin
// looking down -z with +y up and +x right. The seed matters only with jitter.
std::vector<float> camera_rays(uint64_t seed, const Camera& camera);

// Cosine-weighted bounce directions from the hit points of random camera rays in a small fixed
// scene (README.md). Misses are resampled, so there are exactly count rays. When normals is given
// it receives the surface normal of each ray's hit point (count * 3 floats).
std::vector<float> bounce_rays(uint64_t seed, uint64_t count, std::vector<float>* normals = nullptr);

enum class Adversarial {
  identical,
  antipodal,
  poles,
  seams,
  window_borders,
  tiny_cap,
  near_unit,
  great_circle,
  invalid,
};

// Kinds by their command-line names ("window-borders", ...), in enum order.
const std::vector<std::string>& adversarial_names();
std::string adversarial_name(Adversarial kind);
// Throws std::invalid_argument naming the valid kinds.
Adversarial parse_adversarial(const std::string& name);

// Angular radii, radians: antipodal's clusters (0.01 degree), tiny-cap (0.001 degree), poles' offsets.
double antipodal_radius();
double tiny_cap_radius();
constexpr double kPoleOffset = 1e-7;

// One group of window-borders output: `size` vectors from `first`, that differ only in component
// `axis` and are consecutive floats there ("below", "on", "above"; a fourth, -0, when "on" is
// +0). boundary is theta = i*pi/64 (is_theta, i in 1..63) or phi = -pi + j*2pi/128 (j in 0..127).
struct BorderGroup {
  bool is_theta;
  int index;
  int axis;
  size_t first, size;
};

std::vector<float> adversarial(Adversarial kind, uint64_t seed, uint64_t count);
// window-borders with the description of its groups (the last one may be cut short by count).
std::vector<float> window_borders(uint64_t seed, uint64_t count, std::vector<BorderGroup>* groups = nullptr);

}  // namespace uvc::datagen
