// The peers of uvc bench (bench_peers.hpp). Each codec is called through its library's public API
// only, on chunks of kPeerChunk vectors.
#include "bench_peers.hpp"

#include "probe/probe.hpp"  // uvc's window key, which sorts zfp's input as the paper's Lin30 does
#include "vector_io.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#ifdef UVC_BENCH_MESHOPT
#include <meshoptimizer.h>
#endif
#ifdef UVC_BENCH_DRACO
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/point_cloud/point_cloud_builder.h>
#endif
#ifdef UVC_BENCH_ZFP
#include <zfp.h>
#endif
#ifdef UVC_BENCH_LZ4
#include <lz4.h>
#endif
#ifdef UVC_BENCH_ZSTD
#include <zstd.h>
#endif

namespace uvc::tools {

namespace {

// ---- the codecs, one chunk at a time ----------------------------------------------------------

class Codec {
 public:
  virtual ~Codec() = default;
  // Writes the chunk's bytes to out (replacing its contents; its capacity is reused between runs).
  virtual void encode(const float* xyz, size_t n, std::vector<uint8_t>& out) const = 0;
  // Decodes one chunk's bytes into n float triplets.
  virtual void decode(const uint8_t* bytes, size_t size, float* xyz, size_t n) const = 0;
};

void expect(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error(what);
}

#ifdef UVC_BENCH_MESHOPT
// meshopt_encodeFilterOct: K-bit octahedral X/Y in the first two of four 8-bit (K <= 8) or 16-bit
// lanes; Z holds 1.0 and W is kept. The API wants 4 floats per vector in and gives snorm out.
class MeshoptOct final : public Codec {
 public:
  explicit MeshoptOct(int bits) : bits_(bits), stride_(bits <= 8 ? 4 : 8) {}
  void encode(const float* xyz, size_t n, std::vector<uint8_t>& out) const override {
    thread_local std::vector<float> xyzw;
    xyzw.resize(4 * n);
    for (size_t i = 0; i < n; ++i) {
      xyzw[4 * i] = xyz[3 * i];
      xyzw[4 * i + 1] = xyz[3 * i + 1];
      xyzw[4 * i + 2] = xyz[3 * i + 2];
      xyzw[4 * i + 3] = 0.0f;
    }
    out.resize(n * stride_);
    meshopt_encodeFilterOct(out.data(), n, stride_, bits_, xyzw.data());
  }
  void decode(const uint8_t* bytes, size_t size, float* xyz, size_t n) const override {
    expect(size == n * stride_, "meshopt: chunk size");
    thread_local std::vector<uint8_t> buf;
    buf.assign(bytes, bytes + size);  // the filter decodes in place; the file stays as it is
    meshopt_decodeFilterOct(buf.data(), n, stride_);
    if (stride_ == 4) {
      const int8_t* s = reinterpret_cast<const int8_t*>(buf.data());
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) xyz[3 * i + c] = float(s[4 * i + c]) * (1.0f / 127.0f);
    } else {
      thread_local std::vector<int16_t> s;
      s.resize(4 * n);
      std::memcpy(s.data(), buf.data(), size);
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) xyz[3 * i + c] = float(s[4 * i + c]) * (1.0f / 32767.0f);
    }
  }

 private:
  int bits_;
  size_t stride_;
};
#endif

