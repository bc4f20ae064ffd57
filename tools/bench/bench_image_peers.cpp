// The image peers of uvc bench --images (bench_image_peers.hpp). Times include what a caller needs
// to go from the float normals to the file and back (the oct mapping, half conversion, 8-bit
// quantization, z reconstruction).
#include "bench_image_peers.hpp"

#ifdef UVC_BENCH_PNG
#include <png.h>
#endif
#ifdef UVC_BENCH_JXL
#include <jxl/decode_cxx.h>
#include <jxl/encode_cxx.h>
#include <jxl/thread_parallel_runner_cxx.h>
#endif
#ifdef UVC_BENCH_OPENEXR
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <half.h>
#endif
#ifdef UVC_BENCH_NVTT
#include <nvtt/nvtt.h>
#endif

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace uvc::tools {

void oct_encode(const float* n, int bits, uint32_t* c) {
  double x = n[0], y = n[1], z = n[2];
  if (!(std::fabs(x) + std::fabs(y) + std::fabs(z) > 0)) x = 0, y = 0, z = 1;  // no normal (a masked pixel): the code of +z
  const double s = std::fabs(x) + std::fabs(y) + std::fabs(z);
  x /= s, y /= s, z /= s;
  if (z < 0) {
    const double ox = (1 - std::fabs(y)) * (x >= 0 ? 1 : -1), oy = (1 - std::fabs(x)) * (y >= 0 ? 1 : -1);
    x = ox, y = oy;
  }
  const double m = double((1u << bits) - 1);
  c[0] = uint32_t(std::nearbyint((x + 1) * 0.5 * m));
  c[1] = uint32_t(std::nearbyint((y + 1) * 0.5 * m));
}

void oct_decode(const uint32_t* c, int bits, float* n) {
  const double m = double((1u << bits) - 1);
  double x = c[0] / m * 2 - 1, y = c[1] / m * 2 - 1;
  const double z = 1 - std::fabs(x) - std::fabs(y);
  if (z < 0) {
    const double ox = (1 - std::fabs(y)) * (x >= 0 ? 1 : -1), oy = (1 - std::fabs(x)) * (y >= 0 ? 1 : -1);
    x = ox, y = oy;
  }
  const double l = std::sqrt(x * x + y * y + z * z);
  n[0] = float(x / l), n[1] = float(y / l), n[2] = float(z / l);
}

namespace {

// The source's 8-bit RGB (u8 sources only).
[[maybe_unused]] bool has_codes(const ImageInput& im) { return !im.codes.empty(); }

#ifdef UVC_BENCH_PNG
// libpng at level 9, one thread, in memory: rows of `depth`-bit samples (big-endian when 16).
void write_png(const uint8_t* raw, uint32_t w, uint32_t h, int depth, int color, size_t stride, std::vector<uint8_t>* file) {
  // (its own frame, taking only what it never changes: nothing is live across its setjmp but those)
  file->clear();
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng: encoding failed");
  }
  png_set_write_fn(
      png, file, [](png_structp p, png_bytep d, png_size_t n) { static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p))->insert(
                                                                     static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p))->end(), d, d + n); },
      nullptr);
  png_set_IHDR(png, info, w, h, depth, color, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 9);
  png_write_info(png, info);
  for (uint32_t y = 0; y < h; ++y) png_write_row(png, raw + size_t(y) * stride);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

