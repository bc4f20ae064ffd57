// Container v1.0 conformance (format/SPEC.md): the golden files decode to their stored vectors,
// the files of tests/golden/reject fail with their manifest's codes, damaged variants of a small
// valid file all fail cleanly without touching the output buffer, and the independent Python
// reference decoder (format/reference_decoder.py) agrees with libuvc, on the goldens and on
// randomized files, valid and damaged.
//
// Tolerance for "decodes to the stored vectors": the angle between the decoded and the stored
// vector is below 1e-5 degrees for every valid vector, and the invalid ones are exactly (0,0,0).
// An angle is used rather than 1 float32 ulp per component because the decoder's trigonometry
// (window centres, spherical Fibonacci azimuths) comes from the C library: another libm may move a
// result by a double ulp, which can flip a float rounding, and a component near 0 then differs by
// many of its (tiny) ulps while the direction moves by ~1e-14 degrees. On the platform that wrote
// the goldens the output is bit-identical; the test reports how many vectors are.
//
// Suites are named container* so that `ctest -R container` (a case-sensitive regex) selects them.
#include <uvc/uvc.h>

#include "support/manifest.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// ---- helpers --------------------------------------------------------------------------------

const fs::path kSource = UVC_SOURCE_DIR;
const fs::path kGoldenDir = kSource / "tests" / "golden" / "v1";
const fs::path kRejectDir = kSource / "tests" / "golden" / "reject";
constexpr float kSentinel = -12345.5f;

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot open " << p;
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<float> read_f32(const fs::path& p) {
  const std::vector<uint8_t> b = read_bytes(p);
  EXPECT_EQ(b.size() % 12, 0u) << p;
  std::vector<float> v(b.size() / 4);
  if (!b.empty()) std::memcpy(v.data(), b.data(), b.size() / 4 * 4);
  return v;
}

// XXH64 with seed 0, written here from the xxHash specification so that the test checks the
// format's checksum definition independently of the library's. The format's checksum is its low
// 32 bits (format/SPEC.md, section 8).
uint64_t rotl64(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
uint64_t rd64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= uint64_t(p[i]) << (8 * i);
  return v;
}
uint64_t rd32(const uint8_t* p) { return uint64_t(p[0]) | uint64_t(p[1]) << 8 | uint64_t(p[2]) << 16 | uint64_t(p[3]) << 24; }
uint64_t xxh64(const uint8_t* p, size_t n) {
  const uint64_t P1 = 0x9E3779B185EBCA87ull, P2 = 0xC2B2AE3D27D4EB4Full, P3 = 0x165667B19E3779F9ull, P4 = 0x85EBCA77C2B2AE63ull,
                 P5 = 0x27D4EB2F165667C5ull;
  const auto lane_round = [&](uint64_t acc, uint64_t lane) { return rotl64(acc + lane * P2, 31) * P1; };
  size_t i = 0;
  uint64_t h;
  if (n >= 32) {
    uint64_t v[4] = {P1 + P2, P2, 0, 0 - P1};
    for (; i + 32 <= n; i += 32)
      for (int l = 0; l < 4; ++l) v[l] = lane_round(v[l], rd64(p + i + 8 * l));
    h = rotl64(v[0], 1) + rotl64(v[1], 7) + rotl64(v[2], 12) + rotl64(v[3], 18);
    for (int l = 0; l < 4; ++l) h = (h ^ lane_round(0, v[l])) * P1 + P4;
  } else {
    h = P5;
  }
  h += uint64_t(n);
  for (; i + 8 <= n; i += 8) h = rotl64(h ^ lane_round(0, rd64(p + i)), 27) * P1 + P4;
  if (i + 4 <= n) {
    h = rotl64(h ^ (rd32(p + i) * P1), 23) * P2 + P3;
    i += 4;
  }
  for (; i < n; ++i) h = rotl64(h ^ (p[i] * P5), 11) * P1;
  h ^= h >> 33;
  h *= P2;
  h ^= h >> 29;
  h *= P3;
  h ^= h >> 32;
  return h;
}
uint32_t check32(const uint8_t* p, size_t n) { return uint32_t(xxh64(p, n)); }

uint64_t get_le(const std::vector<uint8_t>& f, size_t off, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= uint64_t(f[off + size_t(i)]) << (8 * i);
  return v;
}
void put_le(std::vector<uint8_t>& f, size_t off, int n, uint64_t v) {
  for (int i = 0; i < n; ++i) f[off + size_t(i)] = uint8_t(v >> (8 * i));
}
void put_f64(std::vector<uint8_t>& f, size_t off, double d) {
  uint64_t b;
  std::memcpy(&b, &d, 8);
  put_le(f, off, 8, b);
}
size_t header_size(const std::vector<uint8_t>& f) { return size_t(get_le(f, 10, 2)); }
// The header checksum: the last 4 bytes of the header, over all bytes before them.
void fix_header_sum(std::vector<uint8_t>& f) {
  const size_t hs = header_size(f);
  put_le(f, hs - 4, 4, check32(f.data(), hs - 4));
}
// Sets the chunk count and file size fields after chunks were added or removed.
void fix_counts(std::vector<uint8_t>& f, uint32_t chunks) {
  put_le(f, 20, 4, chunks);
  put_le(f, 24, 8, f.size());
  fix_header_sum(f);
}

// Bit 63 of a chunk's size field: the chunk is blocked (SPEC.md, section 7).
constexpr uint64_t kBlockedFlag = uint64_t(1) << 63;

// The chunks of a well-formed file: offset of the tag, body size (the low 63 bits of the size
// field) and the blocked flag.
struct ChunkAt {
  std::string tag;
  size_t offset;
  size_t size;
  bool blocked = false;
  size_t body() const { return offset + 12; }
  size_t sum() const { return offset + 12 + size; }  // the chunk checksum
};
std::vector<ChunkAt> chunks_of(const std::vector<uint8_t>& f) {
  std::vector<ChunkAt> out;
  size_t pos = header_size(f);
  const uint32_t n = uint32_t(get_le(f, 20, 4));
  for (uint32_t i = 0; i < n; ++i) {
    const uint64_t field = get_le(f, pos + 4, 8);
    const size_t size = size_t(field & ~kBlockedFlag);
    out.push_back({std::string(reinterpret_cast<const char*>(&f[pos]), 4), pos, size, (field & kBlockedFlag) != 0});
    pos += 16 + size;
  }
  return out;
}
ChunkAt find_chunk(const std::vector<uint8_t>& f, const std::string& tag) {
  for (const ChunkAt& c : chunks_of(f))
    if (c.tag == tag) return c;
  ADD_FAILURE() << "no chunk " << tag;
  return {tag, 0, 0};
}
// The block layout of a blocked chunk (DATA, or any chunk flagged blocked) from its size and block
// size (SPEC.md, section 7):
// B = ceil((S - 4) / (2^L + 4)) blocks, the payload the rest after the block table.
struct Blocks {
  size_t count = 0, payload = 0, block = 0;
  size_t table(const ChunkAt& c) const { return c.body() + 4; }
  size_t data(const ChunkAt& c) const { return c.body() + 4 + 4 * count; }
};
Blocks blocks_of(const std::vector<uint8_t>& f, const ChunkAt& c) {
  Blocks b;
  b.block = size_t(1) << f[c.body()];
  b.count = (c.size - 4 + b.block + 3) / (b.block + 4);
  b.payload = c.size - 4 - 4 * b.count;
  return b;
}
// The chunk checksum: over the tag, the size field (as stored, the flag included) and the body,
// but for a blocked chunk only up to the end of its block table (its payload blocks have their own
// checksums).
void fix_chunk_sum(std::vector<uint8_t>& f, const ChunkAt& c) {
  const size_t checked = c.blocked ? 4 + 4 * blocks_of(f, c).count : c.size;
  put_le(f, c.sum(), 4, check32(&f[c.offset], 12 + checked));
}
void fix_block_sums(std::vector<uint8_t>& f, const ChunkAt& c) {
  const Blocks b = blocks_of(f, c);
  for (size_t k = 0; k < b.count; ++k) {
    const size_t begin = k * b.block, len = std::min(b.block, b.payload - begin);
    put_le(f, b.table(c) + 4 * k, 4, check32(&f[b.data(c) + begin], len));
  }
}
// A framed chunk (not a blocked one) with its checksum.
std::vector<uint8_t> make_chunk(const char tag[4], const std::vector<uint8_t>& body) {
  std::vector<uint8_t> c(tag, tag + 4);
  for (int i = 0; i < 8; ++i) c.push_back(uint8_t(uint64_t(body.size()) >> (8 * i)));
  c.insert(c.end(), body.begin(), body.end());
  const uint32_t s = check32(c.data(), c.size());
  for (int i = 0; i < 4; ++i) c.push_back(uint8_t(s >> (8 * i)));
  return c;
}
// A framed blocked chunk: the preamble (blocks of 2^block_log2 bytes), the block checksums of the
// payload, the payload; the chunk checksum over the frame (flag set), preamble and block table.
std::vector<uint8_t> make_blocked_chunk(const char tag[4], const std::vector<uint8_t>& payload, int block_log2) {
  const size_t bs = size_t(1) << block_log2, blocks = (payload.size() + bs - 1) / bs;
  std::vector<uint8_t> c(tag, tag + 4);
  const uint64_t size = 4 + 4 * blocks + payload.size();
  for (int i = 0; i < 8; ++i) c.push_back(uint8_t((size | kBlockedFlag) >> (8 * i)));
  c.insert(c.end(), {uint8_t(block_log2), 0, 0, 0});
  for (size_t k = 0; k < blocks; ++k) {
    const uint32_t s = check32(payload.data() + k * bs, std::min(bs, payload.size() - k * bs));
    for (int i = 0; i < 4; ++i) c.push_back(uint8_t(s >> (8 * i)));
  }
  const uint32_t s = check32(c.data(), c.size());
  c.insert(c.end(), payload.begin(), payload.end());
  for (int i = 0; i < 4; ++i) c.push_back(uint8_t(s >> (8 * i)));
  return c;
}
// f with `chunk` inserted before its chunk `at_index` (at the end when there is none), the chunk
// count, file size and header checksum updated.
std::vector<uint8_t> with_chunk(const std::vector<uint8_t>& f, const std::vector<uint8_t>& chunk, size_t at_index) {
  const std::vector<ChunkAt> ch = chunks_of(f);
  const size_t pos = at_index < ch.size() ? ch[at_index].offset : f.size();
  std::vector<uint8_t> g(f.begin(), f.begin() + long(pos));
  g.insert(g.end(), chunk.begin(), chunk.end());
  g.insert(g.end(), f.begin() + long(pos), f.end());
  fix_counts(g, uint32_t(ch.size() + 1));
  return g;
}
// f with its header grown to `size` bytes at minor version `minor`: the bytes after the 1.0 fields
// (`fill`) stand for fields of a later minor version, the checksum moves to the new end.
std::vector<uint8_t> with_header(const std::vector<uint8_t>& f, size_t size, uint8_t minor, uint8_t fill = 0x5A) {
  std::vector<uint8_t> g(f.begin(), f.begin() + 64);
  g.resize(size, fill);
  g.insert(g.end(), f.begin() + long(header_size(f)), f.end());
  g[9] = minor;
  put_le(g, 10, 2, size);
  fix_counts(g, uint32_t(get_le(f, 20, 4)));
  return g;
}

double angle_deg(const float* a, const float* b) {
  const double ax = a[0], ay = a[1], az = a[2], bx = b[0], by = b[1], bz = b[2];
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) * (180.0 / 3.14159265358979323846);
}

struct Rejected {
  std::string file;
  uvc_code code;
  std::string why;
};
std::vector<Rejected> read_manifest() {
  std::vector<Rejected> out;
  for (const auto& r : uvc::test::read_manifest_rows(kRejectDir / "MANIFEST.tsv", 3))
    out.push_back({r[0], uvc::test::code_from_name(r[1]), r[2]});
  return out;
}

std::vector<fs::path> goldens() {
  std::vector<fs::path> out;
  if (fs::is_directory(kGoldenDir))
    for (const auto& e : fs::directory_iterator(kGoldenDir))
      if (e.path().extension() == ".uvc") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

fs::path with_suffix(const fs::path& uvc, const std::string& suffix) {
  fs::path p = uvc;
  p.replace_extension();
  return fs::path(p.string() + suffix);
}

// Decodes into a buffer of `slots` vectors pre-filled with the sentinel; returns the code.
uvc_code decode_into(const std::vector<uint8_t>& f, std::vector<float>& out, size_t slots, uvc_status* st = nullptr) {
  out.assign(slots * 3, kSentinel);
  uvc_status local;
  return uvc_decode(f.data(), f.size(), out.data(), 12, slots, st ? st : &local);
}

bool untouched(const std::vector<float>& v) {
  for (float x : v)
    if (std::memcmp(&x, &kSentinel, 4) != 0) return false;
  return true;
}

uvc_code inspect(const std::vector<uint8_t>& f, uvc_info* out = nullptr) {
  uvc_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  uvc_status st;
  const uvc_code c = uvc_inspect(f.data(), f.size(), &info, &st);
  if (out) *out = info;
  return c;
}

std::string code_name(uvc_code c);

// The code of decoding f into `slots` vectors, as a name. A count above the buffer is refused as
// such before the codec's data is read (SPEC.md section 18.1): the file's own verdict is then
// uvc_inspect's, and the output must be untouched.
std::string decode_verdict(const std::vector<uint8_t>& f, std::vector<float>& out, size_t slots, const std::string& what) {
  uint64_t declared = 0;
  if (f.size() >= 40) std::memcpy(&declared, f.data() + 32, 8);
  const uvc_code decoded = decode_into(f, out, slots);
  if (decoded != UVC_ERROR_BUFFER_TOO_SMALL || declared <= slots) return code_name(decoded);
  EXPECT_TRUE(untouched(out)) << what << ": output written on failure";
  return code_name(inspect(f));
}

// Both entry points must refuse a damaged file with the same code, and decoding must leave the
// output untouched. Returns the code. The buffer holds the header's count when it is modest (a
// decoder refuses a smaller buffer before it reads the codec's data: SPEC.md section 18.1).
uvc_code check_refused(const std::vector<uint8_t>& f, const std::string& what) {
  const uvc_code ci = inspect(f);
  std::vector<float> out;
  uvc_status st;
  std::memset(&st, 0, sizeof st);
  uint64_t declared = 0;
  if (f.size() >= 40) std::memcpy(&declared, f.data() + 32, 8);
  const uvc_code cd = decode_into(f, out, size_t(std::max<uint64_t>(1024, declared <= (1u << 20) ? declared : 0)), &st);
  EXPECT_NE(cd, UVC_OK) << what << ": accepted";
  EXPECT_EQ(ci, cd) << what << ": uvc_inspect and uvc_decode disagree";
  EXPECT_TRUE(untouched(out)) << what << ": the output buffer was written on failure";
  if (cd != UVC_OK) {
    EXPECT_EQ(st.code, cd) << what;
    EXPECT_GT(std::strlen(st.message), 0u) << what << ": no message";
  }
  return cd;
}

// Encodes with the library; fails the test on an error.
std::vector<uint8_t> encode(const std::vector<float>& xyz, const uvc_encode_params& p) {
  const size_t n = xyz.size() / 3;
  std::vector<uint8_t> f(uvc_encode_bound(n, &p));
  size_t written = 0;
  uvc_status st;
  const uvc_code c = uvc_encode(xyz.data(), n, 12, &p, f.data(), f.size(), &written, nullptr, &st);
  EXPECT_EQ(c, UVC_OK) << st.message;
  f.resize(c == UVC_OK ? written : 0);
  return f;
}

std::vector<float> spiral(int n) {  // n directions spread over the sphere
  std::vector<float> xyz;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z), phi = 2.399963229728653 * i;
    xyz.insert(xyz.end(), {float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)});
  }
  return xyz;
}

