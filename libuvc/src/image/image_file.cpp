// The image layout's file: header, IMAG, DATA, imta (format/SPEC.md section 23).
#include "image/image_file.hpp"

#include "image/half.hpp"
#include "image/tiles.hpp"
#include "internal/bytes.hpp"
#include "internal/entropy.hpp"
#include "internal/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace uvc::detail::image {

constexpr uint32_t kMinorTokens = 4;  // format 1.4: token stripes

namespace {

constexpr uint32_t kMaxSide = 1u << 24;
constexpr size_t kImagFixed = 44;  // bytes of IMAG before the names

size_t value_bytes(uint32_t type) { return size_t(pixel_bytes(PixelType(type))); }

// Whether v is a value of the type exactly (SPEC 23.3: alpha and background values).
bool value_of_type(float v, uint32_t type) {
  switch (type) {
    case UVC_PIXEL_U8: return v >= 0 && v <= 255 && v == std::floor(v);
    case UVC_PIXEL_U16: return v >= 0 && v <= 65535 && v == std::floor(v);
    case UVC_PIXEL_F16: {
      if (std::isnan(v)) return true;
      const float r = half_to_float(float_to_half(v));
      return std::memcmp(&r, &v, 4) == 0;
    }
    default: return true;
  }
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, 4) == 0; }

size_t name_length(const char* s, size_t cap) {
  size_t n = 0;
  while (n < cap && s[n]) ++n;
  return n;
}

void put_f32(std::vector<uint8_t>& o, float v) {
  uint32_t b;
  std::memcpy(&b, &v, 4);
  for (int i = 0; i < 4; ++i) o.push_back(uint8_t(b >> (8 * i)));
}
void put_u32(std::vector<uint8_t>& o, uint64_t v) {
  for (int i = 0; i < 4; ++i) o.push_back(uint8_t(v >> (8 * i)));
}

std::vector<uint8_t> imag_body(const FileDesc& fd) {
  const uvc_image_desc& d = fd.d;
  std::vector<uint8_t> o;
  put_u32(o, d.width);
  put_u32(o, d.height);
  put_u32(o, uint32_t(d.x));
  put_u32(o, uint32_t(d.y));
  put_u32(o, uint32_t(d.full_x));
  put_u32(o, uint32_t(d.full_y));
  put_u32(o, d.full_width);
  put_u32(o, d.full_height);
  o.push_back(uint8_t(d.pixel_type));
  o.push_back(uint8_t(d.space));
  o.push_back(uint8_t(d.flags));
  o.push_back(3);  // components of the normal stored
  o.push_back(uint8_t(d.alpha));
  o.push_back(uint8_t(d.background));
  o.push_back(0);
  o.push_back(0);
  put_u32(o, d.part);
  const size_t ln = name_length(d.layer, sizeof d.layer);
  o.push_back(uint8_t(ln));
  o.insert(o.end(), d.layer, d.layer + ln);
  for (int c = 0; c < fd.components(); ++c) {
    const size_t n = name_length(d.channels[c], UVC_IMAGE_NAME_MAX);
    o.push_back(uint8_t(n));
    o.insert(o.end(), d.channels[c], d.channels[c] + n);
  }
  if (d.alpha) put_f32(o, d.alpha_value);
  if (d.background == 0)
    for (int c = 0; c < fd.components(); ++c) put_f32(o, d.background_value[c]);
  else
    for (float v : fd.background) put_f32(o, v);
  return o;
}

Status corrupt(const std::string& what) { return fail(UVC_ERROR_CORRUPT, "image: " + what); }

}  // namespace

// One component of the given type at p, as float (codes as their integer value; half exactly).
float load_value(const uint8_t* p, uint32_t type) {
  switch (type) {
    case UVC_PIXEL_U8: return float(p[0]);
    case UVC_PIXEL_U16: return float(load_le(p, 2));
    case UVC_PIXEL_F16: return half_to_float(uint16_t(load_le(p, 2)));
    default: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
  }
}