// The rows of a PNG in memory, as written (8 or 16 bits, big-endian), into raw.
void read_png(const std::vector<uint8_t>& file, std::vector<uint8_t>& raw) {
  struct Reader {
    const std::vector<uint8_t>* f;
    size_t at;
  } rd{&file, 0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw std::runtime_error("libpng: decoding failed");
  }
  png_set_read_fn(png, &rd, [](png_structp p, png_bytep d, png_size_t n) {
    Reader* r = static_cast<Reader*>(png_get_io_ptr(p));
    if (r->at + n > r->f->size()) png_error(p, "truncated");
    std::memcpy(d, r->f->data() + r->at, n);
    r->at += n;
  });
  png_read_info(png, info);
  const size_t h = png_get_image_height(png, info), stride = png_get_rowbytes(png, info);
  raw.resize(h * stride);
  for (size_t y = 0; y < h; ++y) png_read_row(png, raw.data() + y * stride, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
}

// Octahedral codes in PNG: 8-bit (bits <= 8) or 16-bit samples, two channels, a third holding the
// mask for images with a background (the codes alone cannot say "no normal").
class PngOct final : public ImageCoder {
 public:
  PngOct(int bits, const ImageInput& im) : bits_(bits) {
    method = "oct" + std::to_string(bits) + "-png", family = "png";
    note = std::string("libpng level 9; one thread; ") + (bits > 8 ? "16-bit samples" : "8-bit samples") + (im.mask.empty() ? "" : "; mask as a 3rd channel");
  }
  void encode(const ImageInput& im, int) override {
    const bool wide = bits_ > 8, masked = !im.mask.empty();
    const size_t ch = masked ? 3 : 2, bps = wide ? 2 : 1, px = im.pixels();
    raw_.assign(px * ch * bps, 0);
    for (size_t i = 0; i < px; ++i) {
      uint32_t c[3] = {0, 0, 0};
      if (!masked || im.mask[i]) oct_encode(&im.xyz[3 * i], bits_, c), c[2] = wide ? 65535 : 255;
      for (size_t k = 0; k < ch; ++k) {
        uint8_t* p = &raw_[(i * ch + k) * bps];
        if (wide) p[0] = uint8_t(c[k] >> 8), p[1] = uint8_t(c[k]);  // PNG is big-endian
        else p[0] = uint8_t(c[k]);
      }
    }
    write_png(raw_.data(), im.width, im.height, wide ? 16 : 8, masked ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY_ALPHA, size_t(im.width) * ch * bps, &file_);
  }
  void decode(const ImageInput& im, std::vector<float>& out, int) override {
    read_png(file_, raw_);
    const size_t ch = im.mask.empty() ? 2 : 3, bps = bits_ > 8 ? 2 : 1, px = im.pixels();
    out.assign(px * 3, 0.0f);
    for (size_t i = 0; i < px; ++i) {
      uint32_t c[3];
      for (size_t k = 0; k < ch; ++k) {
        const uint8_t* p = &raw_[(i * ch + k) * bps];
        c[k] = bps == 2 ? uint32_t(p[0]) << 8 | p[1] : p[0];
      }
      if (ch == 3 && c[2] == 0) continue;  // no normal
      oct_decode(c, bits_, &out[3 * i]);
    }
  }
  size_t bytes() const override { return file_.size(); }

 private:
  int bits_;
  std::vector<uint8_t> raw_, file_;
};

// The source's own 8-bit RGB in PNG level 9 (u8 sources: the issue's lossless peer).
class PngSource final : public ImageCoder {
 public:
  PngSource() { method = "source-rgb8-png", family = "png", note = "the source's 8-bit RGB; libpng level 9; one thread; lossless"; }
  void encode(const ImageInput& im, int) override { write_png(im.codes.data(), im.width, im.height, 8, PNG_COLOR_TYPE_RGB, size_t(im.width) * 3, &file_); }
  void decode(const ImageInput& im, std::vector<float>& out, int) override {
    read_png(file_, raw_);
    out.resize(im.pixels() * 3);
    for (size_t i = 0; i < out.size(); ++i) out[i] = float(2.0 * raw_[i] / 255.0 - 1.0);
  }
  size_t bytes() const override { return file_.size(); }

 private:
  std::vector<uint8_t> raw_, file_;
};
#endif

#ifdef UVC_BENCH_JXL
void jxl_check(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(std::string("libjxl: ") + what + " failed");
}

// JPEG XL lossless at effort 7, in memory: `channels` interleaved samples (1 or 3 colour channels,
// plus alpha when 2 or 4), all threads through libjxl's own runner when asked for more than one.
// libjxl 0.7 reads a 16-bit buffer as full range and keeps bits_per_sample of it: 12-bit codes go
// in as round(c 65535 / 4095), which it brings back to c exactly.
struct JxlImage {
  uint32_t width = 0, height = 0, channels = 0, bits = 0;
  JxlDataType type = JXL_TYPE_UINT8;
  std::vector<uint8_t> file;

  size_t sample_size() const { return type == JXL_TYPE_FLOAT ? 4 : type == JXL_TYPE_UINT16 ? 2 : 1; }

  static JxlThreadParallelRunnerPtr runner(int threads) {
    return threads > 1 ? JxlThreadParallelRunnerMake(nullptr, size_t(threads)) : JxlThreadParallelRunnerPtr();
  }

  void encode(const void* pixels, int threads) {
    const JxlEncoderPtr e = JxlEncoderMake(nullptr);
    const JxlThreadParallelRunnerPtr r = runner(threads);
    JxlEncoder* enc = e.get();
    jxl_check(enc != nullptr, "creating the encoder");
    if (r) jxl_check(JxlEncoderSetParallelRunner(enc, JxlThreadParallelRunner, r.get()) == JXL_ENC_SUCCESS, "setting the runner");
    JxlBasicInfo info;
    JxlEncoderInitBasicInfo(&info);
    info.xsize = width, info.ysize = height;
    info.bits_per_sample = bits;
    info.exponent_bits_per_sample = type == JXL_TYPE_FLOAT ? 8 : 0;
    info.num_color_channels = channels >= 3 ? 3 : 1;
    info.num_extra_channels = channels % 2 == 0 ? 1 : 0;
    info.alpha_bits = info.num_extra_channels ? bits : 0;
    info.alpha_exponent_bits = info.num_extra_channels ? info.exponent_bits_per_sample : 0;
    info.uses_original_profile = JXL_TRUE;  // lossless: no colour transform
    jxl_check(JxlEncoderSetBasicInfo(enc, &info) == JXL_ENC_SUCCESS, "setting the basic info");
    JxlColorEncoding ce;
    JxlColorEncodingSetToLinearSRGB(&ce, info.num_color_channels == 1 ? JXL_TRUE : JXL_FALSE);
    jxl_check(JxlEncoderSetColorEncoding(enc, &ce) == JXL_ENC_SUCCESS, "setting the colour encoding");
    JxlEncoderFrameSettings* fs = JxlEncoderFrameSettingsCreate(enc, nullptr);
    jxl_check(JxlEncoderSetFrameLossless(fs, JXL_TRUE) == JXL_ENC_SUCCESS, "lossless");
    jxl_check(JxlEncoderFrameSettingsSetOption(fs, JXL_ENC_FRAME_SETTING_EFFORT, 7) == JXL_ENC_SUCCESS, "effort 7");
    const JxlPixelFormat pf = {channels, type, JXL_LITTLE_ENDIAN, 0};
    jxl_check(JxlEncoderAddImageFrame(fs, &pf, pixels, size_t(width) * height * channels * sample_size()) == JXL_ENC_SUCCESS, "adding the frame");
    JxlEncoderCloseInput(enc);
    file.resize(65536);
    size_t used = 0;
    for (;;) {
      uint8_t* next = file.data() + used;
      size_t avail = file.size() - used;
      const JxlEncoderStatus st = JxlEncoderProcessOutput(enc, &next, &avail);
      used = size_t(next - file.data());
      if (st == JXL_ENC_SUCCESS) break;
      jxl_check(st == JXL_ENC_NEED_MORE_OUTPUT, "encoding");
      file.resize(file.size() * 2);
    }
    file.resize(used);
  }

  void decode(std::vector<uint8_t>& out, int threads) const {
    const JxlDecoderPtr d = JxlDecoderMake(nullptr);
    const JxlThreadParallelRunnerPtr r = runner(threads);
    JxlDecoder* dec = d.get();
    jxl_check(dec != nullptr, "creating the decoder");
    if (r) jxl_check(JxlDecoderSetParallelRunner(dec, JxlThreadParallelRunner, r.get()) == JXL_DEC_SUCCESS, "setting the runner");
    jxl_check(JxlDecoderSubscribeEvents(dec, JXL_DEC_FULL_IMAGE) == JXL_DEC_SUCCESS, "subscribing");
    jxl_check(JxlDecoderSetInput(dec, file.data(), file.size()) == JXL_DEC_SUCCESS, "input");
    JxlDecoderCloseInput(dec);
    const JxlPixelFormat pf = {channels, type, JXL_LITTLE_ENDIAN, 0};
    out.resize(size_t(width) * height * channels * sample_size());
    for (bool done = false; !done;) {
      const JxlDecoderStatus st = JxlDecoderProcessInput(dec);
      if (st == JXL_DEC_NEED_IMAGE_OUT_BUFFER) {
        size_t need = 0;
        jxl_check(JxlDecoderImageOutBufferSize(dec, &pf, &need) == JXL_DEC_SUCCESS && need == out.size(), "sizing the output");
        jxl_check(JxlDecoderSetImageOutBuffer(dec, &pf, out.data(), out.size()) == JXL_DEC_SUCCESS, "setting the output");
      } else if (st == JXL_DEC_SUCCESS) {
        done = true;
      } else {
        jxl_check(st == JXL_DEC_FULL_IMAGE, "decoding");
      }
    }
  }
};

// oct12 codes in JPEG XL lossless, packed as the acceptance check nm-rate packs them (numpy's
// uint16 pairs through imagecodecs: grey + alpha, 12 bits per sample); no mask channel: the
// background takes the code of +z.
class JxlOct12 final : public ImageCoder {
 public:
  explicit JxlOct12(const ImageInput& im) {
    method = "oct12-jxl", family = "jxl", threaded = true;
    note = "libjxl lossless effort 7; grey + alpha at 12 bits" + std::string(im.mask.empty() ? "" : "; background as the code of +z (no mask)");
    jxl_.width = im.width, jxl_.height = im.height, jxl_.channels = 2, jxl_.bits = 12, jxl_.type = JXL_TYPE_UINT16;
  }
  void encode(const ImageInput& im, int threads) override {
    const size_t px = im.pixels();
    in_.resize(2 * px);
    for (size_t i = 0; i < px; ++i) {
      uint32_t c[2];
      oct_encode(&im.xyz[3 * i], 12, c);
      for (int k = 0; k < 2; ++k) in_[2 * i + size_t(k)] = uint16_t((c[k] * 65535u + 2047u) / 4095u);
    }
    jxl_.encode(in_.data(), threads);
  }
  void decode(const ImageInput& im, std::vector<float>& out, int threads) override {
    jxl_.decode(raw_, threads);
    const size_t px = im.pixels();
    out.assign(px * 3, 0.0f);
    for (size_t i = 0; i < px; ++i) {
      uint32_t c[2];
      for (int k = 0; k < 2; ++k) {
        uint16_t v;
        std::memcpy(&v, &raw_[(2 * i + size_t(k)) * 2], 2);
        c[k] = (uint32_t(v) * 4095u + 32767u) / 65535u;
      }
      oct_decode(c, 12, &out[3 * i]);
    }
  }
  size_t bytes() const override { return jxl_.file.size(); }

 private:
  JxlImage jxl_;
  std::vector<uint16_t> in_;
  std::vector<uint8_t> raw_;
};

// The source's own values in JPEG XL lossless: 8-bit RGB for u8 sources, float32 xyz else (the
// values uvc is given; 0 on the background).
class JxlSource final : public ImageCoder {
 public:
  explicit JxlSource(const ImageInput& im) {
    const bool u8 = has_codes(im);
    method = u8 ? "source-rgb8-jxl" : "source-f32-jxl", family = "jxl", threaded = true;
    note = std::string("the source's ") + (u8 ? "8-bit RGB" : "float32 xyz") + "; libjxl lossless effort 7";
    jxl_.width = im.width, jxl_.height = im.height, jxl_.channels = 3;
    jxl_.bits = u8 ? 8 : 32, jxl_.type = u8 ? JXL_TYPE_UINT8 : JXL_TYPE_FLOAT;
  }
  void encode(const ImageInput& im, int threads) override {
    jxl_.encode(has_codes(im) ? static_cast<const void*>(im.codes.data()) : static_cast<const void*>(im.xyz.data()), threads);
  }
  void decode(const ImageInput& im, std::vector<float>& out, int threads) override {
    jxl_.decode(raw_, threads);
    out.resize(im.pixels() * 3);
    if (has_codes(im))
      for (size_t i = 0; i < out.size(); ++i) out[i] = float(2.0 * raw_[i] / 255.0 - 1.0);
    else
      std::memcpy(out.data(), raw_.data(), out.size() * 4);
  }
  size_t bytes() const override { return jxl_.file.size(); }

 private:
  JxlImage jxl_;
  std::vector<uint8_t> raw_;
};
#endif

#ifdef UVC_BENCH_OPENEXR
// The normals as half floats in an OpenEXR file held in memory (channels R, G, B; 0 where there
// is no normal), with one of its lossless or lossy compressions, one thread.
class MemoryOut final : public Imf::OStream {
 public:
  MemoryOut() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    if (at_ + size_t(n) > bytes.size()) bytes.resize(at_ + size_t(n));
    std::memcpy(bytes.data() + at_, c, size_t(n));
    at_ += size_t(n);
  }
  uint64_t tellp() override { return at_; }
  void seekp(uint64_t pos) override { at_ = size_t(pos); }
  std::vector<char> bytes;

 private:
  size_t at_ = 0;
};