uvc_encode_params params(uvc_quantizer q, uint32_t bits, int window_bits) {
  uvc_encode_params p;
  uvc_encode_params_init(&p);
  p.quantizer = q;
  p.bits = bits;
  p.window_bits = window_bits;
  p.invalid_policy = UVC_INVALID_KEEP;
  return p;
}

// A small valid file made by the library: 64 vectors (2 of them invalid, kept), oct 10 bits,
// 3 window bits, mapping on. The 62 codes of 10 bits leave 4 padding bits in the payload.
std::vector<uint8_t> small_file(std::vector<float>* decoded = nullptr) {
  std::vector<float> xyz = spiral(64);
  xyz[3 * 10] = std::numeric_limits<float>::quiet_NaN();
  xyz[3 * 40 + 0] = xyz[3 * 40 + 1] = xyz[3 * 40 + 2] = 0.0f;
  const std::vector<uint8_t> f = encode(xyz, params(UVC_QUANTIZER_OCT, 10, 3));
  if (decoded) {
    EXPECT_EQ(decode_into(f, *decoded, 64), UVC_OK);
  }
  return f;
}

// f with its DATA chunk rewritten for blocks of 2^block_log2 bytes (every checksum recomputed).
std::vector<uint8_t> reblocked(const std::vector<uint8_t>& f, int block_log2) {
  const ChunkAt d = find_chunk(f, "DATA");
  const Blocks b = blocks_of(f, d);
  const size_t bs = size_t(1) << block_log2, n = (b.payload + bs - 1) / bs;
  std::vector<uint8_t> body(4 + 4 * n, 0);
  body[0] = uint8_t(block_log2);
  body.insert(body.end(), f.begin() + long(b.data(d)), f.begin() + long(b.data(d) + b.payload));
  std::vector<uint8_t> g(f.begin(), f.begin() + long(d.offset));
  g.insert(g.end(), {'D', 'A', 'T', 'A'});
  for (int i = 0; i < 8; ++i) g.push_back(uint8_t((uint64_t(body.size()) | kBlockedFlag) >> (8 * i)));
  g.insert(g.end(), body.begin(), body.end());
  g.insert(g.end(), 4, 0);
  g.insert(g.end(), f.begin() + long(d.sum() + 4), f.end());
  const ChunkAt nd = find_chunk(g, "DATA");
  fix_block_sums(g, nd);
  fix_chunk_sum(g, nd);
  fix_counts(g, uint32_t(get_le(f, 20, 4)));
  return g;
}

// Recomputes every checksum of a possibly damaged file, as far as its framing can be followed, so
// that the checks after the checksums see the damage.
void fix_all(std::vector<uint8_t>& g) {
  if (g.size() < 68) return;
  const size_t hs = header_size(g);
  if (hs < 68 || hs > g.size()) return;
  size_t pos = hs;
  const uint64_t n = get_le(g, 20, 4);
  for (uint64_t i = 0; i < n && g.size() - pos >= 16; ++i) {
    ChunkAt c{std::string(reinterpret_cast<const char*>(&g[pos]), 4), pos, 0};
    const uint64_t field = get_le(g, pos + 4, 8), size = field & ~kBlockedFlag;
    if (size > g.size() - pos - 16) break;
    c.size = size_t(size);
    c.blocked = (field & kBlockedFlag) != 0;
    if (c.blocked) {
      if (c.size < 4 || g[c.body()] < 10 || g[c.body()] > 30) break;
      const Blocks b = blocks_of(g, c);
      if (4 + 4 * b.count > c.size) break;
      fix_block_sums(g, c);
    }
    fix_chunk_sum(g, c);
    pos += 16 + c.size;
  }
  fix_header_sum(g);
}

// ---- the checksum ---------------------------------------------------------------------------

TEST(containerChecksum, Xxh64MatchesPublishedValues) {
  const auto h = [](const char* s) { return xxh64(reinterpret_cast<const uint8_t*>(s), std::strlen(s)); };
  EXPECT_EQ(h(""), 0xEF46DB3751D8E999ull);
  EXPECT_EQ(h("a"), 0xD24EC4F1A98C6E5Bull);
  EXPECT_EQ(h("abc"), 0x44BC2CF5AD770999ull);
  EXPECT_EQ(h("Nobody inspects the spammish repetition"), 0xFBCEA83C8A378BF1ull);
  // The format's checksum keeps the low 32 bits (SPEC.md, section 8).
  EXPECT_EQ(check32(reinterpret_cast<const uint8_t*>(""), 0), 0x51D8E999u);
  EXPECT_EQ(check32(reinterpret_cast<const uint8_t*>("abc"), 3), 0xAD770999u);
  // Every path of the algorithm (stripes, 8-byte lanes, a 4-byte word, single bytes): values of
  // libxxhash for prefixes of a fixed sequence, as in format/reference_decoder.py --self-test.
  std::vector<uint8_t> seq(1000);
  for (size_t i = 0; i < seq.size(); ++i) seq[i] = uint8_t(i * 7 + 3);
  EXPECT_EQ(xxh64(seq.data(), 37), 0xE32EF63802F5A3FDull);
  EXPECT_EQ(xxh64(seq.data(), 74), 0xD340158F8CF0FB15ull);
  EXPECT_EQ(xxh64(seq.data(), 111), 0x6638CBBDD5D3E9ACull);
  EXPECT_EQ(xxh64(seq.data(), 148), 0x097DBA50B0A3A0B0ull);
  EXPECT_EQ(xxh64(seq.data(), 999), 0xC373150BE8D9AF9Cull);
}

// Checks every checksum of a file by SPEC.md's definition of what each covers.
void expect_checksums_as_specified(const std::vector<uint8_t>& f, const std::string& what) {
  const size_t hs = header_size(f);
  EXPECT_EQ(get_le(f, hs - 4, 4), check32(f.data(), hs - 4)) << what << ": header checksum = check of bytes 0..H-5";
  for (const ChunkAt& c : chunks_of(f)) {
    if (c.tag == "DATA") {
      EXPECT_TRUE(c.blocked) << what << ": DATA is blocked";
    }
    if (c.tag == "WTAB") {
      EXPECT_FALSE(c.blocked) << what << ": WTAB is not blocked";
    }
    if (!c.blocked) {
      EXPECT_EQ(get_le(f, c.sum(), 4), check32(&f[c.offset], 12 + c.size)) << what << ": " << c.tag << " checksum = check of tag, size, body";
      continue;
    }
    EXPECT_EQ(get_le(f, c.offset + 4, 8), uint64_t(c.size) | kBlockedFlag) << what << ": " << c.tag << " size field";
    const Blocks b = blocks_of(f, c);
    EXPECT_EQ(get_le(f, c.sum(), 4), check32(&f[c.offset], 12 + 4 + 4 * b.count))
        << what << ": " << c.tag << " checksum = check of tag, size field, preamble, block table";
    for (size_t k = 0; k < b.count; ++k) {
      const size_t begin = k * b.block, len = std::min(b.block, b.payload - begin);
      EXPECT_EQ(get_le(f, b.table(c) + 4 * k, 4), check32(&f[b.data(c) + begin], len)) << what << ": block " << k;
    }
  }
}

TEST(containerChecksum, FilesUseTheLow32BitsOfXxh64OverTheSpecifiedRanges) {
  const std::vector<uint8_t> f = small_file();
  EXPECT_EQ(get_le(f, 64, 4), check32(f.data(), 64)) << "header checksum = check of bytes 0..63";
  const ChunkAt w = find_chunk(f, "WTAB"), d = find_chunk(f, "DATA");
  EXPECT_EQ(get_le(f, w.sum(), 4), check32(&f[w.offset], 12 + w.size)) << "WTAB: tag, size and body";
  const Blocks b = blocks_of(f, d);
  ASSERT_EQ(b.count, 1u);
  EXPECT_EQ(b.payload, 78u);  // 62 codes of 10 bits
  EXPECT_EQ(get_le(f, d.sum(), 4), check32(&f[d.offset], 12 + 8)) << "DATA: tag, size, preamble and block table";
  EXPECT_EQ(get_le(f, b.table(d), 4), check32(&f[b.data(d)], 78)) << "block 0: its payload bytes";
  expect_checksums_as_specified(f, "small file");
  for (const fs::path& p : goldens()) expect_checksums_as_specified(read_bytes(p), p.filename().string());
}

TEST(containerChecksum, ThePayloadIsHashedOnceByItsBlockChecksums) {
  // The DATA chunk checksum stops at the block table: a payload byte is under its block's
  // checksum only, and the block checksums are under the chunk checksum.
  std::vector<float> want;
  const std::vector<uint8_t> f = small_file(&want);
  const ChunkAt d = find_chunk(f, "DATA");
  const Blocks b = blocks_of(f, d);
  std::vector<uint8_t> g = f;
  g[b.data(d) + 3] ^= 0x40;  // stream bit 30: bit 0 of code 3
  uvc_status st;
  std::vector<float> out;
  EXPECT_EQ(check_refused(g, "payload flip"), UVC_ERROR_CORRUPT);
  decode_into(g, out, 64, &st);
  EXPECT_NE(std::strstr(st.message, "payload block 0"), nullptr) << st.message;
  fix_block_sums(g, d);  // the block checksum now matches, the chunk checksum (over the table) not
  EXPECT_EQ(check_refused(g, "payload flip, block checksum recomputed"), UVC_ERROR_CORRUPT);
  decode_into(g, out, 64, &st);
  EXPECT_NE(std::strstr(st.message, "checksum mismatch in chunk 'DATA'"), nullptr) << st.message;
  std::vector<uint8_t> whole = g;  // the rule of other chunks (whole body) is not DATA's
  put_le(whole, d.sum(), 4, check32(&whole[d.offset], 12 + d.size));
  EXPECT_EQ(check_refused(whole, "DATA checksum over the whole body"), UVC_ERROR_CORRUPT);
  fix_chunk_sum(g, d);  // now a valid file holding another code 3
  ASSERT_EQ(decode_into(g, out, 64, &st), UVC_OK) << st.message;
  size_t differ = 0;
  for (size_t i = 0; i < 64; ++i) differ += std::memcmp(&out[3 * i], &want[3 * i], 12) != 0;
  EXPECT_EQ(differ, 1u);
  EXPECT_NE(std::memcmp(&out[9], &want[9], 12), 0) << "vector 3 changes";
}

// ---- golden files ---------------------------------------------------------------------------

TEST(containerGolden, DecodeToTheStoredVectors) {
  const std::vector<fs::path> files = goldens();
  ASSERT_GE(files.size(), 15u) << "golden files missing in " << kGoldenDir;
  size_t vectors = 0, exact = 0;
  double worst = 0.0;
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.filename().string());
    const std::vector<uint8_t> f = read_bytes(path);
    uvc_info info;
    ASSERT_EQ(inspect(f, &info), UVC_OK);
    EXPECT_EQ(info.format_major, 1u);
    EXPECT_EQ(info.file_size, f.size());
    const std::vector<float> want = read_f32(with_suffix(path, ".decoded.f32"));
    const std::vector<float> source = read_f32(with_suffix(path, ".source.f32"));
    ASSERT_EQ(want.size(), 3 * info.count);
    ASSERT_EQ(source.size(), 3 * info.count);
    std::vector<float> got;
    uvc_status st;
    ASSERT_EQ(decode_into(f, got, size_t(info.count) + 1, &st), UVC_OK) << st.message;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(got[3 * info.count + size_t(k)], kSentinel) << "wrote past the last vector";
    const size_t valid = size_t(info.count - info.invalid_count);
    for (size_t i = 0; i < info.count; ++i) {
      const float* g = &got[3 * i];
      const float* w = &want[3 * i];
      if (i >= valid) {
        EXPECT_TRUE(g[0] == 0.0f && g[1] == 0.0f && g[2] == 0.0f) << "invalid vector " << i << " must decode as (0,0,0)";
        EXPECT_TRUE(w[0] == 0.0f && w[1] == 0.0f && w[2] == 0.0f) << "stored invalid vector " << i;
        continue;
      }
      const double a = angle_deg(g, w);
      worst = std::max(worst, a);
      EXPECT_LT(a, 1e-5) << "vector " << i;
      const double len = std::sqrt(double(g[0]) * g[0] + double(g[1]) * g[1] + double(g[2]) * g[2]);
      EXPECT_NEAR(len, 1.0, 1e-6) << "vector " << i;
      ++vectors;
      exact += std::memcmp(g, w, 12) == 0;
    }
    // The declared bound holds for every valid vector against its source (file order recomputed).
    std::vector<uint64_t> perm(size_t(info.count));
    ASSERT_EQ(uvc_file_order(f.data(), f.size(), source.data(), size_t(info.count), 12, perm.data(), &st), UVC_OK) << st.message;
    uint64_t invalid_in_source = 0;
    for (size_t i = 0; i < info.count; ++i) {
      const float* s = &source[3 * perm[i]];
      const double l2 = double(s[0]) * s[0] + double(s[1]) * s[1] + double(s[2]) * s[2];
      if (!(l2 > 0.0) || !std::isfinite(l2)) {
        ++invalid_in_source;
        EXPECT_GE(i, valid) << "an invalid source vector must be placed after the valid ones";
        continue;
      }
      EXPECT_LE(angle_deg(&got[3 * i], s), info.max_error_deg * (1 + 1e-12) + 1e-12) << "vector " << i << " exceeds the declared bound";
    }
    EXPECT_EQ(invalid_in_source, info.invalid_count);
  }
  std::cout << "[ golden   ] " << files.size() << " files, " << vectors << " valid vectors, " << exact
            << " bit-identical to the stored ones, largest angle " << worst << " deg\n";
}