void store_value(uint8_t* p, float v, uint32_t type) {
  switch (type) {
    case UVC_PIXEL_U8: p[0] = uint8_t(v); break;
    case UVC_PIXEL_U16: store_le(p, uint64_t(uint16_t(v)), 2); break;
    case UVC_PIXEL_F16: store_le(p, float_to_half(v), 2); break;
    default: std::memcpy(p, &v, 4);
  }
}

Status check_desc(const uvc_image_desc* in, uvc_image_desc& d) {
  if (!in) return fail(UVC_ERROR_ARGUMENT, "desc is NULL");
  if (in->struct_size < sizeof(uvc_image_desc)) return fail(UVC_ERROR_ARGUMENT, "desc->struct_size is too small: call uvc_image_desc_init");
  d = *in;
  if (d.width == 0 || d.height == 0 || d.width > kMaxSide || d.height > kMaxSide || uint64_t(d.width) * d.height > 0xFFFFFFFFull)
    return fail(UVC_ERROR_ARGUMENT, "image size " + std::to_string(d.width) + "x" + std::to_string(d.height) +
                                        ": width and height must be 1..2^24 and width * height at most 2^32 - 1");
  if (d.pixel_type > UVC_PIXEL_U16) return fail(UVC_ERROR_ARGUMENT, "unknown pixel type " + std::to_string(d.pixel_type));
  if (d.space > UVC_SPACE_WORLD) return fail(UVC_ERROR_ARGUMENT, "unknown space " + std::to_string(d.space));
  if (d.flags & ~uint32_t(UVC_IMAGE_FLIP_Y | UVC_IMAGE_COLOR_ENCODED)) return fail(UVC_ERROR_ARGUMENT, "unknown image flags");
  if ((d.flags & UVC_IMAGE_COLOR_ENCODED) && (d.pixel_type == UVC_PIXEL_U8 || d.pixel_type == UVC_PIXEL_U16))
    return fail(UVC_ERROR_ARGUMENT, "the colour-encoded flag is for float and half pixels (8- and 16-bit codes are colour already)");
  if (d.alpha > 1) return fail(UVC_ERROR_ARGUMENT, "alpha must be 0 or 1");
  if (d.full_width == 0 && d.full_height == 0) {
    d.full_width = d.width;
    d.full_height = d.height;
    d.full_x = d.x;
    d.full_y = d.y;
  }
  if (d.full_width == 0 || d.full_height == 0) return fail(UVC_ERROR_ARGUMENT, "display window of zero size");
  if (name_length(d.layer, sizeof d.layer) == sizeof d.layer) return fail(UVC_ERROR_ARGUMENT, "layer name is not NUL-terminated within 256 bytes");
  for (int c = 0; c < 3 + int(d.alpha); ++c) {
    const size_t n = name_length(d.channels[c], UVC_IMAGE_NAME_MAX);
    if (n == 0 || n == UVC_IMAGE_NAME_MAX) return fail(UVC_ERROR_ARGUMENT, "channel name " + std::to_string(c) + " is empty or longer than 63 bytes");
  }
  return Status::success();
}

