// Encode fuzzer-chosen vectors with fuzzer-chosen parameters, decode, and hold the file to what it
// declares: every valid vector within the file's max_error_deg (measured in double the way
// `uvc stat` does, with the library's uvc_angular_errors), no more than the requested bound for order-free
// files, the permutation a permutation with the invalid vectors last, and uvc_file_order giving
// it back. Input: 6 parameter bytes, then float32 xyz triplets (at most 4096 vectors).
#include "common.hpp"

#include <algorithm>

namespace {

bool invalid_vector(const float* v) {
  const double x = v[0], y = v[1], z = v[2], l2 = x * x + y * y + z * z;
  return !(l2 > 0.0) || !std::isfinite(l2);  // the encoder's own test, in double
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 6) return 0;
  uvc_encode_params p;
  uvc_encode_params_init(&p);
  const uint8_t mode = data[0];
  const bool order_free = mode & 1;
  p.quantizer = (mode >> 1) & 1;
  p.mapping = (mode >> 2) & 1;
  p.precise = (mode >> 3) & 1;
  p.invalid_policy = (mode >> 4) & 1;
  p.bits = 8 + data[1] % 25;
  p.window_bits = int(data[2] % 22) - 1;
  p.margin = data[3] == 255 ? -1.0 : data[3] / 32.0;
  // Order-free bounds from 0.01 to 50 degrees on a log scale. The library's least bound, 2.5e-5,
  // is left out: its encoder cost does not depend on the input (issue 7, part 3), so every input
  // there would be a timeout rather than a test of this input.
  if (order_free) p.max_error_deg = 0.01 * std::pow(5000.0, double(uvc_fuzz::get_le(data + 4, 2)) / 65535.0);
  const size_t n = std::min<size_t>((size - 6) / 12, 4096);
  std::vector<float> xyz(n * 3 + 3);
  if (n) std::memcpy(xyz.data(), data + 6, n * 12);
  size_t invalid = 0;
  for (size_t i = 0; i < n; ++i) invalid += invalid_vector(&xyz[3 * i]);

  const size_t bound = uvc_encode_bound(n, &p);
  FUZZ_CHECK(bound > 0, "no bound for valid parameters");
  std::vector<uint8_t> file(bound);
  std::vector<uint64_t> perm(n + 1, ~uint64_t(0));
  size_t written = 0;
  uvc_status st;
  const uvc_code c = uvc_encode(xyz.data(), n, 12, &p, file.data(), file.size(), &written, perm.data(), &st);
  uvc_fuzz::last_code = c;
  if (c == UVC_ERROR_INPUT) {
    FUZZ_CHECK(invalid > 0 && p.invalid_policy == UVC_INVALID_REJECT, "INPUT with %zu invalid vectors: %s", invalid, st.message);
    return 0;
  }
  FUZZ_CHECK(c == UVC_OK, "encode: %s (%s)", uvc_code_string(c), st.message);
  FUZZ_CHECK(invalid == 0 || p.invalid_policy == UVC_INVALID_KEEP, "encoded %zu invalid vectors", invalid);
  FUZZ_CHECK(written > 0 && written <= bound, "wrote %zu, bound %zu", written, bound);
  file.resize(written);

  uvc_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  FUZZ_CHECK(uvc_inspect(file.data(), file.size(), &info, &st) == UVC_OK, "inspect of a fresh file: %s", st.message);
  FUZZ_CHECK(info.count == n && info.invalid_count == invalid, "count %llu/%llu for %zu/%zu", (unsigned long long)info.count,
             (unsigned long long)info.invalid_count, n, invalid);
  FUZZ_CHECK(info.codec == (order_free ? UVC_CODEC_ORDER_FREE : UVC_CODEC_FIXED_RATE), "codec %u", info.codec);
  if (order_free) FUZZ_CHECK(info.max_error_deg <= p.max_error_deg, "declares %.17g above the requested %.17g", info.max_error_deg, p.max_error_deg);

  std::vector<float> dec(n * 3 + 3, uvc_fuzz::kSentinel);
  FUZZ_CHECK(uvc_decode(file.data(), file.size(), dec.data(), 12, n, &st) == UVC_OK, "decode of a fresh file: %s", st.message);
  std::vector<uint8_t> seen(n, 0);
  for (size_t j = 0; j < n; ++j) {
    FUZZ_CHECK(perm[j] < n && !seen[perm[j]], "position %zu: index %llu repeated or out of range", j, (unsigned long long)perm[j]);
    seen[perm[j]] = 1;
    FUZZ_CHECK(invalid_vector(&xyz[3 * perm[j]]) == (j >= n - invalid), "position %zu of %zu holds a vector of the wrong kind", j, n);
  }
  FUZZ_CHECK(perm[n] == ~uint64_t(0), "permutation written past count");
  uvc_error_stats s;
  s.struct_size = sizeof s;
  FUZZ_CHECK(uvc_angular_errors(dec.data(), 12, xyz.data(), 12, n, perm.data(), 1, nullptr, &s, &st) == UVC_OK, "angular errors: %s", st.message);
  FUZZ_CHECK(s.count == n - invalid, "%llu errors measured for %zu valid vectors", (unsigned long long)s.count, n - invalid);
  FUZZ_CHECK(s.max_deg <= info.max_error_deg, "vector at position %llu errs by %.17g degrees, the file declares %.17g",
             (unsigned long long)s.max_index, s.max_deg, info.max_error_deg);
  for (size_t j = n - invalid; j < n; ++j)
    FUZZ_CHECK(dec[3 * j] == 0 && dec[3 * j + 1] == 0 && dec[3 * j + 2] == 0, "invalid vector at %zu is not (0, 0, 0)", j);

  std::vector<uint64_t> again(n + 1, ~uint64_t(0));
  FUZZ_CHECK(uvc_file_order(file.data(), file.size(), xyz.data(), n, 12, again.data(), &st) == UVC_OK, "file_order on the source: %s", st.message);
  FUZZ_CHECK(std::equal(perm.begin(), perm.end(), again.begin()), "file_order differs from the encoder's permutation");
  return 0;
}
