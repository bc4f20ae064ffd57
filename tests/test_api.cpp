// What the library tells its callers (uvc.h, describe.cpp and measure.cpp): names, ranges and
// version agree with what uvc_encode does at their edges; uvc_angular_errors is the encoder's own
// measure (its max equals the declared bound exactly); uvc_info's blocks and its 0.1.0 size.
#include "support/vectors.hpp"

#include <uvc/uvc.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

using namespace uvc::test;

uvc_limits limits() {
  uvc_limits l;
  l.struct_size = sizeof l;
  EXPECT_EQ(uvc_get_limits(&l), UVC_OK);
  return l;
}

// uvc_encode's verdict on 1000 vectors with these parameters (the bound function checks the same).
uvc_code verdict(const uvc_encode_params& p) {
  static const std::vector<float> v = uniform_vectors(1000, 5);
  return encode(v, p).code;
}

}  // namespace

TEST(Api, VersionIsTheHeaders) {
  const std::string v = std::to_string(UVC_VERSION_MAJOR) + "." + std::to_string(UVC_VERSION_MINOR) + "." + std::to_string(UVC_VERSION_PATCH);
  EXPECT_EQ(uvc_version(), v);
  EXPECT_EQ(uvc_format_version(), std::to_string(UVC_FORMAT_MAJOR) + "." + std::to_string(UVC_FORMAT_MINOR));
}

TEST(Api, NamesOfEveryValueAndNoneForOthers) {
  EXPECT_STREQ(uvc_quantizer_name(UVC_QUANTIZER_OCT), "oct");
  EXPECT_STREQ(uvc_quantizer_name(UVC_QUANTIZER_SF), "sf");
  EXPECT_STREQ(uvc_quantizer_name(UVC_QUANTIZER_RINGS), "rings");
  EXPECT_STREQ(uvc_quantizer_name(UVC_QUANTIZER_IMAGE_GRID), "image-grid");
  EXPECT_EQ(uvc_quantizer_name(99), nullptr);
  EXPECT_EQ(uvc_quantizer_name(0xFFFFFFFFu), nullptr);
  EXPECT_STREQ(uvc_codec_name(UVC_CODEC_FIXED_RATE), "fixed-rate");
  EXPECT_STREQ(uvc_codec_name(UVC_CODEC_ORDER_FREE), "order-free");
  EXPECT_STREQ(uvc_codec_name(UVC_CODEC_IMAGE), "predictive-image");
  EXPECT_EQ(uvc_codec_name(99), nullptr);
  EXPECT_STREQ(uvc_layout_name(0), "set");
  EXPECT_STREQ(uvc_layout_name(UVC_LAYOUT_IMAGE), "image");
  EXPECT_EQ(uvc_layout_name(99), nullptr);
}