Status encode_file(const uvc_image_desc& desc, const uint8_t* pixels, size_t pixel_stride, size_t row_stride, const uint8_t* mask,
                   const uvc_image_params& prm, const uint8_t* meta, size_t meta_size, int threads, std::vector<uint8_t>& out) {
  FileDesc fd;
  fd.d = desc;
  uvc_image_desc& d = fd.d;
  const int nb = fd.components();
  const size_t vb = value_bytes(d.pixel_type);
  if (!pixels) return fail(UVC_ERROR_ARGUMENT, "pixels is NULL");
  if (pixel_stride < vb * size_t(nb)) return fail(UVC_ERROR_ARGUMENT, "pixel stride " + std::to_string(pixel_stride) + " is below one pixel's " + std::to_string(nb) + " values");
  if (row_stride == 0) row_stride = pixel_stride * d.width;
  if (row_stride < pixel_stride * (d.width - 1) + vb * size_t(nb)) return fail(UVC_ERROR_ARGUMENT, "row stride " + std::to_string(row_stride) + " is below one row");
  const size_t w = d.width, h = d.height, n = w * h;
  const bool ints = d.pixel_type == UVC_PIXEL_U8 || d.pixel_type == UVC_PIXEL_U16;
  std::vector<float> xyz(ints ? 0 : n * 3, 0.0f);
  std::vector<uint16_t> codes(ints ? n * 3 : 0, 0);
  uint64_t invalid = 0;
  bool have_alpha = false;
  bool uniform = true;
  float first_bg[4] = {0, 0, 0, 0};
  for (size_t y = 0; y < h; ++y)
    for (size_t x = 0; x < w; ++x) {
      const size_t p = y * w + x;
      const uint8_t* px = pixels + y * row_stride + x * pixel_stride;
      float v[4];
      for (int c = 0; c < nb; ++c) v[c] = load_value(px + size_t(c) * vb, d.pixel_type);
      if (mask && !mask[p]) {  // kept as held
        if (invalid == 0) std::memcpy(first_bg, v, sizeof v);
        for (int c = 0; c < nb && uniform; ++c) uniform = same_bits(v[c], first_bg[c]);
        fd.background.insert(fd.background.end(), v, v + nb);
        ++invalid;
        continue;
      }
      if (d.alpha) {
        if (!have_alpha) d.alpha_value = v[3], have_alpha = true;
        else if (!same_bits(v[3], d.alpha_value))
          return fail(UVC_ERROR_INPUT, "pixel " + std::to_string(x) + "," + std::to_string(y) +
                                           ": alpha differs from the other valid pixels' (only a constant alpha is carried)");
      }
      if (ints) {
        for (int c = 0; c < 3; ++c) codes[3 * p + size_t(c)] = uint16_t(v[c]);
      } else {
        for (int c = 0; c < 3; ++c) xyz[3 * p + size_t(c)] = v[c];
      }
    }
  if (!have_alpha) d.alpha_value = 0;
  d.background = uniform ? 0 : 1;
  for (int c = 0; c < 4; ++c) d.background_value[c] = uniform && c < nb ? first_bg[c] : 0.0f;
  if (uniform) fd.background.clear();

  std::vector<uint8_t> codec_mask;
  if (mask) {
    codec_mask.resize(n);
    for (size_t p = 0; p < n; ++p) codec_mask[p] = mask[p] ? 1 : 0;
  }
  Source s;
  s.width = d.width;
  s.height = d.height;
  s.xyz = ints ? nullptr : xyz.data();
  s.pixel_stride = 3;
  s.row_stride = 0;
  s.mask = mask ? codec_mask.data() : nullptr;
  s.ints = ints ? codes.data() : nullptr;
  Params cp;
  cp.type = PixelType(d.pixel_type);
  cp.lossless = prm.lossless != 0;
  cp.max_error_deg = prm.max_error_deg;
  cp.threads = threads;
  if (cp.lossless && !ints) return fail(UVC_ERROR_ARGUMENT, "lossless needs 8- or 16-bit codes (pixel type U8 or U16)");
  const bool tiled = prm.tile_size != 0;  // format 1.2: fixed-rate tiles (tiles.hpp)
  // The newest format the file may use: the payload versions a reader of that minor version knows.
  if (prm.format_minor > kMinorTokens) return fail(UVC_ERROR_ARGUMENT, "format_minor " + std::to_string(prm.format_minor) + " is not 0..4");
  if (tiled && prm.format_minor == 1) return fail(UVC_ERROR_ARGUMENT, "tiles need format 1.2 or later (format_minor 2..4, or 0)");
  cp.max_version = prm.format_minor == 0 || prm.format_minor >= kMinorTokens ? kPayloadVersionTokens
                   : prm.format_minor == 3 ? kPayloadVersionLinear : kPayloadVersion;
  if (!cp.lossless && !tiled && !(prm.max_error_deg > 0 && prm.max_error_deg < 90)) return fail(UVC_ERROR_ARGUMENT, "max_error_deg must be in (0, 90) degrees");
  Encoded enc;
  tiles::Params tp;
  if (tiled) {
    tp.tile_log2 = 0;
    while (tp.tile_log2 < 31 && (1u << tp.tile_log2) < prm.tile_size) ++tp.tile_log2;
    if (prm.tile_size != (1u << tp.tile_log2) || tp.tile_log2 < tiles::kMinTileLog2 || tp.tile_log2 > tiles::kMaxTileLog2)
      return fail(UVC_ERROR_ARGUMENT, "tile size " + std::to_string(prm.tile_size) + " is not a power of two in 8..256");
    if (cp.lossless) return fail(UVC_ERROR_ARGUMENT, "tiles are fixed rate: lossless must be 0");
    tp.type = cp.type;
    tp.quantizer = int(std::min<uint32_t>(prm.quantizer, 255));
    tp.bits = int(std::min<uint32_t>(prm.bits, 255));
    tp.threads = threads;
    UVC_TRY(tiles::encode(s, tp, enc));
  } else {
    UVC_TRY(encode(s, cp, enc));
  }
  const std::vector<uint8_t> imag = imag_body(fd);

  const uint64_t payload = enc.payload.size();
  const uint64_t data_body = blocked_body_size(payload, kBlockLog2);
  const uint64_t total = kHeaderSize + (kChunkOverhead + imag.size()) + (kChunkOverhead + data_body) + (meta_size ? kChunkOverhead + meta_size : 0);
  out.assign(size_t(total), 0);
  Header hd;
  // The lowest minor version that knows the file: 1.1 images; 1.2 tiles; 1.3 a predictive payload
  // of version 2 (the lattice's linear predictor); 1.4 of version 3 (token stripes).
  const uint8_t pv = enc.payload.empty() ? kPayloadVersion : enc.payload[0];
  hd.minor = tiled ? 2 : pv == kPayloadVersionTokens ? kMinorTokens : pv == kPayloadVersionLinear ? 3 : 1;
  hd.layout = kLayoutImage;
  hd.codec = tiled ? tiles::kCodecTiles : uint8_t(kCodecImage);
  hd.quantizer = tiled ? uint8_t(tp.quantizer) : uint8_t(kQuantizerImageGrid);
  hd.bits = tiled ? uint8_t(tp.bits) : 0;
  hd.window_bits = tiled ? uint8_t(tp.tile_log2) : 0;  // the tile size's log2 (SPEC.md 25.1)
  hd.chunk_count = meta_size ? 3 : 2;
  hd.file_size = total;
  hd.count = n;
  hd.invalid_count = invalid;
  hd.margin = 0;
  hd.max_error_deg = enc.max_error_deg;
  write_header(hd, out.data());
  uint8_t* c = out.data() + kHeaderSize;
  std::memcpy(c + 12, imag.data(), imag.size());
  c += finish_chunk(c, kTagImage, imag.size());
  std::memcpy(blocked_payload(c + 12, payload, kBlockLog2), enc.payload.data(), size_t(payload));
  write_blocked_body(c + 12, payload, kBlockLog2);
  c += finish_blocked_chunk(c, kTagData, data_body);
  if (meta_size) {
    std::memcpy(c + 12, meta, meta_size);
    c += finish_chunk(c, kTagImageMeta, meta_size);
  }
  return Status::success();
}

