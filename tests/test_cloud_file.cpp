// The cloud layout (SPEC.md section 24) through the C API: both orders, properties bit for bit,
// faces remapped, tiny and degenerate clouds, invalid normals, the bound at every point, damage
// rejected, thread-count independence, and the goldens of tests/golden/1.1/ and 1.3/ (the octree).
#include <uvc/uvc.h>

#include "cloud/cloud_codec.hpp"
#include "cloud/cloud_layout.hpp"
#include "internal/container.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

// A wavy sheet z = 0.1 sin(3x) cos(2y) sampled row by row (a scanner's order) with its exact
// normals, a little position noise, and properties of several types.
struct TestCloud {
  size_t n = 0;
  std::vector<float> pos, nrm;
  std::vector<uint8_t> red;
  std::vector<float> radius;
  std::vector<int16_t> tag;
  std::vector<double> time;
  std::vector<uvc_cloud_property> props;
  std::vector<uint32_t> face_sizes, face_indices;
  uvc_cloud c;
};

void make(TestCloud& t, int side, uint32_t seed, bool faces = false) {
  std::mt19937 g(seed);
  std::normal_distribution<float> noise(0.0f, 1e-4f);
  t.n = size_t(side) * size_t(side);
  for (int r = 0; r < side; ++r)
    for (int k = 0; k < side; ++k) {
      const double x = double(k) / side, y = double(r) / side, z = 0.1 * std::sin(3 * x) * std::cos(2 * y);
      t.pos.insert(t.pos.end(), {float(x) + noise(g), float(y) + noise(g), float(z) + noise(g)});
      double n[3] = {-0.3 * std::cos(3 * x) * std::cos(2 * y), 0.2 * std::sin(3 * x) * std::sin(2 * y), 1.0};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      t.nrm.insert(t.nrm.end(), {float(n[0] / l), float(n[1] / l), float(n[2] / l)});
      t.red.push_back(uint8_t(g()));
      t.radius.push_back(0.004f + 0.001f * float(g() % 100));
      t.tag.push_back(int16_t(int(g() % 65536) - 32768));
      t.time.push_back(double(g()) * 1e-3);
    }
  if (!t.radius.empty()) {  // values a lossy or normalizing path would change
    t.radius[0] = -0.0f;
    t.radius[t.n - 1] = std::numeric_limits<float>::quiet_NaN();
  }
  uvc_cloud_init(&t.c);
  t.c.count = t.n;
  t.c.positions = t.pos.data();
  t.c.normals = t.nrm.data();
  // Columns as a PLY might hold them: x y z red nx ny nz radius tag time.
  t.props = {{"red", UVC_SCALAR_UINT8, 3, t.red.data()},
             {"radius", UVC_SCALAR_FLOAT32, 7, t.radius.data()},
             {"tag", UVC_SCALAR_INT16, 8, t.tag.data()},
             {"time", UVC_SCALAR_FLOAT64, 9, t.time.data()}};
  const uint32_t pc[3] = {0, 1, 2}, nc[3] = {4, 5, 6};
  std::memcpy(t.c.position_columns, pc, sizeof pc);
  std::memcpy(t.c.normal_columns, nc, sizeof nc);
  t.c.properties = t.props.data();
  t.c.property_count = uint32_t(t.props.size());
  if (faces && side > 1) {
    for (int r = 0; r + 1 < side; ++r)
      for (int k = 0; k + 1 < side; ++k) {
        const uint32_t a = uint32_t(r * side + k);
        t.face_sizes.push_back(3);
        t.face_indices.insert(t.face_indices.end(), {a, a + 1, a + uint32_t(side)});
      }
    t.face_sizes.push_back(4);  // a quad too
    t.face_indices.insert(t.face_indices.end(), {0, 1, uint32_t(side) + 1, uint32_t(side)});
    t.c.face_count = t.face_sizes.size();
    t.c.face_sizes = t.face_sizes.data();
    t.c.face_indices = t.face_indices.data();
  }
  t.c.comments = "comment made by test_cloud_file\n";
}