class MemoryIn final : public Imf::IStream {
 public:
  explicit MemoryIn(const std::vector<char>& b) : Imf::IStream("memory"), b_(b) {}
  bool read(char c[], int n) override {
    if (at_ + size_t(n) > b_.size()) throw std::runtime_error("OpenEXR: read past the end");
    std::memcpy(c, b_.data() + at_, size_t(n));
    at_ += size_t(n);
    return at_ < b_.size();
  }
  uint64_t tellg() override { return at_; }
  void seekg(uint64_t pos) override { at_ = size_t(pos); }

 private:
  const std::vector<char>& b_;
  size_t at_ = 0;
};

class ExrHalf final : public ImageCoder {
 public:
  ExrHalf(Imf::Compression c, const char* name, const char* what) : comp_(c) {
    method = std::string("exr-half-") + name, family = "openexr";
    note = std::string("OpenEXR ") + what + "; one thread; background as 0";
  }
  void encode(const ImageInput& im, int) override {
    const size_t px = im.pixels();
    h_.resize(px * 3);
    for (size_t i = 0; i < 3 * px; ++i) h_[i] = half(im.xyz[i]);
    Imf::Header hd(int(im.width), int(im.height));
    hd.compression() = comp_;
    for (const char* c : kChannels) hd.channels().insert(c, Imf::Channel(Imf::HALF));
    MemoryOut out;
    {
      Imf::OutputFile f(out, hd, 1);
      f.setFrameBuffer(frame(h_, im.width));
      f.writePixels(int(im.height));
    }
    file_ = std::move(out.bytes);
  }
  void decode(const ImageInput& im, std::vector<float>& out, int) override {
    const size_t px = im.pixels();
    back_.resize(px * 3);
    MemoryIn in(file_);
    Imf::InputFile f(in, 1);
    f.setFrameBuffer(frame(back_, im.width));
    f.readPixels(0, int(im.height) - 1);
    out.resize(3 * px);
    for (size_t i = 0; i < 3 * px; ++i) out[i] = float(back_[i]);
  }
  size_t bytes() const override { return file_.size(); }