Status parse_desc(const ParsedFile& f, FileDesc& fd) {
  const Chunk* ci = f.find(kTagImage);
  if (!ci) return corrupt("no IMAG chunk");
  ByteReader r(ci->body, size_t(ci->size));
  const uint8_t* fixed = r.take(kImagFixed);
  if (!fixed) return corrupt("IMAG is shorter than its 44 fixed bytes");
  uvc_image_desc& d = fd.d;
  uvc_image_desc_init(&d);
  d.width = uint32_t(load_le(fixed, 4));
  d.height = uint32_t(load_le(fixed + 4, 4));
  d.x = int32_t(uint32_t(load_le(fixed + 8, 4)));
  d.y = int32_t(uint32_t(load_le(fixed + 12, 4)));
  d.full_x = int32_t(uint32_t(load_le(fixed + 16, 4)));
  d.full_y = int32_t(uint32_t(load_le(fixed + 20, 4)));
  d.full_width = uint32_t(load_le(fixed + 24, 4));
  d.full_height = uint32_t(load_le(fixed + 28, 4));
  d.pixel_type = fixed[32];
  d.space = fixed[33];
  d.flags = fixed[34];
  const uint8_t comps = fixed[35];
  d.alpha = fixed[36];
  d.background = fixed[37];
  d.part = uint32_t(load_le(fixed + 40, 4));
  if (d.width == 0 || d.height == 0 || d.width > kMaxSide || d.height > kMaxSide) return corrupt("IMAG width or height is 0 or above 2^24");
  if (d.full_width == 0 || d.full_height == 0) return corrupt("IMAG display window of zero size");
  if (d.pixel_type > UVC_PIXEL_U16) return corrupt("IMAG pixel type " + std::to_string(d.pixel_type) + " is not 0..3");
  if (d.space > UVC_SPACE_WORLD) return corrupt("IMAG space " + std::to_string(d.space) + " is not 0..2");
  if (d.flags & ~uint32_t(UVC_IMAGE_FLIP_Y | UVC_IMAGE_COLOR_ENCODED)) return corrupt("IMAG flags have bits this reader does not know");
  if ((d.flags & UVC_IMAGE_COLOR_ENCODED) && d.pixel_type >= UVC_PIXEL_U8) return corrupt("IMAG colour-encoded flag on 8- or 16-bit codes");
  if (comps != 3) return corrupt("IMAG component count " + std::to_string(comps) + " is not 3");
  if (d.alpha > 1) return corrupt("IMAG alpha " + std::to_string(d.alpha) + " is not 0 or 1");
  if (d.background > 1) return corrupt("IMAG background mode " + std::to_string(d.background) + " is not 0 or 1");
  if (fixed[38] || fixed[39]) return corrupt("IMAG reserved bytes 38..39 are not zero");
  const uint8_t ln = r.u8();
  const uint8_t* layer = r.take(ln);
  if (!r.ok() || !layer) return corrupt("IMAG ends inside its layer name");
  if (std::memchr(layer, 0, ln)) return corrupt("IMAG layer name holds a NUL byte");
  std::memcpy(d.layer, layer, ln);
  d.layer[ln] = 0;
  for (int c = 0; c < fd.components(); ++c) {
    const uint8_t n = r.u8();
    const uint8_t* name = r.take(n);
    if (!r.ok() || !name) return corrupt("IMAG ends inside channel name " + std::to_string(c));
    if (n == 0 || n >= UVC_IMAGE_NAME_MAX || std::memchr(name, 0, n)) return corrupt("IMAG channel name " + std::to_string(c) + " is empty, longer than 63 bytes or holds a NUL");
    std::memcpy(d.channels[c], name, n);
    d.channels[c][n] = 0;
  }
  for (int c = fd.components(); c < 4; ++c) d.channels[c][0] = 0;
  const uint64_t invalid = f.header.invalid_count;
  const uint64_t values = uint64_t(d.alpha) + (d.background ? invalid * uint64_t(fd.components()) : uint64_t(fd.components()));
  if (r.left() / 4 != values || r.left() % 4) return corrupt("IMAG holds " + std::to_string(r.left()) + " bytes of values, its fields ask for " + std::to_string(values * 4));
  auto next = [&](float& v) {
    const uint8_t* p = r.take(4);
    std::memcpy(&v, p, 4);
    return value_of_type(v, d.pixel_type);
  };
  if (d.alpha && !next(d.alpha_value)) return corrupt("IMAG alpha value is not a value of its pixel type");
  if (d.background == 0) {
    for (int c = 0; c < fd.components(); ++c)
      if (!next(d.background_value[c])) return corrupt("IMAG background value " + std::to_string(c) + " is not a value of its pixel type");
  } else {
    fd.background.resize(size_t(values - d.alpha));
    for (float& v : fd.background)
      if (!next(v)) return corrupt("IMAG background values include one that is not a value of its pixel type");
  }
  d.valid_count = f.header.count - invalid;
  d.max_error_deg = f.header.max_error_deg;
  return Status::success();
}