#ifdef UVC_BENCH_DRACO
// Draco's normal coding: a point cloud with one NORMAL attribute, quantized with the library's
// octahedral transform at q bits per coordinate, sequential encoding (the only point-cloud method
// without positions), default speed options.
class DracoNormals final : public Codec {
 public:
  explicit DracoNormals(int q) : q_(q) {}
  void encode(const float* xyz, size_t n, std::vector<uint8_t>& out) const override {
    draco::PointCloudBuilder b;
    b.Start(draco::PointIndex::ValueType(n));
    const int att = b.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
    b.SetAttributeValuesForAllPoints(att, xyz, 12);
    std::unique_ptr<draco::PointCloud> pc = b.Finalize(false);
    expect(pc != nullptr, "draco: building the point cloud failed");
    draco::Encoder e;
    e.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, q_);
    e.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
    draco::EncoderBuffer buf;
    const draco::Status st = e.EncodePointCloudToBuffer(*pc, &buf);
    expect(st.ok(), std::string("draco: encoding failed: ") + st.error_msg());
    out.assign(reinterpret_cast<const uint8_t*>(buf.data()), reinterpret_cast<const uint8_t*>(buf.data()) + buf.size());
  }
  void decode(const uint8_t* bytes, size_t size, float* xyz, size_t n) const override {
    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char*>(bytes), size);
    draco::Decoder d;
    auto r = d.DecodePointCloudFromBuffer(&db);
    expect(r.ok(), std::string("draco: decoding failed: ") + r.status().error_msg());
    const std::unique_ptr<draco::PointCloud> pc = std::move(r).value();
    expect(pc->num_points() == n, "draco: point count");
    const draco::PointAttribute* a = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
    expect(a != nullptr, "draco: no normal attribute");
    for (size_t i = 0; i < n; ++i) a->ConvertValue<float>(a->mapped_index(draco::PointIndex(uint32_t(i))), 3, xyz + 3 * i);
  }

 private:
  int q_;
};
#endif

#ifdef UVC_BENCH_ZFP
// zfp fixed-rate on float32: x, y and z each as a 1-D array along the vectors (stride 3), at
// `rate` bits per scalar. A chunk is three streams, each padded to 8 bytes, after their 3 sizes.
class ZfpFixedRate final : public Codec {
 public:
  explicit ZfpFixedRate(double rate) : rate_(rate) {}
  void encode(const float* xyz, size_t n, std::vector<uint8_t>& out) const override {
    zfp_stream* zs = zfp_stream_open(nullptr);
    zfp_stream_set_rate(zs, rate_, zfp_type_float, 1, zfp_false);
    size_t sizes[3] = {0, 0, 0};
    size_t at = 24;
    for (int c = 0; c < 3; ++c) {
      zfp_field* f = zfp_field_1d(const_cast<float*>(xyz + c), zfp_type_float, n);
      zfp_field_set_stride_1d(f, 3);
      const size_t cap = (zfp_stream_maximum_size(zs, f) + 7) & ~size_t(7);
      out.resize(at + cap);
      bitstream* bs = stream_open(out.data() + at, cap);
      zfp_stream_set_bit_stream(zs, bs);
      zfp_stream_rewind(zs);
      const size_t sz = zfp_compress(zs, f);
      stream_close(bs);
      zfp_field_free(f);
      expect(sz > 0, "zfp: compression failed");
      sizes[c] = (sz + 7) & ~size_t(7);
      at += sizes[c];
    }
    zfp_stream_close(zs);
    out.resize(at);
    std::memcpy(out.data(), sizes, 24);
  }
  void decode(const uint8_t* bytes, size_t size, float* xyz, size_t n) const override {
    expect(size >= 24, "zfp: chunk size");
    size_t sizes[3];
    std::memcpy(sizes, bytes, 24);
    zfp_stream* zs = zfp_stream_open(nullptr);
    zfp_stream_set_rate(zs, rate_, zfp_type_float, 1, zfp_false);
    size_t at = 24;
    for (int c = 0; c < 3; ++c) {
      expect(at + sizes[c] <= size, "zfp: stream size");
      zfp_field* f = zfp_field_1d(xyz + c, zfp_type_float, n);
      zfp_field_set_stride_1d(f, 3);
      bitstream* bs = stream_open(const_cast<uint8_t*>(bytes + at), sizes[c]);
      zfp_stream_set_bit_stream(zs, bs);
      zfp_stream_rewind(zs);
      const size_t sz = zfp_decompress(zs, f);
      stream_close(bs);
      zfp_field_free(f);
      expect(sz > 0, "zfp: decompression failed");
      at += sizes[c];
    }
    zfp_stream_close(zs);
  }

