// uvc.h promises that every function is reentrant. Eight threads at once encode, inspect, decode
// and recompute the file order, each on its own buffers (both codecs, both quantizers), and all of
// them also decode one shared file; every result must equal the one the same call gave alone on
// the main thread. CI runs this test under ThreadSanitizer too (.ci/run).
//
// Under ThreadSanitizer (__SANITIZE_THREAD__) every OpenMP region runs on one thread, deliberately:
// libgomp is not instrumented, so TSan cannot see the synchronization inside an OpenMP team and
// would report its workers' accesses as races (false positives). So there the encodes ask for
// threads = 1 and every thread, the main one included, sets its OpenMP default to 1 (what decode
// and file order use); each call then runs on the thread that made it, and what TSan checks is the
// library's own state shared between calls. The normal build keeps the thread counts below, so
// there the eight threads also run the larger jobs' parallel regions side by side.
#include "support/vectors.hpp"

#include <gtest/gtest.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <atomic>
#include <cstring>
#include <string>
#include <thread>

using namespace uvc::test;

namespace {

#ifdef __SANITIZE_THREAD__
constexpr bool kOneThreadRegions = true;  // see the top of this file
#else
constexpr bool kOneThreadRegions = false;
#endif
constexpr int kThreads = 8;
constexpr int kRounds = 3;

// Under TSan, OpenMP regions of this thread run on one thread (see the top of this file).
void one_thread_regions() {
#ifdef _OPENMP
  if (kOneThreadRegions) omp_set_num_threads(1);
#endif
}

struct Job {
  std::vector<float> xyz;
  uvc_encode_params params;
  // what the calls give on the main thread, alone
  Encoded expected;
  std::vector<float> decoded;
};

Job make_job(int t) {
  Job j;
  // Jobs 6 and 7 are above the library's one-thread threshold (32768 vectors).
  const size_t n = t >= 6 ? 40000 : 500 + 300 * size_t(t);
  j.xyz = uniform_vectors(n, 1000 + uint64_t(t));
  if (t % 4 == 1) j.xyz[3 * 7] = std::nanf("");  // an invalid vector, kept
  j.params = params(t % 2 ? UVC_QUANTIZER_SF : UVC_QUANTIZER_OCT, 12 + uint32_t(t));
  j.params.invalid_policy = UVC_INVALID_KEEP;
  if (t % 4 >= 2) j.params.max_error_deg = 0.05 * (t + 1);  // order-free
  j.params.threads = kOneThreadRegions ? 1 : uint32_t(t % 3);  // 0: OpenMP's default
  j.expected = encode(j.xyz, j.params);
  return j;
}

// One worker's calls; returns what differed, empty when nothing did.
std::string work(const Job& j, const Job& shared) {
  std::string bad;
  const Encoded e = encode(j.xyz, j.params);
  if (e.code != UVC_OK) bad += "encode: " + e.message + "; ";
  if (e.bytes != j.expected.bytes) bad += "encoded bytes differ; ";
  if (e.perm != j.expected.perm) bad += "permutation differs; ";
  if (std::memcmp(&e.info, &j.expected.info, sizeof e.info) != 0) bad += "inspect differs; ";
  uvc_code c;
  if (decode(j.expected.bytes, &c) != j.decoded || c != UVC_OK) bad += "decode differs; ";
  if (decode(shared.expected.bytes, &c) != shared.decoded || c != UVC_OK) bad += "decode of the shared file differs; ";
  std::vector<uint64_t> order(j.expected.perm.size());
  uvc_status st{};
  const size_t n = j.xyz.size() / 3;
  if (uvc_file_order(j.expected.bytes.data(), j.expected.bytes.size(), j.xyz.data(), n, 12, order.data(), &st) != UVC_OK ||
      order != j.expected.perm)
    bad += std::string("file order differs: ") + st.message + "; ";
  return bad;
}

TEST(concurrency, EightThreadsEncodeInspectDecode) {
  one_thread_regions();
  std::vector<Job> jobs;
  for (int t = 0; t < kThreads; ++t) {
    jobs.push_back(make_job(t));
    Job& j = jobs.back();
    ASSERT_EQ(j.expected.code, UVC_OK) << "job " << t << ": " << j.expected.message;
    uvc_code c;
    j.decoded = decode(j.expected.bytes, &c);
    ASSERT_EQ(c, UVC_OK) << "job " << t;
    ASSERT_EQ(j.expected.info.codec, t % 4 >= 2 ? UVC_CODEC_ORDER_FREE : UVC_CODEC_FIXED_RATE) << "job " << t;
  }
  std::vector<std::string> failures(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      one_thread_regions();
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();  // start together
      for (int r = 0; r < kRounds; ++r) failures[size_t(t)] += work(jobs[size_t(t)], jobs[0]);
    });
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(failures[size_t(t)], "") << "thread " << t;
}

}  // namespace
