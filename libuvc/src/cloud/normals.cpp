// The normals stream (docs/cloud-codec.md, "Normals"): each normal predicted from the decoded
// positions (a quadric fitted to the points of the 27 grid cells around the point's cell, its
// gradient at the point; its sign taken from the nearest decoded neighbours' normals), the
// residual quantized in the prediction's gnomonic tangent plane on a square grid sized for the
// bound, context coded.
//
// Closed loop: the decoder recomputes every prediction from the same decoded positions with the
// same arithmetic. The prediction uses only + - * / and sqrt in double (this file is compiled
// without floating-point contraction), so it is bit-identical on every IEEE build.
#include "cloud/coder.hpp"
#include "cloud/knn.hpp"
#include "cloud/streams.hpp"
#include "internal/kernels.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace uvc::detail::cloud {

namespace {

constexpr uint8_t kVersion = 1;
constexpr size_t kHeader = 28;
constexpr int kNear = 8;             // nearest neighbours kept for orientation and contexts
constexpr int kDefaultK = 48;        // cell-size target (docs/cloud-codec.md measures it)
constexpr int kSmallK = 16;          // the other one the encoder tries: clean or finely detailed surfaces
constexpr size_t kSearchWhole = size_t(1) << 15;  // up to this many points both k code the whole cloud,
constexpr int kSamples = 4;                        // above it they code kSamples runs of n / 32 points
constexpr int kMinK = 3, kMaxK = 64;
constexpr int kQuality = 8;          // classes of the fit's expected error against the grid step
constexpr int kActivity = image::kBuckets;
constexpr int kFlipCtx = 5;
constexpr double kMarginRad = 1e-7;  // float32 rounding of a unit vector moves it < 5.2e-8 rad
constexpr double kPi = 3.14159265358979323846;
enum Predictor : uint8_t { kPlane = 0, kQuadric = 1, kCell = 2 };

// Trivial, so that an array of them is allocated without being written (a fit writes each).
struct Pred {
  double n[3];
  uint8_t ok;       // 0: no plane (too few neighbours, degenerate, position not finite)
  uint8_t quality;  // 0 .. kQuality - 1
  uint32_t near[kNear];
  uint32_t group;  // the grid cell whose patch predicted it (kCell), else none (~0)
  static Pred none() {  // no prediction, no neighbours, no patch
    Pred p;
    for (double& v : p.n) v = 0;
    p.ok = p.quality = 0;
    for (uint32_t& v : p.near) v = ~uint32_t(0);
    p.group = ~uint32_t(0);
    return p;
  }
};

double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
bool normalize(double v[3]) {
  const double l2 = dot(v, v);
  if (!(l2 > 0) || !std::isfinite(l2)) return false;
  const double l = std::sqrt(l2);
  for (int c = 0; c < 3; ++c) v[c] /= l;
  return true;
}

// Tangent basis of a unit vector: t1 across the axis least aligned with it, t2 = p x t1.
void basis(const double p[3], double t1[3], double t2[3]) {
  const double ax = std::fabs(p[0]), ay = std::fabs(p[1]), az = std::fabs(p[2]);
  if (ax <= ay && ax <= az) {  // p x e_x
    t1[0] = 0, t1[1] = p[2], t1[2] = -p[1];
  } else if (ay <= az) {  // p x e_y
    t1[0] = -p[2], t1[1] = 0, t1[2] = p[0];
  } else {  // p x e_z
    t1[0] = p[1], t1[1] = -p[0], t1[2] = 0;
  }
  normalize(t1);
  t2[0] = p[1] * t1[2] - p[2] * t1[1];
  t2[1] = p[2] * t1[0] - p[0] * t1[2];
  t2[2] = p[0] * t1[1] - p[1] * t1[0];
}

// Symmetric 3x3 eigen-decompositions by cyclic Jacobi rotations (a fixed number of sweeps), of L
// matrices at once: the eigenvalues ascending in w, their vectors as the columns of V. Each
// rotation waits on the one before (divisions and square roots), so the L decompositions advance
// rotation by rotation, side by side; each does the same operations in the same order as alone.
template <int L>
void eigen3(double A[][3][3], double V[][3][3], double w[][3]) {
  for (int l = 0; l < L; ++l)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) V[l][r][c] = r == c;
  static constexpr int kP[3] = {0, 0, 1}, kQ[3] = {1, 2, 2};
  for (int sweep = 0; sweep < 6; ++sweep) {
    for (int t = 0; t < 3; ++t) {
      const int p = kP[t], q = kQ[t];
      // each step for every matrix before the next step, so that their divisions and square
      // roots, which do not wait on each other, are issued together
      double cs[L], sn[L];
      for (int l = 0; l < L; ++l) {  // (a matrix with A[p][q] == 0 skips the rotation)
        const double apq = A[l][p][q];
        const double theta = (A[l][q][q] - A[l][p][p]) / (2 * apq);
        const double at = std::fabs(theta);
        double tn = at > 1e150 ? 1 / (2 * at) : 1 / (at + std::sqrt(theta * theta + 1));
        if (theta < 0) tn = -tn;
        cs[l] = tn, sn[l] = tn;
      }
      for (int l = 0; l < L; ++l) cs[l] = 1 / std::sqrt(cs[l] * cs[l] + 1);
      for (int l = 0; l < L; ++l) {
        if (A[l][p][q] == 0) continue;
        double(&a)[3][3] = A[l];
        double(&v)[3][3] = V[l];
        const double c = cs[l], s = sn[l] * cs[l];
        for (int k = 0; k < 3; ++k) {  // A <- A J (columns p, q)
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A (rows p, q)
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (int l = 0; l < L; ++l) {
    int idx[3] = {0, 1, 2};
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b)
        if (A[l][idx[b]][idx[b]] < A[l][idx[a]][idx[a]]) std::swap(idx[a], idx[b]);
    double W[3][3];
    for (int c = 0; c < 3; ++c) {
      w[l][c] = A[l][idx[c]][idx[c]];
      for (int r = 0; r < 3; ++r) W[r][c] = V[l][r][idx[c]];
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) V[l][r][c] = W[r][c];
  }
}

// Solves the 6x6 system M x = y by Gaussian elimination with partial pivoting; false when a pivot
// is negligible against the largest diagonal entry (the neighbourhood cannot fix a quadric).
bool solve6(double M[6][7], double x[6]) {
  double scale = 0;
  for (int i = 0; i < 6; ++i) scale = std::max(scale, std::fabs(M[i][i]));
  if (!(scale > 0)) return false;
  for (int c = 0; c < 6; ++c) {
    int piv = c;
    for (int r = c + 1; r < 6; ++r)
      if (std::fabs(M[r][c]) > std::fabs(M[piv][c])) piv = r;
    if (!(std::fabs(M[piv][c]) > 1e-10 * scale)) return false;
    if (piv != c)
      for (int k = 0; k < 7; ++k) std::swap(M[c][k], M[piv][k]);
    for (int r = c + 1; r < 6; ++r) {
      const double f = M[r][c] / M[c][c];
      for (int k = c; k < 7; ++k) M[r][k] -= f * M[c][k];
    }
  }
  for (int c = 5; c >= 0; --c) {
    double v = M[c][6];
    for (int k = c + 1; k < 6; ++k) v -= M[c][k] * x[k];
    x[c] = v / M[c][c];
  }
  return true;
}

// The class of expected angular error e (squared: e2) against the grid step s: how many of
// s/8, s/4, ..., 8 s it exceeds.
uint8_t quality_class(double e2, double s) {
  uint8_t q = 0;
  double t = s / 8;
  for (int i = 0; i < kQuality - 1; ++i, t *= 2)
    if (e2 > t * t) ++q;
  return q;
}

// A surface patch fitted to neighbours q (m points, relative to an origin): the PCA frame
// (e0 the normal of the plane), and with the quadric predictor z = c0 x^2 + c1 x y + c2 y^2 + c3 x
// + c4 y + c5 in that frame, coordinates scaled by r; err2 the expected squared slope error.
struct Patch {
  double e0[3], e1[3], e2[3], r = 1, inv_r = 1, c[6] = {0, 0, 0, 0, 0, 0}, err2 = 0;  // inv_r: 1 / r
  bool quadric = false;
};

// The sums over the m[l] points q[l] of X, Y, Z (q in patch f[l]'s frame, scaled by its inv_r)
// and of the products the quadric's normal equations read, each summed in point order: sx sy sz
// -, sxx sxy syy zz, sxxx sxxy sxyy syyy, s4x s3x1y s2x2y s1x3y, szx szy szxx szxy, szyy s4y - -,
// for kLanes patches at once (m[l] = 0: none). Where the compiler has vector types, the lanes of
// a vector are the patches: each sum is the same operations in the same order as alone, with no
// shuffle between lanes; a patch that has run out of points adds the terms of q = 0, which are
// +-0 and leave a sum unchanged (a sum that starts at +0 is never -0). x86-64 glibc builds
// (ifunc) also get an AVX2 clone, chosen when the processor has it (without FMA: no contraction).
constexpr int kMoments = 24;
constexpr int kLanes = 4;  // the grid cells fitted side by side (fit_patches)
#if (defined(__GNUC__) || defined(__clang__))
typedef double V4 __attribute__((vector_size(32)));
static_assert(kLanes == 4, "one patch a lane of V4");
#if defined(__x86_64__) && defined(__GLIBC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && !defined(UVC_NO_CLONES)
__attribute__((target_clones("avx2", "default")))
#endif
void moments(const double* const q[kLanes], const int m[kLanes], const Patch f[kLanes], double out[kLanes][kMoments]) {
  V4 e[3][3], ir;  // e[axis][c]: component c of the patch's e2 (X), e1 (Y), e0 (Z), by lane
  for (int l = 0; l < kLanes; ++l) {
    for (int c = 0; c < 3; ++c) e[0][c][l] = f[l].e2[c], e[1][c][l] = f[l].e1[c], e[2][c][l] = f[l].e0[c];
    ir[l] = f[l].inv_r;
  }
  V4 acc[kMoments];
  for (V4& a : acc) a = V4{0, 0, 0, 0};
  static const double kNone[3] = {0, 0, 0};
  const int most = std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
  for (int t = 0; t < most; ++t) {
    const double* r[kLanes];
    for (int l = 0; l < kLanes; ++l) r[l] = t < m[l] ? q[l] + 3 * t : kNone;
    const V4 q0 = {r[0][0], r[1][0], r[2][0], r[3][0]}, q1 = {r[0][1], r[1][1], r[2][1], r[3][1]};
    const V4 q2 = {r[0][2], r[1][2], r[2][2], r[3][2]};
    const V4 X = (q0 * e[0][0] + q1 * e[0][1] + q2 * e[0][2]) * ir;  // dot's order, then the scale
    const V4 Y = (q0 * e[1][0] + q1 * e[1][1] + q2 * e[1][2]) * ir;
    const V4 Z = (q0 * e[2][0] + q1 * e[2][1] + q2 * e[2][2]) * ir;
    const V4 xx = X * X, xy = X * Y, yy = Y * Y;
    acc[0] += X, acc[1] += Y, acc[2] += Z, acc[4] += xx, acc[5] += xy, acc[6] += yy, acc[7] += Z * Z;
    acc[8] += xx * X, acc[9] += xx * Y, acc[10] += xy * Y, acc[11] += yy * Y;
    acc[12] += xx * xx, acc[13] += xx * xy, acc[14] += xx * yy, acc[15] += xy * yy;
    acc[16] += Z * X, acc[17] += Z * Y, acc[18] += Z * xx, acc[19] += Z * xy, acc[20] += Z * yy, acc[21] += yy * yy;
  }
  for (int l = 0; l < kLanes; ++l)
    for (int k = 0; k < kMoments; ++k) out[l][k] = acc[k][l];
}
#else
void moments(const double* const q[kLanes], const int m[kLanes], const Patch f[kLanes], double out[kLanes][kMoments]) {
  for (int l = 0; l < kLanes; ++l) {
    double* o = out[l];
    for (int a = 0; a < kMoments; ++a) o[a] = 0;
    for (int t = 0; t < m[l]; ++t) {
      const double q0 = q[l][3 * t], q1 = q[l][3 * t + 1], q2 = q[l][3 * t + 2];
      const double X = (q0 * f[l].e2[0] + q1 * f[l].e2[1] + q2 * f[l].e2[2]) * f[l].inv_r;
      const double Y = (q0 * f[l].e1[0] + q1 * f[l].e1[1] + q2 * f[l].e1[2]) * f[l].inv_r;
      const double Z = (q0 * f[l].e0[0] + q1 * f[l].e0[1] + q2 * f[l].e0[2]) * f[l].inv_r;
      const double xx = X * X, xy = X * Y, yy = Y * Y;
      const double v[kMoments] = {X, Y, Z, 0, xx, xy, yy, Z * Z, xx * X, xx * Y, xy * Y, yy * Y,
                                  xx * xx, xx * xy, xx * yy, xy * yy, Z * X, Z * Y, Z * xx, Z * xy, Z * yy, yy * yy, 0, 0};
      for (int a = 0; a < kMoments; ++a) o[a] += v[a];
    }
  }
}
#endif

// The plane of a patch from the eigen-decomposition of its points' covariance; `quadric` when
// the quadric is to be fitted too (its scale r set), from the moments (fit_quadric).
bool fit_frame(int m, Predictor pr, const double V[3][3], const double ev[3], Patch& f, bool& quadric) {
  quadric = false;
  if (!(ev[1] > 0) || !std::isfinite(ev[2])) return false;
  for (int c = 0; c < 3; ++c) f.e0[c] = V[c][0], f.e1[c] = V[c][1], f.e2[c] = V[c][2];
  if (!normalize(f.e0)) return false;
  const double spread = ev[1] + ev[2];
  // the plane: (noise variance / spread) / m
  f.err2 = std::max(ev[0], 0.0) / spread / m;
  f.quadric = false;
  if (pr == kPlane || m < 10) return true;
  f.r = std::sqrt(spread / m);
  f.inv_r = 1 / f.r;
  quadric = true;
  return true;
}

// The quadric z(x, y) of a patch, from the normal equations on its moments sm.
void fit_quadric(int m, const double sm[kMoments], Patch& f) {
  const double sx = sm[0], sy = sm[1], sz = sm[2], sxx = sm[4], sxy = sm[5], syy = sm[6], zz = sm[7];
  const double sxxx = sm[8], sxxy = sm[9], sxyy = sm[10], syyy = sm[11], s4x = sm[12], s3x1y = sm[13];
  const double s2x2y = sm[14], s1x3y = sm[15], szx = sm[16], szy = sm[17], szxx = sm[18], szxy = sm[19];
  const double szyy = sm[20], s4y = sm[21];
  double M[6][7] = {{s4x, s3x1y, s2x2y, sxxx, sxxy, sxx, szxx},
                    {0, s2x2y, s1x3y, sxxy, sxyy, sxy, szxy},
                    {0, 0, s4y, sxyy, syyy, syy, szyy},
                    {0, 0, 0, sxx, sxy, sx, szx},
                    {0, 0, 0, 0, syy, sy, szy},
                    {0, 0, 0, 0, 0, double(m), sz}};
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < a; ++b) M[a][b] = M[b][a];
  double rhs[6];
  for (int a = 0; a < 6; ++a) rhs[a] = M[a][6];
  double x[6];
  if (!solve6(M, x)) return;
  for (int a = 0; a < 6; ++a)
    if (!std::isfinite(x[a])) return;
  // residual sum of squares from the normal equations (a context only: cancellation is harmless)
  double res2 = zz;
  for (int a = 0; a < 6; ++a) res2 -= x[a] * rhs[a];
  for (int a = 0; a < 6; ++a) f.c[a] = x[a];
  f.err2 = std::max(res2, 0.0) / (m - 6) / m;
  f.quadric = true;
}

// L patches at once (points q[l], m[l] of them; fewer than 3: no patch, ok[l] false): the sums of
// the L point sets advance side by side (each sum adds its own set's points in order, as alone),
// then the eigen-decompositions (eigen3), then each patch's rest.
template <int L>
void fit_patches(const double* const q[], const int m[], Predictor pr, Patch f[], bool ok[]) {
  int mm[L], most = 0;
  double mean[L][3];
  for (int l = 0; l < L; ++l) {
    mm[l] = m[l] >= 3 ? m[l] : 0;
    most = std::max(most, mm[l]);
    mean[l][0] = mean[l][1] = mean[l][2] = 0;
  }
  for (int t = 0; t < most; ++t)
    for (int l = 0; l < L; ++l)
      if (t < mm[l])
        for (int c = 0; c < 3; ++c) mean[l][c] += q[l][3 * t + c];
  for (int l = 0; l < L; ++l)
    if (mm[l] > 0)
      for (int c = 0; c < 3; ++c) mean[l][c] /= mm[l];
  // six scalar sums a set (an array of the differences costs a failed store forwarding a point)
  double cxx[L], cxy[L], cxz[L], cyy[L], cyz[L], czz[L];
  for (int l = 0; l < L; ++l) cxx[l] = cxy[l] = cxz[l] = cyy[l] = cyz[l] = czz[l] = 0;
  for (int t = 0; t < most; ++t)
    for (int l = 0; l < L; ++l) {
      if (t >= mm[l]) continue;
      const double* r = q[l] + 3 * t;
      const double dx = r[0] - mean[l][0], dy = r[1] - mean[l][1], dz = r[2] - mean[l][2];
      cxx[l] += dx * dx, cxy[l] += dx * dy, cxz[l] += dx * dz, cyy[l] += dy * dy, cyz[l] += dy * dz, czz[l] += dz * dz;
    }
  double C[L][3][3], V[L][3][3], ev[L][3];
  for (int l = 0; l < L; ++l) {
    const double c[3][3] = {{cxx[l], cxy[l], cxz[l]}, {cxy[l], cyy[l], cyz[l]}, {cxz[l], cyz[l], czz[l]}};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) C[l][r][k] = c[r][k];
  }
  eigen3<L>(C, V, ev);
  static_assert(L <= kLanes, "moments() takes kLanes patches");
  const double* mq[kLanes];
  int mm2[kLanes];
  for (int l = 0; l < kLanes; ++l) mq[l] = q[0], mm2[l] = 0;
  for (int l = 0; l < L; ++l) {
    bool quadric = false;
    ok[l] = mm[l] > 0 && fit_frame(mm[l], pr, V[l], ev[l], f[l], quadric);
    if (ok[l] && quadric) mq[l] = q[l], mm2[l] = mm[l];
  }
  Patch fm[kLanes] = {};  // the lanes without a quadric: zeros
  for (int l = 0; l < L; ++l)
    if (mm2[l] > 0) fm[l] = f[l];
  double sm[kLanes][kMoments];
  moments(mq, mm2, fm, sm);
  for (int l = 0; l < L; ++l)
    if (mm2[l] > 0) fit_quadric(mm2[l], sm[l], f[l]);
}

bool fit_patch(const double* q, int m, Predictor pr, Patch& f) {
  bool ok = false;
  fit_patches<1>(&q, &m, pr, &f, &ok);
  return ok;
}

// The patch's normal at offset q from its origin (the plane's, or the quadric's gradient there).
bool patch_normal(const Patch& f, const double q[3], double n[3]) {
  for (int c = 0; c < 3; ++c) n[c] = f.e0[c];
  if (!f.quadric) return true;
  const double X = dot(q, f.e2) * f.inv_r, Y = dot(q, f.e1) * f.inv_r;
  const double zx = 2 * f.c[0] * X + f.c[1] * Y + f.c[3], zy = f.c[1] * X + 2 * f.c[2] * Y + f.c[4];
  for (int c = 0; c < 3; ++c) n[c] = f.e0[c] - zx * f.e2[c] - zy * f.e1[c];
  if (normalize(n)) return true;
  for (int c = 0; c < 3; ++c) n[c] = f.e0[c];
  return true;
}

// The kNear nearest points decoded before `self` (stored index below it) among m candidates
// (squared distances d2), nearest first, ties by candidate position: what orientation and
// contexts read.
void nearest(const uint32_t* ids, const double* d2, int m, uint32_t self, uint32_t near[kNear]) {
  double dist[kNear];  // the kept ones' squared distances and ids, nearest first
  uint32_t kept[kNear];
  int u = 0;
  for (int t = 0; t < m; ++t) {
    if (ids[t] >= self) continue;
    const double d = d2[t];
    if (u == kNear && !(d < dist[kNear - 1])) continue;
    int at = u < kNear ? u++ : kNear;
    while (at > 0 && d < dist[at - 1]) {
      if (at < kNear) dist[at] = dist[at - 1], kept[at] = kept[at - 1];
      --at;
    }
    if (at < kNear) dist[at] = d, kept[at] = ids[t];
  }
  for (int t = 0; t < kNear; ++t) near[t] = t < u ? kept[t] : ~uint32_t(0);
}

struct Workspace {
  QueryScratch query;
  std::vector<uint32_t> ids, entries;  // kLanes blocks of kMaxScan (a point's query: the first)
  std::vector<double> xyz, d2;
  Workspace() : ids(kLanes * kMaxScan), entries(kLanes * kMaxScan), xyz(3 * kLanes * kMaxScan), d2(kMaxScan) {}
};

// Per point: the patch of its k nearest, evaluated at the point.
void predict_point(const Grid& g, const double* pos, const uint8_t* usable, size_t i, int k, Predictor pr, double s,
                   Workspace& w, Pred& out) {
  out = Pred::none();
  if (!usable[i]) return;
  const int m = g.query(i, k, w.ids.data(), w.xyz.data(), w.d2.data(), w.query);
  nearest(w.ids.data(), w.d2.data(), m, uint32_t(i), out.near);
  const double* pi = pos + 3 * i;
  double* q = w.xyz.data();
  for (int t = 0; t < m; ++t)
    for (int c = 0; c < 3; ++c) q[3 * t + c] -= pi[c];
  Patch f;
  if (!fit_patch(q, m, pr, f)) return;
  const double zero[3] = {0, 0, 0};
  patch_normal(f, zero, out.n);
  out.ok = 1;
  out.quality = quality_class(f.err2, s);
}

// Per grid cell: one patch fitted to the points of the 27 cells around it, evaluated at each of
// the cell's points (an order of magnitude fewer fits and no k-nearest selection). Cells
// [first, first + count), count <= kLanes, fitted side by side.
void predict_cells(const Grid& g, size_t first, int count, Predictor pr, double s, Workspace& w, Pred* preds) {
  const double* q[kLanes];
  int m[kLanes];
  double o[kLanes][3];
  for (int l = 0; l < kLanes; ++l) {
    uint32_t* entries = w.entries.data() + size_t(l) * kMaxScan;
    double* xyz = w.xyz.data() + 3 * size_t(l) * kMaxScan;
    q[l] = xyz;
    m[l] = 0;
    if (l >= count) continue;
    const size_t cell = first + size_t(l);
    m[l] = g.block(cell, entries);
    const uint32_t b = g.cell_begin(cell), e = g.cell_end(cell);
    double* c0 = o[l];
    c0[0] = c0[1] = c0[2] = 0;
    for (uint32_t t = b; t < e; ++t)
      for (int c = 0; c < 3; ++c) c0[c] += g.at(t)[c];
    for (int c = 0; c < 3; ++c) c0[c] /= double(e - b);
    uint32_t* ids = w.ids.data() + size_t(l) * kMaxScan;
    for (int t = 0; t < m[l]; ++t) {
      const double* pt = g.at(entries[size_t(t)]);
      for (int c = 0; c < 3; ++c) xyz[3 * t + c] = pt[c] - c0[c];
      ids[size_t(t)] = g.id(entries[size_t(t)]);
    }
  }
  Patch f[kLanes];
  bool fitted[kLanes];
  fit_patches<kLanes>(q, m, pr, f, fitted);
  for (int l = 0; l < count; ++l) {
    const size_t cell = first + size_t(l);
    const uint32_t* entries = w.entries.data() + size_t(l) * kMaxScan;
    uint32_t* ids = w.ids.data() + size_t(l) * kMaxScan;
    const uint32_t b = g.cell_begin(cell), e = g.cell_end(cell);
    // Orientation neighbours: the cell's first point (smallest stored index) takes the nearest
    // decoded points of the block; every later point of the cell the cell's earlier points, latest
    // first, then the first point's list (they are decoded before it, and as near as the cell).
    uint32_t first_near[kNear];
    const uint8_t quality = fitted[l] ? quality_class(f[l].err2, s) : 0;
    for (uint32_t t = b; t < e; ++t) {
      Pred& out = preds[g.id(t)];
      out = Pred::none();
      out.group = uint32_t(cell);
      const double* pt = g.at(t);
      const uint32_t self = g.id(t);
      if (t == b) {
        for (int u = 0; u < m[l]; ++u) {
          if (ids[size_t(u)] >= self) continue;  // not read by nearest()
          const double* pu = g.at(entries[size_t(u)]);
          const double ex = pu[0] - pt[0], ey = pu[1] - pt[1], ez = pu[2] - pt[2];
          w.d2[size_t(u)] = ex * ex + ey * ey + ez * ez;
        }
        nearest(ids, w.d2.data(), m[l], self, out.near);
        for (int u = 0; u < kNear; ++u) first_near[u] = out.near[u];
      } else {
        int u = 0;
        for (uint32_t r = t; r > b && u < kNear;) out.near[u++] = g.id(--r);
        for (int v = 0; u < kNear; ++v) out.near[u++] = first_near[v];
      }
      if (!fitted[l]) continue;
      const double d[3] = {pt[0] - o[l][0], pt[1] - o[l][1], pt[2] - o[l][2]};
      patch_normal(f[l], d, out.n);
      out.ok = 1;
      out.quality = quality;
    }
  }
}

// Returns the number of patch groups (grid cells with kCell, else 0).
size_t predict_all(const double* pos, const uint8_t* usable, size_t n, int k, Predictor pr, double s, double h,
                   int threads, Pred* preds) {
  Grid g;
  g.build(pos, usable, n, h);
  threads = std::max(1, threads);
  if (n < 4096) threads = 1;
  std::vector<std::unique_ptr<Workspace>> ws;
  for (int t = 0; t < threads; ++t) ws.push_back(std::make_unique<Workspace>());
  // nothing in the loops allocates (every buffer is sized above), so nothing throws in the region
  (void)threads;  // read by the pragmas only, which a build without OpenMP ignores
  if (pr == kCell) {
    const int64_t cells = int64_t(g.cells());
    const Predictor fit = kQuadric;
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads)
    for (int64_t c = 0; c < cells; c += kLanes) {
#ifdef _OPENMP
      const int t = omp_get_thread_num();
#else
      const int t = 0;
#endif
      predict_cells(g, size_t(c), int(std::min<int64_t>(kLanes, cells - c)), fit, s, *ws[size_t(t)], preds);
    }
    for (size_t i = 0; i < n; ++i)  // the points in no cell
      if (!usable[i]) preds[i] = Pred::none();
    return g.cells();
  }
#pragma omp parallel for schedule(dynamic, 2048) num_threads(threads)
  for (int64_t i = 0; i < int64_t(n); ++i) {
#ifdef _OPENMP
    const int t = omp_get_thread_num();
#else
    const int t = 0;
#endif
    predict_point(g, pos, usable, size_t(i), k, pr, s, *ws[size_t(t)], preds[size_t(i)]);
  }
  return 0;
}