Status check_structure(const ParsedFile& f) {
  const Header& h = f.header;
  if (h.layout != kLayoutImage) return fail(UVC_ERROR_UNSUPPORTED, "codec " + std::to_string(h.codec) + " (an image codec) with layout " + std::to_string(h.layout) + ": it codes layout 1 only");
  if (h.codec == tiles::kCodecTiles) {  // SPEC.md 25.5, T1: the header's fields of codec 4
    if (h.quantizer != UVC_QUANTIZER_OCT && h.quantizer != UVC_QUANTIZER_SF) return fail(UVC_ERROR_UNSUPPORTED, "quantizer " + std::to_string(h.quantizer) + " is unknown to this reader for codec 4 (tiles)");
    if (h.bits < 8 || h.bits > 32 || h.window_bits < tiles::kMinTileLog2 || h.window_bits > tiles::kMaxTileLog2 || h.required_flags != 0 || h.margin != 0.0)
      return corrupt("codec 4 requires bits 8..32, window bits (the tile size's log2) 3..8, required flags 0 and margin 0");
  } else {
    if (h.quantizer != kQuantizerImageGrid) return fail(UVC_ERROR_UNSUPPORTED, "quantizer " + std::to_string(h.quantizer) + " is unknown to this reader for codec 2 (written by a newer uvc?)");
    if (h.bits != 0 || h.window_bits != 0 || h.required_flags != 0 || h.margin != 0.0)
      return corrupt("codec 2 requires bits 0, window bits 0, required flags 0 and margin 0");
  }
  if (!f.find(kTagImage)) return corrupt("no IMAG chunk");
  const Chunk* data = f.find(kTagData);
  if (!data) return corrupt("no DATA chunk");
  if (f.find(kTagWindows)) return corrupt("a WTAB chunk in an image file");
  FileDesc fd;
  UVC_TRY(parse_desc(f, fd));
  if (uint64_t(fd.d.width) * fd.d.height != h.count)
    return corrupt("the header's count " + std::to_string(h.count) + " is not width * height = " + std::to_string(uint64_t(fd.d.width) * fd.d.height));
  return Status::success();
}