TEST(containerGolden, ForwardCompatibleFileDecodesLikeItsOriginal) {
  // v1/oct8_w3_minor1_ancillary.uvc is v1/oct8_w3.uvc as a version 1.1 writer could make it: an
  // 80-byte header (12 bytes of later fields before its checksum), an unknown optional flag, and
  // unknown ancillary chunks, one of them twice. A 1.0 reader decodes the same vectors.
  const std::vector<uint8_t> a = read_bytes(kGoldenDir / "oct8_w3.uvc");
  const std::vector<uint8_t> b = read_bytes(kGoldenDir / "oct8_w3_minor1_ancillary.uvc");
  ASSERT_GE(b.size(), 80u);
  EXPECT_EQ(header_size(b), 80u);
  EXPECT_EQ(b[18], 0x80) << "an optional flag bit no reader knows";
  std::vector<std::string> tags;
  for (const ChunkAt& c : chunks_of(b)) tags.push_back(c.tag);
  EXPECT_EQ(tags, (std::vector<std::string>{"note", "WTAB", "note", "DATA", std::string("zz\0\1", 4)}));
  uvc_info ia, ib;
  ASSERT_EQ(inspect(a, &ia), UVC_OK);
  ASSERT_EQ(inspect(b, &ib), UVC_OK);
  EXPECT_EQ(ib.format_minor, 1u);
  EXPECT_EQ(ib.count, ia.count);
  EXPECT_EQ(ib.max_error_deg, ia.max_error_deg);
  std::vector<float> da, db;
  ASSERT_EQ(decode_into(a, da, size_t(ia.count)), UVC_OK);
  ASSERT_EQ(decode_into(b, db, size_t(ib.count)), UVC_OK);
  EXPECT_EQ(da, db);
}

// The first hex dump (xxd format) after the line starting with `heading` in format/SPEC.md.
std::vector<uint8_t> spec_dump(const std::string& heading) {
  std::ifstream in(kSource / "format" / "SPEC.md");
  EXPECT_TRUE(in.good());
  std::string line;
  bool found = false;
  while (std::getline(in, line))
    if (line.rfind(heading, 0) == 0) {
      found = true;
      break;
    }
  EXPECT_TRUE(found) << "no heading " << heading;
  while (std::getline(in, line) && line != "```") {
  }
  std::vector<uint8_t> dump;
  while (std::getline(in, line) && line != "```") {
    EXPECT_GT(line.size(), 10u) << line;
    const size_t colon = line.find(':');
    if (colon == std::string::npos || line.size() < colon + 2) {
      ADD_FAILURE() << line;
      break;
    }
    EXPECT_EQ(std::stoul(line.substr(0, colon), nullptr, 16), dump.size()) << line;
    const std::string hex = line.substr(colon + 2, 40);  // 8 groups of 4 hex digits, spaces between
    for (size_t i = 0; i + 1 < hex.size(); ++i) {
      if (hex[i] == ' ' || hex[i + 1] == ' ') continue;
      dump.push_back(uint8_t(std::stoul(hex.substr(i, 2), nullptr, 16)));
      ++i;
    }
  }
  return dump;
}

TEST(containerGolden, TheSpecWorkedExamplesAreTheGoldens) {
  // format/SPEC.md section 21 shows v1/example5.uvc (codec 0) and v1/set_example5_1deg.uvc
  // (codec 1) as hex dumps: they must be the goldens' bytes.
  EXPECT_EQ(spec_dump("### 21.1 Codec 0"), read_bytes(kGoldenDir / "example5.uvc"));
  EXPECT_EQ(spec_dump("### 21.2 Codec 1"), read_bytes(kGoldenDir / "set_example5_1deg.uvc"));
}

// ---- rejected files -------------------------------------------------------------------------

TEST(containerReject, EachFileFailsWithItsManifestCode) {
  const std::vector<Rejected> rows = read_manifest();
  ASSERT_GE(rows.size(), 20u);
  size_t on_disk = 0;
  for (const auto& e : fs::directory_iterator(kRejectDir)) on_disk += e.path().extension() == ".uvc";
  EXPECT_EQ(on_disk, rows.size()) << "every file in " << kRejectDir << " needs a manifest line";
  size_t codec1 = 0;
  for (const Rejected& r : rows) {
    SCOPED_TRACE(r.file + " (" + r.why + ")");
    const std::vector<uint8_t> f = read_bytes(kRejectDir / r.file);
    // uvc_inspect and uvc_decode agree, and decoding leaves the output untouched (check_refused)
    const uvc_code c = check_refused(f, r.file);
    codec1 += f.size() >= 68 && f[13] == 1;
    EXPECT_EQ(c, r.code) << "got " << uvc_code_string(c) << ", expected " << uvc_code_string(r.code);
  }
  std::cout << "[ reject   ] " << rows.size() << " files (" << codec1 << " with codec 1 in the header)\n";
}

// SPEC.md section 16.7 (M16) and 18: a reader checks every block's streams before any output, and
// uvc_inspect reads them too: every codec-1 file of the manifest whose defect is in a block's
// streams is refused by uvc_inspect with the manifest's code.
TEST(containerReject, InspectReadsTheBlockStreams) {
  size_t streams = 0;
  for (const Rejected& r : read_manifest()) {
    const std::vector<uint8_t> f = read_bytes(kRejectDir / r.file);
    if (f.size() < 68 || f[13] != 1) continue;
    uvc_status st;
    uvc_info info;
    std::memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    EXPECT_EQ(uvc_inspect(f.data(), f.size(), &info, &st), r.code) << r.file;
    streams += std::string(st.message).find("does not decode") != std::string::npos;
  }
  EXPECT_GE(streams, 25u) << "files whose defect only decoding a block finds";
}

// ---- hardening on a file made here ----------------------------------------------------------

TEST(containerHardening, TheSmallFileIsValid) {
  std::vector<float> d;
  const std::vector<uint8_t> f = small_file(&d);
  uvc_info info;
  ASSERT_EQ(inspect(f, &info), UVC_OK);
  EXPECT_EQ(info.count, 64u);
  EXPECT_EQ(info.invalid_count, 2u);
  EXPECT_EQ(header_size(f), 68u);
  EXPECT_EQ(f[9], 0) << "a 1.0 writer writes minor version 0";
  EXPECT_EQ(f[17], 1) << "required flags: mapping";
  EXPECT_EQ(f[18], 0) << "optional flags: none";
  EXPECT_EQ(f[19], 0) << "reserved";
  EXPECT_EQ(get_le(f, 20, 4), 2u);
  EXPECT_EQ(chunks_of(f).size(), 2u);
  EXPECT_EQ(chunks_of(f)[0].tag, "WTAB");
  EXPECT_EQ(chunks_of(f)[1].tag, "DATA");
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(d[3 * 62 + size_t(k)], 0.0f);
    EXPECT_EQ(d[3 * 63 + size_t(k)], 0.0f);
  }
}

TEST(containerHardening, EveryPrefixFails) {
  const std::vector<uint8_t> f = small_file();
  for (size_t len = 0; len < f.size(); ++len) {
    const std::vector<uint8_t> p(f.begin(), f.begin() + long(len));
    const uvc_code c = check_refused(p, "prefix of " + std::to_string(len) + " bytes");
    // An empty file is not a uvc file; any other prefix is a truncated one (its first bytes
    // match the magic, or it is shorter than its header, or its header declares more bytes).
    EXPECT_EQ(c, len == 0 ? UVC_ERROR_NOT_UVC : UVC_ERROR_TRUNCATED) << "prefix of " << len << " bytes";
  }
  // The same with a grown header (minor version 1): a prefix ending inside the header is
  // truncated too, once the header size field (bytes 10..11) is in it.
  const std::vector<uint8_t> g = with_header(f, 200, 1);
  for (size_t len = 1; len < g.size(); ++len) {
    const std::vector<uint8_t> p(g.begin(), g.begin() + long(len));
    EXPECT_EQ(check_refused(p, "grown header, prefix of " + std::to_string(len)), UVC_ERROR_TRUNCATED) << len;
  }
}

TEST(containerHardening, TrailingBytesFail) {
  const std::vector<uint8_t> f = small_file();
  for (size_t extra = 1; extra <= 20; ++extra)
    for (uint8_t v : {uint8_t(0), uint8_t(0xFF)}) {
      std::vector<uint8_t> g = f;
      g.insert(g.end(), extra, v);
      EXPECT_EQ(check_refused(g, std::to_string(extra) + " trailing bytes"), UVC_ERROR_CORRUPT) << extra << " trailing bytes";
    }
}

TEST(containerHardening, EverySingleBitFlipFails) {
  // Every byte of a file is under a checksum: the header's bytes under the header checksum (and
  // the magic, major version and header size, read before it, under their own checks too); each
  // chunk's tag, size and body under its chunk checksum, but for DATA's payload, whose bytes are
  // under their block's checksum; and the checksums compare against themselves. So no flip is
  // accepted, in the small file, in a file with a grown header, an optional flag and ancillary
  // chunks, in a file with several payload blocks, and in a codec-1 file of seven blocks.
  std::vector<std::pair<std::string, std::vector<uint8_t>>> files = {
      {"small file", small_file()},
      {"oct8_w3_minor1_ancillary.uvc", read_bytes(kGoldenDir / "oct8_w3_minor1_ancillary.uvc")},
      {"sf32_w3_blocks1k.uvc", read_bytes(kGoldenDir / "sf32_w3_blocks1k.uvc")},
      {"set_blocks_mixed.uvc (codec 1)", read_bytes(kGoldenDir / "set_blocks_mixed.uvc")},
  };
  for (const auto& [name, f] : files) {
    std::map<uvc_code, int> seen;
    for (size_t byte = 0; byte < f.size(); ++byte)
      for (int bit = 0; bit < 8; ++bit) {
        std::vector<uint8_t> g = f;
        g[byte] ^= uint8_t(1u << bit);
        ++seen[check_refused(g, name + ": bit " + std::to_string(bit) + " of byte " + std::to_string(byte))];
      }
    EXPECT_EQ(seen.count(UVC_OK), 0u) << name;
    std::cout << "[ flips    ] " << name << ", " << 8 * f.size() << " single-bit flips:";
    for (const auto& [code, n] : seen) std::cout << " " << uvc_code_string(code) << " " << n;
    std::cout << "\n";
  }
}

struct FieldCase {
  const char* what;
  size_t offset;
  int width;  // bytes; 0: an f64
  uint64_t value;
  double fvalue;
  uvc_code expected;
};