void unit_float(const double r[3], float out[3]) {
  const double l = std::sqrt(dot(r, r));
  for (int c = 0; c < 3; ++c) out[c] = float(r[c] / l);
}
void reconstruct(const double P[3], const double t1[3], const double t2[3], int64_t a, int64_t b, double s, float out[3]) {
  double r[3];
  for (int c = 0; c < 3; ++c) r[c] = P[c] + (double(a) * s) * t1[c] + (double(b) * s) * t2[c];
  unit_float(r, out);
}

void face_frame(int f, double P[3], double t1[3], double t2[3]) {
  P[0] = P[1] = P[2] = 0;
  P[f >> 1] = (f & 1) ? -1 : 1;
  basis(P, t1, t2);
}

struct Models {
  Bit valid[2], flip[kFlipCtx], zero[kQuality][kActivity], escape[kQuality], raw;
  IntModel a[kQuality][kActivity], b[kQuality][kActivity][3], ea, eb;
  Bit face[8];
};

// What the sequential pass needs at point i: the oriented prediction and the contexts.
struct Context {
  double P[3];
  int flip_ctx, ctx_q, ctx_a;
};

struct State {
  std::vector<float> normals;     // decoded, stored order
  std::vector<uint8_t> valid;     // decoded normal valid
  std::vector<uint16_t> mag;      // |a| + |b| of the coded cell, capped
  double last[3] = {0, 0, 1};
  bool have_last = false;
  // per patch: the sum of (decoded - predicted) over its points decoded so far, and their count
  std::vector<double> bias;
  std::vector<uint32_t> seen;
  State(size_t n, size_t groups) : normals(3 * n), valid(n), mag(n), bias(3 * groups), seen(groups) {}
};