 private:
  double rate_;
};
#endif

#ifdef UVC_BENCH_LZ4
class Lz4Raw final : public Codec {
 public:
  void encode(const float* xyz, size_t n, std::vector<uint8_t>& out) const override {
    const int src = int(n * 12);
    out.resize(size_t(LZ4_compressBound(src)));
    const int sz = LZ4_compress_default(reinterpret_cast<const char*>(xyz), reinterpret_cast<char*>(out.data()), src, int(out.size()));
    expect(sz > 0, "lz4: compression failed");
    out.resize(size_t(sz));
  }
  void decode(const uint8_t* bytes, size_t size, float* xyz, size_t n) const override {
    const int r = LZ4_decompress_safe(reinterpret_cast<const char*>(bytes), reinterpret_cast<char*>(xyz), int(size), int(n * 12));
    expect(r == int(n * 12), "lz4: decompression failed");
  }
};
#endif

#ifdef UVC_BENCH_ZSTD
class ZstdRaw final : public Codec {
 public:
  explicit ZstdRaw(int level) : level_(level) {}
  void encode(const float* xyz, size_t n, std::vector<uint8_t>& out) const override {
    struct Ctx {
      ZSTD_CCtx* c = ZSTD_createCCtx();
      ~Ctx() { ZSTD_freeCCtx(c); }
    };
    thread_local Ctx ctx;  // one context per thread, reused (as a caller would)
    out.resize(ZSTD_compressBound(n * 12));
    const size_t sz = ZSTD_compressCCtx(ctx.c, out.data(), out.size(), xyz, n * 12, level_);
    expect(!ZSTD_isError(sz), "zstd: compression failed");
    out.resize(sz);
  }
  void decode(const uint8_t* bytes, size_t size, float* xyz, size_t n) const override {
    struct Ctx {
      ZSTD_DCtx* d = ZSTD_createDCtx();
      ~Ctx() { ZSTD_freeDCtx(d); }
    };
    thread_local Ctx ctx;
    const size_t r = ZSTD_decompressDCtx(ctx.d, xyz, n * 12, bytes, size);
    expect(!ZSTD_isError(r) && r == n * 12, "zstd: decompression failed");
  }

 private:
  int level_;
};
#endif

std::unique_ptr<Codec> make_codec(const PeerConfig& c) {
#ifdef UVC_BENCH_MESHOPT
  if (c.family == "meshopt") return std::make_unique<MeshoptOct>(c.param);
#endif
#ifdef UVC_BENCH_DRACO
  if (c.family == "draco") return std::make_unique<DracoNormals>(c.param);
#endif
#ifdef UVC_BENCH_ZFP
  if (c.family == "zfp") return std::make_unique<ZfpFixedRate>(c.rate);
#endif
#ifdef UVC_BENCH_LZ4
  if (c.family == "lz4") return std::make_unique<Lz4Raw>();
#endif
#ifdef UVC_BENCH_ZSTD
  if (c.family == "zstd") return std::make_unique<ZstdRaw>(c.param);
#endif
  throw std::runtime_error(c.method + ": this peer is not built in (its package was not found at configure time)");
}

// ---- the chunked file --------------------------------------------------------------------------
//
// u64 count, u64 chunks, u64 size of each chunk, the chunks (each zero-padded to a multiple of 8
// bytes). With `sorted`, the vectors were reordered first (as uvc reorders): the permutation is
// not part of the file, as it is not part of uvc's.

class Runner {
 public:
  Runner(const PeerConfig& c) : codec_(make_codec(c)), sorted_(c.sorted) {}

