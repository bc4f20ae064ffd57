// The stability bench's window onto libuvc's internals (tools/bench/bench_stability.cpp): the
// comparisons it makes against the library's own steps, the closed-form spherical Fibonacci
// inverse against the exact one, the mapping in float and as Eq. 19 is written against uvc's
// double form, and the Morton key zfp's input is sorted by (bench_peers.cpp).
//
// Deliberately not the public API: these measure how the codec is built, which no caller needs
// and which changes with it (the public uvc.h stays the contract). Only plain types cross this
// header, so the bench includes uvc/uvc.h and this, never a private header; probe.cpp alone
// reaches libuvc/src/internal, through the uvc_internal target that only tests and this probe
// link (it is never installed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::probe {

// The codec's steps (windows by key, the mapping, the quantizer, the inverse mapping) with the
// mapping computed in one of these ways; the quantizer is uvc's, in double, in every variant.
enum class MapVariant { uvc_double, uvc_float, eq19_double, eq19_float };
const char* variant_name(MapVariant v);
// xyz: float triplets; quantizer: UVC_QUANTIZER_OCT or _SF; the margin is the library's default.
std::vector<float> emulate_mapping(uint32_t quantizer, int bits, int window_bits, const std::vector<float>& xyz, MapVariant v);

// Every vector through a spherical Fibonacci encoder and the exact decoder: the closed-form
// inverse in double (the library's), or at the published implementations' float precision.
std::vector<float> sf_closed_form_trip(int bits, const std::vector<float>& xyz);
std::vector<float> sf_closed_form_float_trip(int bits, const std::vector<float>& xyz);

struct SfVariantStats {
  uint64_t misses = 0;       // strictly farther than the nearest point (ties are not misses)
  uint64_t beyond = 0;       // farther than the exact quantizer's largest error on the samples
  uint64_t far = 0;          // more than 90 degrees off
  double max_deg = 0, worst_excess_deg = 0;
};

struct SfRow {
  int bits;
  uint64_t samples = 0;
  double max_exact_deg = 0;
  SfVariantStats closed_double, closed_float;
  uint64_t brute_checked = 0, brute_agree = 0;
};

// The closed form (double and float) against the exact encoder on samples (unit double
// triplets), and the exact encoder against exhaustion on `brute` of them.
SfRow sf_closed_form_row(int bits, const std::vector<double>& samples, size_t brute);

// A unit vector orthogonal to unit v (the library's choice).
void any_orthogonal(const double v[3], double out[3]);

// uvc's window key of each float triplet at `bits` key bits (0..20), on `threads` threads.
void window_keys(const float* xyz, size_t n, int bits, uint32_t* keys, int threads);

}  // namespace uvc::probe
