// uvcodec._core: libuvc's public C API (uvc.h) for Python. uvcodec/__init__.py turns array-likes
// into the arrays these functions take; here each call checks its arrays, releases the GIL for the
// C call and turns a failure into uvcodec.Error (a ValueError with the library's code and message).
// Nothing is copied: vectors are read where numpy holds them, results are written into arrays and
// bytes objects allocated before the call.
#include <uvc/uvc.h>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <omp.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace nb = nanobind;

namespace {

// (N, 3) float32 with packed xyz in each row; rows may be any stride >= 3 floats apart.
using Vectors = nb::ndarray<const float, nb::ndim<2>, nb::device::cpu>;
using VectorsOut = nb::ndarray<float, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Bytes = nb::ndarray<const uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Indices = nb::ndarray<uint64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// Raises uvcodec.Error(code, message). Needs the GIL.
[[noreturn]] void raise(uvc_code code, const std::string& message) {
  nb::object cls = nb::module_::import_("uvcodec._errors").attr("Error");
  nb::object e = cls(int(code), message);
  PyErr_SetObject(cls.ptr(), e.ptr());
  throw nb::python_error();
}

void check(uvc_code code, const uvc_status& st) {
  if (code != UVC_OK) raise(code, st.message);
}

// The row stride in bytes of an (N, 3) array of packed float triplets.
size_t row_stride(const Vectors& v) {
  if (v.shape(1) != 3) raise(UVC_ERROR_ARGUMENT, "vectors must have shape (N, 3)");
  if (v.shape(0) < 2) return 3 * sizeof(float);
  if (v.stride(1) != 1 || v.stride(0) < 3) raise(UVC_ERROR_ARGUMENT, "each row of the vectors must hold 3 packed float32 values");
  return size_t(v.stride(0)) * sizeof(float);
}

// libgomp cannot start threads in a process forked after it started some (a multiprocessing "fork"
// pool): such a child hangs at its first parallel region. So a child forked after a call that may
// have run threads runs every call on one thread.
std::atomic<bool> g_threads_used{false}, g_forked_child{false};

uint32_t effective_threads(uint32_t threads) {
  if (g_forked_child.load()) return 1;
  if (threads != 1) g_threads_used.store(true);
  return threads;
}

// SEAM (decode threads): today's uvc_inspect, uvc_decode and uvc_file_order run with OpenMP's
// default team size, which belongs to the calling thread; set it for the call, as libuvc's encoder
// does with params.threads. Becomes the decode params' thread count when that entry point lands.
struct ThreadCount {
  int saved;
  explicit ThreadCount(uint32_t threads) : saved(omp_get_max_threads()) {
    threads = effective_threads(threads);
    if (threads > 0) omp_set_num_threads(int(threads));
  }
  ~ThreadCount() { omp_set_num_threads(saved); }
};

// Releases the GIL for a C call, and adds the call's time to this thread's total: the benchmark
// (python/bench/overhead.py) reads it to tell the module's own time from the library's.
thread_local double t_c_seconds = 0;

struct CCall {
  nb::gil_scoped_release unlocked;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~CCall() { t_c_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

// The encoder's parameters from the options dict built by uvcodec.encode (names as in the CLI).
uvc_encode_params params_from(const nb::dict& o) {
  uvc_encode_params p;
  uvc_encode_params_init(&p);
  p.quantizer = nb::cast<uint32_t>(o["quantizer"]);
  p.bits = nb::cast<uint32_t>(o["bits"]);
  p.window_bits = nb::cast<int32_t>(o["window_bits"]);
  p.mapping = nb::cast<bool>(o["mapping"]) ? 1 : 0;
  p.precise = nb::cast<bool>(o["precise"]) ? 1 : 0;
  p.margin = nb::cast<double>(o["margin"]);
  p.invalid_policy = nb::cast<bool>(o["keep_invalid"]) ? UVC_INVALID_KEEP : UVC_INVALID_REJECT;
  p.threads = effective_threads(nb::cast<uint32_t>(o["threads"]));
  p.max_error_deg = nb::cast<double>(o["max_error"]);
  return p;
}

nb::bytes encode(const Vectors& xyz, const nb::dict& options, std::optional<Indices> permutation) {
  const size_t n = xyz.shape(0), stride = row_stride(xyz);
  const uvc_encode_params p = params_from(options);
  if (permutation && permutation->shape(0) != n) raise(UVC_ERROR_ARGUMENT, "the permutation must hold one index per vector");
  uvc_status st;
  size_t written = 0;
  const size_t bound = uvc_encode_bound(n, &p);
  if (bound == 0) {  // invalid parameters: the encoder names which
    unsigned char none[1];
    check(uvc_encode(xyz.data(), n, stride, &p, none, 0, &written, nullptr, &st), st);
    raise(UVC_ERROR_ARGUMENT, "invalid encoding parameters");
  }
  // The file is written straight into the bytes object, then the object is shrunk to its size.
  PyObject* out = PyBytes_FromStringAndSize(nullptr, Py_ssize_t(bound));
  if (!out) throw nb::python_error();
  nb::object keep = nb::steal(out);
  uvc_code code;
  {
    CCall call;
    code = uvc_encode(xyz.data(), n, stride, &p, PyBytes_AS_STRING(out), bound, &written, permutation ? permutation->data() : nullptr, &st);
  }
  check(code, st);
  keep.release();
  if (_PyBytes_Resize(&out, Py_ssize_t(written)) != 0) throw nb::python_error();
  return nb::steal<nb::bytes>(out);
}

uvc_info inspect(const Bytes& src, uint32_t threads) {
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    ThreadCount t(threads);
    code = uvc_inspect(src.data(), src.shape(0), &info, &st);
  }
  check(code, st);
  return info;
}

// SEAM (names): the words `uvc stat --json` prints for these fields (tools/uvc/commands.cpp), until
// the library exports them.
const char* quantizer_name(uint32_t q) { return q == UVC_QUANTIZER_OCT ? "oct" : q == UVC_QUANTIZER_SF ? "sf" : q == UVC_QUANTIZER_RINGS ? "rings" : "?"; }
const char* codec_name(uint32_t c) { return c == UVC_CODEC_FIXED_RATE ? "fixed-rate" : c == UVC_CODEC_ORDER_FREE ? "order-free" : "unknown"; }
const char* layout_name(uint32_t l) { return l == 0 ? "set" : "unknown"; }

// What `uvc stat --json` prints about a file, same keys, same order, same values ("file" aside).
nb::dict info(const Bytes& src) {
  const uvc_info i = inspect(src, 0);
  nb::dict d;
  d["format_version"] = std::to_string(i.format_major) + "." + std::to_string(i.format_minor);
  d["layout"] = layout_name(i.layout);
  d["codec"] = codec_name(i.codec);
  d["count"] = i.count;
  d["invalid_count"] = i.invalid_count;
  d["quantizer"] = quantizer_name(i.quantizer);
  d["bits"] = i.bits;
  d["mapping"] = bool(i.mapping);
  d["margin"] = i.margin;
  d["window_bits"] = i.window_bits;
  d["windows"] = i.windows;
  d["nonempty_windows"] = i.nonempty_windows;
  d["file_bytes"] = i.file_size;
  d["bits_per_vector"] = i.bits_per_vector;
  d["compression_ratio"] = i.bits_per_vector > 0 ? 96.0 / i.bits_per_vector : 0.0;
  d["declared_max_error_deg"] = i.max_error_deg;
  return d;
}

// The file's vectors in a new numpy array (which owns its memory): uvc_inspect for the count, then
// uvc_decode, as a C caller of a file of unknown size does.
nb::object decode(const Bytes& src, uint32_t threads) {
  const uvc_info i = inspect(src, threads);
  nb::object out = nb::module_::import_("numpy").attr("empty")(nb::make_tuple(i.count, 3), "float32");
  VectorsOut xyz = nb::cast<VectorsOut>(out);
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    ThreadCount t(threads);
    code = uvc_decode(src.data(), src.shape(0), xyz.data(), 3 * sizeof(float), xyz.shape(0), &st);
  }
  check(code, st);
  return out;
}

void file_order(const Bytes& src, const Vectors& xyz, Indices& permutation, uint32_t threads) {
  const size_t n = xyz.shape(0), stride = row_stride(xyz);
  if (permutation.shape(0) != n) raise(UVC_ERROR_ARGUMENT, "the permutation must hold one index per vector");
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    ThreadCount t(threads);
    code = uvc_file_order(src.data(), src.shape(0), xyz.data(), n, stride, permutation.data(), &st);
  }
  check(code, st);
}

