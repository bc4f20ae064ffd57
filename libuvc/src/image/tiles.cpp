// Fixed-rate tiles (tiles.hpp; format/SPEC.md section 25). Each tile's record is its cap (an oct32
// centre, a bfloat16 ratio whose sign bit says "some pixels have no normal") and one b-bit code per
// pixel, the code 2^b - 1 marking a pixel without a normal in a tile with that flag. Tiles are coded
// in parallel, each into its own bytes: the output does not depend on the thread count.
#include "image/tiles.hpp"

#include "image/half.hpp"
#include "image/stripe.hpp"  // source_vector: the reference every image codec measures against
#include "internal/bitpack.hpp"
#include "internal/bytes.hpp"
#include "internal/kernels.hpp"
#include "internal/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <string>
#include <vector>

namespace uvc::detail::image::tiles {

namespace {

constexpr uint8_t kVersion = 1;
constexpr uint32_t kMaxSide = 1u << 24;
constexpr uint16_t kHasInvalid = 0x8000;  // in a record's ratio field
constexpr uint16_t kRatioOne = 0x3F80;    // bfloat16 1.0
constexpr int kCentreBits = 32;           // the cap centre: an oct code of 32 bits (SPEC.md 14.1)

Status corrupt(const std::string& what) { return fail(UVC_ERROR_CORRUPT, "tiled image payload: " + what); }

// The ratio of a record, 0 < k <= 1: the float32 whose top 16 bits are the field's low 15.
double ratio_of(uint16_t field) {
  const uint32_t b = uint32_t(field & 0x7FFF) << 16;
  float f;
  std::memcpy(&f, &b, 4);
  return double(f);
}

// The smallest bfloat16 field whose ratio is at least k (k in [0, 1]), at least the least positive.
uint16_t ratio_field(double k) {
  if (!(k < 1.0)) return kRatioOne;
  float f = float(k);
  if (double(f) < k) f = std::nextafter(f, 2.0f);
  uint32_t b;
  std::memcpy(&b, &f, 4);
  if (b & 0xFFFF) b = (b & 0xFFFF0000u) + 0x10000u;
  const uint32_t field = b >> 16;
  return uint16_t(std::min<uint32_t>(std::max<uint32_t>(field, 1), kRatioOne));
}

uint64_t sentinel(int bits) { return (uint64_t(1) << bits) - 1; }

WindowMapping tile_mapping(uint32_t centre, uint16_t field) {
  const dvec3 p = OctQuantizer(kCentreBits).decode(centre);
  const double k = ratio_of(field);
  return WindowMapping{MapCentre(p), k, 1.0 / k, k < 1.0};
}

// The decoder's float output as the pixel type (SPEC.md 25.4): typed values and the normal they
// hold (u8, u16: 2 v / M - 1 in double, as the error is measured).
void to_type(PixelType t, const float f[3], uint8_t* typed, double out[3]) {
  for (int c = 0; c < 3; ++c) {
    switch (t) {
      case PixelType::f32:
        out[c] = f[c];
        if (typed) std::memcpy(typed + 4 * c, &f[c], 4);
        break;
      case PixelType::f16: {
        const uint16_t h = float_to_half(f[c]);
        out[c] = half_to_float(h);
        if (typed) store_le(typed + 2 * c, h, 2);
        break;
      }
      default: {
        const double m = t == PixelType::u8 ? 255.0 : 65535.0;
        const double v = std::min(m, std::max(0.0, std::floor((double(f[c]) + 1.0) * (0.5 * m) + 0.5)));
        out[c] = 2.0 * v / m - 1.0;
        if (typed) {
          if (t == PixelType::u8) typed[c] = uint8_t(v);
          else store_le(typed + 2 * c, uint64_t(v), 2);
        }
      }
    }
  }
}

template <class F>
auto with_quantizer(int quantizer, int bits, F&& f) {
  if (quantizer == UVC_QUANTIZER_SF) return f(SfQuantizer(bits));
  return f(OctQuantizer(bits));
}

struct TileResult {
  double max_err = 0;  // radians
  bool bad_input = false;
  uint32_t bad_x = 0, bad_y = 0;
};

// Encodes tile (tx, ty) into its record at rec (zeroed by the caller).
template <class Q>
void encode_tile(const Q& q, const Source& s, const Params& p, const Layout& L, uint32_t tx, uint32_t ty, uint8_t* rec, TileResult& res) {
  const uint32_t x0 = tx << L.tile_log2, y0 = ty << L.tile_log2, w = L.tile_width(tx), h = L.tile_height(ty);
  const size_t n = size_t(w) * h;
  std::vector<dvec3> v(n);
  std::vector<uint8_t> valid(n, 0);
  dvec3 sum(0.0);
  size_t nvalid = 0, first = n;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (!source_valid(s, x0 + x, y0 + y)) continue;
      if (!source_vector(s, p.type, x0 + x, y0 + y, v[i])) {
        if (!res.bad_input) res.bad_input = true, res.bad_x = x0 + x, res.bad_y = y0 + y;
        return;
      }
      valid[i] = 1;
      sum += v[i];
      ++nvalid;
      if (first == n) first = i;
    }
  const uint64_t none = sentinel(p.bits);
  std::vector<uint32_t> codes(n, uint32_t(none));
  uint32_t centre = 0;
  uint16_t field = kRatioOne;
  if (nvalid > 0) {
    // The cap: centred on the mean direction (the first normal if they cancel), its centre as the
    // decoder will read it, its ratio the largest (1 - <v, p>) / 2, enlarged by the margin, rounded up.
    const double len = std::sqrt(squared_length(sum));
    const dvec3 mean = len > 0 ? sum / len : v[first];
    const OctQuantizer oct(kCentreBits);
    // The largest (1 - <v, c>) / 2 over the tile, and the normal that has it.
    auto radius = [&](const dvec3& c, size_t& far) {
      double k = -1;
      for (size_t i = 0; i < n; ++i)
        if (valid[i] && 0.25 * squared_length(v[i] - c) > k) k = 0.25 * squared_length(v[i] - c), far = i;
      return k;
    };
    size_t far = first;
    centre = oct.encode(mean);
    double kg = radius(oct.decode(centre), far);
    if (p.cap_iterations > 0) {
      // Badoiu-Clarkson steps towards the smallest enclosing cap: move the centre a shrinking
      // fraction of the way to the farthest normal, keep the best stored centre.
      dvec3 c = mean;
      for (int it = 1; it <= p.cap_iterations; ++it) {
        size_t f = far;
        radius(c, f);
        c = c + (v[f] - c) * (1.0 / double(it + 1));
        const double l = std::sqrt(squared_length(c));
        if (!(l > 0)) break;
        c = c / l;
        const uint32_t code = oct.encode(c);
        size_t f2 = f;
        const double k = radius(oct.decode(code), f2);
        if (k < kg) kg = k, centre = code, far = f2;
      }
    }
    field = ratio_field(std::min(1.0, kg * (1.0 + p.margin)));
  }
  if (nvalid < n) field = uint16_t(field | kHasInvalid);
  const WindowMapping m = tile_mapping(centre, field);
  Normalized batch;
  size_t idx[kBatch];
  EncodedBatch e;
  auto flush = [&](int len) {
    encode_batch(q, batch, len, m, e);
    for (int j = 0; j < len; ++j) {
      const size_t i = idx[j];
      uint32_t c = e.code[j];
      float d[3] = {e.decoded[3 * j], e.decoded[3 * j + 1], e.decoded[3 * j + 2]};
      if ((field & kHasInvalid) && c == none) {  // the code that marks "no normal": its neighbour instead
        c = uint32_t(none - 1);
        decode_one(q, c, m, d);
      }
      codes[i] = c;
      double out[3];
      to_type(p.type, d, nullptr, out);
      res.max_err = std::max(res.max_err, angle_between(v[i], dvec3(out[0], out[1], out[2])));
    }
  };
  int len = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    batch.x[len] = v[i].x, batch.y[len] = v[i].y, batch.z[len] = v[i].z, batch.valid[len] = 1;
    idx[len++] = i;
    if (len == kBatch) flush(len), len = 0;
  }
  if (len) flush(len);
  store_le(rec, centre, 4);
  store_le(rec + 4, field, 2);
  pack_codes(codes.data(), n, p.bits, rec + 6);
}

}  // namespace

