// Lossless coding of one per-point property (docs/cloud-codec.md, "Properties"): each element's
// bytes, raw or as the difference from the previous element (little-endian integers, wrapping),
// coded byte plane by byte plane with an adaptive binary tree per plane, in the context of the same
// plane's previous byte. The encoder keeps the smaller of the two.
#include "cloud/cloud_codec.hpp"
#include "cloud/coder.hpp"

#include <memory>
#include <new>

namespace uvc::detail::cloud {

namespace {

constexpr uint8_t kVersion = 1;
constexpr uint8_t kRaw = 0, kDelta = 1;
constexpr size_t kHeader = 2;
constexpr size_t kMaxElem = 256;

struct PlaneModel {
  Bit tree[3][256];
};
int byte_ctx(uint8_t v) { return v == 0 ? 0 : (v < 16 || v >= 240) ? 1 : 2; }

// Element i's transformed bytes (t) from its bytes (x) and the previous element's (p).
void forward(uint8_t mode, const uint8_t* x, const uint8_t* p, size_t e, uint8_t* t) {
  if (mode == kRaw) {
    for (size_t b = 0; b < e; ++b) t[b] = x[b];
    return;
  }
  unsigned borrow = 0;  // x - p as one little-endian integer
  for (size_t b = 0; b < e; ++b) {
    const unsigned d = unsigned(x[b]) - unsigned(p[b]) - borrow;
    t[b] = uint8_t(d);
    borrow = (d >> 8) & 1;
  }
}
void inverse(uint8_t mode, const uint8_t* t, const uint8_t* p, size_t e, uint8_t* x) {
  if (mode == kRaw) {
    for (size_t b = 0; b < e; ++b) x[b] = t[b];
    return;
  }
  unsigned carry = 0;
  for (size_t b = 0; b < e; ++b) {
    const unsigned s = unsigned(t[b]) + unsigned(p[b]) + carry;
    x[b] = uint8_t(s);
    carry = s >> 8;
  }
}

std::vector<uint8_t> encode_mode(const uint8_t* bytes, size_t count, size_t e, uint8_t mode) {
  std::vector<PlaneModel> models(e);
  std::vector<uint8_t> prev(e, 0), prev_t(e, 0), t(e);
  RangeEncoder rc;
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* x = bytes + i * e;
    forward(mode, x, prev.data(), e, t.data());
    for (size_t b = 0; b < e; ++b) {
      Bit* tree = models[b].tree[byte_ctx(prev_t[b])];
      unsigned node = 1;
      for (int k = 7; k >= 0; --k) {
        const int bit = (t[b] >> k) & 1;
        rc.encode(tree[node], bit);
        node = 2 * node + unsigned(bit);
      }
      prev_t[b] = t[b];
      prev[b] = x[b];
    }
  }
  std::vector<uint8_t> out = {kVersion, mode};
  append_body(out, rc.finish());
  return out;
}

}  // namespace

Status encode_property(const uint8_t* bytes, size_t count, size_t elem_bytes, std::vector<uint8_t>& out) {
  if (elem_bytes == 0 || elem_bytes > kMaxElem) return fail(UVC_ERROR_ARGUMENT, "cloud property: element size must be 1 .. 256 bytes");
  if (count > 0 && bytes == nullptr) return fail(UVC_ERROR_ARGUMENT, "cloud property: no bytes");
  if (count > 0xFFFFFFFFull) return fail(UVC_ERROR_ARGUMENT, "cloud property: more than 2^32 - 1 points");
  try {
    std::vector<uint8_t> raw = encode_mode(bytes, count, elem_bytes, kRaw);
    std::vector<uint8_t> delta = encode_mode(bytes, count, elem_bytes, kDelta);
    out = delta.size() < raw.size() ? std::move(delta) : std::move(raw);
  } catch (...) {
    return fail(UVC_ERROR_MEMORY, "cloud property: out of memory");
  }
  return Status::success();
}

Status decode_property(const uint8_t* data, size_t size, size_t count, size_t elem_bytes, std::vector<uint8_t>& out) {
  if (elem_bytes == 0 || elem_bytes > kMaxElem) return fail(UVC_ERROR_ARGUMENT, "cloud property: element size must be 1 .. 256 bytes");
  if (size < kHeader) return fail(UVC_ERROR_TRUNCATED, "cloud property: the stream is shorter than its header");
  if (data[0] != kVersion) return fail(UVC_ERROR_UNSUPPORTED, "cloud property: unknown stream version " + std::to_string(data[0]));
  const uint8_t mode = data[1];
  if (mode > kDelta) return fail(UVC_ERROR_CORRUPT, "cloud property: unknown mode " + std::to_string(mode));
  size_t body = 0;
  if (!body_fits(data, size, kHeader, body)) return fail(UVC_ERROR_TRUNCATED, "cloud property: the stream's size does not match its bytes");
  // every byte is 8 decisions
  if (count > 0xFFFFFFFFull || uint64_t(count) * elem_bytes * 8 > uint64_t(body) * kMaxDecisionsPerByte)
    return fail(UVC_ERROR_CORRUPT, "cloud property: the stream is too short for " + std::to_string(count) + " elements");
  try {
    out.assign(count * elem_bytes, 0);
    std::vector<PlaneModel> models(elem_bytes);
    std::vector<uint8_t> prev(elem_bytes, 0), prev_t(elem_bytes, 0), t(elem_bytes);
    Decoder rd(data + kHeader + 8, body);
    for (size_t i = 0; i < count; ++i) {
      for (size_t b = 0; b < elem_bytes; ++b) {
        Bit* tree = models[b].tree[byte_ctx(prev_t[b])];
        unsigned node = 1;
        for (int k = 0; k < 8; ++k) node = 2 * node + unsigned(rd.decode(tree[node]));
        t[b] = uint8_t(node);
        prev_t[b] = t[b];
      }
      uint8_t* x = out.data() + i * elem_bytes;
      inverse(mode, t.data(), prev.data(), elem_bytes, x);
      for (size_t b = 0; b < elem_bytes; ++b) prev[b] = x[b];
      if (!rd.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud property: the stream ends inside element " + std::to_string(i));
    }
  } catch (...) {
    return fail(UVC_ERROR_MEMORY, "cloud property: out of memory");
  }
  return Status::success();
}

}  // namespace uvc::detail::cloud