// The points of one patch share its fitting error: the mean of the residuals seen so far in the
// patch (shrunk towards zero while few) corrects the prediction of the next one.
constexpr double kBiasShrink = 1.0;
void correct(const State& st, const Pred& p, const double P0[3], double P[3]) {
  for (int c = 0; c < 3; ++c) P[c] = P0[c];
  if (p.group >= st.seen.size() || st.seen[p.group] == 0) return;
  const double w = 1 / (double(st.seen[p.group]) + kBiasShrink);
  double q[3];
  for (int c = 0; c < 3; ++c) q[c] = P0[c] + w * st.bias[3 * size_t(p.group) + size_t(c)];
  if (normalize(q))
    for (int c = 0; c < 3; ++c) P[c] = q[c];
}
void learn(State& st, const Pred& p, const double P0[3], const float D[3]) {
  if (p.group >= st.seen.size()) return;
  const double d[3] = {double(D[0]), double(D[1]), double(D[2])};
  if (!(dot(d, P0) > 0.9)) return;  // an escape or a flip: not this patch's error
  for (int c = 0; c < 3; ++c) st.bias[3 * size_t(p.group) + size_t(c)] += d[c] - P0[c];
  ++st.seen[p.group];
}

void orient(const Pred& p, size_t i, const State& st, Context& cx) {
  double sum[3] = {0, 0, 0}, S = 0;
  int cnt = 0, cnt4 = 0;
  uint32_t act = 0;
  for (int t = 0; t < kNear; ++t) {
    const uint32_t j = p.near[t];
    if (j >= i || !st.valid[j]) continue;  // (no neighbour: ~0)
    const double nj[3] = {double(st.normals[3 * size_t(j)]), double(st.normals[3 * size_t(j) + 1]),
                          double(st.normals[3 * size_t(j) + 2])};
    for (int c = 0; c < 3; ++c) sum[c] += nj[c];
    if (p.ok) S += dot(p.n, nj);
    ++cnt;
    if (cnt4 < 4) {
      act += st.mag[j];
      ++cnt4;
    }
  }
  if (cnt4 > 0) act = (act * 4 + uint32_t(cnt4) / 2) / uint32_t(cnt4);
  else if (i > 0) act = 4u * st.mag[i - 1];
  cx.ctx_a = image::bucket(act);
  cx.ctx_q = p.ok ? p.quality : kQuality - 1;
  if (!p.ok) {
    cx.flip_ctx = 4;
    if (cnt > 0 && normalize(sum)) {
      for (int c = 0; c < 3; ++c) cx.P[c] = sum[c];
    } else {
      for (int c = 0; c < 3; ++c) cx.P[c] = st.last[c];
    }
    return;
  }
  for (int c = 0; c < 3; ++c) cx.P[c] = p.n[c];
  double sign = 0;
  if (cnt > 0) {
    sign = S;
    cx.flip_ctx = std::fabs(S) > 0.5 * cnt ? 0 : 1;
  } else if (st.have_last) {
    sign = dot(p.n, st.last);
    cx.flip_ctx = 2;
  } else {
    cx.flip_ctx = 3;
  }
  if (sign < 0)
    for (int c = 0; c < 3; ++c) cx.P[c] = -cx.P[c];
}