uint32_t Layout::tile_width(uint32_t tx) const { return std::min<uint32_t>(1u << tile_log2, width - (tx << tile_log2)); }
uint32_t Layout::tile_height(uint32_t ty) const { return std::min<uint32_t>(1u << tile_log2, height - (ty << tile_log2)); }
uint64_t Layout::record_bytes(uint32_t w, uint32_t h) const { return 6 + packed_bytes(uint64_t(w) * h, bits); }

uint64_t Layout::offset(uint32_t tx, uint32_t ty) const {
  // Every tile row but the last is T high, every tile column but the last T wide.
  const uint32_t t = 1u << tile_log2, full_x = width >> tile_log2, rest_x = width & (t - 1);
  auto row_bytes = [&](uint32_t h) { return uint64_t(full_x) * record_bytes(t, h) + (rest_x ? record_bytes(rest_x, h) : 0); };
  return kPayloadHeader + uint64_t(ty) * row_bytes(t) + uint64_t(tx) * record_bytes(t, tile_height(ty));
}

uint64_t Layout::payload_bytes() const {  // the end of the last tile's record
  return offset(tiles_x - 1, tiles_y - 1) + record_bytes(tile_width(tiles_x - 1), tile_height(tiles_y - 1));
}

Status read_layout(const uint8_t* d, size_t size, Layout& L) {
  if (size < kPayloadHeader) return corrupt("shorter than its 24-byte header");
  if (d[0] != kVersion) return fail(UVC_ERROR_UNSUPPORTED, "tiled image payload: version " + std::to_string(d[0]) + " is unknown to this reader");
  if (d[1] > uint8_t(PixelType::u16)) return corrupt("pixel type " + std::to_string(d[1]) + " is not 0..3");
  if (d[2] != UVC_QUANTIZER_OCT && d[2] != UVC_QUANTIZER_SF) return corrupt("quantizer " + std::to_string(d[2]) + " is not 0 (oct) or 1 (sf)");
  if (d[3] < quantizer_min_bits(d[2]) || d[3] > quantizer_max_bits(d[2])) return corrupt(std::to_string(d[3]) + " bits is not 8..32");
  if (d[4] < kMinTileLog2 || d[4] > kMaxTileLog2) return corrupt("tile size 2^" + std::to_string(d[4]) + " is not 2^3..2^8");
  if (d[5] || d[6] || d[7]) return corrupt("reserved bytes 5..7 are not zero");
  L.type = PixelType(d[1]);
  L.quantizer = d[2];
  L.bits = d[3];
  L.tile_log2 = d[4];
  L.width = uint32_t(load_le(d + 8, 4));
  L.height = uint32_t(load_le(d + 12, 4));
  L.max_error_deg = load_f64(d + 16);
  if (L.width == 0 || L.height == 0 || L.width > kMaxSide || L.height > kMaxSide) return corrupt("width or height is 0 or above 2^24");
  if (!(L.max_error_deg >= 0 && L.max_error_deg <= 180)) return corrupt("declared max error is not in [0, 180]");
  const uint32_t t = 1u << L.tile_log2;
  L.tiles_x = (L.width + t - 1) / t;
  L.tiles_y = (L.height + t - 1) / t;
  if (L.payload_bytes() != size)
    return corrupt(std::to_string(size) + " bytes, its geometry needs " + std::to_string(L.payload_bytes()));
  return Status::success();
}

