// Round trips of the fixed-rate codec through the public API: every quantizer and depth, the
// degenerate sets, the declared bound, invalid vectors, determinism, and the batch kernels
// against the scalar element functions.
#include "internal/kernels.hpp"
#include "internal/morton.hpp"
#include "support/vectors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

using namespace uvc::test;

namespace {

// Encodes, decodes, checks the declared bound against the measured max error, returns the max.
double round_trip(const std::vector<float>& src, const uvc_encode_params& p, const char* what) {
  const Encoded e = encode(src, p);
  EXPECT_EQ(e.code, UVC_OK) << what << ": " << e.message;
  if (e.code != UVC_OK) return -1;
  uvc_code c;
  const std::vector<float> dec = decode(e.bytes, &c);
  EXPECT_EQ(c, UVC_OK) << what;
  EXPECT_EQ(dec.size(), src.size()) << what;
  const double measured = max_error_deg(src, dec, e.perm);
  // the bound the file declares is the measured maximum, exactly (same arithmetic as uvc stat)
  EXPECT_EQ(measured, e.info.max_error_deg) << what;
  // decoded vectors are unit to float precision
  for (size_t i = 0; i < dec.size() / 3; ++i) {
    const double l = std::sqrt(double(dec[3 * i]) * dec[3 * i] + double(dec[3 * i + 1]) * dec[3 * i + 1] + double(dec[3 * i + 2]) * dec[3 * i + 2]);
    if (e.info.invalid_count == 0) {
      EXPECT_NEAR(l, 1.0, 3e-7) << what;
    }
  }
  // the permutation is a permutation
  std::vector<uint64_t> sorted = e.perm;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i) << what;
  return measured;
}

std::vector<float> repeat(const float v[3], size_t n) {
  std::vector<float> out;
  for (size_t i = 0; i < n; ++i) out.insert(out.end(), v, v + 3);
  return out;
}

}  // namespace

TEST(Codec, EveryQuantizerAndDepth) {
  const std::vector<float> src = uniform_vectors(20000, 42);
  for (uint32_t q : {UVC_QUANTIZER_OCT, UVC_QUANTIZER_SF}) {
    double previous = 1e9;
    for (uint32_t bits = 8; bits <= 32; ++bits) {
      uvc_encode_params p = params(q, bits, 7);
      const double err = round_trip(src, p, (std::string(q ? "sf" : "oct") + std::to_string(bits)).c_str());
      // more bits never hurt much, and every 2 bits roughly halve the error
      EXPECT_LT(err, previous * 1.2) << q << " " << bits;
      if (bits >= 10) {
        EXPECT_LT(err, 90.0 * std::pow(2.0, -0.5 * bits)) << q << " " << bits;
      }
      previous = err;
    }
  }
}

TEST(Codec, MappingBeatsNoMapping) {
  const std::vector<float> src = uniform_vectors(200000, 7);
  for (uint32_t q : {UVC_QUANTIZER_OCT, UVC_QUANTIZER_SF}) {
    uvc_encode_params p = params(q, 16, 13);
    const double with = round_trip(src, p, "mapping");
    p.mapping = 0;
    const double without = round_trip(src, p, "no mapping");
    EXPECT_LT(with * 8, without) << q;  // the paper's factor is 8.5 to 10.5 on the max
  }
}

