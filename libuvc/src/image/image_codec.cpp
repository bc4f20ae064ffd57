// The image codec's payload (docs/image-codec.md, "Payload"): a small header, the directory of
// stripe sizes, the stripes' range-coder streams. Stripes are coded in parallel; their bytes do
// not depend on the thread count.
#include "image/image_codec.hpp"

#include "image/stripe.hpp"
#include "internal/bytes.hpp"
#include "internal/entropy.hpp"
#include "internal/sphere.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <new>
#include <string>

namespace uvc::detail::image {

int pixel_bytes(PixelType t) {
  switch (t) {
    case PixelType::f32: return 4;
    case PixelType::f16: return 2;
    case PixelType::u8: return 1;
    case PixelType::u16: return 2;
  }
  return 0;
}

namespace {

constexpr uint32_t kMaxSide = 1u << 24;
constexpr int kModeTangent = 0, kModeLattice = 1;

bool is_lattice(PixelType t) { return t == PixelType::u8 || t == PixelType::u16; }
int32_t lattice_max(PixelType t) { return t == PixelType::u8 ? 255 : 65535; }

// The grid step as a fraction of the largest one (covering radius = bound), measured in
// docs/image-codec.md: 0.95 leaves the search around the cell little to do after float or half
// rounding; smaller steps (room for half's own rounding) only cost bits.
constexpr double kStepFactor = 0.95;

// Stripes of about 2^17 pixels (at least 16 rows): smaller ones cost rate (each restarts its
// contexts and its first row has no row above), larger ones parallelism.
uint32_t default_stripe_rows(uint32_t w, uint32_t h) {
  const uint64_t rows = std::max<uint64_t>(16, ((uint64_t(1) << 17) + w - 1) / w);
  return uint32_t(std::min<uint64_t>(rows, h));
}

struct Header {
  uint8_t version = kPayloadVersion;
  PixelType type = PixelType::f32;
  int mode = kModeTangent;
  bool has_mask = false, lossless = false;
  uint32_t width = 0, height = 0, rows = 0;
  double max_error_deg = 0;
};

std::vector<uint8_t> write_header(const Header& h) {
  std::vector<uint8_t> out;
  out.push_back(h.version);
  out.push_back(uint8_t(h.type));
  out.push_back(uint8_t(h.mode));
  out.push_back(uint8_t((h.has_mask ? 1 : 0) | (h.lossless ? 2 : 0)));
  put_varint(out, h.width);
  put_varint(out, h.height);
  put_varint(out, h.rows);
  uint8_t b[8];
  store_f64(b, h.max_error_deg);
  out.insert(out.end(), b, b + 8);
  return out;
}

StripeParams stripe_params(const Header& h, uint32_t stripe) {
  StripeParams p;
  p.type = h.type;
  p.version = h.version;
  p.has_mask = h.has_mask;
  p.lossless = h.lossless;
  p.width = h.width;
  p.y0 = stripe * h.rows;
  p.y1 = std::min(h.height, p.y0 + h.rows);
  return p;
}

// What each stripe tries; it keeps the smallest stream (the first on ties).
struct Candidates {
  std::vector<Predictor> predictors;
  std::vector<double> steps;
  std::vector<int> deltas;
  bool hex = false;
  int token_stripes = -1;  // Params::token_stripes
};

// A token stripe decodes 1.6-2.5 x faster than the adaptive coder's stream (docs/image-codec.md,
// "Token stripes"); it is taken where it costs at most this much more.
constexpr double kTokenSlack = 0.02;

// With more than one candidate, each is tried on the stripe's first kTrialRows rows (all of it if
// the stripe is short) and the winner codes the whole stripe.
constexpr uint32_t kTrialRows = 12;

// The linear predictor's fits for a quantizer half-width above 0 (solve_linear): for clean
// neighbours, and for neighbours carrying twice the quantization noise. Measured at 0.94 degrees
// (u8, the predictor forced): clean, noisy x 1, x 2: bumps 0.740, 0.822, 0.936 b/px; data-gen's
// bumps 1.846, 1.368, 1.282 (wide: 1.458); Bricks102 5.445, 5.435, 5.424. Neither wins
// everywhere, so a stripe tries both.
constexpr double kLinearNoise[2] = {0.0, 2.0};

void encode_stripe(const Source& s, const Header& h, const Candidates& c, double tan_bound, uint32_t k, StripeOut& best) {
  const size_t n_alt = h.mode == kModeTangent ? c.steps.size() : c.deltas.size();
  const StripeParams whole = stripe_params(h, k);
  std::unique_ptr<LinearFit> fit;
  if (h.mode == kModeLattice && std::find(c.predictors.begin(), c.predictors.end(), Predictor::linear) != c.predictors.end())
    fit = std::make_unique<LinearFit>(), fit_linear(s, whole, *fit);
  // The fits a (predictor, alternative) pair tries: two for the linear predictor above delta 0.
  auto variants = [&](Predictor pr, size_t j) { return pr == Predictor::linear && c.deltas[j] > 0 ? 2 : 1; };
  size_t tries = 0;
  for (Predictor pr : c.predictors)
    for (size_t j = 0; j < n_alt; ++j) tries += size_t(h.mode == kModeLattice ? variants(pr, j) : 1);
  const bool trial = tries > 1 && whole.y1 - whole.y0 > 2 * kTrialRows;
  auto run = [&](Predictor pr, size_t j, int v, uint32_t y1, StripeOut& o) {
    StripeParams p = whole;
    p.y1 = y1;
    p.tan_bound = tan_bound;
    p.predictor = pr;
    if (h.mode == kModeTangent) {
      p.step = c.steps[j], p.hex = c.hex, encode_tangent(s, p, o);
      return;
    }
    p.delta = c.deltas[j];
    p.tokens = c.token_stripes != 0 && y1 == whole.y1;  // the stripe's last run also codes its tokens
    if (pr == Predictor::linear) solve_linear(*fit, p.delta, kLinearNoise[v], p.linear);
    encode_lattice(s, p, o);
  };
  bool have = false;
  Predictor best_pr = c.predictors[0];
  size_t best_j = 0;
  int best_v = 0;
  // A trial's size with the linear predictor's taps (sent once per stripe) counted at the trial's
  // share of the stripe: counted whole, 104 bytes weigh on a 12-row trial as they do not on the stripe.
  const double share = trial ? double(kTrialRows) / double(whole.y1 - whole.y0) : 1.0;
  auto cost = [&](const StripeOut& o, Predictor pr) {
    const double taps = pr == Predictor::linear ? kLinearTapBytes : 0.0;
    return double(o.bytes.size()) - taps + taps * share;
  };
  double best_cost = 0;
  auto consider = [&](Predictor pr, size_t j, int v) {
    StripeOut o;
    run(pr, j, v, trial ? whole.y0 + kTrialRows : whole.y1, o);
    const double oc = cost(o, pr);
    if (!have || oc < best_cost) best = std::move(o), best_cost = oc, best_pr = pr, best_j = j, best_v = v, have = true;
  };
  for (Predictor pr : c.predictors)
    for (size_t j = 0; j < n_alt; ++j)
      for (int v = 0; v < (h.mode == kModeLattice ? variants(pr, j) : 1); ++v) consider(pr, j, v);
  if (trial) {
    best = StripeOut();
    run(best_pr, best_j, best_v, whole.y1, best);
  }
  if (!best.token_bytes.empty() &&
      (c.token_stripes == 1 || double(best.token_bytes.size()) <= double(best.bytes.size()) * (1 + kTokenSlack))) {
    best.bytes = std::move(best.token_bytes);
    best.token = true;
  }
  best.token_bytes = std::vector<uint8_t>();
}

Status encode_stripes(const Source& s, Header& h, const Candidates& c, double tan_bound, int threads,
                      std::vector<uint8_t>& payload) {
  const uint32_t n = (h.height + h.rows - 1) / h.rows;
  std::vector<StripeOut> outs(n);
  std::atomic<bool> no_memory{false};
  (void)threads;  // read by the pragma only, which a build without OpenMP ignores
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int64_t k = 0; k < int64_t(n); ++k) {
    try {
      encode_stripe(s, h, c, tan_bound, uint32_t(k), outs[size_t(k)]);
    } catch (...) {
      no_memory = true;
    }
  }
  if (no_memory) return fail(UVC_ERROR_MEMORY, "image codec: out of memory while encoding");
  double max_ratio = 0;
  for (const StripeOut& o : outs) {
    if (o.bad_input)
      return fail(UVC_ERROR_INPUT, "image codec: pixel " + std::to_string(o.bad_index % h.width) + "," +
                                       std::to_string(o.bad_index / h.width) + " is marked valid but is NaN, Inf or of zero length");
    max_ratio = std::max(max_ratio, o.max_ratio);
    if (o.predictor == Predictor::linear) h.version = std::max(h.version, kPayloadVersionLinear);
    if (o.token) h.version = kPayloadVersionTokens;
  }
  // A few parts in 10^12 above the measured angle, so that any verifier's rounding stays below it
  // (the pixels were checked a part in 10^9 inside the bound).
  h.max_error_deg = std::atan(max_ratio) * kDegPerRad * (1 + 4e-12);
  payload = write_header(h);
  for (const StripeOut& o : outs) put_varint(payload, o.bytes.size());
  for (const StripeOut& o : outs) payload.insert(payload.end(), o.bytes.begin(), o.bytes.end());
  return Status::success();
}

}  // namespace