Status decode_tile(const uint8_t* data, const Layout& L, uint32_t tx, uint32_t ty, float* xyz, uint8_t* typed, uint8_t* mask, size_t row,
                   uint64_t& invalid) {
  const uint32_t w = L.tile_width(tx), h = L.tile_height(ty);
  const size_t n = size_t(w) * h;
  const uint8_t* rec = data + L.offset(tx, ty);
  const uint32_t centre = uint32_t(load_le(rec, 4));
  const uint16_t field = uint16_t(load_le(rec + 4, 2));
  auto bad = [&](const std::string& what) { return corrupt("tile " + std::to_string(tx) + "," + std::to_string(ty) + ": " + what); };
  if ((field & 0x7FFF) == 0 || (field & 0x7FFF) > kRatioOne) return bad("ratio field " + std::to_string(field & 0x7FFF) + " is not a bfloat16 in (0, 1]");
  const uint64_t used = uint64_t(n) * uint64_t(L.bits);
  if (used % 8 && (rec[6 + used / 8] >> (used % 8))) return bad("padding bits after the last code are not zero");
  const WindowMapping m = tile_mapping(centre, field);
  const uint64_t none = sentinel(L.bits);
  const bool flagged = (field & kHasInvalid) != 0;
  const size_t vb = size_t(pixel_bytes(L.type));
  invalid = 0;
  with_quantizer(L.quantizer, L.bits, [&](const auto q) {
    uint32_t codes[kBatch];
    float f[3 * kBatch];
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x0 = 0; x0 < w; x0 += kBatch) {
        const int len = int(std::min<uint32_t>(kBatch, w - x0));
        unpack_codes(rec + 6, size_t((used + 7) / 8), uint64_t(y) * w + x0, size_t(len), L.bits, codes);
        decode_batch(q, codes, len, m, f, 12);
        for (int j = 0; j < len; ++j) {
          const size_t o = size_t(y) * row + x0 + uint32_t(j);
          const bool none_here = flagged && codes[j] == none;
          invalid += none_here ? 1 : 0;
          if (mask) mask[o] = none_here ? 0 : 1;
          double out[3] = {0, 0, 0};
          if (none_here) {
            if (typed) std::memset(typed + o * 3 * vb, 0, 3 * vb);
          } else {
            to_type(L.type, f + 3 * j, typed ? typed + o * 3 * vb : nullptr, out);
          }
          if (xyz) xyz[3 * o] = float(out[0]), xyz[3 * o + 1] = float(out[1]), xyz[3 * o + 2] = float(out[2]);
        }
      }
    return 0;
  });
  if (flagged && invalid == 0) return bad("flagged as holding pixels without a normal, but none is marked");
  if (invalid == n && (centre != 0 || (field & 0x7FFF) != kRatioOne)) return bad("no pixel holds a normal, yet its cap is not centre 0, ratio 1");
  return Status::success();
}