TEST(Codec, DegenerateSets) {
  const float z[3] = {0, 0, 1}, nz[3] = {0, 0, -1}, x[3] = {1, 0, 0}, mx[3] = {-1, 0, 0}, diag[3] = {0.6f, -0.8f, 0};
  std::vector<std::pair<std::string, std::vector<float>>> sets;
  sets.push_back({"one", repeat(diag, 1)});
  sets.push_back({"two", {1, 0, 0, -1, 0, 0}});
  sets.push_back({"three", {0, 0, 1, 0, 1, 0, 1, 0, 0}});
  sets.push_back({"identical", repeat(diag, 5000)});
  sets.push_back({"north pole", repeat(z, 300)});
  sets.push_back({"south pole", repeat(nz, 300)});
  sets.push_back({"phi = +-pi", repeat(mx, 300)});
  sets.push_back({"x axis", repeat(x, 300)});
  {  // two tight antipodal clusters
    std::vector<float> v;
    Rng r(3);
    for (int i = 0; i < 4000; ++i) {
      const float s = (i & 1) ? -1.f : 1.f;
      v.insert(v.end(), {s * 0.3f + 1e-4f * float(r.uniform()), s * 0.4f, s * 0.866f});
    }
    sets.push_back({"antipodal clusters", v});
  }
  {  // octahedral seams and folds: coordinate planes and |x| + |y| = 1
    std::vector<float> v;
    Rng r(4);
    for (int i = 0; i < 3000; ++i) {
      const double t = 2 * r.uniform() - 1, u = 2 * r.uniform() - 1;
      v.insert(v.end(), {float(t), float(u), 0.f, 0.f, float(t), float(u), float(t), 0.f, float(u)});
      v.insert(v.end(), {float(t), float(1 - std::abs(t)), -1e-7f});
    }
    sets.push_back({"seams", v});
  }
  {  // within 0.001 degree of one direction
    std::vector<float> v;
    Rng r(5);
    for (int i = 0; i < 3000; ++i) v.insert(v.end(), {0.48f + float(1e-5 * r.uniform()), 0.6f, 0.64f + float(1e-5 * r.uniform())});
    sets.push_back({"tiny cap", v});
  }
  {  // scaled far from unit length, and one ulp off
    std::vector<float> v = uniform_vectors(1000, 6);
    for (size_t i = 0; i < v.size(); ++i) v[i] *= (i % 9 < 3) ? 1e-30f : (i % 9 < 6) ? 1e30f : 1.0000001f;
    sets.push_back({"scaled", v});
  }
  for (const auto& s : sets)
    for (uint32_t q : {UVC_QUANTIZER_OCT, UVC_QUANTIZER_SF})
      for (int wb : {-1, 0, 13}) {
        uvc_encode_params p = params(q, 16, wb);
        const double err = round_trip(s.second, p, s.first.c_str());
        // never worse than the unmapped quantizer (oct16 0.951, sf16 0.5895 degrees on 10^7 vectors)
        EXPECT_LT(err, q == UVC_QUANTIZER_OCT ? 0.96 : 0.6) << s.first << " q" << q << " wb" << wb;
        if (wb == 13) {
          EXPECT_LT(err, q == UVC_QUANTIZER_OCT ? 0.04 : 0.025) << s.first << " q" << q;
        }
      }
}