  void encode(const float* xyz, size_t n, int threads, std::vector<uint8_t>& file, std::vector<uint64_t>* perm) {
    const float* src = xyz;
    if (sorted_) {
      sort(xyz, n, threads);
      src = sorted_xyz_.data();
      if (perm) *perm = order_;
    }
    const size_t chunks = (n + kPeerChunk - 1) / kPeerChunk;
    parts_.resize(chunks);
    run_parallel(chunks, threads, [&](size_t c) {
      const size_t a = c * kPeerChunk, cn = std::min(kPeerChunk, n - a);
      codec_->encode(src + 3 * a, cn, parts_[c]);
    });
    offsets_.resize(chunks + 1);
    offsets_[0] = 16 + 8 * chunks;
    for (size_t c = 0; c < chunks; ++c) offsets_[c + 1] = offsets_[c] + padded(parts_[c].size());
    file.resize(offsets_[chunks]);
    const uint64_t head[2] = {n, chunks};
    std::memcpy(file.data(), head, 16);
    for (size_t c = 0; c < chunks; ++c) {
      const uint64_t s = parts_[c].size();
      std::memcpy(file.data() + 16 + 8 * c, &s, 8);
    }
    run_parallel(chunks, threads, [&](size_t c) {
      std::memcpy(file.data() + offsets_[c], parts_[c].data(), parts_[c].size());
      std::memset(file.data() + offsets_[c] + parts_[c].size(), 0, offsets_[c + 1] - offsets_[c] - parts_[c].size());
    });
  }

  void decode(const std::vector<uint8_t>& file, float* xyz, size_t n, int threads) {
    expect(file.size() >= 16, "peer file: too short");
    uint64_t head[2];
    std::memcpy(head, file.data(), 16);
    const size_t chunks = (n + kPeerChunk - 1) / kPeerChunk;
    expect(head[0] == n && head[1] == chunks && file.size() >= 16 + 8 * chunks, "peer file: header");
    offsets_.resize(chunks + 1);
    sizes_.resize(chunks);
    offsets_[0] = 16 + 8 * chunks;
    for (size_t c = 0; c < chunks; ++c) {
      std::memcpy(&sizes_[c], file.data() + 16 + 8 * c, 8);
      offsets_[c + 1] = offsets_[c] + padded(sizes_[c]);
    }
    expect(offsets_[chunks] == file.size(), "peer file: chunk sizes");
    run_parallel(chunks, threads, [&](size_t c) {
      const size_t a = c * kPeerChunk, cn = std::min(kPeerChunk, n - a);
      codec_->decode(file.data() + offsets_[c], sizes_[c], xyz + 3 * a, cn);
    });
  }

 private:
  static size_t padded(size_t s) { return (s + 7) & ~size_t(7); }  // every chunk starts 8-byte aligned (zfp reads words)

  template <class F>
  static void run_parallel(size_t count, int threads, F&& f) {
    std::string error;
    std::mutex mu;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int64_t c = 0; c < int64_t(count); ++c) {
      try {
        f(size_t(c));
      } catch (const std::exception& e) {  // nothing may leave an OpenMP region
        std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = e.what();
      }
    }
    if (!error.empty()) throw std::runtime_error(error);
  }

  // A stable counting sort by the 20-bit Morton key of the spherical coordinates (uvc's window
  // key at 20 bits), then the vectors gathered in that order.
  void sort(const float* xyz, size_t n, int threads) {
    constexpr int kBits = 20;
    keys_.resize(n);
    probe::window_keys(xyz, n, kBits, keys_.data(), threads);
    std::vector<uint64_t> start(size_t(1) << kBits, 0);
    for (size_t i = 0; i < n; ++i) ++start[keys_[i]];
    uint64_t sum = 0;
    for (uint64_t& s : start) {
      const uint64_t c = s;
      s = sum;
      sum += c;
    }
    order_.resize(n);
    for (size_t i = 0; i < n; ++i) order_[start[keys_[i]]++] = i;
    sorted_xyz_.resize(3 * n);
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t j = 0; j < int64_t(n); ++j) std::memcpy(&sorted_xyz_[3 * size_t(j)], xyz + 3 * order_[size_t(j)], 12);
  }

  std::unique_ptr<Codec> codec_;
  bool sorted_;
  std::vector<std::vector<uint8_t>> parts_;
  std::vector<uint64_t> offsets_, sizes_;
  std::vector<uint32_t> keys_;
  std::vector<uint64_t> order_;
  std::vector<float> sorted_xyz_;
};

