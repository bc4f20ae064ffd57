// Hostile files fail fast and small (format/SPEC.md section 18.1): the files of tests/golden/hostile
// (about a hundred bytes each, valid checksums, declaring up to 2^64 - 1 vectors) give their
// manifest's codes from uvc_inspect, from uvc_decode into a 16-vector buffer and from
// uvc_decode_with_params with max_count 16, each run in a child process under an address-space
// limit, within a time and a peak memory that do not grow with the declared count. The same limits
// hold for recomputing the order of a 2^23-ring file and for encoding 3 vectors on the finest grid.
// The limits are generous (a loaded 2-core machine): what they catch is the gigabytes and the
// minutes a declared count used to cost.
#include <uvc/uvc.h>

#include "support/manifest.hpp"
#include "support/vectors.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kHostileDir = fs::path(UVC_SOURCE_DIR) / "tests" / "golden" / "hostile";
constexpr rlim_t kAddressSpace = rlim_t(1) << 30;  // the child's limit: 1 GiB of address space
constexpr long kMaxPeakKiB = 128 * 1024;            // peak resident memory allowed, KiB
constexpr double kMaxSeconds = 20.0;                // wall time allowed (what took minutes)

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot open " << p;
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

struct ChildRun {
  bool exited = false;  // normally, not by a signal
  std::vector<int> codes;
  double seconds = 0;
  long peak_kib = 0;
};