TEST(Codec, RejectsInvalidVectorsByDefault) {
  std::vector<float> v = uniform_vectors(100, 1);
  v[3 * 17] = std::numeric_limits<float>::quiet_NaN();
  v[3 * 40] = v[3 * 40 + 1] = v[3 * 40 + 2] = 0.f;
  v[3 * 41 + 2] = std::numeric_limits<float>::infinity();
  const Encoded e = encode(v, params(UVC_QUANTIZER_OCT, 16));
  EXPECT_EQ(e.code, UVC_ERROR_INPUT);
  EXPECT_NE(e.message.find("3 of 100"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("index 17"), std::string::npos) << e.message;
}

TEST(Codec, KeepsInvalidVectorsAsNoVector) {
  std::vector<float> v = uniform_vectors(100, 1);
  v[3 * 17] = std::numeric_limits<float>::quiet_NaN();
  v[3 * 40] = v[3 * 40 + 1] = v[3 * 40 + 2] = 0.f;
  uvc_encode_params p = params(UVC_QUANTIZER_OCT, 16);
  p.invalid_policy = UVC_INVALID_KEEP;
  const Encoded e = encode(v, p);
  ASSERT_EQ(e.code, UVC_OK) << e.message;
  EXPECT_EQ(e.info.invalid_count, 2u);
  const std::vector<float> dec = decode(e.bytes);
  // the invalid ones are last in file order, as (0,0,0), and the permutation names them
  EXPECT_EQ(e.perm[98], 17u);
  EXPECT_EQ(e.perm[99], 40u);
  for (int c = 0; c < 6; ++c) EXPECT_EQ(dec[3 * 98 + size_t(c)], 0.f);
  EXPECT_LE(max_error_deg(v, dec, e.perm), e.info.max_error_deg);
}

TEST(Codec, SameBytesForAnyThreadCount) {
  const std::vector<float> src = uniform_vectors(300000, 9);
  for (uint32_t q : {UVC_QUANTIZER_OCT, UVC_QUANTIZER_SF}) {
    uvc_encode_params p = params(q, 16, 13);
    p.threads = 1;
    const Encoded a = encode(src, p);
    for (uint32_t t : {2u, 3u, 7u}) {
      p.threads = t;
      const Encoded b = encode(src, p);
      EXPECT_EQ(a.bytes, b.bytes) << "threads " << t;
      EXPECT_EQ(a.perm, b.perm) << "threads " << t;
    }
  }
}

TEST(Codec, SameBytesForBothMortonPaths) {
  const std::vector<float> src = uniform_vectors(100000, 10);
  const Encoded a = encode(src, params(UVC_QUANTIZER_OCT, 16, 13));
  uvc::detail::set_morton_path(uvc::detail::MortonPath::portable);
  const Encoded b = encode(src, params(UVC_QUANTIZER_OCT, 16, 13));
  uvc::detail::set_morton_path(uvc::detail::MortonPath::automatic);
  EXPECT_EQ(a.bytes, b.bytes);
}

TEST(Codec, BatchKernelsRoundLikeScalarCode) {
  // The kernels may run as AVX2 clones; the scalar element functions compiled here may not. Both
  // must give the same codes and the same decoded floats, bit for bit.
  using namespace uvc::detail;
  const std::vector<float> src = uniform_vectors(kBatch, 12);
  const OctQuantizer q(16);
  const WindowCap cap = window_cap(window_rect(777, 13));
  const WindowMapping m{MapCentre(cap.centre), 2e-4, 1.0 / 2e-4, true};
  Normalized v;
  load_normalized(src.data(), 12, kBatch, v);
  EncodedBatch e;
  encode_batch(q, v, kBatch, m, e);
  float dec[3 * kBatch];
  std::vector<uint32_t> codes(e.code, e.code + kBatch);
  decode_batch(q, codes.data(), kBatch, m, dec, 12);
  for (int i = 0; i < kBatch; ++i) {
    const double inv = 1.0 / std::sqrt(double(src[3 * i]) * src[3 * i] + double(src[3 * i + 1]) * src[3 * i + 1] + double(src[3 * i + 2]) * src[3 * i + 2]);
    ASSERT_EQ(v.x[i], src[3 * i] * inv);
    double mx, my, mz;
    stretch_xyz(v.x[i], v.y[i], v.z[i], m.centre, m.inv_k, mx, my, mz);
    ASSERT_EQ(e.code[i], q.encode_xyz(mx, my, mz)) << i;
    float one[3];
    decode_one(q, e.code[i], m, one);
    ASSERT_EQ(std::memcmp(one, e.decoded + 3 * i, 12), 0) << i;
    ASSERT_EQ(std::memcmp(one, dec + 3 * i, 12), 0) << i;
  }
}

TEST(Codec, PreciseNeverWorse) {
  const std::vector<float> src = uniform_vectors(50000, 13);
  for (uint32_t q : {UVC_QUANTIZER_OCT, UVC_QUANTIZER_SF}) {
    uvc_encode_params p = params(q, 12, 9);
    const double plain = round_trip(src, p, "plain");
    p.precise = 1;
    const double precise = round_trip(src, p, "precise");
    EXPECT_LE(precise, plain) << q;
  }
}

TEST(Codec, FileOrderIsRecomputable) {
  std::vector<float> src = uniform_vectors(5000, 14);
  src[30] = std::numeric_limits<float>::quiet_NaN();
  uvc_encode_params p = params(UVC_QUANTIZER_SF, 14);
  p.invalid_policy = UVC_INVALID_KEEP;
  const Encoded e = encode(src, p);
  ASSERT_EQ(e.code, UVC_OK);
  std::vector<uint64_t> perm(5000);
  uvc_status st;
  ASSERT_EQ(uvc_file_order(e.bytes.data(), e.bytes.size(), src.data(), 5000, 12, perm.data(), &st), UVC_OK) << st.message;
  EXPECT_EQ(perm, e.perm);
  // other vectors are refused
  const std::vector<float> other = uniform_vectors(5000, 15);
  EXPECT_EQ(uvc_file_order(e.bytes.data(), e.bytes.size(), other.data(), 5000, 12, perm.data(), &st), UVC_ERROR_ARGUMENT);
}

TEST(Codec, SmallSetsUseFewerWindowBits) {
  EXPECT_EQ(encode(uniform_vectors(1000, 1), params(0, 16)).info.window_bits, 3u);
  EXPECT_EQ(encode(uniform_vectors(10, 1), params(0, 16)).info.window_bits, 0u);
  EXPECT_EQ(encode(uniform_vectors(600000, 1), params(0, 16)).info.window_bits, 13u);
}

TEST(Codec, EmptySet) {
  const Encoded e = encode({}, params(0, 16));
  ASSERT_EQ(e.code, UVC_OK) << e.message;
  EXPECT_EQ(e.info.count, 0u);
  uvc_code c;
  EXPECT_TRUE(decode(e.bytes, &c).empty());
  EXPECT_EQ(c, UVC_OK);
}

TEST(Api, ArgumentsAreChecked) {
  const std::vector<float> src = uniform_vectors(10, 1);
  std::vector<uint8_t> out(4096);
  size_t written;
  uvc_status st;
  uvc_encode_params p = params(0, 16);
  p.bits = 33;
  EXPECT_EQ(uvc_encode(src.data(), 10, 12, &p, out.data(), out.size(), &written, nullptr, &st), UVC_ERROR_ARGUMENT);
  EXPECT_NE(std::string(st.message).find("33 bits"), std::string::npos);
  p = params(7, 16);
  EXPECT_EQ(uvc_encode(src.data(), 10, 12, &p, out.data(), out.size(), &written, nullptr, &st), UVC_ERROR_ARGUMENT);
  p = params(0, 16);
  EXPECT_EQ(uvc_encode(src.data(), 10, 8, &p, out.data(), out.size(), &written, nullptr, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_encode(src.data(), 10, 12, &p, out.data(), 10, &written, nullptr, &st), UVC_ERROR_BUFFER_TOO_SMALL);
  p.struct_size = 8;
  EXPECT_EQ(uvc_encode(src.data(), 10, 12, &p, out.data(), out.size(), &written, nullptr, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_encode(src.data(), 10, 12, nullptr, out.data(), out.size(), &written, nullptr, nullptr), UVC_ERROR_ARGUMENT);
  EXPECT_STREQ(uvc_code_string(UVC_ERROR_TRUNCATED), "truncated");
  EXPECT_STREQ(uvc_code_string(uvc_code(999)), "unknown error code");
}

TEST(Api, StrideIsHonoured) {
  const std::vector<float> src = uniform_vectors(500, 2);
  std::vector<float> strided(500 * 5, 99.f);
  for (size_t i = 0; i < 500; ++i) std::memcpy(&strided[5 * i], &src[3 * i], 12);
  uvc_encode_params p = params(0, 16);
  std::vector<uint8_t> a(uvc_encode_bound(500, &p)), b(a.size());
  size_t wa, wb;
  ASSERT_EQ(uvc_encode(src.data(), 500, 12, &p, a.data(), a.size(), &wa, nullptr, nullptr), UVC_OK);
  ASSERT_EQ(uvc_encode(strided.data(), 500, 20, &p, b.data(), b.size(), &wb, nullptr, nullptr), UVC_OK);
  a.resize(wa);
  b.resize(wb);
  EXPECT_EQ(a, b);
  std::vector<float> dec(500 * 4, 7.f);
  ASSERT_EQ(uvc_decode(a.data(), a.size(), dec.data(), 16, 500, nullptr), UVC_OK);
  EXPECT_EQ(dec[3], 7.f);  // the gap is untouched
}