PeerConfig meshopt_config(int k) {
  PeerConfig c;
  c.family = "meshopt";
  c.method = "meshopt-oct" + std::to_string(k);
  c.quantizer = "octahedral";
  c.bits = uint32_t(2 * k);
  c.param = k;
  c.note = k <= 8 ? "meshopt_encodeFilterOct: K-bit X/Y stored in 4 bytes (int8 xyzw)" : "meshopt_encodeFilterOct: K-bit X/Y stored in 8 bytes (int16 xyzw)";
  c.cost = 0.3;
  return c;
}

PeerConfig draco_config(int q) {
  PeerConfig c;
  c.family = "draco";
  c.method = "draco-q" + std::to_string(q);
  c.quantizer = "octahedral";
  c.bits = uint32_t(2 * q);
  c.param = q;
  c.note = "Draco point cloud, NORMAL attribute quantized at q bits (octahedral transform), sequential encoding";
  c.cost = 3;
  return c;
}

PeerConfig zfp_config(double rate, bool sorted) {
  PeerConfig c;
  c.family = "zfp";
  char name[64];
  std::snprintf(name, sizeof name, "zfp%s-r%g", sorted ? "-sorted" : "", rate);
  c.method = name;
  c.quantizer = "fixed-rate";
  c.bits = uint32_t(std::lround(3 * rate));
  c.rate = rate;
  c.sorted = sorted;
  c.note = sorted ? "zfp fixed-rate, 1-D per component, vectors sorted by 20-bit Morton key first (as the paper's Lin30)"
                  : "zfp fixed-rate, 1-D per component, input order";
  c.cost = 1;
  return c;
}

PeerConfig lossless_config(const std::string& family, int level) {
  PeerConfig c;
  c.family = family;
  c.method = family == "lz4" ? "lz4" : "zstd-" + std::to_string(level);
  c.quantizer = "lossless";
  c.bits = 96;
  c.param = level;
  c.note = family == "lz4" ? "LZ4_compress_default on the raw float32" : "ZSTD_compress at level " + std::to_string(level) + " on the raw float32";
  c.cost = family == "lz4" ? 0.5 : 1.0 + 0.3 * level;
  return c;
}

bool built(const std::string& family) {
  const std::vector<std::string> f = peer_families();
  return std::find(f.begin(), f.end(), family) != f.end();
}

}  // namespace

std::vector<std::string> peer_families() {
  std::vector<std::string> f;
#ifdef UVC_BENCH_MESHOPT
  f.push_back("meshopt");
#endif
#ifdef UVC_BENCH_DRACO
  f.push_back("draco");
#endif
#ifdef UVC_BENCH_ZFP
  f.push_back("zfp");
#endif
#ifdef UVC_BENCH_LZ4
  f.push_back("lz4");
#endif
#ifdef UVC_BENCH_ZSTD
  f.push_back("zstd");
#endif
  return f;
}

std::vector<std::string> missing_peer_families() {
  std::vector<std::string> m;
  for (const char* f : {"meshopt", "draco", "zfp", "lz4", "zstd"})
    if (!built(f)) m.push_back(f);
  return m;
}