Status encode(const Source& s, const Params& prm, Encoded& out) {
  out = Encoded();
  if (s.width == 0 || s.height == 0 || s.width > kMaxSide || s.height > kMaxSide)
    return fail(UVC_ERROR_ARGUMENT, "image codec: width and height must be 1.." + std::to_string(kMaxSide));
  if (uint8_t(prm.type) > 3) return fail(UVC_ERROR_ARGUMENT, "image codec: unknown pixel type");
  if (prm.predictor < -1 || prm.predictor >= int(Predictor::count) ||
      (prm.predictor == int(Predictor::adaptive) && is_lattice(prm.type)) ||
      (prm.predictor == int(Predictor::linear) && !is_lattice(prm.type)))
    return fail(UVC_ERROR_ARGUMENT, "image codec: unknown predictor (adaptive is for float and half output, linear for 8 and 16 bits)");
  const bool lattice = is_lattice(prm.type);
  if (!(s.ints && lattice) && !s.xyz) return fail(UVC_ERROR_ARGUMENT, "image codec: no pixels (xyz is null)");
  if (!(s.ints && lattice) && (s.pixel_stride < 3 || (s.row_stride && s.row_stride < (size_t(s.width) - 1) * s.pixel_stride + 3)))
    return fail(UVC_ERROR_ARGUMENT, "image codec: pixel stride below 3 or row stride below a row");
  if (prm.lossless && !lattice) return fail(UVC_ERROR_ARGUMENT, "image codec: lossless needs u8 or u16 output");
  if (!prm.lossless && !(prm.max_error_deg > 0 && prm.max_error_deg < 90))
    return fail(UVC_ERROR_ARGUMENT, "image codec: max error must be in (0, 90) degrees");
  if (s.ints && prm.type == PixelType::u8)
    for (size_t i = 0; i < size_t(s.width) * s.height * 3; ++i)
      if (s.ints[i] > 255) return fail(UVC_ERROR_ARGUMENT, "image codec: an 8-bit source value is above 255");
  if (prm.threads < 1) return fail(UVC_ERROR_ARGUMENT, "image codec: threads must be at least 1");
  if (!payload_version_known(prm.max_version)) return fail(UVC_ERROR_ARGUMENT, "image codec: max_version must be 1..3");

  Header h;
  h.type = prm.type;
  h.mode = lattice ? kModeLattice : kModeTangent;
  // From payload version 3 on, a mask without an invalid pixel is not coded (it costs a decision a
  // pixel to decode); a writer asked for an earlier version writes what that version's writer did.
  const size_t px = size_t(s.width) * s.height;
  h.has_mask = s.mask && (prm.max_version < kPayloadVersionTokens || std::find(s.mask, s.mask + px, uint8_t(0)) != s.mask + px);
  h.lossless = prm.lossless;
  h.width = s.width;
  h.height = s.height;
  h.rows = prm.stripe_rows ? std::min(prm.stripe_rows, s.height) : default_stripe_rows(s.width, s.height);
  // The check runs a hair inside the bound, so the declared maximum never exceeds it by rounding.
  const double bound_rad = prm.max_error_deg / kDegPerRad;
  const double tan_bound = prm.lossless ? 0.0 : std::tan(bound_rad * (1 - 1e-9));
  try {  // nothing throws out of here: allocation failures become UVC_ERROR_MEMORY
    Candidates c;
    c.token_stripes = prm.max_version < kPayloadVersionTokens ? 0 : prm.token_stripes;
    if (prm.predictor >= 0) c.predictors = {Predictor(prm.predictor)};
    // 8 bits: without planar (W + N - NW) as a candidate, the sizes of every 8-bit map of
    // docs/image-codec.md stayed the same but data-gen's bumps (+0.25 % at 0.5 and 0.06 degrees and
    // lossless), for a third fewer trials. 16 bits from floats at bounds of tens of lattice steps:
    // planar takes a third less than wide or linear (data-gen's bumps at 0.06 degrees: 4.72 b/px
    // against 7.01 and 7.04), so it stays there.
    else if (prm.type == PixelType::u8) c.predictors = {Predictor::wide, Predictor::linear};
    else if (lattice) c.predictors = {Predictor::wide, Predictor::planar, Predictor::linear};
    else c.predictors = {Predictor::adaptive};
    if (prm.max_version < kPayloadVersionLinear) {
      if (prm.predictor == int(Predictor::linear)) return fail(UVC_ERROR_ARGUMENT, "image codec: the linear predictor needs payload version 2 (format 1.3)");
      c.predictors.erase(std::remove(c.predictors.begin(), c.predictors.end(), Predictor::linear), c.predictors.end());
    }
    if (!lattice) {
      const double f = prm.step_factor > 0 ? prm.step_factor : kStepFactor;
      // A cell's farthest point is step / sqrt(2) from its centre on the square grid, step / sqrt(3)
      // on the hexagonal one.
      c.hex = prm.hex_grid;
      c.steps = {f * std::sqrt(c.hex ? 3.0 : 2.0) * bound_rad};
    } else if (prm.lossless) {
      c.deltas = {0};
    } else if (prm.delta >= 0) {
      c.deltas = {std::min(prm.delta, lattice_max(prm.type) / 4)};
    } else {
      // An error of delta steps in x and in y is about 2 sqrt(2) delta / M radians: candidates around
      // the delta where that meets the bound.
      // Below one lattice step (hi = 1) only the source's own values can pass: delta 0 alone.
      const double hi = std::floor(bound_rad * lattice_max(prm.type) / (2 * std::sqrt(2.0))) + 1;
      for (double f : {0.0, 0.5, 0.75, 1.0, 1.25}) {
        if (f > 0 && hi < 2) break;
        const int d = std::min(int(std::lround(f * hi)), lattice_max(prm.type) / 4);
        if (std::find(c.deltas.begin(), c.deltas.end(), d) == c.deltas.end()) c.deltas.push_back(d);
      }
    }
    UVC_TRY(encode_stripes(s, h, c, tan_bound, prm.threads, out.payload));
    out.max_error_deg = h.max_error_deg;
    return Status::success();
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "image codec: out of memory");
  } catch (...) {
    return fail(UVC_ERROR_MEMORY, "image codec: unexpected failure");
  }
}