Status check_file(const ParsedFile& f) {
  UVC_TRY(check_structure(f));
  const Chunk* data = f.find(kTagData);
  const int64_t bad = first_bad_block(*data);
  if (bad >= 0) return fail(UVC_ERROR_CORRUPT, "checksum mismatch in payload block " + std::to_string(bad) + " of chunk 'DATA'");
  return Status::success();
}

Status check_blocks(const Chunk& c, uint64_t begin, uint64_t end) {
  if (end <= begin) return Status::success();
  const uint64_t bs = uint64_t(1) << c.block_log2;
  for (uint64_t b = begin >> c.block_log2; b <= (end - 1) >> c.block_log2; ++b) {
    const uint64_t at = b * bs, len = std::min(bs, c.payload_size - at);
    if (check32(c.payload + at, size_t(len)) != uint32_t(load_le(c.block_checks + 4 * b, 4)))
      return fail(UVC_ERROR_CORRUPT, "checksum mismatch in payload block " + std::to_string(b) + " of chunk '" + tag_name(c.tag) + "'");
  }
  return Status::success();
}

Status tiles_match(const ParsedFile& f, const Chunk* data, tiles::Layout* layout) {
  tiles::Layout L;
  UVC_TRY(tiles::read_layout(data->payload, size_t(data->payload_size), L));
  FileDesc fd;
  UVC_TRY(parse_desc(f, fd));
  const Header& h = f.header;
  if (L.width != fd.d.width || L.height != fd.d.height || uint32_t(L.type) != fd.d.pixel_type || L.quantizer != h.quantizer || L.bits != h.bits ||
      L.tile_log2 != h.window_bits)
    return corrupt("the tiled payload's size, pixel type, quantizer, bits or tile size differs from IMAG's or the header's");
  if (!(L.max_error_deg == h.max_error_deg)) return corrupt("the payload's declared max error differs from the header's");
  if (layout) *layout = L;
  return Status::success();
}