TEST(Api, LimitsAreWhatTheEncoderAccepts) {
  const uvc_limits l = limits();
  ASSERT_EQ(l.quantizers, 2u);  // oct and sf; RINGS is not a parameter
  EXPECT_EQ(uvc_quantizer_min_bits(UVC_QUANTIZER_RINGS), 0u);
  EXPECT_EQ(uvc_quantizer_max_bits(l.quantizers), 0u);
  for (uint32_t q = 0; q < l.quantizers; ++q) {
    const uint32_t lo = uvc_quantizer_min_bits(q), hi = uvc_quantizer_max_bits(q);
    ASSERT_GT(lo, 0u);
    ASSERT_GE(hi, lo);
    EXPECT_EQ(verdict(params(q, lo)), UVC_OK) << q;
    EXPECT_EQ(verdict(params(q, hi)), UVC_OK) << q;
    EXPECT_EQ(verdict(params(q, lo - 1)), UVC_ERROR_ARGUMENT) << q;
    EXPECT_EQ(verdict(params(q, hi + 1)), UVC_ERROR_ARGUMENT) << q;
  }
  EXPECT_EQ(verdict(params(l.quantizers, 16)), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(verdict(params(0, 16, l.window_bits_min)), UVC_OK);
  EXPECT_EQ(verdict(params(0, 16, l.window_bits_max)), UVC_OK);
  EXPECT_EQ(verdict(params(0, 16, l.window_bits_max + 1)), UVC_ERROR_ARGUMENT);
  uvc_encode_params p = params(0, 16);
  p.margin = l.margin_max;
  EXPECT_EQ(verdict(p), UVC_OK);
  p.margin = std::nextafter(l.margin_max, 2 * l.margin_max);
  EXPECT_EQ(verdict(p), UVC_ERROR_ARGUMENT);
  p = params(0, 16);
  p.max_error_deg = l.max_error_max_deg;
  EXPECT_EQ(verdict(p), UVC_OK);
  p.max_error_deg = std::nextafter(l.max_error_max_deg, 1000.0);
  EXPECT_EQ(verdict(p), UVC_ERROR_ARGUMENT);
  p.max_error_deg = std::nextafter(l.max_error_min_deg, 0.0);
  EXPECT_EQ(verdict(p), UVC_ERROR_BOUND);
  EXPECT_EQ(l.max_count, 0xFFFFFFFFull);
  uvc_limits small;
  small.struct_size = sizeof small - 1;
  EXPECT_EQ(uvc_get_limits(&small), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_get_limits(nullptr), UVC_ERROR_ARGUMENT);
}

// The declared bound is the max of uvc_angular_errors over the file's vectors, exactly, for both
// codecs; every error is the independent oracle's (tests/support) to the bit.
TEST(Api, AngularErrorsAreTheEncodersMeasure) {
  std::vector<float> v = uniform_vectors(40000, 9);  // above the one-thread threshold
  for (size_t i = 0; i < v.size(); i += 7) v[i] *= 3.5f;  // not unit length: normalized as the encoder does
  uvc_encode_params orderfree = params(0, 16);
  orderfree.max_error_deg = 0.5;
  for (const uvc_encode_params& p : {params(UVC_QUANTIZER_OCT, 12), params(UVC_QUANTIZER_SF, 18), orderfree}) {
    const Encoded e = encode(v, p);
    ASSERT_EQ(e.code, UVC_OK) << e.message;
    const std::vector<float> d = decode(e.bytes);
    std::vector<double> err(e.perm.size());
    uvc_error_stats s;
    s.struct_size = sizeof s;
    for (uint32_t threads : {1u, 2u}) {
      ASSERT_EQ(uvc_angular_errors(d.data(), 12, v.data(), 12, e.perm.size(), e.perm.data(), threads, err.data(), &s, nullptr), UVC_OK);
      EXPECT_EQ(s.max_deg, e.info.max_error_deg) << "codec " << e.info.codec;
      EXPECT_EQ(s.count, e.perm.size());
      EXPECT_EQ(err[s.max_index], s.max_deg);
      EXPECT_LE(s.mean_deg, s.rms_deg);
      EXPECT_LE(s.rms_deg, s.max_deg);
      EXPECT_LE(s.p99_deg, s.max_deg);
    }
    for (size_t j = 0; j < e.perm.size(); j += 97) ASSERT_EQ(err[j], error_deg(&v[3 * e.perm[j]], &d[3 * j])) << j;
  }
}

TEST(Api, AngularErrorsAtTheirEdges) {
  // identical, antipodal, orthogonal; an invalid reference (zero, NaN, Inf) is skipped as -1
  const float inf = INFINITY;
  const std::vector<float> ref = {0, 0, 2, 0, 0, 1, 1, 0, 0, 0, 0, 0, NAN, 0, 1, inf, 0, 0};
  const std::vector<float> dec = {0, 0, 1, 0, 0, -1, 0, 1, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0};
  std::vector<double> err(6);
  uvc_error_stats s;
  s.struct_size = sizeof s;
  ASSERT_EQ(uvc_angular_errors(dec.data(), 12, ref.data(), 12, 6, nullptr, 0, err.data(), &s, nullptr), UVC_OK);
  EXPECT_EQ(err[0], 0.0);
  EXPECT_EQ(err[1], 180.0);
  EXPECT_DOUBLE_EQ(err[2], 90.0);
  EXPECT_EQ(err[3], -1.0);
  EXPECT_EQ(err[4], -1.0);
  EXPECT_EQ(err[5], -1.0);
  EXPECT_EQ(s.count, 3u);
  EXPECT_EQ(s.max_deg, 180.0);
  EXPECT_EQ(s.max_index, 1u);
  EXPECT_EQ(s.p99_deg, 180.0);
  // strides and the permutation: the second reference of a padded array for every position
  const std::vector<float> padded = {9, 9, 9, 9, 0, 0, 1, 9, 1, 0, 0, 9};
  const uint64_t perm[2] = {1, 0};
  const std::vector<float> two = {1, 0, 0, 0, 0, 1};
  ASSERT_EQ(uvc_angular_errors(two.data(), 12, padded.data() + 4, 16, 2, perm, 0, err.data(), nullptr, nullptr), UVC_OK);
  EXPECT_EQ(err[0], 0.0);
  EXPECT_EQ(err[1], 0.0);
  // nothing to compare: no division by zero, a zero summary
  s.mean_deg = 7;
  ASSERT_EQ(uvc_angular_errors(nullptr, 12, nullptr, 12, 0, nullptr, 0, nullptr, &s, nullptr), UVC_OK);
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.mean_deg, 0.0);
  ASSERT_EQ(uvc_angular_errors(dec.data(), 12, ref.data(), 12, 4, nullptr, 0, nullptr, &s, nullptr), UVC_OK);
  EXPECT_EQ(s.count, 3u);  // only the summary
  // bad arguments
  uvc_status st;
  EXPECT_EQ(uvc_angular_errors(nullptr, 12, ref.data(), 12, 1, nullptr, 0, nullptr, nullptr, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(st.code, UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_angular_errors(dec.data(), 8, ref.data(), 12, 1, nullptr, 0, nullptr, nullptr, nullptr), UVC_ERROR_ARGUMENT);
  uvc_error_stats small;
  small.struct_size = sizeof small - 1;
  EXPECT_EQ(uvc_angular_errors(dec.data(), 12, ref.data(), 12, 1, nullptr, 0, nullptr, &small, nullptr), UVC_ERROR_ARGUMENT);
}

TEST(Api, InfoBlocksAndTheSizeOfZeroOne) {
  const std::vector<float> v = uniform_vectors(200000, 4);
  uvc_encode_params p = params(0, 16);
  p.max_error_deg = 1.0;
  const Encoded of = encode(v, p);
  ASSERT_EQ(of.code, UVC_OK) << of.message;
  EXPECT_EQ(of.info.codec, uint32_t(UVC_CODEC_ORDER_FREE));
  EXPECT_EQ(of.info.quantizer, uint32_t(UVC_QUANTIZER_RINGS));
  EXPECT_GT(of.info.blocks, 1u);  // 200000 vectors: more than one block
  EXPECT_EQ(of.info.windows, 0u);
  EXPECT_EQ(of.info.nonempty_windows, 0u);
  const Encoded fr = encode(v, params(0, 16));
  ASSERT_EQ(fr.code, UVC_OK);
  EXPECT_EQ(fr.info.blocks, 0u);
  EXPECT_GT(fr.info.windows, 0u);
  // A caller built against 0.1.0 passes the smaller struct: it gets the blocks where 0.1.0 put
  // them, and nothing is written past its struct.
  for (const Encoded* e : {&of, &fr}) {
    std::vector<unsigned char> raw(sizeof(uvc_info), 0xAB);
    uvc_info old;
    std::memcpy(&old, raw.data(), sizeof old);
    old.struct_size = UVC_INFO_SIZE_0_1;
    ASSERT_EQ(uvc_inspect(e->bytes.data(), e->bytes.size(), &old, nullptr), UVC_OK);
    const unsigned char* tail = reinterpret_cast<const unsigned char*>(&old) + UVC_INFO_SIZE_0_1;
    for (size_t i = 0; i < sizeof(uvc_info) - UVC_INFO_SIZE_0_1; ++i) ASSERT_EQ(tail[i], 0xAB) << i;
    EXPECT_EQ(old.struct_size, UVC_INFO_SIZE_0_1);
    EXPECT_EQ(old.count, e->info.count);
    EXPECT_EQ(old.max_error_deg, e->info.max_error_deg);
    EXPECT_EQ(old.windows, e->info.codec == UVC_CODEC_ORDER_FREE ? e->info.blocks : e->info.windows);
  }
  uvc_info tiny;
  tiny.struct_size = UVC_INFO_SIZE_0_1 - 1;
  EXPECT_EQ(uvc_inspect(of.bytes.data(), of.bytes.size(), &tiny, nullptr), UVC_ERROR_ARGUMENT);
}
