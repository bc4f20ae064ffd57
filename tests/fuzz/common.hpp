// Shared by the fuzz targets: a check that aborts (libFuzzer and the replay driver both report an
// abort as a finding), the code of the target's main call (the replay driver compares it with
// findings/MANIFEST.tsv), checksum resealing, and the invariants every decode must keep.
#pragma once

#include <uvc/uvc.h>

#include <xxhash.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#define FUZZ_CHECK(cond, ...)                                                        \
  do {                                                                               \
    if (!(cond)) {                                                                   \
      std::fprintf(stderr, "fuzz check failed, %s:%d: %s: ", __FILE__, __LINE__, #cond); \
      std::fprintf(stderr, __VA_ARGS__);                                             \
      std::fputc('\n', stderr);                                                      \
      std::abort();                                                                  \
    }                                                                                \
  } while (0)

namespace uvc_fuzz {

// The result of the target's main call on the last input (a uvc_code; the vector-reader targets
// use UVC_OK and UVC_ERROR_INPUT for "read" and "refused").
inline int last_code = UVC_OK;

inline uint64_t get_le(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t(p[i]) << (8 * i);
  return v;
}
inline void put_le(uint8_t* p, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline uint32_t checksum(const uint8_t* p, size_t n) { return uint32_t(XXH64(p, n, 0)); }  // SPEC.md section 8

// Rewrites every checksum the file's own layout lets one place (format/SPEC.md sections 6 to 8):
// the file-size field, the header checksum, the block checksums of each blocked chunk whose block
// table fits, and each chunk checksum, so that mutated fields get past the checksums to the code
// that reads them. codec/quantizer >= 0 are written into the header first. Chunks are walked as
// far as their frames fit; what does not fit is left for the reader to refuse.
inline void reseal(std::vector<uint8_t>& f, int codec = -1, int quantizer = -1) {
  const size_t n = f.size();
  if (n < 68) return;
  if (codec >= 0) f[13] = uint8_t(codec);
  if (quantizer >= 0) f[14] = uint8_t(quantizer);
  put_le(&f[24], n, 8);
  const size_t h = size_t(get_le(&f[10], 2));
  if (h < 68 || h > 4096 || h > n) return;
  put_le(&f[h - 4], checksum(f.data(), h - 4), 4);
  const uint64_t chunks = get_le(&f[20], 4);
  size_t pos = h;
  for (uint64_t c = 0; c < chunks && n - pos >= 16; ++c) {
    const uint64_t field = get_le(&f[pos + 4], 8);
    const uint64_t body = field & ~(uint64_t(1) << 63);
    if (body > n - pos - 16) return;
    const size_t s = size_t(body);
    if (field >> 63) {  // blocked: preamble, block table, payload
      const unsigned log2 = s >= 4 ? f[pos + 12] : 0;
      if (log2 >= 10 && log2 <= 30) {
        const uint64_t block = uint64_t(1) << log2;
        const uint64_t blocks = (s - 4 + block + 3) / (block + 4);
        if (4 + 4 * blocks <= s) {
          const uint64_t payload = s - 4 - 4 * blocks;
          const uint8_t* p = &f[pos + 16 + 4 * blocks];
          for (uint64_t k = 0; k < blocks && k * block < payload; ++k) {
            const uint64_t len = payload - k * block < block ? payload - k * block : block;
            put_le(&f[pos + 16 + 4 * k], checksum(p + k * block, size_t(len)), 4);
          }
          put_le(&f[pos + 12 + s], checksum(&f[pos], size_t(16 + 4 * blocks)), 4);
        }
      }
    } else {
      put_le(&f[pos + 12 + s], checksum(&f[pos], 12 + s), 4);
    }
    pos += 16 + s;
  }
}

// The most vectors a decode target writes out; larger files are decoded into a short buffer,
// which must be refused before any work proportional to the declared count.
constexpr uint64_t kMaxDecode = 1 << 16;
constexpr float kSentinel = -12345.5f;

inline bool untouched(const std::vector<float>& v, size_t from) {
  for (size_t i = from; i < v.size(); ++i)
    if (std::memcmp(&v[i], &kSentinel, sizeof(float)) != 0) return false;
  return true;
}

// uvc_inspect then uvc_decode of bytes, with what uvc.h promises of them: the same code from both
// when the file is refused (or BUFFER_TOO_SMALL when it declares more than the buffer holds),
// nothing written then, BUFFER_TOO_SMALL for a short buffer, and for a
// file that inspects clean a decode that succeeds, writes exactly count vectors, unit length
// (invalid ones (0, 0, 0), last), identical for another stride and thread count; a max_count below
// the count is UVC_ERROR_LIMIT, whatever the capacity.
inline void check_decode(const uint8_t* data, size_t size) {
  uvc_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  uvc_status si, sd;
  const uvc_code ci = uvc_inspect(data, size, &info, &si);
  // The capacity follows the header's count field, read here, since uvc_decode refuses a short
  // buffer as soon as the header and the chunk frames are read, before checking the blocks.
  const uint64_t declared = size >= 40 ? get_le(data + 32, 8) : 0;
  const bool fits = declared <= kMaxDecode;
  const size_t cap = fits ? size_t(declared) : 16;
  std::vector<float> out(cap * 3 + 3, kSentinel);
  const uvc_code cd = uvc_decode(data, size, out.data(), 12, cap, &sd);
  last_code = cd;
  if (cd != UVC_OK) FUZZ_CHECK(std::strlen(sd.message) > 0 && sd.code == cd, "failure without its message");
  if (ci != UVC_OK) {
    FUZZ_CHECK(cd == ci || (cd == UVC_ERROR_BUFFER_TOO_SMALL && !fits), "inspect says %s (%s), decode says %s (%s)", uvc_code_string(ci),
               si.message, uvc_code_string(cd), sd.message);
    FUZZ_CHECK(untouched(out, 0), "a refused file wrote to the output");
    return;
  }
  FUZZ_CHECK(info.invalid_count <= info.count, "invalid count %llu above count %llu", (unsigned long long)info.invalid_count,
             (unsigned long long)info.count);
  FUZZ_CHECK(info.file_size == size && info.count == declared, "file size %llu for %zu bytes, count %llu", (unsigned long long)info.file_size,
             size, (unsigned long long)info.count);
  FUZZ_CHECK(info.max_error_deg >= 0 && info.max_error_deg <= 180, "max error %g", info.max_error_deg);
  if (!fits) {
    FUZZ_CHECK(cd == UVC_ERROR_BUFFER_TOO_SMALL || cd == UVC_ERROR_MEMORY, "%llu vectors into 16: %s (%s)",
               (unsigned long long)info.count, uvc_code_string(cd), sd.message);
    FUZZ_CHECK(untouched(out, 0), "a refused decode wrote to the output");
    uvc_decode_params dp;
    uvc_decode_params_init(&dp);
    dp.max_count = cap;
    const uvc_code cl = uvc_decode_with_params(data, size, out.data(), 12, size_t(-1) / 16, &dp, &sd);
    FUZZ_CHECK(cl == UVC_ERROR_LIMIT, "%llu vectors with max_count %zu: %s (%s)", (unsigned long long)info.count, cap, uvc_code_string(cl),
               sd.message);
    FUZZ_CHECK(untouched(out, 0), "a decode over the limit wrote to the output");
    return;
  }
  FUZZ_CHECK(cd == UVC_OK, "inspects clean, decode says %s (%s)", uvc_code_string(cd), sd.message);
  FUZZ_CHECK(untouched(out, cap * 3), "decode wrote past count vectors");
  const size_t valid = size_t(info.count - info.invalid_count);
  for (size_t i = 0; i < cap; ++i) {
    const double x = out[3 * i], y = out[3 * i + 1], z = out[3 * i + 2];
    if (i < valid) {
      const double len = std::sqrt(x * x + y * y + z * z);
      FUZZ_CHECK(std::fabs(len - 1.0) < 1e-5, "vector %zu has length %.9g", i, len);
    } else {
      FUZZ_CHECK(x == 0 && y == 0 && z == 0, "invalid vector %zu decodes to (%g, %g, %g)", i, x, y, z);
    }
  }
  // Again with another stride, two threads and the count as the limit: the same vectors.
  std::vector<float> wide(cap * 4 + 1, kSentinel);
  uvc_decode_params dp;
  uvc_decode_params_init(&dp);
  dp.threads = 2;
  dp.max_count = cap ? cap : 1;
  FUZZ_CHECK(uvc_decode_with_params(data, size, wide.data(), 16, cap, &dp, &sd) == UVC_OK, "second decode: %s", sd.message);
  for (size_t i = 0; i < cap; ++i)
    FUZZ_CHECK(std::memcmp(&wide[4 * i], &out[3 * i], 12) == 0, "vector %zu differs with stride 16", i);
}

}  // namespace uvc_fuzz