std::vector<uint8_t> encode(const uvc_cloud& c, double bound, bool keep, double pos_err = 0, uint32_t threads = 1, std::vector<uint32_t>* order = nullptr) {
  uvc_cloud_params p;
  uvc_cloud_params_init(&p);
  p.max_error_deg = bound;
  p.keep_order = keep ? 1 : 0;
  p.position_error = pos_err;
  p.threads = threads;
  void* out = nullptr;
  size_t size = 0;
  uvc_status st;
  std::vector<uint32_t> ord(size_t(c.count));
  const uvc_code code = uvc_cloud_encode(&c, &p, &out, &size, ord.data(), &st);
  EXPECT_EQ(code, UVC_OK) << st.message;
  std::vector<uint8_t> bytes(static_cast<uint8_t*>(out), static_cast<uint8_t*>(out) + size);
  uvc_free(out);
  if (order) *order = ord;
  return bytes;
}

struct Back {
  uvc_cloud_info info;
  std::vector<uint8_t> pos;
  std::vector<float> nrm;
  std::vector<std::vector<uint8_t>> props;
  std::vector<uint32_t> face_sizes, face_indices;
  std::string comments;
};

uvc_code decode(const std::vector<uint8_t>& f, Back& b, uint32_t threads = 1) {
  uvc_status st;
  b.info.struct_size = sizeof b.info;
  uvc_code code = uvc_cloud_inspect(f.data(), f.size(), &b.info, &st);
  if (code != UVC_OK) return code;
  const size_t n = size_t(b.info.count);
  b.pos.assign(n * 3 * uvc_scalar_size(b.info.position_type), 0);
  b.nrm.assign(n * 3, 0.0f);
  std::vector<uvc_cloud_property> props(b.info.property_count);
  b.props.resize(b.info.property_count);
  for (uint32_t i = 0; i < b.info.property_count; ++i) {
    uvc_cloud_property_info pi;
    pi.struct_size = sizeof pi;
    code = uvc_cloud_property_at(f.data(), f.size(), i, &pi, &st);
    if (code != UVC_OK) return code;
    b.props[i].assign(n * uvc_scalar_size(pi.type), 0);
    props[i] = {nullptr, pi.type, pi.column, b.props[i].data()};
  }
  b.face_sizes.assign(size_t(b.info.face_count), 0);
  b.face_indices.assign(size_t(b.info.face_index_count), 0);
  std::vector<char> text(size_t(b.info.comments_bytes) + 1);
  uvc_cloud_out o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.threads = threads;
  o.positions = b.pos.data();
  o.normals = b.nrm.data();
  o.properties = props.data();
  o.property_count = b.info.property_count;
  o.face_sizes = b.face_sizes.data();
  o.face_indices = b.face_indices.data();
  o.comments = text.data();
  code = uvc_cloud_decode(f.data(), f.size(), &o, &st);
  b.comments = text.data();
  return code;
}

double angle_deg(const float* a, const float* b) {  // a is the source: normalized in double
  const double l = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
  const double x = a[0] / l, y = a[1] / l, z = a[2] / l;
  const double cx = y * b[2] - z * b[1], cy = z * b[0] - x * b[2], cz = x * b[1] - y * b[0];
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), x * b[0] + y * b[1] + z * b[2]) * 180.0 / 3.14159265358979323846;
}

// Every stored point against its source through the order: positions and properties bit for
// bit, normals within the declared bound (and the declared bound within the requested one).
void expect_same(const TestCloud& t, const Back& b, const std::vector<uint32_t>& order, double bound) {
  ASSERT_EQ(b.info.count, t.n);
  ASSERT_EQ(order.size(), t.n);
  EXPECT_LE(b.info.max_error_deg, bound);
  // The library's own measure (uvc_angular_errors: the encoder's, bit for bit).
  std::vector<uint64_t> perm(order.begin(), order.end());
  std::vector<double> err(t.n + 1);
  uvc_error_stats es;
  es.struct_size = sizeof es;
  uvc_status st;
  ASSERT_EQ(uvc_angular_errors(b.nrm.data(), 12, t.nrm.data(), 12, t.n, perm.data(), 1, err.data(), &es, &st), UVC_OK);
  double worst = 0;
  for (size_t i = 0; i < t.n; ++i) {
    const size_t s = order[i];
    ASSERT_LT(s, t.n);
    EXPECT_EQ(std::memcmp(b.pos.data() + 12 * i, t.pos.data() + 3 * s, 12), 0) << "point " << i;
    EXPECT_LE(angle_deg(t.nrm.data() + 3 * s, b.nrm.data() + 3 * i), bound) << "point " << i;  // an independent measure
    EXPECT_LE(err[i], b.info.max_error_deg) << "point " << i;
    worst = std::max(worst, err[i]);
    EXPECT_EQ(b.props[0][i], t.red[s]);
    EXPECT_EQ(std::memcmp(b.props[1].data() + 4 * i, &t.radius[s], 4), 0);
    EXPECT_EQ(std::memcmp(b.props[2].data() + 2 * i, &t.tag[s], 2), 0);
    EXPECT_EQ(std::memcmp(b.props[3].data() + 8 * i, &t.time[s], 8), 0);
  }
  if (t.n) {
    EXPECT_EQ(worst, b.info.max_error_deg);  // the declared maximum is the measured one
  }
}