 private:
  static constexpr const char* kChannels[3] = {"R", "G", "B"};  // DWAA and B44 are lossy on colour-named channels
  static Imf::FrameBuffer frame(std::vector<half>& h, uint32_t width) {
    Imf::FrameBuffer fb;
    for (int k = 0; k < 3; ++k) fb.insert(kChannels[k], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data() + k), 6, 6 * size_t(width)));
    return fb;
  }
  Imf::Compression comp_;
  std::vector<half> h_, back_;
  std::vector<char> file_;
};
#endif

#ifdef UVC_BENCH_NVTT
// BC5 through nvtt 2.0 (CPU, no mipmaps, quality Normal): x and y as 8-bit red and green (the
// source's codes for u8 sources), z rebuilt as sqrt(1 - x^2 - y^2) when decoding, so a normal
// with z < 0 comes back mirrored. nvtt 2.0 has no decoder: the blocks are decoded here, as the
// BC4/BC5 specification says (two 8-byte blocks a 4x4 tile, red then green).
class Bc5 final : public ImageCoder {
 public:
  Bc5() { method = "bc5-nvtt", family = "bc5", note = "nvtt 2.0 BC5; one thread; 8-bit x y; z = sqrt(1 - x^2 - y^2)"; }
  void encode(const ImageInput& im, int) override {
    const size_t px = im.pixels();
    bgra_.assign(px * 4, 0);
    for (size_t i = 0; i < px; ++i) {
      for (int k = 0; k < 2; ++k) {
        const uint8_t v = has_codes(im) ? im.codes[3 * i + size_t(k)] : uint8_t(std::nearbyint(std::min(1.0, std::max(0.0, (im.xyz[3 * i + size_t(k)] + 1.0) * 0.5)) * 255.0));
        bgra_[4 * i + 2 - size_t(k)] = v;  // BGRA: red at 2, green at 1
      }
      bgra_[4 * i + 3] = 255;
    }
    nvtt::InputOptions in;
    in.setTextureLayout(nvtt::TextureType_2D, int(im.width), int(im.height));
    in.setMipmapData(bgra_.data(), int(im.width), int(im.height));
    in.setMipmapGeneration(false);
    in.setNormalMap(true);
    nvtt::CompressionOptions co;
    co.setFormat(nvtt::Format_BC5);
    co.setQuality(nvtt::Quality_Normal);
    Sink sink;
    nvtt::OutputOptions oo;
    oo.setOutputHandler(&sink);
    oo.setOutputHeader(false);
    nvtt::Compressor c;
    c.enableCudaAcceleration(false);
    if (!c.process(in, co, oo)) throw std::runtime_error("nvtt: BC5 compression failed");
    file_ = std::move(sink.bytes);
    if (file_.size() != blocks(im) * 16) throw std::runtime_error("nvtt: BC5 output of an unexpected size");
  }
  void decode(const ImageInput& im, std::vector<float>& out, int) override {
    const size_t bw = (im.width + 3) / 4;
    out.assign(im.pixels() * 3, 0.0f);
    double v[2][16];
    for (size_t b = 0; b < blocks(im); ++b) {
      for (int k = 0; k < 2; ++k) bc4_block(&file_[16 * b + 8 * size_t(k)], v[k]);
      for (size_t t = 0; t < 16; ++t) {
        const size_t x = (b % bw) * 4 + t % 4, y = (b / bw) * 4 + t / 4;
        if (x >= im.width || y >= im.height) continue;
        const double nx = 2 * v[0][t] - 1, ny = 2 * v[1][t] - 1;
        float* o = &out[3 * (y * im.width + x)];
        o[0] = float(nx), o[1] = float(ny), o[2] = float(std::sqrt(std::max(0.0, 1 - nx * nx - ny * ny)));
      }
    }
  }
  size_t bytes() const override { return file_.size(); }