TEST(containerHardening, HeaderFieldsOutOfRangeFailWithTheirCodes) {
  const std::vector<uint8_t> f = small_file();
  const uint64_t n = f.size();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const FieldCase cases[] = {
      {"major 0", 8, 1, 0, 0, UVC_ERROR_VERSION},
      {"major 2", 8, 1, 2, 0, UVC_ERROR_VERSION},
      {"major 255", 8, 1, 255, 0, UVC_ERROR_VERSION},
      {"header size 0", 10, 2, 0, 0, UVC_ERROR_CORRUPT},
      {"header size 67", 10, 2, 67, 0, UVC_ERROR_CORRUPT},
      {"header size 69 (minor 0)", 10, 2, 69, 0, UVC_ERROR_CORRUPT},
      {"header size 72 (minor 0)", 10, 2, 72, 0, UVC_ERROR_CORRUPT},
      {"header size 4096 (minor 0)", 10, 2, 4096, 0, UVC_ERROR_CORRUPT},
      {"header size 65535", 10, 2, 65535, 0, UVC_ERROR_CORRUPT},
      {"layout 1", 12, 1, 1, 0, UVC_ERROR_UNSUPPORTED},
      {"layout 255", 12, 1, 255, 0, UVC_ERROR_UNSUPPORTED},
      {"codec 128", 13, 1, 128, 0, UVC_ERROR_UNSUPPORTED},
      {"codec 255", 13, 1, 255, 0, UVC_ERROR_UNSUPPORTED},
      {"quantizer 2", 14, 1, 2, 0, UVC_ERROR_UNSUPPORTED},
      {"quantizer 255", 14, 1, 255, 0, UVC_ERROR_UNSUPPORTED},
      {"bits 0", 15, 1, 0, 0, UVC_ERROR_CORRUPT},
      {"bits 7", 15, 1, 7, 0, UVC_ERROR_CORRUPT},
      {"bits 33", 15, 1, 33, 0, UVC_ERROR_CORRUPT},
      {"bits 255", 15, 1, 255, 0, UVC_ERROR_CORRUPT},
      {"bits 11 (in range, payload size then wrong)", 15, 1, 11, 0, UVC_ERROR_CORRUPT},
      {"window bits 21", 16, 1, 21, 0, UVC_ERROR_CORRUPT},
      {"window bits 255", 16, 1, 255, 0, UVC_ERROR_CORRUPT},
      {"window bits 4 (in range, table size then wrong)", 16, 1, 4, 0, UVC_ERROR_CORRUPT},
      {"required flags 0x02", 17, 1, 0x02, 0, UVC_ERROR_UNSUPPORTED},
      {"required flags 0x03", 17, 1, 0x03, 0, UVC_ERROR_UNSUPPORTED},
      {"required flags 0x80", 17, 1, 0x80, 0, UVC_ERROR_UNSUPPORTED},
      {"required flags 0xFF", 17, 1, 0xFF, 0, UVC_ERROR_UNSUPPORTED},
      {"reserved byte 19 = 1", 19, 1, 1, 0, UVC_ERROR_CORRUPT},
      {"reserved byte 19 = 0x40", 19, 1, 0x40, 0, UVC_ERROR_CORRUPT},
      {"reserved byte 19 = 0xFF", 19, 1, 0xFF, 0, UVC_ERROR_CORRUPT},
      {"chunk count 0", 20, 4, 0, 0, UVC_ERROR_CORRUPT},
      {"chunk count 1", 20, 4, 1, 0, UVC_ERROR_CORRUPT},
      {"chunk count 3 (no room for a third frame)", 20, 4, 3, 0, UVC_ERROR_CORRUPT},
      {"chunk count 2^32-1", 20, 4, 0xFFFFFFFFull, 0, UVC_ERROR_CORRUPT},
      {"file size 0", 24, 8, 0, 0, UVC_ERROR_CORRUPT},
      {"file size - 1", 24, 8, n - 1, 0, UVC_ERROR_CORRUPT},
      {"file size + 1", 24, 8, n + 1, 0, UVC_ERROR_TRUNCATED},
      {"file size 2^64-1", 24, 8, ~uint64_t(0), 0, UVC_ERROR_TRUNCATED},
      {"count 0 (< invalid count)", 32, 8, 0, 0, UVC_ERROR_CORRUPT},
      {"count 63", 32, 8, 63, 0, UVC_ERROR_CORRUPT},
      {"count 65", 32, 8, 65, 0, UVC_ERROR_CORRUPT},
      {"count 2^64-1", 32, 8, ~uint64_t(0), 0, UVC_ERROR_CORRUPT},
      {"invalid count 0", 40, 8, 0, 0, UVC_ERROR_CORRUPT},
      {"invalid count 3", 40, 8, 3, 0, UVC_ERROR_CORRUPT},
      {"invalid count 65 (> count)", 40, 8, 65, 0, UVC_ERROR_CORRUPT},
      {"margin -1", 48, 0, 0, -1.0, UVC_ERROR_CORRUPT},
      {"margin -1e-300", 48, 0, 0, -1e-300, UVC_ERROR_CORRUPT},
      {"margin 1.000001e6", 48, 0, 0, 1.000001e6, UVC_ERROR_CORRUPT},
      {"margin NaN", 48, 0, 0, nan, UVC_ERROR_CORRUPT},
      {"margin +inf", 48, 0, 0, inf, UVC_ERROR_CORRUPT},
      {"max error -0.001", 56, 0, 0, -0.001, UVC_ERROR_CORRUPT},
      {"max error 180.000001", 56, 0, 0, 180.000001, UVC_ERROR_CORRUPT},
      {"max error NaN", 56, 0, 0, nan, UVC_ERROR_CORRUPT},
      {"max error -inf", 56, 0, 0, -inf, UVC_ERROR_CORRUPT},
      // Values in range are accepted (the header checksum is recomputed in every case).
      {"minor 1", 9, 1, 1, 0, UVC_OK},
      {"minor 255", 9, 1, 255, 0, UVC_OK},
      {"required flags 0 (no mapping: other vectors, still a valid file)", 17, 1, 0, 0, UVC_OK},
      {"optional flags 0x01", 18, 1, 0x01, 0, UVC_OK},
      {"optional flags 0x80", 18, 1, 0x80, 0, UVC_OK},
      {"optional flags 0xFF", 18, 1, 0xFF, 0, UVC_OK},
      {"margin 0", 48, 0, 0, 0.0, UVC_OK},
      {"margin 1e6", 48, 0, 0, 1e6, UVC_OK},
      {"max error 0", 56, 0, 0, 0.0, UVC_OK},
      {"max error 180", 56, 0, 0, 180.0, UVC_OK},
  };
  for (const FieldCase& c : cases) {
    std::vector<uint8_t> g = f;
    if (c.width) put_le(g, c.offset, c.width, c.value);
    else put_f64(g, c.offset, c.fvalue);
    put_le(g, 64, 4, check32(g.data(), 64));  // where a 68-byte header has it
    if (c.expected == UVC_OK) {
      std::vector<float> out;
      EXPECT_EQ(inspect(g), UVC_OK) << c.what;
      EXPECT_EQ(decode_into(g, out, 64), UVC_OK) << c.what;
    } else {
      EXPECT_EQ(check_refused(g, c.what), c.expected) << c.what;
    }
  }
  // The header checksum itself.
  std::vector<uint8_t> g = f;
  g[66] ^= 0x20;
  EXPECT_EQ(check_refused(g, "header checksum"), UVC_ERROR_CORRUPT);
}

TEST(containerHardening, HeaderChecksComeInTheSpecifiedOrder) {
  // SPEC.md section 18: ... header size, size >= header, header checksum, reserved byte 19,
  // required flags, file size, ... Each pair below breaks two checks; the earlier one reports.
  const std::vector<uint8_t> f = small_file();
  const auto edit = [&](std::initializer_list<std::pair<size_t, uint8_t>> bytes, bool fix = true) {
    std::vector<uint8_t> g = f;
    for (const auto& [off, v] : bytes) g[off] = v;
    if (fix) put_le(g, 64, 4, check32(g.data(), 64));
    return g;
  };
  EXPECT_EQ(check_refused(edit({{8, 2}, {10, 69}}), "major 2, header size 69"), UVC_ERROR_VERSION);
  EXPECT_EQ(check_refused(edit({{10, 69}}, false), "header size 69, checksum stale"), UVC_ERROR_CORRUPT);
  EXPECT_EQ(check_refused(edit({{19, 1}, {17, 2}}), "byte 19 set and an unknown required flag"), UVC_ERROR_CORRUPT);
  EXPECT_EQ(check_refused(edit({{17, 3}, {24, uint8_t(f.size() + 1)}}), "unknown required flag and wrong file size"), UVC_ERROR_UNSUPPORTED);
  EXPECT_EQ(check_refused(edit({{17, 3}}, false), "unknown required flag, checksum stale"), UVC_ERROR_CORRUPT);
  EXPECT_EQ(check_refused(edit({{17, 3}, {15, 7}}), "unknown required flag and 7 bits"), UVC_ERROR_UNSUPPORTED);
  std::vector<uint8_t> g = edit({{17, 3}});
  g[g.size() - 1] ^= 1;  // and DATA's chunk checksum damaged: the flags are read first
  EXPECT_EQ(check_refused(g, "unknown required flag and a damaged chunk"), UVC_ERROR_UNSUPPORTED);
}

TEST(containerHardening, GrownHeadersOfLaterMinorVersions) {
  // From minor version 1 on, the header may be 68..4096 bytes: a 1.0 reader skips the fields
  // after byte 63 (under the header checksum, its last 4 bytes) and finds the chunks after it.
  std::vector<float> want;
  const std::vector<uint8_t> f = small_file(&want);
  for (uint8_t minor : {uint8_t(1), uint8_t(2), uint8_t(255)})
    for (size_t size : {size_t(68), size_t(69), size_t(72), size_t(100), size_t(1000), size_t(4096)}) {
      const std::vector<uint8_t> g = with_header(f, size, minor);
      const std::string what = "minor " + std::to_string(minor) + ", header of " + std::to_string(size) + " bytes";
      uvc_info info;
      ASSERT_EQ(inspect(g, &info), UVC_OK) << what;
      EXPECT_EQ(info.format_minor, minor) << what;
      EXPECT_EQ(info.file_size, g.size()) << what;
      std::vector<float> got;
      ASSERT_EQ(decode_into(g, got, 64), UVC_OK) << what;
      EXPECT_EQ(got, want) << what;
    }
  // Out of range, or grown at minor version 0.
  for (size_t size : {size_t(69), size_t(72), size_t(4096)})
    EXPECT_EQ(check_refused(with_header(f, size, 0), "minor 0, header of " + std::to_string(size)), UVC_ERROR_CORRUPT) << size;
  for (uint64_t field : {uint64_t(0), uint64_t(67), uint64_t(4097), uint64_t(65535)}) {
    std::vector<uint8_t> g = with_header(f, 100, 1);
    put_le(g, 10, 2, field);
    EXPECT_EQ(check_refused(g, "minor 1, header size field " + std::to_string(field)), UVC_ERROR_CORRUPT) << field;
  }
  // The checksum is the header's last 4 bytes, over everything before them.
  std::vector<uint8_t> g = with_header(f, 100, 1);
  put_le(g, 64, 4, check32(g.data(), 64));  // as in a 68-byte header
  put_le(g, 96, 4, 0);
  EXPECT_EQ(check_refused(g, "grown header with its checksum at 64"), UVC_ERROR_CORRUPT);
  g = with_header(f, 100, 1);
  for (size_t byte = 64; byte < 100; ++byte) {
    std::vector<uint8_t> h = g;
    h[byte] ^= 0x10;
    EXPECT_EQ(check_refused(h, "grown header, byte " + std::to_string(byte) + " flipped"), UVC_ERROR_CORRUPT) << byte;
  }
  // A header size that runs past the end of the file.
  g = with_header(f, 100, 1);
  put_le(g, 10, 2, g.size() + 1);
  EXPECT_EQ(check_refused(g, "header longer than the file"), UVC_ERROR_TRUNCATED);
  // The chunk count is bounded by what follows the (grown) header.
  g = with_header(f, 1000, 1);
  put_le(g, 20, 4, (g.size() - 1000) / 16 + 1);
  fix_header_sum(g);
  EXPECT_EQ(check_refused(g, "chunk count beyond what follows the header"), UVC_ERROR_CORRUPT);
}

TEST(containerHardening, ChunkFieldsOutOfRangeFailWithTheirCodes) {
  const std::vector<uint8_t> f = small_file();
  struct Case {
    const char* what;
    const char* tag;
    size_t body_offset;
    uint8_t value;
    uvc_code expected;
  };
  const Case cases[] = {
      {"WTAB entry format 1", "WTAB", 0, 1, UVC_ERROR_UNSUPPORTED},
      {"WTAB entry format 255", "WTAB", 0, 255, UVC_ERROR_UNSUPPORTED},
      {"WTAB count width 65", "WTAB", 1, 65, UVC_ERROR_CORRUPT},
      {"WTAB count width 0 (table size then wrong)", "WTAB", 1, 0, UVC_ERROR_CORRUPT},
      {"WTAB reserved byte 2", "WTAB", 2, 1, UVC_ERROR_CORRUPT},
      {"WTAB reserved byte 3", "WTAB", 3, 0x80, UVC_ERROR_CORRUPT},
      {"WTAB first count, bit 0 flipped", "WTAB", 4, 0, UVC_ERROR_CORRUPT},  // offset 4: a bit is flipped
      {"DATA block size 2^0", "DATA", 0, 0, UVC_ERROR_CORRUPT},
      {"DATA block size 2^9", "DATA", 0, 9, UVC_ERROR_CORRUPT},
      {"DATA block size 2^31", "DATA", 0, 31, UVC_ERROR_CORRUPT},
      {"DATA block size 2^255", "DATA", 0, 255, UVC_ERROR_CORRUPT},
      {"DATA reserved byte 1", "DATA", 1, 1, UVC_ERROR_CORRUPT},
      {"DATA reserved byte 2", "DATA", 2, 1, UVC_ERROR_CORRUPT},
      {"DATA reserved byte 3", "DATA", 3, 1, UVC_ERROR_CORRUPT},
      {"DATA block checksum, bit 0 flipped (chunk checksum recomputed)", "DATA", 4, 0, UVC_ERROR_CORRUPT},
      // One payload block either way, so these block sizes are valid.
      {"DATA block size 2^10", "DATA", 0, 10, UVC_OK},
      {"DATA block size 2^30", "DATA", 0, 30, UVC_OK},
  };
  for (const Case& c : cases) {
    std::vector<uint8_t> g = f;
    const ChunkAt ch = find_chunk(g, c.tag);
    uint8_t& b = g[ch.body() + c.body_offset];
    b = c.body_offset == 4 ? uint8_t(b ^ 1) : c.value;
    if (c.tag == std::string("DATA") && (g[ch.body()] < 10 || g[ch.body()] > 30)) {
      put_le(g, ch.sum(), 4, check32(&g[ch.offset], 12 + 8));  // as for a valid L: one block
    } else {
      fix_chunk_sum(g, ch);
    }
    if (c.expected == UVC_OK) {
      std::vector<float> out;
      EXPECT_EQ(decode_into(g, out, 64), UVC_OK) << c.what;
    } else {
      EXPECT_EQ(check_refused(g, c.what), c.expected) << c.what;
    }
  }
}

TEST(containerHardening, ChunkFramesBeyondTheFileAreCorrupt) {
  // The file size is verified first, so a chunk that does not fit is damage, not truncation.
  const std::vector<uint8_t> f = small_file();
  const ChunkAt w = find_chunk(f, "WTAB"), d = find_chunk(f, "DATA");
  for (uint64_t size : {uint64_t(f.size() - w.offset - 16 + 1), uint64_t(f.size()), uint64_t(1) << 40, ~uint64_t(0), ~uint64_t(0) - 15}) {
    std::vector<uint8_t> g = f;
    put_le(g, w.offset + 4, 8, size);
    EXPECT_EQ(check_refused(g, "WTAB size " + std::to_string(size)), UVC_ERROR_CORRUPT) << size;
  }
  for (uint64_t size : {uint64_t(d.size + 1), uint64_t(f.size()), ~uint64_t(0)}) {
    std::vector<uint8_t> g = f;
    put_le(g, d.offset + 4, 8, size);
    EXPECT_EQ(check_refused(g, "DATA size " + std::to_string(size)), UVC_ERROR_CORRUPT) << size;
  }
  // 1..15 bytes after the last chunk, declared by the file size, with a third chunk announced:
  // no room for its frame.
  for (size_t extra = 1; extra < 16; ++extra) {
    std::vector<uint8_t> g = f;
    g.insert(g.end(), extra, 'a');
    fix_counts(g, 3);
    EXPECT_EQ(check_refused(g, std::to_string(extra) + " bytes for a third chunk"), UVC_ERROR_CORRUPT) << extra;
  }
}