void round_trip_both_orders(const TestCloud& t) {
  for (bool keep : {false, true}) {
    std::vector<uint32_t> order;
    const std::vector<uint8_t> f = encode(t.c, 0.5, keep, 0, 1, &order);
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK);
    expect_same(t, b, order, 0.5);
  }
}

TEST(CloudFile, BothOrdersKeepEveryPropertyBitForBit) {
  TestCloud t;
  make(t, 40, 1);
  for (bool keep : {false, true}) {
    std::vector<uint32_t> order;
    const std::vector<uint8_t> f = encode(t.c, 0.5, keep, 0, 1, &order);
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK);
    EXPECT_EQ(b.info.keep_order, keep ? 1u : 0u);
    if (keep) {
      for (size_t i = 0; i < t.n; ++i) ASSERT_EQ(order[i], i);
    }
    expect_same(t, b, order, 0.5);
    // The columns come back in the source's order, with their names.
    EXPECT_EQ(b.info.normal_columns[0], 4u);
    uvc_cloud_property_info pi;
    pi.struct_size = sizeof pi;
    uvc_status st;
    ASSERT_EQ(uvc_cloud_property_at(f.data(), f.size(), 0, &pi, &st), UVC_OK);
    EXPECT_STREQ(pi.name, "red");
    EXPECT_EQ(pi.column, 3u);
    EXPECT_EQ(b.comments, "comment made by test_cloud_file\n");
    // uvc_decode gives the normals in stored order.
    std::vector<float> n(3 * t.n);
    ASSERT_EQ(uvc_decode(f.data(), f.size(), n.data(), 12, t.n, &st), UVC_OK) << st.message;
    EXPECT_EQ(n, b.nrm);
    // uvc_cloud_order recomputes the order from the source, and refuses another cloud.
    std::vector<uint32_t> again(t.n);
    ASSERT_EQ(uvc_cloud_order(f.data(), f.size(), t.pos.data(), UVC_SCALAR_FLOAT32, t.nrm.data(), t.n, again.data(), &st), UVC_OK) << st.message;
    EXPECT_EQ(again, order);
    std::vector<float> moved = t.pos;
    moved[5] += 0.25f;
    EXPECT_EQ(uvc_cloud_order(f.data(), f.size(), moved.data(), UVC_SCALAR_FLOAT32, t.nrm.data(), t.n, again.data(), &st), UVC_ERROR_ARGUMENT);
  }
}