Status decode_file(const ParsedFile& f, int threads, DecodedFile& out) {
  UVC_TRY(parse_desc(f, out.desc));
  const Chunk* data = f.find(kTagData);
  const bool tiled = f.header.codec == tiles::kCodecTiles;
  Status s = tiled ? tiles::decode(data->payload, size_t(data->payload_size), threads, out.img)
                   : decode(data->payload, size_t(data->payload_size), threads, out.img);
  if (!s.ok()) return fail(s.code == UVC_ERROR_TRUNCATED ? UVC_ERROR_CORRUPT : s.code, s.message);
  const uvc_image_desc& d = out.desc.d;
  if (out.img.width != d.width || out.img.height != d.height || uint32_t(out.img.type) != d.pixel_type)
    return corrupt("the DATA payload's size or pixel type differs from IMAG's");
  uint64_t invalid = 0;
  for (uint8_t m : out.img.mask) invalid += m ? 0 : 1;
  if (invalid != f.header.invalid_count)
    return corrupt("the payload's mask has " + std::to_string(invalid) + " pixels without a normal, the header declares " + std::to_string(f.header.invalid_count));
  if (!(out.img.max_error_deg == f.header.max_error_deg)) return corrupt("the payload's declared max error differs from the header's");
  if (tiled) UVC_TRY(tiles_match(f, data));
  out.desc.d.lossless = !tiled && data->payload_size > 3 && (data->payload[3] & 2) ? 1 : 0;  // the payload's lossless flag
  out.meta = f.find(kTagImageMeta);
  return Status::success();
}

Status inspect_file(const ParsedFile& f, int threads, FileDesc& out, const Chunk*& meta, uint64_t decode_max) {
  meta = f.find(kTagImageMeta);
  if (f.header.count <= decode_max) {
    DecodedFile df;
    UVC_TRY(decode_file(f, threads, df));
    out = std::move(df.desc);
    return Status::success();
  }
  // A large image: the payload's header against IMAG's (docs/image-codec.md, "Payload"); the
  // stripes are checked by the decoder, before it writes anything.
  UVC_TRY(parse_desc(f, out));
  const Chunk* data = f.find(kTagData);
  if (f.header.codec == tiles::kCodecTiles) return tiles_match(f, data);
  ByteReader r(data->payload, size_t(data->payload_size));
  const uint8_t version = r.u8(), type = r.u8(), mode = r.u8(), flags = r.u8();
  const uint64_t w = r.varint(), h = r.varint(), rows = r.varint();
  const uint8_t* me = r.take(8);
  if (!r.ok() || !me) return corrupt("the DATA payload ends inside its header");
  if (!payload_version_known(version))
    return fail(UVC_ERROR_UNSUPPORTED, "image payload: version " + std::to_string(version) + " is not 1 or 2");
  if (w != out.d.width || h != out.d.height || type != out.d.pixel_type || rows == 0 || rows > h || flags > 3 || mode > 1)
    return corrupt("the DATA payload's header does not match IMAG's");
  if (!(load_f64(me) == f.header.max_error_deg)) return corrupt("the payload's declared max error differs from the header's");
  out.d.lossless = (flags & 2) ? 1 : 0;
  return Status::success();
}

Status decode_vectors(const ParsedFile& f, float* xyz, size_t stride) {
  DecodedFile df;
  UVC_TRY(decode_file(f, team(), df));
  char* o = reinterpret_cast<char*>(xyz);
  for (size_t p = 0; p < df.img.mask.size(); ++p) std::memcpy(o + p * stride, df.img.xyz.data() + 3 * p, 12);
  return Status::success();
}

Status stats(const ParsedFile& f, CodecStats& out) {
  FileDesc fd;
  const Chunk* meta = nullptr;
  UVC_TRY(inspect_file(f, team(), fd, meta));  // every stripe decoded up to 2^24 pixels, as codec 1 reads every block
  out.image_width = fd.d.width;
  out.image_height = fd.d.height;
  return Status::success();
}

Status file_order(const ParsedFile&, const VectorsIn& in, uint64_t* permutation) {
  for (size_t i = 0; i < in.count; ++i) permutation[i] = i;
  return Status::success();
}

}  // namespace uvc::detail::image