// After the flip decision: P0 the oriented prediction, cx.P it corrected by the patch's bias, and
// the tangent frame of cx.P.
void aim(const State& st, const Pred& p, bool flip, Context& cx, double P0[3]) {
  for (int c = 0; c < 3; ++c) P0[c] = flip ? -cx.P[c] : cx.P[c];
  correct(st, p, P0, cx.P);
}
void frame(const State& st, const Pred& p, bool flip, Context& cx, double P0[3], double t1[3], double t2[3]) {
  aim(st, p, flip, cx, P0);
  basis(cx.P, t1, t2);
}

void write_header(std::vector<uint8_t>& out, Predictor pr, int k, double s, double declared, double h) {
  out.assign({kVersion, uint8_t(pr), uint8_t(k), 0});
  put_f64(out, s);
  put_f64(out, declared);
  put_f64(out, h);
}

// The cell (a, b) of u (lane l of v) in frame (P, t1, t2) whose decoded float32 value is within
// the bound (degrees, measured as uvc_angular_errors does): the nearest cell, else the first of
// its 8 neighbours that is. False when none is.
bool find_cell(const Normalized& v, int l, const double u[3], const double P[3], const double t1[3], const double t2[3],
               double s, double bound_deg, int64_t& a, int64_t& b, float dec[3], double& err_deg) {
  const double dn = dot(u, P);
  const double ga = dot(u, t1) / dn / s, gb = dot(u, t2) / dn / s;
  const double lim = 0x1p30;
  if (!(std::fabs(ga) < lim) || !(std::fabs(gb) < lim)) return false;
  const int64_t a0 = int64_t(std::nearbyint(ga)), b0 = int64_t(std::nearbyint(gb));
  static constexpr int kD[9][2] = {{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  for (const auto& d : kD) {
    a = a0 + d[0], b = b0 + d[1];
    reconstruct(P, t1, t2, a, b, s, dec);
    err_deg = error_deg(v, l, dec);
    if (err_deg <= bound_deg) return true;
  }
  return false;
}

}  // namespace

namespace {

// The stream for one neighbourhood size k (the cell-size target of the per-cell predictor).
Status encode_normals_k(const float* normals, size_t n, const std::vector<double>& positions,
                        const std::vector<uint8_t>& usable, const Params& params, int k, std::vector<uint8_t>& out,
                        double& max_error_deg) {
  const double bound_deg = params.max_error_deg;
  const double R = bound_deg * (kPi / 180) - kMarginRad;
  const double s = R > 0 ? std::sqrt(2.0) * R * (1 - 1e-9) : 1e-9;
  const Predictor pr = params.predictor == 0 ? kPlane : params.predictor == 1 ? kQuadric : kCell;
  const double h = choose_cell(positions.data(), usable.data(), n, k);
  std::unique_ptr<Pred[]> preds(new Pred[n]);
  const size_t groups = predict_all(positions.data(), usable.data(), n, k, pr, s, h, params.threads, preds.get());

  auto m = std::make_unique<Models>();
  State st(n, groups);
  RangeEncoder rc;
  double max_err = 0;  // degrees
  int prev_valid = 1;
  Normalized v;  // the inputs normalized kBatch at a time, as uvc_angular_errors reads them
  for (size_t i = 0; i < n; ++i) {
    const float* src = normals + 3 * i;
    float* dec = st.normals.data() + 3 * i;
    const int l = int(i % kBatch);
    if (l == 0) load_normalized(src, 12, int(std::min<size_t>(kBatch, n - i)), v);
    const double u[3] = {v.x[l], v.y[l], v.z[l]};
    const bool valid = v.valid[l] != 0;
    rc.encode(m->valid[prev_valid], valid);
    prev_valid = valid;
    if (!valid) {  // kept bit for bit
      for (int c = 0; c < 3; ++c) {
        put_raw(rc, f32_bits(src[c]), 32);
        dec[c] = src[c];
      }
      continue;
    }
    Context cx;
    orient(preds[i], i, st, cx);
    const bool flip = dot(u, cx.P) < 0;
    rc.encode(m->flip[cx.flip_ctx], flip);
    double P0[3], t1[3], t2[3];
    frame(st, preds[i], flip, cx, P0, t1, t2);
    int64_t a = 0, b = 0;
    double err = 0;
    bool escape = !(dot(u, cx.P) > 0.5) || !find_cell(v, l, u, cx.P, t1, t2, s, bound_deg, a, b, dec, err);
    const bool zero = !escape && a == 0 && b == 0;
    rc.encode(m->zero[cx.ctx_q][cx.ctx_a], zero);
    uint32_t mag = 0;
    if (!zero) {
      rc.encode(m->escape[cx.ctx_q], escape);
      if (!escape) {
        const int64_t aa = a < 0 ? -a : a;
        image::encode_int(rc, m->a[cx.ctx_q][cx.ctx_a], a);
        image::encode_int(rc, m->b[cx.ctx_q][cx.ctx_a][std::min<int64_t>(aa, 2)], b, a == 0);
        mag = uint32_t(std::min<int64_t>(aa + (b < 0 ? -b : b), 1024));
      } else {
        mag = 1024;
        // the cube face nearest u (within 54.7 degrees), else u itself in float32
        int axis = 0;
        for (int c = 1; c < 3; ++c)
          if (std::fabs(u[c]) > std::fabs(u[axis])) axis = c;
        const int f = 2 * axis + (u[axis] < 0);
        double F[3], f1[3], f2[3];
        face_frame(f, F, f1, f2);
        const bool raw = !find_cell(v, l, u, F, f1, f2, s, bound_deg, a, b, dec, err);
        rc.encode(m->raw, raw);
        if (raw) {
          for (int c = 0; c < 3; ++c) {
            dec[c] = float(u[c]);
            put_raw(rc, f32_bits(dec[c]), 32);
          }
          err = error_deg(v, l, dec);
        } else {
          rc.encode(m->face[0], f >> 2);
          rc.encode(m->face[1 + (f >> 2)], (f >> 1) & 1);
          rc.encode(m->face[3 + (f >> 1)], f & 1);
          image::encode_int(rc, m->ea, a);
          image::encode_int(rc, m->eb, b);
        }
      }
    }
    st.mag[i] = uint16_t(mag);
    st.valid[i] = 1;
    for (int c = 0; c < 3; ++c) st.last[c] = double(dec[c]);
    st.have_last = true;
    learn(st, preds[i], P0, dec);
    max_err = std::max(max_err, err);
  }
  max_error_deg = max_err;
  write_header(out, pr, k, s, max_error_deg, h);
  append_body(out, rc.finish());
  return Status::success();
}

}  // namespace

Status encode_normals(const float* normals, size_t n, const std::vector<double>& positions,
                      const std::vector<uint8_t>& usable, const Params& params, std::vector<uint8_t>& out,
                      double& max_error_deg) {
  if (params.neighbours > 0)
    return encode_normals_k(normals, n, positions, usable, params, std::max(kMinK, std::min(kMaxK, params.neighbours)),
                            out, max_error_deg);
  // Model no more than the scene needs: a noisy scan wants large patches (its noise averages out),
  // a clean or finely detailed one small patches (curvature varies within a large one). The
  // stream carries k, so the encoder tries both and keeps the smaller (docs/cloud-codec.md,
  // "The neighbourhood, per cloud": k 16 against 48 on the bunny and on the generated scan).
  if (n <= kSearchWhole) {
    UVC_TRY(encode_normals_k(normals, n, positions, usable, params, kDefaultK, out, max_error_deg));
    std::vector<uint8_t> small;
    double small_max = 0;
    UVC_TRY(encode_normals_k(normals, n, positions, usable, params, kSmallK, small, small_max));
    if (small.size() < out.size()) {
      out.swap(small);
      max_error_deg = small_max;
    }
    return Status::success();
  }
  // A large cloud decides on samples: kSamples runs of n / 32 consecutive stored points, spread
  // over the stored order (spatially compact runs in the reordered order, so at the cloud's own
  // density), each coded alone with both k; the full cloud is then coded once (about 1.25 times
  // the work of one k instead of 2).
  const size_t run = n / 32;
  size_t bytes[2] = {0, 0};
  std::vector<double> pos;
  std::vector<uint8_t> use, part;
  for (int r = 0; r < kSamples; ++r) {
    const size_t first = size_t(r) * (n - run) / (kSamples - 1);
    pos.assign(positions.begin() + 3 * first, positions.begin() + 3 * (first + run));
    use.assign(usable.begin() + first, usable.begin() + first + run);
    for (int c = 0; c < 2; ++c) {
      double ignored = 0;
      UVC_TRY(encode_normals_k(normals + 3 * first, run, pos, use, params, c ? kSmallK : kDefaultK, part, ignored));
      bytes[c] += part.size();
    }
  }
  return encode_normals_k(normals, n, positions, usable, params, bytes[1] < bytes[0] ? kSmallK : kDefaultK, out,
                          max_error_deg);
}

Status decode_normals(const uint8_t* data, size_t size, size_t n, const std::vector<double>& positions,
                      const std::vector<uint8_t>& usable, int threads, std::vector<float>& normals,
                      double& max_error_deg) {
  if (size < kHeader) return fail(UVC_ERROR_TRUNCATED, "cloud normals: the stream is shorter than its header");
  if (data[0] != kVersion) return fail(UVC_ERROR_UNSUPPORTED, "cloud normals: unknown stream version " + std::to_string(data[0]));
  const int k = data[2];
  if (data[1] > kCell || k < kMinK || k > kMaxK || data[3] != 0)
    return fail(UVC_ERROR_CORRUPT, "cloud normals: bad header (predictor, neighbours or flags)");
  const Predictor pr = Predictor(data[1]);
  const double s = load_f64(data + 4), h = load_f64(data + 20);
  max_error_deg = load_f64(data + 12);
  if (!(s >= 1e-9 && s <= 5) || !(h > 0) || !std::isfinite(h) || !(max_error_deg >= 0 && max_error_deg <= 180))
    return fail(UVC_ERROR_CORRUPT, "cloud normals: bad header (grid step, cell size or declared error)");
  size_t body = 0;
  if (!body_fits(data, size, kHeader, body)) return fail(UVC_ERROR_TRUNCATED, "cloud normals: the stream's size does not match its bytes");
  // every point costs 3 decisions at least (valid, flip, zero cell; an invalid one 1 and 96 bits)
  if (3 * uint64_t(n) > uint64_t(body) * kMaxDecisionsPerByte || positions.size() != 3 * n || usable.size() != n)
    return fail(UVC_ERROR_CORRUPT, "cloud normals: the stream is too short for " + std::to_string(n) + " points");
  std::unique_ptr<Pred[]> preds(new Pred[n]);
  const size_t groups = predict_all(positions.data(), usable.data(), n, k, pr, s, h, threads, preds.get());
  auto m = std::make_unique<Models>();
  State st(n, groups);
  Decoder rd(data + kHeader + 8, body);
  int prev_valid = 1;
  for (size_t i = 0; i < n; ++i) {
    float* dec = st.normals.data() + 3 * i;
    const int valid = rd.decode(m->valid[prev_valid]);
    prev_valid = valid;
    if (!valid) {
      for (int c = 0; c < 3; ++c) dec[c] = f32_from(uint32_t(get_raw(rd, 32)));
      if (!rd.ok()) break;
      continue;
    }
    Context cx;
    orient(preds[i], i, st, cx);
    double P0[3], t1[3], t2[3];
    aim(st, preds[i], rd.decode(m->flip[cx.flip_ctx]), cx, P0);
    uint32_t mag = 0;
    if (rd.decode(m->zero[cx.ctx_q][cx.ctx_a])) {
      // cell (0, 0): P + 0 t1 + 0 t2 is P itself where no coordinate of P is zero (a zero's sign
      // could change), so the frame is needed only then
      if (cx.P[0] != 0 && cx.P[1] != 0 && cx.P[2] != 0) {
        unit_float(cx.P, dec);
      } else {
        basis(cx.P, t1, t2);
        reconstruct(cx.P, t1, t2, 0, 0, s, dec);
      }
    } else if (!rd.decode(m->escape[cx.ctx_q])) {
      basis(cx.P, t1, t2);
      int64_t a, b;
      decode_int(rd, m->a[cx.ctx_q][cx.ctx_a], a);
      const int64_t aa = a < 0 ? -a : a;
      decode_int(rd, m->b[cx.ctx_q][cx.ctx_a][std::min<int64_t>(aa, 2)], b, a == 0);
      reconstruct(cx.P, t1, t2, a, b, s, dec);
      mag = uint32_t(std::min<int64_t>(aa + (b < 0 ? -b : b), 1024));
    } else {
      mag = 1024;
      if (rd.decode(m->raw)) {
        for (int c = 0; c < 3; ++c) dec[c] = f32_from(uint32_t(get_raw(rd, 32)));
      } else {
        const int hi = rd.decode(m->face[0]);
        const int mid = rd.decode(m->face[1 + hi]);
        const int f = (hi << 2) | (mid << 1) | rd.decode(m->face[3 + ((hi << 1) | mid)]);
        if (f > 5) return fail(UVC_ERROR_CORRUPT, "cloud normals: bad face at point " + std::to_string(i));
        int64_t a, b;
        decode_int(rd, m->ea, a);
        decode_int(rd, m->eb, b);
        double F[3], f1[3], f2[3];
        face_frame(f, F, f1, f2);
        reconstruct(F, f1, f2, a, b, s, dec);
      }
    }
    if (!rd.ok()) break;
    st.mag[i] = uint16_t(mag);
    st.valid[i] = 1;
    for (int c = 0; c < 3; ++c) st.last[c] = double(dec[c]);
    st.have_last = true;
    learn(st, preds[i], P0, dec);
  }
  if (!rd.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud normals: the stream ends early");
  normals = std::move(st.normals);
  return Status::success();
}

}  // namespace uvc::detail::cloud