Status decode(const uint8_t* data, size_t size, int threads, Decoded& out) {
  out = Decoded();
  if (threads < 1) threads = 1;
  if (!data && size) return fail(UVC_ERROR_ARGUMENT, "image codec: null payload");
  ByteReader r(data, size);
  const auto truncated = [] { return fail(UVC_ERROR_TRUNCATED, "image payload: ends inside its header"); };
  const auto corrupt = [](const std::string& what) { return fail(UVC_ERROR_CORRUPT, "image payload: " + what); };
  if (size == 0) return truncated();
  const uint8_t version = r.u8();
  if (!payload_version_known(version))
    return fail(UVC_ERROR_UNSUPPORTED, "image payload: version " + std::to_string(version) + " is not 1, 2 or 3");
  Header h;
  h.version = version;
  const uint8_t type = r.u8(), mode = r.u8(), flags = r.u8();
  const uint64_t w = r.varint(), hgt = r.varint(), rows = r.varint();
  const uint8_t* me = r.take(8);
  if (!r.ok() || !me) return truncated();
  if (type > 3) return corrupt("pixel type " + std::to_string(type) + " is not 0..3");
  h.type = PixelType(type);
  const int want_mode = is_lattice(h.type) ? kModeLattice : kModeTangent;
  if (mode != want_mode) return corrupt("mode " + std::to_string(mode) + " does not match the pixel type");
  if (flags > 3 || ((flags & 2) && mode != kModeLattice)) return corrupt("flags " + std::to_string(flags) + " are not valid");
  if (w == 0 || hgt == 0 || w > kMaxSide || hgt > kMaxSide) return corrupt("width or height is 0 or above 2^24");
  if (rows == 0 || rows > hgt) return corrupt("stripe rows are 0 or above the height");
  h.mode = mode;
  h.has_mask = flags & 1;
  h.lossless = flags & 2;
  h.width = uint32_t(w);
  h.height = uint32_t(hgt);
  h.rows = uint32_t(rows);
  h.max_error_deg = load_f64(me);
  if (!(h.max_error_deg >= 0 && h.max_error_deg <= 180)) return corrupt("declared max error is not in [0, 180]");

  // The directory: one size per stripe, each at least the coder's 5 flushed bytes, and a stripe
  // of n bytes can hold at most kMaxDecisionsPerByte * (n + kSlack) pixels (one decision each).
  const uint64_t stripes = (h.height + uint64_t(h.rows) - 1) / h.rows;
  if (stripes > r.left() / 6 + 1) return fail(UVC_ERROR_TRUNCATED, "image payload: too short for its stripe directory");
  std::vector<uint64_t> sizes;
  sizes.reserve(size_t(stripes));
  uint64_t total = 0;
  for (uint64_t k = 0; k < stripes; ++k) {
    const uint64_t n = r.varint();
    if (!r.ok()) return fail(UVC_ERROR_TRUNCATED, "image payload: ends inside its stripe directory");
    if (n < 5) return corrupt("stripe " + std::to_string(k) + " is shorter than 5 bytes");
    const uint64_t px = uint64_t(std::min<uint64_t>(h.height - k * h.rows, h.rows)) * h.width;
    if (px > kMaxDecisionsPerByte * (n + kSlack)) return corrupt("stripe " + std::to_string(k) + " declares more pixels than its bytes can hold");
    total += n;
    if (total > r.left()) return fail(UVC_ERROR_TRUNCATED, "image payload: ends inside stripe " + std::to_string(k));
    sizes.push_back(n);
  }
  if (total != r.left()) return corrupt(std::to_string(r.left() - total) + " bytes after the last stripe");
  const uint8_t* base = r.pos();

  try {
    const size_t px = size_t(h.width) * h.height;
    out.width = h.width;
    out.height = h.height;
    out.type = h.type;
    out.max_error_deg = h.max_error_deg;
    out.mask.assign(px, 0);
    out.xyz.assign(px * 3, 0.0f);
    out.typed.assign(px * 3 * size_t(pixel_bytes(h.type)), 0);
  } catch (...) {
    out = Decoded();
    return fail(UVC_ERROR_MEMORY, "image codec: out of memory for the decoded image");
  }
  std::vector<size_t> offsets(sizes.size(), 0);
  for (size_t k = 1; k < sizes.size(); ++k) offsets[k] = offsets[k - 1] + size_t(sizes[k - 1]);
  std::vector<uint8_t> failed(sizes.size(), 0);
  // The largest stripes first (their bytes follow their valid pixels and residuals), so that the
  // last ones handed out are small. data-gen's render pass has 4 stripes 11, 37, 75 and 100 %
  // valid: counting work by valid pixels, two threads taking them in index order reach 1.6 x one
  // thread, largest first 2.0 x. The output does not depend on the order.
  std::vector<uint32_t> order(sizes.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = uint32_t(k);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return sizes[a] > sizes[b]; });
  std::atomic<bool> no_memory{false};
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int64_t j = 0; j < int64_t(sizes.size()); ++j) {
    const int64_t k = int64_t(order[size_t(j)]);
    try {
      const StripeParams p = stripe_params(h, uint32_t(k));
      const bool ok = h.mode == kModeTangent ? decode_tangent(base + offsets[size_t(k)], size_t(sizes[size_t(k)]), p, out)
                                             : decode_lattice(base + offsets[size_t(k)], size_t(sizes[size_t(k)]), p, out);
      failed[size_t(k)] = !ok;
    } catch (...) {
      no_memory = true;
    }
  }
  if (no_memory) {
    out = Decoded();
    return fail(UVC_ERROR_MEMORY, "image codec: out of memory while decoding");
  }
  for (size_t k = 0; k < failed.size(); ++k)
    if (failed[k]) {
      out = Decoded();
      return corrupt("stripe " + std::to_string(k) + " does not decode");
    }
  return Status::success();
}

}  // namespace uvc::detail::image