 private:
  struct Sink final : nvtt::OutputHandler {
    std::vector<uint8_t> bytes;
    void beginImage(int, int, int, int, int, int) override {}
    bool writeData(const void* d, int n) override {
      bytes.insert(bytes.end(), static_cast<const uint8_t*>(d), static_cast<const uint8_t*>(d) + n);
      return true;
    }
  };
  static size_t blocks(const ImageInput& im) { return size_t((im.width + 3) / 4) * ((im.height + 3) / 4); }
  // One BC4 (unsigned) block: two endpoints, sixteen 3-bit indices; values in [0, 1].
  static void bc4_block(const uint8_t* p, double* v) {
    const double r0 = p[0], r1 = p[1];
    double pal[8] = {r0, r1};
    if (p[0] > p[1]) {
      for (int i = 1; i < 7; ++i) pal[i + 1] = ((7 - i) * r0 + i * r1) / 7;
    } else {
      for (int i = 1; i < 5; ++i) pal[i + 1] = ((5 - i) * r0 + i * r1) / 5;
      pal[6] = 0, pal[7] = 255;
    }
    uint64_t bits = 0;
    for (int i = 0; i < 6; ++i) bits |= uint64_t(p[2 + i]) << (8 * i);
    for (int t = 0; t < 16; ++t) v[t] = pal[(bits >> (3 * t)) & 7] / 255.0;
  }
  std::vector<uint8_t> bgra_, file_;
};
#endif

}  // namespace