// uvc_cloud_inspect_with_params: uvc_cloud_inspect's description and every property's, as
// uvc_cloud_property_at gives them, in one call; the output limit on points, faces and face
// indices before anything is decoded; and the comments alone read without decoding a stream.
TEST(CloudFile, InspectWithParamsGivesEveryPropertyAndTheLimit) {
  TestCloud t;
  make(t, 12, 3, true);
  const std::vector<uint8_t> f = encode(t.c, 0.5, false);
  uvc_status st;
  uvc_cloud_info a, b;
  a.struct_size = b.struct_size = sizeof a;
  ASSERT_EQ(uvc_cloud_inspect(f.data(), f.size(), &a, &st), UVC_OK) << st.message;
  ASSERT_GE(a.property_count, 3u);
  ASSERT_GT(a.face_index_count, a.count) << "the test needs more face indices than points";
  for (uint32_t cap : {0u, 2u, a.property_count, a.property_count + 3}) {
    std::vector<uvc_cloud_property_info> got(cap);
    for (auto& q : got) q.struct_size = sizeof q, q.name[0] = 'X', q.name[1] = 0;
    ASSERT_EQ(uvc_cloud_inspect_with_params(f.data(), f.size(), nullptr, &b, got.data(), cap, &st), UVC_OK) << st.message;
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
    for (uint32_t i = 0; i < cap; ++i) {
      if (i >= a.property_count) {
        EXPECT_STREQ(got[i].name, "X") << "entries past the file's properties are left alone";
        continue;
      }
      uvc_cloud_property_info one;
      one.struct_size = sizeof one;
      ASSERT_EQ(uvc_cloud_property_at(f.data(), f.size(), i, &one, &st), UVC_OK);
      EXPECT_EQ(std::memcmp(&one, &got[i], sizeof one), 0) << "property " << i;
    }
  }
  uvc_decode_params p;
  uvc_decode_params_init(&p);
  Back back;
  ASSERT_EQ(decode(f, back), UVC_OK);
  std::vector<uint8_t> pos(back.pos.size(), 0);
  std::vector<float> nrm(back.nrm.size(), 0.0f);
  std::vector<uint32_t> fs(back.face_sizes.size()), fi(back.face_indices.size());
  uvc_cloud_out o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.positions = pos.data();
  o.normals = nrm.data();
  o.face_sizes = fs.data();
  o.face_indices = fi.data();
  p.max_count = a.face_index_count;  // the largest of the three counts: accepted
  EXPECT_EQ(uvc_cloud_inspect_with_params(f.data(), f.size(), &p, &b, nullptr, 0, &st), UVC_OK);
  ASSERT_EQ(uvc_cloud_decode_with_params(f.data(), f.size(), &o, &p, &st), UVC_OK) << st.message;
  EXPECT_EQ(pos, back.pos);
  EXPECT_EQ(nrm, back.nrm);
  EXPECT_EQ(fi, back.face_indices);
  for (uint64_t limit : {a.face_index_count - 1, a.count - 1}) {  // the face indices, then the points, over it
    p.max_count = limit;
    EXPECT_EQ(uvc_cloud_inspect_with_params(f.data(), f.size(), &p, &b, nullptr, 0, &st), UVC_ERROR_LIMIT) << limit;
    std::fill(pos.begin(), pos.end(), 0);
    EXPECT_EQ(uvc_cloud_decode_with_params(f.data(), f.size(), &o, &p, &st), UVC_ERROR_LIMIT) << limit;
    EXPECT_TRUE(std::all_of(pos.begin(), pos.end(), [](uint8_t v) { return v == 0; })) << "nothing written";
  }
  p.struct_size = sizeof p - 1;
  EXPECT_EQ(uvc_cloud_inspect_with_params(f.data(), f.size(), &p, &b, nullptr, 0, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_cloud_decode_with_params(f.data(), f.size(), &o, &p, &st), UVC_ERROR_ARGUMENT);
  uvc_cloud_property_info bad;
  bad.struct_size = 4;
  EXPECT_EQ(uvc_cloud_inspect_with_params(f.data(), f.size(), nullptr, &b, &bad, 1, &st), UVC_ERROR_ARGUMENT);
  // The comments alone: the text back, with no array to fill.
  std::vector<char> text(size_t(a.comments_bytes) + 1, 'Z');
  uvc_cloud_out c;
  std::memset(&c, 0, sizeof c);
  c.struct_size = sizeof c;
  c.comments = text.data();
  ASSERT_EQ(uvc_cloud_decode(f.data(), f.size(), &c, &st), UVC_OK) << st.message;
  EXPECT_EQ(std::string(text.data()), back.comments);
}

TEST(CloudFile, TheBoundHoldsAtEveryPointForSeveralBounds) {
  TestCloud t;
  make(t, 30, 2);
  for (double bound : {0.05, 0.3, 2.0}) {
    std::vector<uint32_t> order;
    const std::vector<uint8_t> f = encode(t.c, bound, false, 0, 1, &order);
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK);
    expect_same(t, b, order, bound);
  }
}