// ---- the benchmark's C side (python/bench/overhead.py) ---------------------------------------
// The same C calls as encode() and decode() above, with the same allocations, timed here in C++:
// what a C++ caller pays. The difference from the same calls timed in Python is the module's cost.

template <class F>
std::vector<double> time_runs(int runs, F&& f) {
  std::vector<double> s;
  nb::gil_scoped_release unlocked;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return s;
}

nb::list as_list(const std::vector<double>& v) {
  nb::list l;
  for (double x : v) l.append(x);
  return l;
}

nb::list time_encode(const Vectors& xyz, const nb::dict& options, int runs) {
  const size_t n = xyz.shape(0), stride = row_stride(xyz);
  const uvc_encode_params p = params_from(options);
  uvc_code code = UVC_OK;
  uvc_status st;
  const auto s = time_runs(runs, [&] {
    const size_t bound = uvc_encode_bound(n, &p);
    std::unique_ptr<unsigned char[]> out(new unsigned char[bound]);
    size_t written = 0;
    code = uvc_encode(xyz.data(), n, stride, &p, out.get(), bound, &written, nullptr, &st);
  });
  check(code, st);
  return as_list(s);
}

nb::list time_decode(const Bytes& src, uint32_t threads, int runs) {
  uvc_code code = UVC_OK;
  uvc_status st;
  const auto s = time_runs(runs, [&] {
    ThreadCount t(threads);
    uvc_info i;
    i.struct_size = sizeof i;
    if ((code = uvc_inspect(src.data(), src.shape(0), &i, &st)) != UVC_OK) return;
    std::unique_ptr<float[]> out(new float[size_t(i.count) * 3]);
    code = uvc_decode(src.data(), src.shape(0), out.get(), 3 * sizeof(float), size_t(i.count), &st);
  });
  check(code, st);
  return as_list(s);
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "libuvc's C API, as used by the uvcodec package (call uvcodec's functions, not these)";
  pthread_atfork(nullptr, nullptr, [] {
    if (g_threads_used.load()) g_forked_child.store(true);
  });
  // SEAM (version): from the header's macros until the library exports its version string.
  m.attr("__version__") = std::to_string(UVC_VERSION_MAJOR) + "." + std::to_string(UVC_VERSION_MINOR) + "." + std::to_string(UVC_VERSION_PATCH);
  m.attr("FORMAT_VERSION") = std::to_string(UVC_FORMAT_MAJOR) + "." + std::to_string(UVC_FORMAT_MINOR);
  // The codes by their names in uvc.h (UVC_ERROR_ dropped), for uvcodec.Code.
  nb::dict codes;
  codes["OK"] = int(UVC_OK);
  codes["ARGUMENT"] = int(UVC_ERROR_ARGUMENT);
  codes["INPUT"] = int(UVC_ERROR_INPUT);
  codes["BUFFER_TOO_SMALL"] = int(UVC_ERROR_BUFFER_TOO_SMALL);
  codes["NOT_UVC"] = int(UVC_ERROR_NOT_UVC);
  codes["TRUNCATED"] = int(UVC_ERROR_TRUNCATED);
  codes["CORRUPT"] = int(UVC_ERROR_CORRUPT);
  codes["VERSION"] = int(UVC_ERROR_VERSION);
  codes["UNSUPPORTED"] = int(UVC_ERROR_UNSUPPORTED);
  codes["BOUND"] = int(UVC_ERROR_BOUND);
  codes["MEMORY"] = int(UVC_ERROR_MEMORY);
  m.attr("CODES") = codes;
  nb::dict quantizers;
  quantizers[quantizer_name(UVC_QUANTIZER_OCT)] = int(UVC_QUANTIZER_OCT);
  quantizers[quantizer_name(UVC_QUANTIZER_SF)] = int(UVC_QUANTIZER_SF);
  m.attr("QUANTIZERS") = quantizers;
  m.def("code_string", [](int code) { return std::string(uvc_code_string(uvc_code(code))); }, nb::arg("code"));
  m.def("encode", &encode, nb::arg("xyz").noconvert(), nb::arg("options"), nb::arg("permutation").noconvert().none());
  m.def("info", &info, nb::arg("data").noconvert());
  m.def("decode", &decode, nb::arg("data").noconvert(), nb::arg("threads"));
  m.def("file_order", &file_order, nb::arg("data").noconvert(), nb::arg("xyz").noconvert(), nb::arg("permutation").noconvert(),
        nb::arg("threads"));
  m.def("_c_seconds", [] { return std::exchange(t_c_seconds, 0.0); }, "seconds this thread spent in libuvc calls since the last call");
  m.def("_time_encode", &time_encode, nb::arg("xyz").noconvert(), nb::arg("options"), nb::arg("runs"));
  m.def("_time_decode", &time_decode, nb::arg("data").noconvert(), nb::arg("threads"), nb::arg("runs"));
}