std::vector<std::unique_ptr<ImageCoder>> image_peers(const ImageInput& im) {
  std::vector<std::unique_ptr<ImageCoder>> out;
  (void)im;
#ifdef UVC_BENCH_PNG
  out.push_back(std::make_unique<PngOct>(8, im));
  out.push_back(std::make_unique<PngOct>(12, im));
#endif
#ifdef UVC_BENCH_JXL
  out.push_back(std::make_unique<JxlOct12>(im));
#endif
#ifdef UVC_BENCH_PNG
  if (has_codes(im)) out.push_back(std::make_unique<PngSource>());
#endif
#ifdef UVC_BENCH_JXL
  out.push_back(std::make_unique<JxlSource>(im));
#endif
#ifdef UVC_BENCH_OPENEXR
  out.push_back(std::make_unique<ExrHalf>(Imf::ZIP_COMPRESSION, "zip", "ZIP (lossless on half)"));
  out.push_back(std::make_unique<ExrHalf>(Imf::PXR24_COMPRESSION, "pxr24", "PXR24 (lossless on half)"));
  out.push_back(std::make_unique<ExrHalf>(Imf::B44_COMPRESSION, "b44", "B44 (lossy, fixed rate)"));
  out.push_back(std::make_unique<ExrHalf>(Imf::B44A_COMPRESSION, "b44a", "B44A (lossy; flat blocks smaller)"));
  out.push_back(std::make_unique<ExrHalf>(Imf::DWAA_COMPRESSION, "dwaa", "DWAA-45 (lossy)"));
#endif
#ifdef UVC_BENCH_NVTT
  out.push_back(std::make_unique<Bc5>());
#endif
  return out;
}