TEST(CloudFile, PositionErrorIsWithinItsBound) {
  TestCloud t;
  make(t, 30, 3);
  const double d = 1e-3;
  for (bool keep : {false, true}) {
    std::vector<uint32_t> order;
    const std::vector<uint8_t> f = encode(t.c, 0.5, keep, d, 1, &order);
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK);
    EXPECT_GT(b.info.max_position_error, 0.0);
    EXPECT_LE(b.info.max_position_error, d);
    EXPECT_EQ(b.info.requested_position_error, d);
    const float* q = reinterpret_cast<const float*>(b.pos.data());
    for (size_t i = 0; i < t.n; ++i)
      for (int c = 0; c < 3; ++c) ASSERT_LE(std::fabs(double(q[3 * i + c]) - t.pos[3 * order[i] + c]), b.info.max_position_error);
  }
}

TEST(CloudFile, MeshFacesAreRemappedWithTheirPoints) {
  TestCloud t;
  make(t, 12, 4, true);
  for (bool keep : {false, true}) {
    std::vector<uint32_t> order;
    const std::vector<uint8_t> f = encode(t.c, 0.5, keep, 0, 1, &order);
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK);
    ASSERT_EQ(b.face_sizes, t.face_sizes);
    ASSERT_EQ(b.face_indices.size(), t.face_indices.size());
    for (size_t k = 0; k < t.face_indices.size(); ++k)  // the same point, wherever it is stored
      EXPECT_EQ(order[b.face_indices[k]], t.face_indices[k]);
    EXPECT_STREQ(b.info.face_property, "vertex_indices");
  }
}

TEST(CloudFile, ZeroOneAndTwoPoints) {
  for (int side : {0, 1}) {
    TestCloud t;
    make(t, side, 5);
    round_trip_both_orders(t);
  }
  TestCloud t;  // two points: the first two of a larger sheet
  make(t, 2, 6);
  t.n = t.c.count = 2;
  round_trip_both_orders(t);
}

TEST(CloudFile, DuplicatePoints) {
  TestCloud t;
  make(t, 10, 7);
  for (size_t i = 0; i < t.n; ++i)  // every point at one of three places
    for (int c = 0; c < 3; ++c) t.pos[3 * i + c] = t.pos[3 * (i % 3) + c];
  round_trip_both_orders(t);
}

TEST(CloudFile, MissingAndNanNormalsAndPointsComeBackWithTheirBits) {
  TestCloud t;
  make(t, 10, 8);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int c = 0; c < 3; ++c) t.nrm[3 * 4 + c] = 0.0f;  // no normal
  t.nrm[3 * 9 + 1] = nan;                               // a NaN normal
  t.nrm[3 * 20] = std::numeric_limits<float>::infinity();
  t.pos[3 * 30 + 2] = nan;  // a NaN point
  for (bool keep : {false, true}) {
    std::vector<uint32_t> order;
    const std::vector<uint8_t> f = encode(t.c, 0.5, keep, 0, 1, &order);
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK);
    EXPECT_EQ(b.info.invalid_count, 3u);
    for (size_t i = 0; i < t.n; ++i) {
      const size_t s = order[i];
      EXPECT_EQ(std::memcmp(b.pos.data() + 12 * i, t.pos.data() + 3 * s, 12), 0) << "point " << i;
      if (s == 4 || s == 9 || s == 20) {
        EXPECT_EQ(std::memcmp(b.nrm.data() + 3 * i, t.nrm.data() + 3 * s, 12), 0) << "normal of point " << s;
      } else {
        EXPECT_LE(angle_deg(t.nrm.data() + 3 * s, b.nrm.data() + 3 * i), 0.5);  // an independent measure, against the bound
      }
    }
  }
}

TEST(CloudFile, SameBytesForAnyThreadCount) {
  TestCloud t;
  make(t, 70, 9, true);
  for (bool keep : {false, true}) {
    for (double perr : {0.0, 1e-3}) {  // reordered within 1e-3: the octree
      const std::vector<uint8_t> one = encode(t.c, 0.3, keep, perr, 1);
      EXPECT_EQ(encode(t.c, 0.3, keep, perr, 2), one);
      EXPECT_EQ(encode(t.c, 0.3, keep, perr, 7), one);
      Back b1, b7;
      ASSERT_EQ(decode(one, b1, 1), UVC_OK);
      ASSERT_EQ(decode(one, b7, 7), UVC_OK);
      EXPECT_EQ(b1.nrm, b7.nrm);
      EXPECT_EQ(b1.pos, b7.pos);
    }
  }
}