// Runs f in a child under the address-space limit; f returns codes, passed back through a pipe.
ChildRun in_child(const std::function<std::vector<int>()>& f) {
  int fds[2];
  ChildRun r;
  if (pipe(fds) != 0) {
    ADD_FAILURE() << "pipe failed";
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    // AddressSanitizer reserves terabytes of address space for its shadow, so under it the limit
    // is left out; the peak resident memory below is still checked.
#if !defined(__SANITIZE_ADDRESS__)
    const rlimit lim{kAddressSpace, kAddressSpace};
    setrlimit(RLIMIT_AS, &lim);
#endif
    const std::vector<int> codes = f();
    for (int c : codes)
      if (write(fds[1], &c, sizeof c) != ssize_t(sizeof c)) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  int c;
  while (read(fds[0], &c, sizeof c) == ssize_t(sizeof c)) r.codes.push_back(c);
  close(fds[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exited = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  r.peak_kib = ru.ru_maxrss;
  return r;
}

void expect_fast_and_small(const ChildRun& r, const std::string& what, double max_seconds = kMaxSeconds) {
  EXPECT_TRUE(r.exited) << what << ": the child did not end normally (a signal, or the address-space limit)";
  EXPECT_LT(r.seconds, max_seconds) << what;
  EXPECT_LT(r.peak_kib, kMaxPeakKiB) << what << ": peak resident memory in KiB";
  std::printf("[ hostile  ] %-36s %6.3f s %7ld KiB\n", what.c_str(), r.seconds, r.peak_kib);
}

struct Entry {
  std::string file;
  uvc_code inspect, decode16, limited16;
};

std::vector<Entry> manifest() {
  std::vector<Entry> out;
  for (const auto& r : uvc::test::read_manifest_rows(kHostileDir / "MANIFEST.tsv", 5))
    out.push_back({r[0], uvc::test::code_from_name(r[1]), uvc::test::code_from_name(r[2]), uvc::test::code_from_name(r[3])});
  return out;
}

TEST(hostile, EachFileGivesItsCodesFastAndSmall) {
  const std::vector<Entry> files = manifest();
  ASSERT_GE(files.size(), 10u);
  for (const Entry& e : files) {
    SCOPED_TRACE(e.file);
    const std::vector<uint8_t> f = read_bytes(kHostileDir / e.file);
    ASSERT_LT(f.size(), 1024u) << "hostile files are tiny";
    const ChildRun r = in_child([&] {
      uvc_info info;
      std::memset(&info, 0, sizeof info);
      info.struct_size = sizeof info;
      uvc_status st;
      const int ci = uvc_inspect(f.data(), f.size(), &info, &st);
      std::vector<float> out(16 * 3, 0.0f);
      const int cd = uvc_decode(f.data(), f.size(), out.data(), 12, 16, &st);
      uvc_decode_params p;
      uvc_decode_params_init(&p);
      p.max_count = 16;
      // a capacity far above the limit: the limit, not the buffer, must stop it
      const int cl = uvc_decode_with_params(f.data(), f.size(), out.data(), 12, SIZE_MAX / 16, &p, &st);
      return std::vector<int>{ci, cd, cl};
    });
    expect_fast_and_small(r, e.file);
    ASSERT_EQ(r.codes.size(), 3u);
    EXPECT_EQ(r.codes[0], e.inspect) << "uvc_inspect";
    EXPECT_EQ(r.codes[1], e.decode16) << "uvc_decode into 16 vectors";
    EXPECT_EQ(r.codes[2], e.limited16) << "uvc_decode_with_params, max_count 16";
  }
}

// The image and cloud files of the manifest (format 1.1) declare more than 16 pixels or points
// under a description that reads as valid: the layouts' own calls give it without decoding
// (uvc_image_describe, uvc_cloud_inspect_with_params), refuse it under max_count 16
// (UVC_ERROR_LIMIT), and so do their decoders, whatever the buffer, before anything is decoded.
TEST(hostile, LayoutCallsTakeTheLimit) {
  int images = 0, clouds = 0;
  for (const Entry& e : manifest()) {
    const bool image = e.file.rfind("image_", 0) == 0, cloud = e.file.rfind("cloud_", 0) == 0;
    if (!image && !cloud) continue;
    (image ? images : clouds)++;
    SCOPED_TRACE(e.file);
    const std::vector<uint8_t> f = read_bytes(kHostileDir / e.file);
    ASSERT_LT(f.size(), 1024u) << "hostile files are tiny";
    const ChildRun r = in_child([&] {
      uvc_decode_params p;
      uvc_decode_params_init(&p);
      p.max_count = 16;
      uvc_status st;
      std::vector<int> codes;
      std::vector<float> xyz(16 * 3);
      if (image) {
        uvc_image_desc d;
        uvc_image_desc_init(&d);
        codes.push_back(uvc_image_describe(f.data(), f.size(), nullptr, &d, nullptr, 0, nullptr, &st));
        codes.push_back(d.width * uint64_t(d.height) > 16 ? 1 : 0);
        codes.push_back(uvc_image_describe(f.data(), f.size(), &p, &d, nullptr, 0, nullptr, &st));
        codes.push_back(uvc_image_decode_with_params(f.data(), f.size(), xyz.data(), nullptr, nullptr, SIZE_MAX / 16, &p, &st));
        codes.push_back(uvc_image_decode(f.data(), f.size(), xyz.data(), nullptr, nullptr, 16, 0, &st));
      } else {
        uvc_cloud_info info;
        info.struct_size = sizeof info;
        std::vector<uvc_cloud_property_info> props(4);
        for (auto& q : props) q.struct_size = sizeof q;
        codes.push_back(uvc_cloud_inspect_with_params(f.data(), f.size(), nullptr, &info, props.data(), 4, &st));
        codes.push_back(info.count > 16 ? 1 : 0);
        codes.push_back(uvc_cloud_inspect_with_params(f.data(), f.size(), &p, &info, props.data(), 4, &st));
        uvc_cloud_out o;
        std::memset(&o, 0, sizeof o);
        o.struct_size = sizeof o;
        o.normals = xyz.data();  // 16 points' room: the limit must stop it before a byte is written
        codes.push_back(uvc_cloud_decode_with_params(f.data(), f.size(), &o, &p, &st));
      }
      return codes;
    });
    expect_fast_and_small(r, e.file + " (layout calls)");
    ASSERT_EQ(r.codes.size(), image ? 5u : 4u);
    EXPECT_EQ(r.codes[0], UVC_OK) << "the description, no limit";
    EXPECT_EQ(r.codes[1], 1) << "it declares more than 16";
    EXPECT_EQ(r.codes[2], UVC_ERROR_LIMIT) << "the description, max_count 16";
    EXPECT_EQ(r.codes[3], UVC_ERROR_LIMIT) << "the decode, max_count 16";
    if (image) {
      EXPECT_EQ(r.codes[4], UVC_ERROR_BUFFER_TOO_SMALL) << "the image decode into 16 pixels";
    }
  }
  EXPECT_GE(images, 2);
  EXPECT_GE(clouds, 2);
}

// uvc_file_order on the finest grid (2^23 rings) with one vector: nothing per ring.
TEST(hostile, FileOrderOfAFineGridCostsItsVectors) {
  const std::vector<uint8_t> f = read_bytes(kHostileDir / "set_rings_2p23_one_vector.uvc");
  const std::vector<float> v = uvc::test::uniform_vectors(1, 5);
  const ChildRun r = in_child([&] {
    uint64_t perm = 99;
    uvc_status st;
    const int c = uvc_file_order(f.data(), f.size(), v.data(), 1, 12, &perm, &st);
    return std::vector<int>{c, int(perm)};
  });
  expect_fast_and_small(r, "uvc_file_order, 2^23 rings, 1 vector");
  ASSERT_EQ(r.codes.size(), 2u);
  EXPECT_EQ(r.codes[0], UVC_OK);
  EXPECT_EQ(r.codes[1], 0);
}

// The order-free encoder's memory follows its input: 3 vectors at the least bound (2^23 rings)
// used to take 444 MB of tables per ring. Its time still includes choosing the grid, which visits
// every ring once (the chosen width must not change), hence the time limit alone.
TEST(hostile, EncodingFewVectorsOnTheFinestGridIsSmall) {
  const std::vector<float> v = uvc::test::uniform_vectors(3, 11);
  const ChildRun r = in_child([&] {
    uvc_encode_params p;
    uvc_encode_params_init(&p);
    p.max_error_deg = 2.5e-5;
    std::vector<uint8_t> out(uvc_encode_bound(3, &p));
    size_t written = 0;
    uint64_t perm[3];
    const int c = uvc_encode(v.data(), 3, 12, &p, out.data(), out.size(), &written, perm, nullptr);
    // and back: the order recomputed from the same vectors is the encoder's
    uint64_t again[3] = {9, 9, 9};
    const int o = uvc_file_order(out.data(), written, v.data(), 3, 12, again, nullptr);
    return std::vector<int>{c, o, int(perm[0] == again[0] && perm[1] == again[1] && perm[2] == again[2])};
  });
  expect_fast_and_small(r, "uvc_encode, 3 vectors at 2.5e-5 deg", 90.0);
  ASSERT_EQ(r.codes.size(), 3u);
  EXPECT_EQ(r.codes[0], UVC_OK);
  EXPECT_EQ(r.codes[1], UVC_OK);
  EXPECT_EQ(r.codes[2], 1);
}

TEST(hostile, EncodeBoundNeverWraps) {
  uvc_encode_params p;
  uvc_encode_params_init(&p);
  for (int fr = 0; fr < 2; ++fr) {
    p.max_error_deg = fr ? 0.1 : 0.0;
    for (uint64_t n : {uint64_t(1) << 61, (uint64_t(1) << 62) + 7, ~uint64_t(0), uint64_t(1) << 32})
      EXPECT_EQ(uvc_encode_bound(size_t(n), &p), 0u) << n << " vectors, order-free " << fr;
    const size_t most = size_t(0xFFFFFFFFull);
    EXPECT_GT(uvc_encode_bound(most, &p), most) << "the largest count uvc_encode accepts has a bound above it";
  }
}

TEST(hostile, DecodeParams) {
  const std::vector<float> v = uvc::test::uniform_vectors(100000, 3);
  uvc_encode_params ep;
  uvc_encode_params_init(&ep);
  std::vector<uint8_t> f(uvc_encode_bound(v.size() / 3, &ep));
  size_t written = 0;
  ASSERT_EQ(uvc_encode(v.data(), v.size() / 3, 12, &ep, f.data(), f.size(), &written, nullptr, nullptr), UVC_OK);
  f.resize(written);
  uvc_decode_params p;
  uvc_decode_params_init(&p);
  EXPECT_EQ(p.struct_size, sizeof p);
  EXPECT_EQ(p.threads, 0u);
  EXPECT_EQ(p.max_count, 0u);
  std::vector<float> a(v.size()), b(v.size(), 1.0f);
  uvc_status st;
  ASSERT_EQ(uvc_decode(f.data(), f.size(), a.data(), 12, v.size() / 3, &st), UVC_OK);
  for (uint32_t t : {1u, 2u, 3u}) {
    p.threads = t;
    ASSERT_EQ(uvc_decode_with_params(f.data(), f.size(), b.data(), 12, v.size() / 3, &p, &st), UVC_OK) << st.message;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0) << t << " threads";
  }
  p.max_count = v.size() / 3;  // exactly the count: accepted
  EXPECT_EQ(uvc_decode_with_params(f.data(), f.size(), b.data(), 12, v.size() / 3, &p, &st), UVC_OK);
  p.max_count = v.size() / 3 - 1;
  std::vector<float> untouched(b);
  EXPECT_EQ(uvc_decode_with_params(f.data(), f.size(), b.data(), 12, v.size() / 3, &p, &st), UVC_ERROR_LIMIT);
  EXPECT_NE(std::strstr(st.message, "100000"), nullptr) << "the message names the declared count: " << st.message;
  EXPECT_EQ(b, untouched);
  EXPECT_EQ(uvc_decode_with_params(f.data(), f.size(), b.data(), 12, v.size() / 3, nullptr, &st), UVC_OK) << "NULL: the defaults";
  p.struct_size = sizeof p - 1;
  EXPECT_EQ(uvc_decode_with_params(f.data(), f.size(), b.data(), 12, v.size() / 3, &p, &st), UVC_ERROR_ARGUMENT);
  EXPECT_STRNE(uvc_code_string(UVC_ERROR_LIMIT), "unknown error code");
}

// Many identical vectors: the zero-cost block (one symbol, k = 0) is read as one run, and decodes
// to the same vector everywhere, within the bound.
TEST(hostile, IdenticalVectorsDecodeAsOneRun) {
  const size_t n = 200000;
  std::vector<float> v(3 * n);
  for (size_t i = 0; i < n; ++i) v[3 * i] = 0.6f, v[3 * i + 1] = 0.0f, v[3 * i + 2] = 0.8f;
  uvc_encode_params ep;
  uvc_encode_params_init(&ep);
  ep.max_error_deg = 1.0;
  std::vector<uint8_t> f(uvc_encode_bound(n, &ep));
  size_t written = 0;
  ASSERT_EQ(uvc_encode(v.data(), n, 12, &ep, f.data(), f.size(), &written, nullptr, nullptr), UVC_OK);
  EXPECT_LT(written, 200u) << "identical vectors cost no bits a vector";
  std::vector<float> out(3 * n, 0.0f);
  ASSERT_EQ(uvc_decode(f.data(), written, out.data(), 12, n, nullptr), UVC_OK);
  for (size_t i = 1; i < n; ++i) ASSERT_EQ(std::memcmp(&out[3 * i], &out[0], 12), 0) << i;
  const double dot = 0.6 * out[0] + 0.8 * out[2];
  EXPECT_GT(dot, std::cos(1.0 * 3.14159265358979 / 180.0));
}

}  // namespace