std::vector<MissingPeer> image_peers_not_built(const ImageInput& im) {
  std::vector<MissingPeer> out;
  (void)im;
#ifndef UVC_BENCH_PNG
  for (const char* m : {"oct8-png", "oct12-png"}) out.push_back({m, "png", "not built: libpng not found at configure time"});
  if (has_codes(im)) out.push_back({"source-rgb8-png", "png", "not built: libpng not found at configure time"});
#endif
#ifndef UVC_BENCH_JXL
  out.push_back({"oct12-jxl", "jxl", "not built: libjxl (libjxl-dev) not found at configure time"});
  out.push_back({has_codes(im) ? "source-rgb8-jxl" : "source-f32-jxl", "jxl", "not built: libjxl (libjxl-dev) not found at configure time"});
#endif
#ifndef UVC_BENCH_OPENEXR
  for (const char* m : {"exr-half-zip", "exr-half-pxr24", "exr-half-b44", "exr-half-b44a", "exr-half-dwaa"})
    out.push_back({m, "openexr", "not built: OpenEXR not found at configure time"});
#endif
#ifndef UVC_BENCH_NVTT
  out.push_back({"bc5-nvtt", "bc5", "not built: nvtt (libnvtt-dev) not found at configure time"});
#endif
  return out;
}

}  // namespace uvc::tools