std::vector<PeerConfig> peer_configs(const std::vector<int>& depths, bool quick) {
  std::vector<PeerConfig> out;
  if (built("meshopt"))
    for (int k : {8, 12, 16}) out.push_back(meshopt_config(k));
  if (built("draco"))
    for (int d : depths)
      if (d / 2 >= 2 && d / 2 <= 30 && (out.empty() || out.back().method != "draco-q" + std::to_string(d / 2))) out.push_back(draco_config(d / 2));
  if (built("zfp")) {
    const std::vector<double> rates = quick ? std::vector<double>{6, 10, 16} : std::vector<double>{4, 6, 8, 10, 12, 16, 20};
    for (double r : rates) out.push_back(zfp_config(r, false));
    for (double r : {10.0, 16.0}) out.push_back(zfp_config(r, true));
  }
  if (built("lz4")) out.push_back(lossless_config("lz4", 0));
  if (built("zstd"))
    for (int level : quick ? std::vector<int>{3} : std::vector<int>{3, 9}) out.push_back(lossless_config("zstd", level));
  return out;
}

std::vector<PeerConfig> peer_configs_by_depth(const std::vector<int>& depths) {
  std::vector<PeerConfig> out;
  for (int d : depths) {
    if (built("meshopt") && d / 2 >= 1 && d / 2 <= 16 && d % 2 == 0) out.push_back(meshopt_config(d / 2));
    if (built("draco") && d / 2 >= 2 && d / 2 <= 30 && d % 2 == 0) out.push_back(draco_config(d / 2));
    if (built("zfp")) {
      PeerConfig c = zfp_config(d / 3.0, false);
      c.bits = uint32_t(d);
      char name[32];
      std::snprintf(name, sizeof name, "zfp-%db", d);  // rate d/3 bits per scalar
      c.method = name;
      out.push_back(c);
    }
  }
  return out;
}

Measurement measure_peer(const PeerConfig& c, const std::vector<float>& xyz, const BenchOptions& o) {
  const size_t n = xyz.size() / 3;
  Measurement m;
  m.method = c.method;
  m.family = c.family;
  m.quantizer = c.quantizer;
  m.bits = c.bits;
  m.count = n;
  m.note = c.note;
  m.threads_nt = bench_threads(o.threads);
  Runner r(c);
  std::vector<uint8_t> file;
  std::vector<uint64_t> perm;
  r.encode(xyz.data(), n, m.threads_nt, file, c.sorted ? &perm : nullptr);
  m.bits_per_vector = double(file.size()) * 8.0 / double(n);
  {
    std::vector<float> dec(3 * n);
    r.decode(file, dec.data(), n, m.threads_nt);
    measure_errors(dec.data(), xyz.data(), n, c.sorted ? perm.data() : nullptr, m);
  }
  perm = {};
  if (!o.timing) return m;
  const size_t tn = o.time_count > 0 && o.time_count < n ? size_t(o.time_count) : n;
  m.timed_count = tn;
  if (tn != n) r.encode(xyz.data(), tn, m.threads_nt, file, nullptr);
  std::vector<float> dec(3 * tn);
  auto time_with = [&](int threads, double& enc_s, double& dec_s) {
    enc_s = median_seconds(o.runs, [&] { r.encode(xyz.data(), tn, threads, file, nullptr); });
    dec_s = median_seconds(o.runs, [&] { r.decode(file, dec.data(), tn, threads); });
  };
  m.memcpy = memcpy_timing(xyz.data(), tn, std::max(o.runs, 5), m.threads_nt);
  if (o.time_1t) time_with(1, m.encode.seconds_1t, m.decode.seconds_1t);
  time_with(m.threads_nt, m.encode.seconds_nt, m.decode.seconds_nt);
  return m;
}

PeerRoundTrip peer_round_trip(const PeerConfig& c, const float* xyz, size_t count) {
  PeerRoundTrip rt;
  Runner r(c);
  std::vector<uint8_t> file;
  const int threads = count > kPeerChunk ? bench_threads(0) : 1;  // one chunk: no parallel region
  r.encode(xyz, count, threads, file, c.sorted ? &rt.perm : nullptr);
  rt.bytes = file.size();
  rt.decoded.resize(3 * count);
  r.decode(file, rt.decoded.data(), count, threads);
  return rt;
}

}  // namespace uvc::tools