Status encode(const Source& s, const Params& p, Encoded& out) {
  if (s.width == 0 || s.height == 0 || s.width > kMaxSide || s.height > kMaxSide) return fail(UVC_ERROR_ARGUMENT, "image width and height must be 1..2^24");
  if (p.quantizer != UVC_QUANTIZER_OCT && p.quantizer != UVC_QUANTIZER_SF) return fail(UVC_ERROR_ARGUMENT, "tiles: quantizer must be oct (0) or sf (1)");
  if (p.bits < quantizer_min_bits(uint32_t(p.quantizer)) || p.bits > quantizer_max_bits(uint32_t(p.quantizer)))
    return fail(UVC_ERROR_ARGUMENT, "tiles: " + std::to_string(p.bits) + " bits is out of range for " + quantizer_name(uint32_t(p.quantizer)) + " (8..32)");
  if (p.tile_log2 < kMinTileLog2 || p.tile_log2 > kMaxTileLog2) return fail(UVC_ERROR_ARGUMENT, "tiles: the tile size must be 8..256, a power of two");
  if (!s.xyz && !s.ints) return fail(UVC_ERROR_ARGUMENT, "no pixels");
  Layout L;
  L.type = p.type;
  L.quantizer = p.quantizer;
  L.bits = p.bits;
  L.tile_log2 = p.tile_log2;
  L.width = s.width;
  L.height = s.height;
  const uint32_t t = 1u << p.tile_log2;
  L.tiles_x = (s.width + t - 1) / t;
  L.tiles_y = (s.height + t - 1) / t;
  const uint64_t tiles = uint64_t(L.tiles_x) * L.tiles_y;
  std::vector<TileResult> res;
  try {
    out.payload.assign(size_t(L.payload_bytes()), 0);
    res.resize(size_t(tiles));
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "out of memory for a payload of " + std::to_string(L.payload_bytes()) + " bytes");
  }
  bool oom = false;
  with_quantizer(p.quantizer, p.bits, [&](const auto q) {
#pragma omp parallel for num_threads(std::max(1, p.threads)) schedule(dynamic, 1)
    for (int64_t i = 0; i < int64_t(tiles); ++i) {
      const uint32_t tx = uint32_t(uint64_t(i) % L.tiles_x), ty = uint32_t(uint64_t(i) / L.tiles_x);
      try {
        encode_tile(q, s, p, L, tx, ty, out.payload.data() + L.offset(tx, ty), res[size_t(i)]);
      } catch (const std::bad_alloc&) {
#pragma omp atomic write
        oom = true;
      }
    }
    return 0;
  });
  if (oom) return fail(UVC_ERROR_MEMORY, "out of memory while coding tiles");
  double max_err = 0;
  for (const TileResult& r : res) {  // tile order: the first bad pixel named is the same for any thread count
    if (r.bad_input)
      return fail(UVC_ERROR_INPUT, "pixel " + std::to_string(r.bad_x) + "," + std::to_string(r.bad_y) + " holds a normal that is NaN, infinite or of zero length");
    max_err = std::max(max_err, r.max_err);
  }
  // As codec 2 declares: the measured maximum, with room for a reader's own atan2 and normalization.
  out.max_error_deg = max_err * kDegPerRad * (1 + 4e-12);
  uint8_t* h = out.payload.data();
  h[0] = kVersion;
  h[1] = uint8_t(p.type);
  h[2] = uint8_t(p.quantizer);
  h[3] = uint8_t(p.bits);
  h[4] = uint8_t(p.tile_log2);
  store_le(h + 8, s.width, 4);
  store_le(h + 12, s.height, 4);
  store_f64(h + 16, out.max_error_deg);
  return Status::success();
}