TEST(CloudFile, EveryPrefixAndBitFlipIsRejected) {
  TestCloud t;
  make(t, 5, 10, true);
  for (double perr : {0.0, 1e-3}) {  // 1e-3: the octree
    const std::vector<uint8_t> f = encode(t.c, 0.5, false, perr);
    Back ok;
    ASSERT_EQ(decode(f, ok), UVC_OK);
    for (size_t len = 0; len < f.size(); ++len) {
      const std::vector<uint8_t> cut(f.begin(), f.begin() + long(len));
      Back b;
      EXPECT_NE(decode(cut, b), UVC_OK) << "prefix of " << len << " bytes";
    }
    for (size_t bit = 0; bit < 8 * f.size(); ++bit) {
      std::vector<uint8_t> bad = f;
      bad[bit / 8] ^= uint8_t(1u << (bit % 8));
      Back b;
      // Byte 18 (optional flags) may be anything but is under the header check; so is every bit.
      EXPECT_NE(decode(bad, b), UVC_OK) << "bit " << bit;
    }
  }
}

TEST(CloudFile, BadArgumentsAreRefused) {
  TestCloud t;
  make(t, 4, 11);
  uvc_cloud_params p;
  uvc_cloud_params_init(&p);
  void* out = nullptr;
  size_t size = 0;
  uvc_status st;
  uvc_cloud c = t.c;
  c.position_type = UVC_SCALAR_INT32;
  EXPECT_EQ(uvc_cloud_encode(&c, &p, &out, &size, nullptr, &st), UVC_ERROR_ARGUMENT);
  c = t.c;
  c.position_columns[0] = 5;  // two columns at 5
  c.normal_columns[1] = 5;
  EXPECT_EQ(uvc_cloud_encode(&c, &p, &out, &size, nullptr, &st), UVC_ERROR_ARGUMENT);
  std::vector<uvc_cloud_property> dup = t.props;
  dup[1].name = "red";
  c = t.c;
  c.properties = dup.data();
  EXPECT_EQ(uvc_cloud_encode(&c, &p, &out, &size, nullptr, &st), UVC_ERROR_ARGUMENT);
  uint32_t sizes[1] = {3}, idx[3] = {0, 1, 99};
  c = t.c;
  c.face_count = 1;
  c.face_sizes = sizes;
  c.face_indices = idx;
  EXPECT_EQ(uvc_cloud_encode(&c, &p, &out, &size, nullptr, &st), UVC_ERROR_ARGUMENT);
  p.max_error_deg = 0;
  EXPECT_EQ(uvc_cloud_encode(&t.c, &p, &out, &size, nullptr, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(out, nullptr);
  // A set file is not a cloud.
  uvc_encode_params sp;
  uvc_encode_params_init(&sp);
  std::vector<uint8_t> set(uvc_encode_bound(t.n, &sp));
  size_t written = 0;
  ASSERT_EQ(uvc_encode(t.nrm.data(), t.n, 12, &sp, set.data(), set.size(), &written, nullptr, &st), UVC_OK);
  uvc_cloud_info ci;
  ci.struct_size = sizeof ci;
  EXPECT_EQ(uvc_cloud_inspect(set.data(), written, &ci, &st), UVC_ERROR_UNSUPPORTED);
}

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

// tests/golden/1.1/cloud-*.uvc decode to their cloud-*.expected: a dump of every array
// (DISABLED_WriteGoldens below writes both; the dump's layout is dump()).
std::vector<uint8_t> dump(const Back& b) {
  std::vector<uint8_t> d;
  const auto add = [&](const void* p, size_t n) { d.insert(d.end(), static_cast<const uint8_t*>(p), static_cast<const uint8_t*>(p) + n); };
  add(&b.info.count, 8);
  add(&b.info.invalid_count, 8);
  add(&b.info.max_error_deg, 8);
  add(b.pos.data(), b.pos.size());
  add(b.nrm.data(), 4 * b.nrm.size());
  for (const auto& p : b.props) add(p.data(), p.size());
  add(b.face_sizes.data(), 4 * b.face_sizes.size());
  add(b.face_indices.data(), 4 * b.face_indices.size());
  add(b.comments.data(), b.comments.size());
  return d;
}

TEST(CloudFile, GoldensDecodeAsExpected) {
  const std::string dir = std::string(UVC_SOURCE_DIR) + "/tests/golden/1.1/";
  int seen = 0;
  for (const char* name : {"cloud-surfels", "cloud-kept", "cloud-mesh", "cloud-empty"}) {
    const std::vector<uint8_t> f = read_all(dir + name + ".uvc");
    const std::vector<uint8_t> want = read_all(dir + name + ".expected");
    ASSERT_FALSE(f.empty()) << name;
    ASSERT_FALSE(want.empty()) << name;
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK) << name;
    EXPECT_EQ(dump(b), want) << name;
    ++seen;
  }
  EXPECT_EQ(seen, 4);
}

// Format 1.3 (the octree of reordered grids, docs/cloud-codec.md): tests/golden/1.3/.
void make_octree_golden(TestCloud& t) {
  make(t, 7, 103, true);
  t.pos[3 * 10 + 1] = std::numeric_limits<float>::quiet_NaN();  // an escaped point
  for (int k = 0; k < 3; ++k) t.pos[3 * 20 + size_t(k)] = t.pos[3 * 21 + size_t(k)];  // a duplicate
}

TEST(CloudFile, Goldens13DecodeAsExpected) {
  const std::string dir = std::string(UVC_SOURCE_DIR) + "/tests/golden/1.3/";
  const std::vector<uint8_t> f = read_all(dir + "cloud-octree.uvc");
  const std::vector<uint8_t> want = read_all(dir + "cloud-octree.expected");
  ASSERT_FALSE(f.empty());
  ASSERT_FALSE(want.empty());
  EXPECT_EQ(f[9], 3);  // minor version
  Back b;
  ASSERT_EQ(decode(f, b), UVC_OK);
  EXPECT_EQ(dump(b), want);
}

TEST(CloudFile, MinorVersionIsThreeOnlyWithTheOctree) {
  TestCloud t;
  make(t, 6, 104);
  const std::vector<uint8_t> octree = encode(t.c, 0.5, false, 1e-3), kept = encode(t.c, 0.5, true, 1e-3),
                             lossless = encode(t.c, 0.5, false);
  EXPECT_EQ(octree[9], 3);
  EXPECT_EQ(kept[9], 1);
  EXPECT_EQ(lossless[9], 1);
  Back b;
  ASSERT_EQ(decode(octree, b), UVC_OK);
  // the same file marked 1.1 (header check rewritten) is refused: a 1.1 file has no octree
  uvc::detail::ParsedFile pf;
  ASSERT_TRUE(uvc::detail::parse_file(octree.data(), octree.size(), pf).ok());
  uvc::detail::Header h = pf.header;
  h.minor = 1;
  std::vector<uint8_t> marked = octree;
  uvc::detail::write_header(h, marked.data());
  EXPECT_EQ(decode(marked, b), UVC_ERROR_CORRUPT);
}

// A reordered grid as writers before 1.3 wrote it (a 1.1 file, its positions as Morton
// differences, mode 1), built here from the codec's streams: it decodes within the bound, and
// uvc_cloud_order finds its order from the source (the stream's version says which coder).
TEST(CloudFile, ReorderedGridOfA11FileDecodesAndOrders) {
  namespace ud = uvc::detail;
  TestCloud t;
  make(t, 9, 105);
  t.c.property_count = 0;  // x y z nx ny nz
  const uint32_t nc[3] = {3, 4, 5};
  std::memcpy(t.c.normal_columns, nc, sizeof nc);
  t.c.comments = nullptr;
  const std::vector<uint8_t> f13 = encode(t.c, 0.5, false, 1e-3);
  ud::ParsedFile pf;
  ASSERT_TRUE(ud::parse_file(f13.data(), f13.size(), pf).ok());
  ud::cloud::CloudFile cf;
  ASSERT_TRUE(ud::cloud::read_cloud(pf, cf).ok());
  ud::cloud::Source s;
  s.count = t.n;
  s.positions = t.pos.data();
  s.normals = t.nrm.data();
  ud::cloud::Params p;
  p.max_error_deg = 0.5;
  p.position_error = 1e-3;
  p.position_coder = 1;
  ud::cloud::Encoded e;
  ASSERT_TRUE(ud::cloud::encode(s, p, e).ok());
  ASSERT_EQ(e.positions[0], 1);
  ASSERT_EQ(e.positions[2], 1);
  ud::cloud::Description d = cf.d;
  d.max_position_error = e.max_position_error;
  std::vector<uint8_t> f(ud::kHeaderSize, 0);
  const auto chunk = [&](uint32_t tag, const std::vector<uint8_t>& body) {
    const size_t at = f.size();
    f.resize(at + ud::kChunkOverhead + body.size());
    std::memcpy(f.data() + at + 12, body.data(), body.size());
    ud::finish_chunk(f.data() + at, tag, body.size());
  };
  chunk(ud::cloud::kTagCloud, ud::cloud::description_body(d));
  chunk(ud::cloud::kTagPositions, e.positions);
  chunk(ud::cloud::kTagNormals, e.normals);
  ud::Header h = pf.header;
  h.minor = 1;
  h.max_error_deg = e.max_error_deg;
  h.chunk_count = 3;
  h.file_size = f.size();
  ud::write_header(h, f.data());
  Back b;
  ASSERT_EQ(decode(f, b), UVC_OK);
  EXPECT_EQ(b.info.max_position_error, e.max_position_error);
  for (size_t i = 0; i < 3 * t.n; ++i) {
    float v;
    std::memcpy(&v, b.pos.data() + 4 * i, 4);
    EXPECT_LE(std::fabs(double(v) - double(t.pos[3 * size_t(e.order[i / 3]) + i % 3])), 1e-3);
  }
  std::vector<uint32_t> order(t.n);
  uvc_status st;
  ASSERT_EQ(uvc_cloud_order(f.data(), f.size(), t.pos.data(), UVC_SCALAR_FLOAT32, t.nrm.data(), t.n, order.data(), &st), UVC_OK) << st.message;
  EXPECT_EQ(order, e.order);
  // and the 1.3 file of the same cloud: the octree's order
  std::vector<uint32_t> order13;
  encode(t.c, 0.5, false, 1e-3, 1, &order13);
  ASSERT_EQ(uvc_cloud_order(f13.data(), f13.size(), t.pos.data(), UVC_SCALAR_FLOAT32, t.nrm.data(), t.n, order.data(), &st), UVC_OK) << st.message;
  EXPECT_EQ(order, order13);
  EXPECT_NE(order13, e.order);
}

TEST(CloudFile, DISABLED_WriteGoldens13) {
  const std::string dir = std::string(UVC_SOURCE_DIR) + "/tests/golden/1.3/";
  TestCloud t;
  make_octree_golden(t);
  const std::vector<uint8_t> f = encode(t.c, 0.5, false, 1e-3);
  std::ofstream(dir + "cloud-octree.uvc", std::ios::binary).write(reinterpret_cast<const char*>(f.data()), std::streamsize(f.size()));
  Back b;
  ASSERT_EQ(decode(f, b), UVC_OK);
  const std::vector<uint8_t> d = dump(b);
  std::ofstream(dir + "cloud-octree.expected", std::ios::binary).write(reinterpret_cast<const char*>(d.data()), std::streamsize(d.size()));
}

// The goldens' generator, run by tests/golden/1.1/make_cloud_goldens.sh only (disabled in test runs).
TEST(CloudFile, DISABLED_WriteGoldens) {
  const std::string dir = std::string(UVC_SOURCE_DIR) + "/tests/golden/1.1/";
  const auto write = [&](const std::string& name, const std::vector<uint8_t>& f) {
    std::ofstream(dir + name + ".uvc", std::ios::binary).write(reinterpret_cast<const char*>(f.data()), std::streamsize(f.size()));
    Back b;
    ASSERT_EQ(decode(f, b), UVC_OK);
    const std::vector<uint8_t> d = dump(b);
    std::ofstream(dir + name + ".expected", std::ios::binary).write(reinterpret_cast<const char*>(d.data()), std::streamsize(d.size()));
  };
  TestCloud s, m, e;
  make(s, 6, 100);
  write("cloud-surfels", encode(s.c, 0.5, false));
  write("cloud-kept", encode(s.c, 0.2, true, 1e-3));
  make(m, 4, 101, true);
  write("cloud-mesh", encode(m.c, 1.0, false));
  make(e, 0, 102);
  write("cloud-empty", encode(e.c, 0.5, true));
}

}  // namespace