TEST(containerHardening, TagsAndRepeatedChunks) {
  // The first tag byte decides: 'A'..'Z' critical (refused when unknown), 'a'..'z' ancillary
  // (skipped; may repeat), anything else corrupt. A critical chunk may appear once.
  const std::vector<uint8_t> f = small_file();
  std::vector<float> want;
  ASSERT_EQ(decode_into(f, want, 64), UVC_OK);
  const std::vector<uint8_t> hi = {'h', 'i'};
  for (size_t at = 0; at <= 2; ++at) {
    for (const char* tag : {"ZZZZ", "Wtab", "DATa", "Aaaa", "A\0\0\0", "Z\xff\xff\xff"})
      EXPECT_EQ(check_refused(with_chunk(f, make_chunk(tag, hi), at), tag), UVC_ERROR_UNSUPPORTED) << tag << " at " << at;
    for (const char* tag : {"zzzz", "wTAB", "dATA", "note", "a\x01\x02\x03", "z\xff\0 "}) {
      std::vector<float> got;
      EXPECT_EQ(decode_into(with_chunk(f, make_chunk(tag, hi), at), got, 64), UVC_OK) << tag << " at " << at;
      EXPECT_EQ(got, want) << tag;
    }
    for (const char* tag : {"1234", "\x7f\x01\x02\x03", "@ABC", "[abc", "`abc", "{abc", "\x80" "abc", "\xc1" "BCD", " abc", "\0\0\0\0"})
      EXPECT_EQ(check_refused(with_chunk(f, make_chunk(tag, hi), at), tag), UVC_ERROR_CORRUPT) << int(uint8_t(tag[0])) << " at " << at;
  }
  // Ancillary chunks may repeat, with the same or other bodies, anywhere.
  std::vector<uint8_t> g = f;
  for (size_t at : {size_t(0), size_t(2), size_t(4), size_t(1)}) g = with_chunk(g, make_chunk("note", at % 2 ? hi : std::vector<uint8_t>{}), at);
  std::vector<float> got;
  ASSERT_EQ(decode_into(g, got, 64), UVC_OK);
  EXPECT_EQ(got, want);
  EXPECT_EQ(chunks_of(g).size(), 6u);
  // Critical chunks may not.
  const ChunkAt w = find_chunk(f, "WTAB"), d = find_chunk(f, "DATA");
  const std::vector<uint8_t> wtab(f.begin() + long(w.offset), f.begin() + long(w.sum() + 4));
  const std::vector<uint8_t> data(f.begin() + long(d.offset), f.begin() + long(d.sum() + 4));
  for (size_t at = 0; at <= 2; ++at) {
    EXPECT_EQ(check_refused(with_chunk(f, wtab, at), "a second WTAB"), UVC_ERROR_CORRUPT) << at;
    EXPECT_EQ(check_refused(with_chunk(f, data, at), "a second DATA"), UVC_ERROR_CORRUPT) << at;
  }
  // The chunk checksum covers the tag: a renamed chunk is damage, whatever the new name means.
  for (int bit = 0; bit < 8; ++bit)
    for (size_t byte = 0; byte < 4; ++byte) {
      std::vector<uint8_t> h = with_chunk(f, make_chunk("note", hi), 1);
      h[w.offset + 16 + w.size + byte] ^= uint8_t(1u << bit);
      EXPECT_EQ(check_refused(h, "note's tag byte " + std::to_string(byte) + " bit " + std::to_string(bit)), UVC_ERROR_CORRUPT);
    }
}

TEST(containerHardening, PaddingBitsMustBeZero) {
  // WTAB: with 0..2 window bits the counts leave padding bits (at 3 and more, 2^N * cw is a
  // multiple of 8). DATA: 62 codes of 10 bits leave 4. Each padding bit set, checksums recomputed.
  size_t tried = 0;
  for (int wb = 0; wb <= 2; ++wb) {
    const std::vector<uint8_t> f = encode(spiral(100), params(UVC_QUANTIZER_SF, 12, wb));
    const ChunkAt w = find_chunk(f, "WTAB");
    const size_t used = (size_t(1) << wb) * f[w.body() + 1];
    for (size_t bit = used; bit < 8 * (w.size - 4); ++bit) {
      std::vector<uint8_t> g = f;
      g[w.body() + 4 + bit / 8] |= uint8_t(1u << (bit % 8));
      fix_chunk_sum(g, w);
      uvc_status st;
      std::vector<float> out;
      EXPECT_EQ(check_refused(g, "WTAB padding bit " + std::to_string(bit)), UVC_ERROR_CORRUPT) << wb << " " << bit;
      decode_into(g, out, 100, &st);
      EXPECT_NE(std::strstr(st.message, "padding"), nullptr) << st.message;
      ++tried;
    }
  }
  EXPECT_GE(tried, 3u);
  const std::vector<uint8_t> f = small_file();
  const ChunkAt d = find_chunk(f, "DATA");
  const Blocks b = blocks_of(f, d);
  for (size_t bit = 620; bit < 8 * b.payload; ++bit) {
    std::vector<uint8_t> g = f;
    g[b.data(d) + bit / 8] |= uint8_t(1u << (bit % 8));
    fix_block_sums(g, d);
    fix_chunk_sum(g, d);
    uvc_status st;
    std::vector<float> out;
    EXPECT_EQ(check_refused(g, "DATA padding bit " + std::to_string(bit)), UVC_ERROR_CORRUPT) << bit;
    decode_into(g, out, 64, &st);
    EXPECT_NE(std::strstr(st.message, "padding"), nullptr) << st.message;
  }
}

TEST(containerHardening, BlockLayoutsAndDamagedBlocks) {
  // The block count follows from DATA's size and block size. Payloads of exactly 1, 2 or 3 blocks
  // of 1 KiB and one byte beyond (oct 16 bits: 2 bytes per code), reblocked: all decode the same.
  for (int n : {512, 513, 1024, 1536, 1537}) {
    const std::vector<uint8_t> f = encode(spiral(n), params(UVC_QUANTIZER_OCT, 16, 4));
    std::vector<float> want, got;
    ASSERT_EQ(decode_into(f, want, size_t(n)), UVC_OK);
    for (int L : {10, 11, 12, 30}) {
      const std::vector<uint8_t> g = reblocked(f, L);
      const ChunkAt d = find_chunk(g, "DATA");
      const Blocks b = blocks_of(g, d);
      EXPECT_EQ(b.payload, size_t(2 * n));
      EXPECT_EQ(b.count, (size_t(2 * n) + (size_t(1) << L) - 1) >> L);
      uvc_status st;
      ASSERT_EQ(decode_into(g, got, size_t(n), &st), UVC_OK) << n << " codes, L = " << L << ": " << st.message;
      EXPECT_EQ(got, want);
      // A damaged block is named by its check; so is a damaged block checksum.
      for (size_t k = 0; k < b.count; ++k) {
        const std::string name = "payload block " + std::to_string(k);
        std::vector<uint8_t> h = g;
        h[b.data(d) + std::min(k * b.block + 7, b.payload - 1)] ^= 0x01;
        EXPECT_EQ(check_refused(h, name), UVC_ERROR_CORRUPT);
        decode_into(h, got, size_t(n), &st);
        EXPECT_NE(std::strstr(st.message, name.c_str()), nullptr) << st.message;
        h = g;
        h[b.table(d) + 4 * k] ^= 0x01;
        fix_chunk_sum(h, d);
        EXPECT_EQ(check_refused(h, name + " checksum"), UVC_ERROR_CORRUPT);
        decode_into(h, got, size_t(n), &st);
        EXPECT_NE(std::strstr(st.message, name.c_str()), nullptr) << st.message;
      }
    }
  }
  // Every other DATA size fails: either no block table fits it (SPEC.md section 11), or the
  // payload it leaves is not the codes' size. Sizes around a file with 1 KiB blocks, checksums
  // of the preamble and table recomputed.
  const std::vector<uint8_t> f = reblocked(encode(spiral(1537), params(UVC_QUANTIZER_OCT, 16, 4)), 10);
  const ChunkAt d = find_chunk(f, "DATA");
  std::map<std::string, int> why;
  for (size_t size = 4; size < d.size + 1100; ++size) {
    if (size == d.size) continue;
    std::vector<uint8_t> g(f.begin(), f.begin() + long(d.body()));
    std::vector<uint8_t> body(f.begin() + long(d.body()), f.begin() + long(d.sum()));
    body.resize(size, 0);
    g.insert(g.end(), body.begin(), body.end());
    g.insert(g.end(), 4, 0);
    put_le(g, d.offset + 4, 8, size | kBlockedFlag);
    const ChunkAt nd{"DATA", d.offset, size, true};
    if (blocks_of(g, nd).count * 4 + 4 <= size) fix_chunk_sum(g, nd);
    fix_counts(g, 2);
    uvc_status st;
    std::vector<float> out;
    ASSERT_EQ(check_refused(g, "DATA of " + std::to_string(size) + " bytes"), UVC_ERROR_CORRUPT) << size;
    decode_into(g, out, 2000, &st);
    why[std::strstr(st.message, "block table") ? "no block table" : std::strstr(st.message, "payload of") ? "payload size" : st.message]++;
  }
  for (const auto& [w, k] : why) EXPECT_TRUE(w == "no block table" || w == "payload size") << w << " (" << k << " sizes)";
  EXPECT_GT(why["no block table"], 0);
}