Status decode(const uint8_t* data, size_t size, int threads, Decoded& out) {
  Layout L;
  UVC_TRY(read_layout(data, size, L));
  const size_t n = size_t(L.width) * L.height, vb = size_t(pixel_bytes(L.type));
  try {
    out.mask.assign(n, 0);
    out.xyz.assign(3 * n, 0.0f);
    out.typed.assign(3 * n * vb, 0);
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "out of memory for " + std::to_string(n) + " pixels");
  }
  out.width = L.width;
  out.height = L.height;
  out.type = L.type;
  out.max_error_deg = L.max_error_deg;
  const uint64_t tiles = uint64_t(L.tiles_x) * L.tiles_y;
  std::vector<Status> st(size_t(tiles), Status::success());
  (void)threads;  // read by the pragma only, which a build without OpenMP ignores
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(dynamic, 1)
  for (int64_t i = 0; i < int64_t(tiles); ++i) {
    const uint32_t tx = uint32_t(uint64_t(i) % L.tiles_x), ty = uint32_t(uint64_t(i) / L.tiles_x);
    const size_t o = (size_t(ty) << L.tile_log2) * L.width + (size_t(tx) << L.tile_log2);
    uint64_t invalid = 0;
    try {
      st[size_t(i)] = decode_tile(data, L, tx, ty, out.xyz.data() + 3 * o, out.typed.data() + 3 * vb * o, out.mask.data() + o, L.width, invalid);
    } catch (const std::bad_alloc&) {
      st[size_t(i)] = fail(UVC_ERROR_MEMORY, "out of memory while decoding tiles");
    }
  }
  for (const Status& s : st) UVC_TRY(s);  // the first damaged tile in tile order
  return Status::success();
}

}  // namespace uvc::detail::image::tiles