TEST(containerHardening, DecodeArgumentsAndBufferSize) {
  std::vector<float> d;
  const std::vector<uint8_t> f = small_file(&d);
  std::vector<float> out;
  EXPECT_EQ(decode_into(f, out, 63), UVC_ERROR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(untouched(out));
  out.assign(64 * 3, kSentinel);
  uvc_status st;
  EXPECT_EQ(uvc_decode(f.data(), f.size(), out.data(), 8, 64, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_decode(f.data(), f.size(), nullptr, 12, 64, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_decode(nullptr, f.size(), out.data(), 12, 64, &st), UVC_ERROR_ARGUMENT);
  EXPECT_TRUE(untouched(out));
  // A wider stride writes the triplets only.
  std::vector<float> wide(64 * 5, kSentinel);
  ASSERT_EQ(uvc_decode(f.data(), f.size(), wide.data(), 20, 64, &st), UVC_OK) << st.message;
  for (size_t i = 0; i < 64; ++i) {
    EXPECT_EQ(std::memcmp(&wide[5 * i], &d[3 * i], 12), 0) << i;
    EXPECT_EQ(wide[5 * i + 3], kSentinel) << i;
    EXPECT_EQ(wide[5 * i + 4], kSentinel) << i;
  }
}

// ---- the blocked flag (bit 63 of a chunk's size field) --------------------------------------------

// f with the chunk at `index` replaced by `chunk` (counts, file size, header checksum updated).
std::vector<uint8_t> with_chunk_replaced(const std::vector<uint8_t>& f, size_t index, const std::vector<uint8_t>& chunk) {
  const std::vector<ChunkAt> ch = chunks_of(f);
  std::vector<uint8_t> g(f.begin(), f.begin() + long(ch[index].offset));
  g.insert(g.end(), chunk.begin(), chunk.end());
  g.insert(g.end(), f.begin() + long(ch[index].sum() + 4), f.end());
  fix_counts(g, uint32_t(ch.size()));
  return g;
}

std::string message_of(const std::vector<uint8_t>& f) {
  uvc_status st;
  std::memset(&st, 0, sizeof st);
  std::vector<float> out;
  decode_into(f, out, 1 << 16, &st);
  return st.message;
}

TEST(containerBlocked, DataMustBeBlockedAndWtabMustNot) {
  const std::vector<uint8_t> f = small_file();
  const ChunkAt w = find_chunk(f, "WTAB"), d = find_chunk(f, "DATA");
  EXPECT_TRUE(d.blocked);
  EXPECT_FALSE(w.blocked);
  // DATA without the flag, its checksum over its whole body: a well-framed chunk, refused.
  std::vector<uint8_t> g = f;
  put_le(g, d.offset + 4, 8, d.size);
  fix_chunk_sum(g, ChunkAt{"DATA", d.offset, d.size, false});
  EXPECT_EQ(check_refused(g, "DATA not blocked"), UVC_ERROR_CORRUPT);
  EXPECT_NE(message_of(g).find("must be blocked"), std::string::npos) << message_of(g);
  // WTAB as a blocked chunk (its body as the payload of one 1 KiB block).
  const std::vector<uint8_t> body(f.begin() + long(w.body()), f.begin() + long(w.sum()));
  g = with_chunk_replaced(f, 0, make_blocked_chunk("WTAB", body, 10));
  EXPECT_EQ(check_refused(g, "WTAB blocked"), UVC_ERROR_CORRUPT);
  EXPECT_NE(message_of(g).find("must not be blocked"), std::string::npos) << message_of(g);
  // The flag is under the chunk checksum: flipping it alone is caught.
  g = f;
  g[d.offset + 11] ^= 0x80;
  EXPECT_EQ(check_refused(g, "DATA's flag cleared"), UVC_ERROR_CORRUPT);
  std::vector<uint8_t> h = with_chunk(f, make_blocked_chunk("blob", std::vector<uint8_t>(100, 7), 10), 1);
  const ChunkAt b = find_chunk(h, "blob");
  ASSERT_TRUE(b.blocked);
  std::vector<float> want, got;
  ASSERT_EQ(decode_into(f, want, 64), UVC_OK);
  ASSERT_EQ(decode_into(h, got, 64), UVC_OK);
  EXPECT_EQ(got, want);
  h[b.offset + 11] ^= 0x80;  // now an unblocked chunk whose checksum covered only its table
  EXPECT_EQ(check_refused(h, "blob's flag cleared"), UVC_ERROR_CORRUPT);
}

TEST(containerBlocked, UnknownBlockedChunksAreCheckedBeforeTheyAreSkipped) {
  // Any reader can lay out a blocked chunk from its frame: an unknown ancillary one is skipped
  // after its preamble, block table and chunk checksum are checked; an unknown critical one is
  // refused as unsupported, not as damaged.
  const std::vector<uint8_t> f = small_file();
  std::vector<float> want;
  ASSERT_EQ(decode_into(f, want, 64), UVC_OK);
  std::vector<uint8_t> payload(3000);
  for (size_t i = 0; i < payload.size(); ++i) payload[i] = uint8_t(i * 13 + 5);
  for (int L : {10, 11, 12, 30})
    for (size_t len : {size_t(0), size_t(1), size_t(1024), size_t(1025), size_t(3000)})
      for (size_t at = 0; at <= 2; ++at) {
        const std::string what = "blocked 'blob', L = " + std::to_string(L) + ", " + std::to_string(len) + " bytes at " + std::to_string(at);
        const std::vector<uint8_t> p(payload.begin(), payload.begin() + long(len));
        std::vector<float> got;
        EXPECT_EQ(decode_into(with_chunk(f, make_blocked_chunk("blob", p, L), at), got, 64), UVC_OK) << what;
        EXPECT_EQ(got, want) << what;
        EXPECT_EQ(check_refused(with_chunk(f, make_blocked_chunk("BLOB", p, L), at), what), UVC_ERROR_UNSUPPORTED) << what;
        std::vector<uint8_t> g = with_chunk(f, make_blocked_chunk("blob", p, L), at);
        const ChunkAt b = find_chunk(g, "blob");
        g[b.body()] = 9;  // block size 2^9
        fix_chunk_sum(g, b);
        EXPECT_EQ(check_refused(g, what + ", L = 9"), UVC_ERROR_CORRUPT) << what;
        if (len > 0) {
          g = with_chunk(f, make_blocked_chunk("blob", p, L), at);
          g[b.body() + 4] ^= 0x01;  // a block checksum: under the chunk checksum
          EXPECT_EQ(check_refused(g, what + ", block table damaged"), UVC_ERROR_CORRUPT) << what;
        }
      }
  // A flagged chunk whose size fits no block table.
  std::vector<uint8_t> c = make_chunk("blob", {10, 0, 0, 0, 1, 2, 3});
  put_le(c, 4, 8, 7 | kBlockedFlag);
  put_le(c, c.size() - 4, 4, check32(c.data(), 12 + 7));
  EXPECT_EQ(check_refused(with_chunk(f, c, 1), "blocked 'blob' of 7 bytes"), UVC_ERROR_CORRUPT);
}

// SPEC.md section 18 (C41): the payload blocks of a blocked chunk a reader skips are verified too,
// so that every byte of a file is checked; the message names the chunk. It is the last check: a
// defect the codec finds is reported first.
TEST(containerBlocked, SkippedBlockedChunksHaveTheirPayloadBlocksVerified) {
  const std::vector<uint8_t> f = read_bytes(kGoldenDir / "oct8_w3_blocked_ancillary.uvc");
  const ChunkAt b = find_chunk(f, "blob");
  const Blocks bl = blocks_of(f, b);
  ASSERT_EQ(bl.count, 2u);
  for (size_t k = 0; k < bl.count; ++k) {
    std::vector<uint8_t> g = f;
    g[bl.data(b) + k * bl.block + 3] ^= 0x20;
    EXPECT_EQ(check_refused(g, "blob payload block " + std::to_string(k)), UVC_ERROR_CORRUPT) << k;
    uvc_status st;
    std::vector<float> out(300 * 3);
    ASSERT_EQ(uvc_decode(g.data(), g.size(), out.data(), 12, 300, &st), UVC_ERROR_CORRUPT);
    EXPECT_NE(std::string(st.message).find("'blob'"), std::string::npos) << st.message;
    EXPECT_NE(std::string(st.message).find("block " + std::to_string(k)), std::string::npos) << st.message;
    // with an unknown window table format as well: the codec's UNSUPPORTED comes first
    std::vector<uint8_t> h = g;
    const ChunkAt w = find_chunk(h, "WTAB");
    h[w.body()] = 255;
    fix_chunk_sum(h, w);
    EXPECT_EQ(check_refused(h, "blob payload block and WTAB format 255"), UVC_ERROR_UNSUPPORTED) << k;
  }
  // the same in a codec-1 file, the blocked chunk after DATA
  const std::vector<uint8_t> s = read_bytes(kGoldenDir / "set_example5_1deg.uvc");
  std::vector<uint8_t> payload(3000);
  for (size_t i = 0; i < payload.size(); ++i) payload[i] = uint8_t(i * 7 + 1);
  const std::vector<uint8_t> sb = with_chunk(s, make_blocked_chunk("blob", payload, 10), 1);
  std::vector<float> a, c;
  ASSERT_EQ(decode_into(s, a, 5), UVC_OK);
  ASSERT_EQ(decode_into(sb, c, 5), UVC_OK);
  EXPECT_EQ(a, c);
  const ChunkAt sbb = find_chunk(sb, "blob");
  const Blocks sbl = blocks_of(sb, sbb);
  ASSERT_EQ(sbl.count, 3u);
  for (size_t k = 0; k < sbl.count; ++k) {
    std::vector<uint8_t> g = sb;
    g[sbl.data(sbb) + k * sbl.block + 5] ^= 0x01;
    EXPECT_EQ(check_refused(g, "codec 1, blob payload block " + std::to_string(k)), UVC_ERROR_CORRUPT) << k;
  }
}

// ---- codec 1 ----------------------------------------------------------------------------------

// A minimal LSB-first bit writer, to write codec-1 block streams (SPEC.md section 16.6).
struct BitSink {
  std::vector<uint8_t> bytes;
  size_t n = 0;
  void put(uint64_t v, int k) {
    for (int i = 0; i < k; ++i, ++n) {
      if (n % 8 == 0) bytes.push_back(0);
      if ((v >> i) & 1) bytes.back() |= uint8_t(1u << (n % 8));
    }
  }
};

void put_varint(std::vector<uint8_t>& out, uint64_t v) {
  for (; v >= 0x80; v >>= 7) out.push_back(uint8_t(v) | 0x80);
  out.push_back(uint8_t(v));
}
uint64_t read_varint(const std::vector<uint8_t>& f, size_t& at) {
  uint64_t v = 0;
  for (int shift = 0;; shift += 7) {
    const uint8_t b = f[at++];
    v |= uint64_t(b & 0x7f) << shift;
    if (!(b & 0x80)) return v;
  }
}

// The DATA payload of a codec-1 file, parsed (no check: the files are valid): a varint ring
// count, the f64 width, a varint block count, the directory, the blocks (SPEC.md section 16.4).
struct SetFile {
  uint64_t rings = 0;
  std::vector<uint8_t> width;  // its 8 bytes
  struct Entry {
    uint64_t rings, vectors;
    std::vector<uint8_t> bytes;
  };
  std::vector<Entry> blocks;
  explicit SetFile(const std::vector<uint8_t>& f) {
    const ChunkAt d = find_chunk(f, "DATA");
    const Blocks b = blocks_of(f, d);
    const std::vector<uint8_t> p(f.begin() + long(b.data(d)), f.begin() + long(b.data(d) + b.payload));
    size_t at = 0;
    rings = read_varint(p, at);
    width.assign(p.begin() + long(at), p.begin() + long(at + 8));
    at += 8;
    blocks.resize(size_t(read_varint(p, at)));
    for (Entry& e : blocks) {
      e.rings = read_varint(p, at);
      e.vectors = read_varint(p, at);
      e.bytes.resize(size_t(read_varint(p, at)));
    }
    for (Entry& e : blocks) {
      std::copy(p.begin() + long(at), p.begin() + long(at + e.bytes.size()), e.bytes.begin());
      at += e.bytes.size();
    }
  }
  // f with this payload in its DATA chunk (64 KiB blocks), every checksum recomputed.
  std::vector<uint8_t> into(const std::vector<uint8_t>& f) const {
    std::vector<uint8_t> p;
    put_varint(p, rings);
    p.insert(p.end(), width.begin(), width.end());
    put_varint(p, blocks.size());
    for (const Entry& e : blocks) {
      put_varint(p, e.rings);
      put_varint(p, e.vectors);
      put_varint(p, e.bytes.size());
    }
    for (const Entry& e : blocks) p.insert(p.end(), e.bytes.begin(), e.bytes.end());
    const std::vector<ChunkAt> ch = chunks_of(f);
    const size_t index = size_t(std::find_if(ch.begin(), ch.end(), [](const ChunkAt& c) { return c.tag == "DATA"; }) - ch.begin());
    return with_chunk_replaced(f, index, make_blocked_chunk("DATA", p, 16));
  }
};

TEST(containerSet, HeaderFieldsOfCodec1) {
  const std::vector<uint8_t> f = read_bytes(kGoldenDir / "set_example5_1deg.uvc");
  ASSERT_EQ(f[13], 1);
  struct Case {
    const char* what;
    size_t offset;
    uint8_t value;
    uvc_code expected;
  };
  for (const Case& c : {Case{"layout 1", 12, 1, UVC_ERROR_UNSUPPORTED}, Case{"codec 2", 13, 2, UVC_ERROR_UNSUPPORTED},
                        Case{"quantizer 0", 14, 0, UVC_ERROR_UNSUPPORTED}, Case{"quantizer 3", 14, 3, UVC_ERROR_UNSUPPORTED},
                        Case{"quantizer 255", 14, 255, UVC_ERROR_UNSUPPORTED},
                        Case{"bits 1", 15, 1, UVC_ERROR_CORRUPT}, Case{"window bits 1", 16, 1, UVC_ERROR_CORRUPT},
                        Case{"mapping flag", 17, 1, UVC_ERROR_CORRUPT}, Case{"unknown required flag", 17, 2, UVC_ERROR_UNSUPPORTED},
                        Case{"margin byte 55 (margin 2)", 55, 0x40, UVC_ERROR_CORRUPT},
                        Case{"optional flags 0xff", 18, 0xff, UVC_OK}, Case{"minor 3", 9, 3, UVC_OK}}) {
    std::vector<uint8_t> g = f;
    g[c.offset] = c.value;
    fix_header_sum(g);
    if (c.expected == UVC_OK) {
      std::vector<float> a, b;
      EXPECT_EQ(decode_into(f, a, 5), UVC_OK);
      EXPECT_EQ(decode_into(g, b, 5), UVC_OK) << c.what;
      EXPECT_EQ(a, b) << c.what;
    } else {
      EXPECT_EQ(check_refused(g, c.what), c.expected) << c.what;
    }
  }
  // The payload parses as the specification says: the re-serialized golden is the golden.
  for (const char* name : {"set_example5_1deg.uvc", "set_blocks_mixed.uvc", "set_empty0_1deg.uvc", "set_c400_1deg.uvc"}) {
    const std::vector<uint8_t> g = read_bytes(kGoldenDir / name);
    EXPECT_EQ(SetFile(g).into(g), g) << name;
  }
}

// SPEC.md section 18: every check before any output. libuvc decodes the blocks in parallel, but
// it reads every block's streams before it writes a vector.
TEST(containerSet, NoOutputIsWrittenBeforeEveryBlockIsRead) {
  for (const char* name : {"set_gap_leaves_block_rans.uvc", "set_rans_final_state.uvc", "set_counts_exceed.uvc"}) {
    const std::vector<uint8_t> f = read_bytes(kRejectDir / name);
    std::vector<float> out;
    EXPECT_EQ(decode_into(f, out, 2000), UVC_ERROR_CORRUPT) << name;
    EXPECT_TRUE(untouched(out)) << name << ": output written before the damaged block was found";
  }
}

int bit_length(uint64_t v) { return v ? 64 - __builtin_clzll(v) : 0; }

// A block of mode 2 (SPEC.md section 16.6): the mode, the varint m, then per value q zeros and a
// one, and r = v mod m in truncated binary, most significant bit first. `q0`, when given, replaces
// the first value's quotient (its remainder kept).
std::vector<uint8_t> golomb_block(const std::vector<uint64_t>& values, uint64_t m, uint64_t q0 = ~uint64_t(0)) {
  std::vector<uint8_t> out{2};
  put_varint(out, m);
  const int b = bit_length(m - 1);
  const uint64_t u = (uint64_t(1) << b) - m;
  BitSink raw;
  for (size_t i = 0; i < values.size(); ++i) {
    const uint64_t q = i == 0 && q0 != ~uint64_t(0) ? q0 : values[i] / m, r = values[i] % m;
    for (uint64_t z = 0; z < q; ++z) raw.put(0, 1);
    raw.put(1, 1);
    if (b == 0) continue;
    const uint64_t code = r < u ? r : r + u;
    for (int bit = (r < u ? b - 1 : b) - 1; bit >= 0; --bit) raw.put((code >> bit) & 1, 1);
  }
  out.insert(out.end(), raw.bytes.begin(), raw.bytes.end());
  return out;
}

// The values of a block of mode 2 (no check: the block is valid).
std::vector<uint64_t> golomb_values(const std::vector<uint8_t>& block, size_t n) {
  size_t at = 1;
  const uint64_t m = read_varint(block, at);
  const int b = bit_length(m - 1);
  const uint64_t u = (uint64_t(1) << b) - m;
  size_t pos = 8 * at;
  const auto bit = [&]() { const uint64_t v = (block[pos / 8] >> (pos % 8)) & 1; ++pos; return v; };
  std::vector<uint64_t> out;
  for (size_t i = 0; i < n; ++i) {
    uint64_t q = 0, r = 0;
    while (bit() == 0) ++q;
    if (b > 0) {
      for (int j = 0; j < b - 1; ++j) r = (r << 1) | bit();
      if (r >= u) r = ((r << 1) | bit()) - u;
    }
    out.push_back(q * m + r);
  }
  return out;
}

// A block of mode 0 with one rANS symbol (frequency 4096: the stream is the state 2^23 alone), so
// that every quotient is 0 and each value is its k raw bits.
std::vector<uint8_t> rans1_block(const std::vector<uint64_t>& values, int k) {
  std::vector<uint8_t> out{0, uint8_t(k), 1, 0x80, 0x20, 4, 0x00, 0x80, 0x00, 0x00};  // mode, k, nsym, f = 4096, L = 4, the state
  BitSink raw;
  for (uint64_t v : values) raw.put(v, k);
  out.insert(out.end(), raw.bytes.begin(), raw.bytes.end());
  return out;
}

// The block rules of SPEC.md section 16.6 at their limits, on set_example5_1deg.uvc's 5 gaps
// re-coded: the largest parameters decode, one beyond is refused, and no value may wrap around 64
// bits back to a valid gap (each refused file would decode as the original in 64-bit arithmetic).
TEST(containerSet, BlockRulesAtTheirLimits) {
  const std::vector<uint8_t> base = read_bytes(kGoldenDir / "set_example5_1deg.uvc");
  SetFile s(base);
  ASSERT_EQ(s.blocks.size(), 1u);
  ASSERT_EQ(s.blocks[0].bytes[0], 2) << "a Golomb block";
  const std::vector<uint64_t> gaps = golomb_values(s.blocks[0].bytes, 5);
  ASSERT_EQ(golomb_block(gaps, [&] { size_t at = 1; return read_varint(s.blocks[0].bytes, at); }()), s.blocks[0].bytes)
      << "the writer here reproduces libuvc's block";
  std::vector<float> want;
  ASSERT_EQ(decode_into(base, want, 5), UVC_OK);
  const auto with_block = [&](const std::vector<uint8_t>& block) {
    SetFile t = s;
    t.blocks[0].bytes = block;
    return t.into(base);
  };
  const auto decodes_as_base = [&](const std::vector<uint8_t>& block, const std::string& what) {
    std::vector<float> got;
    const std::vector<uint8_t> f = with_block(block);
    ASSERT_EQ(inspect(f), UVC_OK) << what;
    ASSERT_EQ(decode_into(f, got, 5), UVC_OK) << what;
    EXPECT_EQ(got, want) << what;
  };
  // valid: Golomb at m = 1 (unary only), 3 (truncated binary of 1 and 2 bits), 2^40 and 2^62 (the
  // largest, a 9-byte varint); rANS at k = 56, the largest split, and 55 (raw bits at odd offsets)
  for (uint64_t m : {uint64_t(1), uint64_t(3), uint64_t(1) << 40, uint64_t(1) << 62}) decodes_as_base(golomb_block(gaps, m), "Golomb m = " + std::to_string(m));
  decodes_as_base(rans1_block(gaps, 56), "rANS k = 56");
  decodes_as_base(rans1_block(gaps, 55), "rANS k = 55 (values at bit offsets 0, 7, 6, 5, 4)");
  // refused
  std::vector<uint8_t> m0 = golomb_block(gaps, 1);  // m = 1's stream, m written as 0
  m0[1] = 0;
  EXPECT_EQ(check_refused(with_block(m0), "Golomb m = 0"), UVC_ERROR_CORRUPT);
  EXPECT_EQ(check_refused(with_block(golomb_block(gaps, (uint64_t(1) << 62) + 1)), "Golomb m = 2^62 + 1"), UVC_ERROR_CORRUPT);
  EXPECT_EQ(check_refused(with_block(golomb_block(gaps, uint64_t(1) << 62, 4)), "Golomb 4 * 2^62 + r"), UVC_ERROR_CORRUPT);
  EXPECT_EQ(check_refused(with_block(golomb_block(gaps, uint64_t(1) << 61, 8)), "Golomb 8 * 2^61 + r"), UVC_ERROR_CORRUPT);
  EXPECT_EQ(check_refused(with_block(rans1_block(gaps, 57)), "rANS k = 57"), UVC_ERROR_CORRUPT);
  std::vector<uint64_t> high = gaps;
  high[2] |= uint64_t(1) << 55;
  EXPECT_EQ(check_refused(with_block(rans1_block(high, 56)), "rANS k = 56, bit 55 of a value"), UVC_ERROR_CORRUPT);
  // the old layout of mode 2 (Rice: a k byte, then k raw bits lowest first) is not a Golomb block
  {
    BitSink raw;
    for (uint64_t g : gaps) {
      raw.put(0, int(g >> 11));
      raw.put(1, 1);
      raw.put(g, 11);
    }
    std::vector<uint8_t> rice{2, 11};
    rice.insert(rice.end(), raw.bytes.begin(), raw.bytes.end());
    EXPECT_EQ(check_refused(with_block(rice), "a Rice block of the draft layout"), UVC_ERROR_CORRUPT);
  }
  // a block has bytes exactly when it holds vectors
  const std::vector<uint8_t> mixed = read_bytes(kGoldenDir / "set_blocks_mixed.uvc");
  SetFile t(mixed);
  ASSERT_EQ(t.blocks[0].vectors, 0u);
  for (const std::vector<uint8_t>& bytes : {std::vector<uint8_t>{2, 1}, std::vector<uint8_t>{0}, std::vector<uint8_t>{0, 0, 1, 0x80, 0x20, 4, 0, 0x80, 0, 0}}) {
    SetFile u = t;
    u.blocks[0].bytes = bytes;
    EXPECT_EQ(check_refused(u.into(mixed), "an empty block of " + std::to_string(bytes.size()) + " bytes"), UVC_ERROR_CORRUPT);
  }
  SetFile v = s;
  v.blocks[0].bytes.clear();
  EXPECT_EQ(check_refused(v.into(base), "5 vectors in no byte"), UVC_ERROR_CORRUPT);
}

// ---- the Python reference decoder -----------------------------------------------------------

std::string quote(const fs::path& p) {
  std::string s = "'";
  for (char c : p.string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}

int run(const std::string& cmd) {
  const int r = std::system(cmd.c_str());
  return (r != -1 && WIFEXITED(r)) ? WEXITSTATUS(r) : -1;
}

const fs::path kPython = "/usr/bin/python3";
const fs::path kScript = kSource / "format" / "reference_decoder.py";

// Fails the test (never skips it) when the reference decoder cannot run here: the independent
// check of the format is part of every run. tools/scripts/deps.sh installs what it needs.
#define REQUIRE_REFERENCE_DECODER()                                                                                          \
  do {                                                                                                                       \
    ASSERT_TRUE(fs::exists(kPython)) << kPython << " is missing: the reference decoder cannot run (bash tools/scripts/deps.sh)"; \
    ASSERT_EQ(run(quote(kPython) + " -c 'import numpy' >/dev/null 2>&1"), 0)                                                 \
        << kPython << " cannot import numpy: the reference decoder cannot run (bash tools/scripts/deps.sh)";                 \
    ASSERT_TRUE(fs::exists(kScript)) << kScript;                                                                             \
  } while (0)

// Runs the reference decoder once over `files` (--many): the code name it reports for each, and
// the decoded vectors of the accepted ones in out_dir/NAME.f32.
std::map<std::string, std::string> reference_codes(const std::vector<fs::path>& files, const fs::path& out_dir, const std::string& options = "") {
  const fs::path list = out_dir / "codes.tsv";
  std::string cmd = quote(kPython) + " " + quote(kScript) + " --many --output-dir " + quote(out_dir) + " " + options;
  for (const fs::path& p : files) cmd += " " + quote(p);
  EXPECT_EQ(run(cmd + " >" + quote(list)), 0) << "the reference decoder failed to run";
  std::map<std::string, std::string> out;
  std::ifstream in(list);
  std::string line;
  while (std::getline(in, line)) {
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) out[line.substr(tab + 1)] = line.substr(0, tab);
  }
  return out;
}

struct Agreement {
  size_t vectors = 0, exact = 0;
  double worst = 0.0;
  double tolerance = 1e-5;  // degrees (SPEC.md section 17)
};

// Compares the reference decoder's vectors (theirs) with libuvc's for one accepted file.
void compare_decoded(const std::vector<uint8_t>& f, const fs::path& theirs_path, Agreement& a, const std::string& what) {
  uvc_info info;
  ASSERT_EQ(inspect(f, &info), UVC_OK) << what;
  std::vector<float> mine;
  ASSERT_EQ(decode_into(f, mine, size_t(info.count)), UVC_OK) << what;
  const std::vector<float> theirs = read_f32(theirs_path);
  ASSERT_EQ(theirs.size(), mine.size()) << what;
  for (size_t i = 0; i < info.count; ++i) {
    if (i >= info.count - info.invalid_count) {
      EXPECT_TRUE(theirs[3 * i] == 0.0f && theirs[3 * i + 1] == 0.0f && theirs[3 * i + 2] == 0.0f) << what << ": " << i;
      continue;
    }
    const double angle = angle_deg(&mine[3 * i], &theirs[3 * i]);
    a.worst = std::max(a.worst, angle);
    EXPECT_LT(angle, a.tolerance) << what << ": vector " << i;
    ++a.vectors;
    a.exact += std::memcmp(&mine[3 * i], &theirs[3 * i], 12) == 0;
  }
}

TEST(containerReference, PythonDecoderMatchesLibuvc) {
  REQUIRE_REFERENCE_DECODER();
  ASSERT_EQ(run(quote(kPython) + " " + quote(kScript) + " --self-test >/dev/null"), 0) << "the reference decoder's XXH64 self-test failed";

  const fs::path tmp = fs::temp_directory_path() / ("uvc_refdec_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::vector<fs::path> files = goldens();
  ASSERT_GE(files.size(), 15u);
  // One file through the single-file interface (exit status, -o), the rest through --many.
  const fs::path one = tmp / "one.f32";
  ASSERT_EQ(run(quote(kPython) + " " + quote(kScript) + " " + quote(files[0]) + " -o " + quote(one) + " >/dev/null"), 0);
  Agreement a;
  compare_decoded(read_bytes(files[0]), one, a, files[0].filename().string());
  a = Agreement{};
  const std::map<std::string, std::string> codes = reference_codes(files, tmp);
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.filename().string());
    ASSERT_EQ(codes.count(path.string()), 1u);
    ASSERT_EQ(codes.at(path.string()), "UVC_OK");
    compare_decoded(read_bytes(path), tmp / (path.stem().string() + ".f32"), a, path.filename().string());
  }
  EXPECT_EQ(a.exact, a.vectors) << "on the platform that wrote the goldens the reference decoder is bit-identical";
  // Codec 1 with the C library's sin and cos for the cell azimuths instead of the specified
  // polynomials (SPEC.md section 16.3 allows any sin/cos accurate to 1e-15): within tolerance.
  std::vector<fs::path> sets;
  for (const fs::path& p : files)
    if (read_bytes(p)[13] == 1) sets.push_back(p);
  ASSERT_GE(sets.size(), 10u);
  const fs::path libm = tmp / "libm";
  fs::create_directories(libm);
  const std::map<std::string, std::string> libm_codes = reference_codes(sets, libm, "--libm-azimuth");
  Agreement al;
  for (const fs::path& path : sets) {
    ASSERT_EQ(libm_codes.count(path.string()), 1u);
    ASSERT_EQ(libm_codes.at(path.string()), "UVC_OK");
    compare_decoded(read_bytes(path), libm / (path.stem().string() + ".f32"), al, path.filename().string() + " (libm azimuths)");
  }
  std::cout << "[ reference] " << sets.size() << " codec-1 goldens with the C library's sin/cos for the azimuths: " << al.vectors
            << " valid vectors, max deviation " << al.worst << " deg, " << al.exact << " bit-identical\n";
  RecordProperty("libm_azimuth_max_deviation_deg", std::to_string(al.worst));
  for (const Rejected& r : read_manifest()) {
    const int rc = run(quote(kPython) + " " + quote(kScript) + " " + quote(kRejectDir / r.file) + " >/dev/null 2>&1");
    EXPECT_EQ(rc, 10 + int(r.code)) << r.file << ": the reference decoder exits " << rc << ", expected " << 10 + int(r.code) << " ("
                                    << uvc_code_string(r.code) << ")";
  }
  fs::remove_all(tmp);
  std::cout << "[ reference] " << files.size() << " goldens, " << a.vectors << " valid vectors: max deviation from libuvc " << a.worst
            << " deg, " << a.exact << " bit-identical\n";
  RecordProperty("max_deviation_deg", std::to_string(a.worst));
}

std::string code_name(uvc_code c) {
  switch (c) {
    case UVC_OK: return "UVC_OK";
    case UVC_ERROR_NOT_UVC: return "UVC_ERROR_NOT_UVC";
    case UVC_ERROR_TRUNCATED: return "UVC_ERROR_TRUNCATED";
    case UVC_ERROR_CORRUPT: return "UVC_ERROR_CORRUPT";
    case UVC_ERROR_VERSION: return "UVC_ERROR_VERSION";
    case UVC_ERROR_UNSUPPORTED: return "UVC_ERROR_UNSUPPORTED";
    default: return "code " + std::to_string(int(c));
  }
}

TEST(containerReference, PythonDecoderMatchesLibuvcOnRandomFiles) {
  // Files encoded here with random parameters (quantizer, bits, window bits, mapping, margin,
  // precise, invalid vectors), some reblocked, given a grown header or ancillary chunks; then
  // random damage to them. Both decoders must accept the same files and decode them to the same
  // vectors, and refuse the others with the same code.
  REQUIRE_REFERENCE_DECODER();
  const fs::path tmp = fs::temp_directory_path() / ("uvc_refrnd_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::mt19937_64 rng(20261215);
  const auto pick = [&](uint64_t n) { return size_t(rng() % n); };
  std::vector<std::pair<fs::path, std::vector<uint8_t>>> files;
  const auto keep = [&](const std::string& name, std::vector<uint8_t> f) {
    files.emplace_back(tmp / (name + ".uvc"), std::move(f));
    std::ofstream(files.back().first, std::ios::binary).write(reinterpret_cast<const char*>(files.back().second.data()), long(files.back().second.size()));
  };
  std::vector<std::vector<uint8_t>> valid;
  for (int i = 0; i < 24; ++i) {
    const int counts[] = {0, 1, 2, 7, 64, 300, 1000, 3000};
    const int n = counts[pick(8)];
    std::vector<float> xyz;
    std::normal_distribution<double> g(0.0, 1.0);
    const bool clustered = pick(2);
    const double cx = g(rng), cy = g(rng), cz = g(rng);
    for (int k = 0; k < n; ++k) {
      double x = g(rng), y = g(rng), z = g(rng);
      if (clustered) x = cx + 0.05 * x, y = cy + 0.05 * y, z = cz + 0.05 * z;
      xyz.insert(xyz.end(), {float(x), float(y), float(z)});
    }
    for (int k = 0; k < n; ++k)
      if (pick(40) == 0) xyz[3 * size_t(k) + pick(3)] = pick(2) ? std::numeric_limits<float>::quiet_NaN() : 0.0f * float(pick(2));
    for (int k = 0; k < n; ++k)
      if (pick(60) == 0) xyz[3 * size_t(k)] = xyz[3 * size_t(k) + 1] = xyz[3 * size_t(k) + 2] = 0.0f;
    uvc_encode_params p = params(pick(2) ? UVC_QUANTIZER_SF : UVC_QUANTIZER_OCT, uint32_t(8 + pick(25)), int(pick(15)) - 1);
    p.mapping = pick(4) != 0;
    p.precise = pick(4) == 0;
    const double margins[] = {-1.0, 0.0, 0.1, 0.75, 2.0, 1000.0};
    p.margin = margins[pick(6)];
    std::vector<uint8_t> f = encode(xyz, p);
    if (pick(3) == 0) f = reblocked(f, int(10 + pick(7)));
    if (pick(3) == 0) f = with_header(f, 68 + pick(200), uint8_t(1 + pick(3)), uint8_t(rng()));
    if (pick(3) == 0)
      for (size_t k = 0, m = 1 + pick(3); k < m; ++k) {
        std::vector<uint8_t> body(pick(20));
        for (uint8_t& b : body) b = uint8_t(rng());
        const char tag[5] = {char('a' + pick(26)), char(rng()), char(rng()), char(rng()), 0};
        f = with_chunk(f, make_chunk(tag, body), pick(4));
      }
    if (pick(4) == 0) {
      f[18] = uint8_t(rng());  // optional flags
      fix_header_sum(f);
    }
    keep("valid" + std::to_string(i), f);
    valid.push_back(f);
  }
  // Damage: bit flips anywhere (checksums as they were), or a byte changed and every checksum
  // recomputed, or a header byte, a cut, an extension, an inserted chunk with a random tag.
  for (int i = 0; i < 400; ++i) {
    std::vector<uint8_t> g = valid[pick(valid.size())];
    switch (pick(6)) {
      case 0:
        for (size_t k = 0, m = 1 + pick(3); k < m; ++k) g[pick(g.size())] ^= uint8_t(1u << pick(8));
        break;
      case 1:
        g[pick(g.size())] = uint8_t(rng());
        fix_all(g);
        break;
      case 2: {
        const size_t off = 8 + pick(56);
        g[off] = pick(2) ? uint8_t(rng()) : uint8_t(g[off] ^ (1u << pick(8)));
        fix_all(g);
        break;
      }
      case 3: {
        const size_t hs = header_size(g);  // a byte of a chunk body or frame
        if (g.size() > hs) g[hs + pick(g.size() - hs)] ^= uint8_t(1u << pick(8));
        fix_all(g);
        break;
      }
      case 4:
        if (pick(2)) g.resize(pick(g.size()));
        else g.insert(g.end(), 1 + pick(40), uint8_t(rng()));
        if (pick(2)) fix_all(g);
        break;
      default: {
        std::vector<uint8_t> body(pick(10));
        for (uint8_t& b : body) b = uint8_t(rng());
        const char tag[5] = {char(rng()), char(rng()), char(rng()), char(rng()), 0};
        g = with_chunk(g, make_chunk(tag, body), pick(4));
        break;
      }
    }
    keep("damaged" + std::to_string(i), g);
  }
  std::vector<fs::path> paths;
  for (const auto& [p, f] : files) paths.push_back(p);
  const std::map<std::string, std::string> codes = reference_codes(paths, tmp);
  Agreement a;
  std::map<std::string, int> seen;
  for (const auto& [p, f] : files) {
    ASSERT_EQ(codes.count(p.string()), 1u) << p;
    std::vector<float> out;
    const std::string mine = decode_verdict(f, out, 1 << 16, p.filename().string());
    const std::string& theirs = codes.at(p.string());
    EXPECT_EQ(theirs, mine) << p.filename() << ": the reference decoder and libuvc disagree";
    ++seen[p.filename().string().rfind("valid", 0) == 0 ? "valid: " + mine : "damaged: " + mine];
    if (mine == "UVC_OK" && theirs == "UVC_OK") compare_decoded(f, tmp / (p.stem().string() + ".f32"), a, p.filename().string());
  }
  EXPECT_EQ(seen["valid: UVC_OK"], 24);
  fs::remove_all(tmp);
  std::cout << "[ random   ] " << files.size() << " files:";
  for (const auto& [k, n] : seen) std::cout << " " << k << " " << n << ";";
  std::cout << " accepted ones: " << a.vectors << " valid vectors, max deviation " << a.worst << " deg, " << a.exact << " bit-identical\n";
  RecordProperty("random_max_deviation_deg", std::to_string(a.worst));
}

TEST(containerReference, PythonDecoderMatchesLibuvcOnRandomSetFiles) {
  // Codec-1 files encoded here from random sets (uniform, clustered, duplicated, on the poles and
  // the azimuth seam, with invalid vectors kept) at random bounds, some with a grown header or
  // ancillary chunks; then damaged, most often inside DATA's payload with every checksum
  // recomputed, so that the codec's own checks (the grid, the directory, the block streams) see
  // the damage. Both decoders must agree on every code and, bit for bit, on every vector.
  // libuvc is asked through uvc_decode and uvc_inspect, which must agree (both read the block streams).
  REQUIRE_REFERENCE_DECODER();
  const fs::path tmp = fs::temp_directory_path() / ("uvc_refset_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::mt19937_64 rng(20261216);
  const auto pick = [&](uint64_t n) { return size_t(rng() % n); };
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::pair<fs::path, std::vector<uint8_t>>> files;
  const auto keep = [&](const std::string& name, std::vector<uint8_t> f) {
    files.emplace_back(tmp / (name + ".uvc"), std::move(f));
    std::ofstream(files.back().first, std::ios::binary).write(reinterpret_cast<const char*>(files.back().second.data()), long(files.back().second.size()));
  };
  std::vector<std::vector<uint8_t>> valid;
  std::map<int, int> modes;  // how often each block mode occurs in the valid files
  // Bounds from 30 to 1e-4 degrees (the encoder and the reference decoder prepare every ring of the
  // grid, 1.3 million at 1e-4 degrees and 7.6 million near the least bound, so finer bounds would
  // only slow the test).
  const double bounds[] = {30.0, 10.0, 3.0, 1.0, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001, 1e-4};
  for (int i = 0; i < 40; ++i) {
    const int counts[] = {0, 1, 2, 5, 64, 300, 1000, 3000};
    const int n = counts[pick(8)];
    std::vector<float> xyz;
    const int kind = int(pick(4));
    const double cx = normal(rng), cy = normal(rng), cz = normal(rng);
    std::vector<std::array<double, 3>> distinct;
    for (int k = 0; k < 1 + n / 16; ++k) distinct.push_back({normal(rng), normal(rng), normal(rng)});
    for (int k = 0; k < n; ++k) {
      double x = normal(rng), y = normal(rng), z = normal(rng);
      if (kind == 1) x = cx + 0.02 * x, y = cy + 0.02 * y, z = cz + 0.02 * z;
      if (kind == 2) {
        const auto& d = distinct[pick(distinct.size())];
        x = d[0], y = d[1], z = d[2];
      }
      if (kind == 3 && pick(2)) {
        const double special[][3] = {{0, 0, 1}, {0, 0, -1}, {-1, 0, 0}, {-1, -0.0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
        const auto& sp = special[pick(7)];
        x = sp[0], y = sp[1], z = sp[2];
      }
      xyz.insert(xyz.end(), {float(x), float(y), float(z)});
    }
    for (int k = 0; k < n; ++k)
      if (pick(30) == 0) xyz[3 * size_t(k) + pick(3)] = pick(2) ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
    for (int k = 0; k < n; ++k)
      if (pick(50) == 0) xyz[3 * size_t(k)] = xyz[3 * size_t(k) + 1] = xyz[3 * size_t(k) + 2] = 0.0f;
    uvc_encode_params p;
    uvc_encode_params_init(&p);
    p.max_error_deg = bounds[pick(10) + (pick(4) == 0)];  // 1e-4 once in 40
    p.invalid_policy = UVC_INVALID_KEEP;
    std::vector<uint8_t> f = encode(xyz, p);
    ASSERT_EQ(f.size() >= 68 ? f[13] : 0, 1) << "codec 1";
    for (const SetFile::Entry& e : SetFile(f).blocks) ++modes[e.bytes.empty() ? -1 : e.bytes[0]];
    if (pick(4) == 0) f = with_header(f, 68 + pick(100), uint8_t(1 + pick(3)), uint8_t(rng()));
    if (pick(4) == 0) {
      std::vector<uint8_t> body(pick(30));
      for (uint8_t& b : body) b = uint8_t(rng());
      const char tag[5] = {char('a' + pick(26)), char(rng()), char(rng()), char(rng()), 0};
      f = with_chunk(f, pick(2) ? make_chunk(tag, body) : make_blocked_chunk(tag, body, int(10 + pick(3))), pick(2));
    }
    keep("valid" + std::to_string(i), f);
    valid.push_back(f);
  }
  for (int i = 0; i < 360; ++i) {
    std::vector<uint8_t> g = valid[pick(valid.size())];
    const ChunkAt d = find_chunk(g, "DATA");
    const Blocks b = blocks_of(g, d);
    switch (pick(6)) {
      case 0:  // bit flips anywhere, checksums as they were
        for (size_t k = 0, m = 1 + pick(3); k < m; ++k) g[pick(g.size())] ^= uint8_t(1u << pick(8));
        break;
      case 1:  // one payload byte (grid, directory or blocks), every checksum recomputed
      case 2:
        if (b.payload) g[b.data(d) + pick(b.payload)] = pick(2) ? uint8_t(rng()) : uint8_t(g[b.data(d) + pick(b.payload)] ^ (1u << pick(8)));
        fix_all(g);
        break;
      case 3:  // a few bytes near the payload's end (the blocks), every checksum recomputed
        for (size_t k = 0, m = 1 + pick(3); b.payload && k < m; ++k) g[b.data(d) + b.payload - 1 - pick(std::min<size_t>(b.payload, 24))] ^= uint8_t(1u << pick(8));
        fix_all(g);
        break;
      case 4: {  // a header byte, the header checksum recomputed
        const size_t off = 8 + pick(56);
        g[off] = pick(2) ? uint8_t(rng()) : uint8_t(g[off] ^ (1u << pick(8)));
        fix_all(g);
        break;
      }
      default:  // cut or extended
        if (pick(2)) g.resize(pick(g.size()));
        else g.insert(g.end(), 1 + pick(40), uint8_t(rng()));
        if (pick(2)) fix_all(g);
        break;
    }
    keep("damaged" + std::to_string(i), g);
  }
  std::vector<fs::path> paths;
  for (const auto& [p, f] : files) paths.push_back(p);
  const std::map<std::string, std::string> codes = reference_codes(paths, tmp);
  Agreement a;
  std::map<std::string, int> seen;
  std::vector<fs::path> accepted;
  for (const auto& [p, f] : files) {
    ASSERT_EQ(codes.count(p.string()), 1u) << p;
    std::vector<float> out;
    const std::string mine = decode_verdict(f, out, 1 << 16, p.filename().string());
    const std::string& theirs = codes.at(p.string());
    EXPECT_EQ(theirs, mine) << p.filename() << ": the reference decoder and libuvc disagree";
    EXPECT_EQ(code_name(inspect(f)), mine) << p.filename() << ": uvc_inspect and uvc_decode disagree";
    if (mine != "UVC_OK") {
      EXPECT_TRUE(untouched(out)) << p.filename() << ": output written on failure";
    }
    ++seen[p.filename().string().rfind("valid", 0) == 0 ? "valid: " + mine : "damaged: " + mine];
    if (mine == "UVC_OK" && theirs == "UVC_OK") {
      compare_decoded(f, tmp / (p.stem().string() + ".f32"), a, p.filename().string());
      accepted.push_back(p);
    }
  }
  EXPECT_EQ(seen["valid: UVC_OK"], 40);
  EXPECT_EQ(a.exact, a.vectors) << "the specified polynomials make the reference decoder bit-identical";
  // The same accepted files with the C library's sin/cos for the azimuths.
  const fs::path libm = tmp / "libm";
  fs::create_directories(libm);
  const std::map<std::string, std::string> libm_codes = reference_codes(accepted, libm, "--libm-azimuth");
  Agreement al;
  for (const fs::path& p : accepted) {
    ASSERT_EQ(libm_codes.count(p.string()), 1u);
    ASSERT_EQ(libm_codes.at(p.string()), "UVC_OK");
    compare_decoded(read_bytes(p), libm / (p.stem().string() + ".f32"), al, p.filename().string() + " (libm azimuths)");
  }
  fs::remove_all(tmp);
  std::cout << "[ random   ] " << files.size() << " codec-1 files:";
  for (const auto& [k, n] : seen) std::cout << " " << k << " " << n << ";";
  std::cout << " block modes in the valid ones:";
  for (const auto& [m, n] : modes) std::cout << " " << (m < 0 ? std::string("empty") : "mode " + std::to_string(m)) << " " << n;
  std::cout << "; accepted ones: " << a.vectors << " valid vectors, " << a.exact << " bit-identical (max deviation " << a.worst
            << " deg); with libm azimuths: max deviation " << al.worst << " deg, " << al.exact << " of " << al.vectors << " bit-identical\n";
  RecordProperty("set_random_max_deviation_deg", std::to_string(a.worst));
  RecordProperty("set_random_libm_max_deviation_deg", std::to_string(al.worst));
}

}  // namespace
