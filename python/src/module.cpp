// uvcodec._core: libuvc's public C API (uvc.h) for Python. uvcodec/__init__.py turns array-likes
// into the arrays these functions take; here each call checks its arrays, releases the GIL for the
// C call and turns a failure into uvcodec.Error (a ValueError with the library's code and message).
// Nothing is copied: vectors are read where numpy holds them, results are written into arrays and
// bytes objects allocated before the call. pybind11 (python/CMakeLists.txt says why) takes plain
// py::array arguments, which it never converts; vectors_of() and friends check them.
// This file: sets (layout 0) and the module itself; image.cpp and cloud.cpp: the other layouts.
#include "core.hpp"

#include <pthread.h>

#include <memory>
#include <utility>
#include <vector>

using namespace uvcodec_py;

namespace {

// The arrays uvcodec/__init__.py passes, checked here and read in place (py::array never converts):
// (N, 3) float32 with packed xyz in each row, rows any stride >= 3 floats apart (a[:, :3] of a
// wider array); bytes as a C-contiguous uint8 array; a permutation as a writable uint64 array.
struct Vectors {
  const float* data;
  size_t n, stride;  // stride in bytes
};

Vectors vectors_of(const py::array& a) {
  if (!py::isinstance<py::array_t<float>>(a) || a.ndim() != 2 || a.shape(1) != 3)
    raise(UVC_ERROR_ARGUMENT, "vectors must be a float32 array of shape (N, 3)");
  const size_t n = size_t(a.shape(0));
  const py::ssize_t f = sizeof(float);
  const bool packed = a.strides(1) == f && a.strides(0) >= 3 * f && a.strides(0) % f == 0;
  const bool aligned = reinterpret_cast<uintptr_t>(a.data()) % alignof(float) == 0;
  if ((n >= 2 && !(packed && aligned)) || (n == 1 && (a.strides(1) != f || !aligned)))
    raise(UVC_ERROR_ARGUMENT, "each row of the vectors must hold 3 packed float32 values");
  return {static_cast<const float*>(a.data()), n, n >= 2 ? size_t(a.strides(0)) : 3 * sizeof(float)};
}

uint64_t* indices_of(py::handle h, size_t n) {
  if (!py::isinstance<py::array_t<uint64_t>>(h)) raise(UVC_ERROR_ARGUMENT, "the permutation must be a uint64 array");
  py::array a = py::reinterpret_borrow<py::array>(h);
  if (a.ndim() != 1 || !(a.flags() & py::array::c_style) || !a.writeable())
    raise(UVC_ERROR_ARGUMENT, "the permutation must be a writable contiguous uint64 array");
  if (size_t(a.shape(0)) != n) raise(UVC_ERROR_ARGUMENT, "the permutation must hold one index per vector");
  return static_cast<uint64_t*>(a.mutable_data());
}

// The encoder's parameters from the options dict built by uvcodec.encode (names as in the CLI).
uvc_encode_params params_from(const py::dict& o) {
  uvc_encode_params p;
  uvc_encode_params_init(&p);
  p.quantizer = o["quantizer"].cast<uint32_t>();
  p.bits = o["bits"].cast<uint32_t>();
  p.window_bits = o["window_bits"].cast<int32_t>();
  p.mapping = o["mapping"].cast<bool>() ? 1 : 0;
  p.precise = o["precise"].cast<bool>() ? 1 : 0;
  p.margin = o["margin"].cast<double>();
  p.invalid_policy = o["keep_invalid"].cast<bool>() ? UVC_INVALID_KEEP : UVC_INVALID_REJECT;
  p.threads = effective_threads(o["threads"].cast<uint32_t>());
  p.max_error_deg = o["max_error"].cast<double>();
  return p;
}

py::bytes encode(const py::array& vectors, const py::dict& options, const py::object& permutation) {
  const Vectors xyz = vectors_of(vectors);
  const uvc_encode_params p = params_from(options);
  uint64_t* perm = permutation.is_none() ? nullptr : indices_of(permutation, xyz.n);
  uvc_status st;
  size_t written = 0;
  const size_t bound = uvc_encode_bound(xyz.n, &p);
  if (bound == 0) {  // invalid parameters: the encoder names which
    unsigned char none[1];
    check(uvc_encode(xyz.data, xyz.n, xyz.stride, &p, none, 0, &written, nullptr, &st), st);
    raise(UVC_ERROR_ARGUMENT, "invalid encoding parameters");
  }
  // The file is written straight into the bytes object, then the object is shrunk to its size.
  OutBytes out(bound);
  uvc_code code;
  {
    CCall call;
    code = uvc_encode(xyz.data, xyz.n, xyz.stride, &p, out.data(), bound, &written, perm, &st);
  }
  check(code, st);
  return out.finish(written);
}

// What `uvc stat --json` prints about a file, same keys, same order, same values ("file" aside);
// image and cloud files have their own keys (image.cpp, cloud.cpp).
py::dict info(const py::array& data) {
  const Bytes src = bytes_of(data);
  const uvc_info i = inspect(src, 0);
  if (i.layout == UVC_LAYOUT_IMAGE) return image_info(src, i);
  if (i.layout == UVC_LAYOUT_CLOUD) return cloud_info(src, i);
  py::dict d;
  d["format_version"] = format_version(i);
  d["layout"] = name_or_unknown(uvc_layout_name(i.layout));
  d["codec"] = name_or_unknown(uvc_codec_name(i.codec));
  d["count"] = i.count;
  d["invalid_count"] = i.invalid_count;
  d["quantizer"] = name_or_unknown(uvc_quantizer_name(i.quantizer));
  d["bits"] = i.bits;
  d["mapping"] = bool(i.mapping);
  d["margin"] = i.margin;
  d["window_bits"] = i.window_bits;
  d["windows"] = i.windows;
  d["nonempty_windows"] = i.nonempty_windows;
  if (i.codec == UVC_CODEC_ORDER_FREE) d["blocks"] = i.blocks;
  d["file_bytes"] = i.file_size;
  d["bits_per_vector"] = i.bits_per_vector;
  d["compression_ratio"] = i.bits_per_vector > 0 ? 96.0 / i.bits_per_vector : 0.0;
  d["declared_max_error_deg"] = i.max_error_deg;
  return d;
}

// The file's vectors in a new numpy array (which owns its memory): uvc_inspect for the count, then
// uvc_decode, as a C caller of a file of unknown size does.
py::array_t<float> decode(const py::array& data, uint32_t threads, uint64_t max_count) {
  const Bytes src = bytes_of(data);
  uvc_decode_params dp;
  uvc_decode_params_init(&dp);
  dp.threads = effective_threads(threads);
  dp.max_count = max_count;
  uvc_status st;
  uvc_code code;
  {
    // The limit before anything is allocated: capacity 0 reads the header and the chunk frames.
    CCall call;
    code = uvc_decode_with_params(src.data, src.size, nullptr, 3 * sizeof(float), 0, &dp, &st);
  }
  if (code == UVC_ERROR_LIMIT) check(code, st);
  const uvc_info i = inspect(src, threads);
  py::array_t<float> out({py::ssize_t(i.count), py::ssize_t(3)});
  float* xyz = out.mutable_data();
  {
    CCall call;
    code = uvc_decode_with_params(src.data, src.size, xyz, 3 * sizeof(float), size_t(i.count), &dp, &st);
  }
  check(code, st);
  return out;
}

void file_order(const py::array& data, const py::array& vectors, const py::array& permutation, uint32_t threads) {
  const Bytes src = bytes_of(data);
  const Vectors xyz = vectors_of(vectors);
  uint64_t* perm = indices_of(permutation, xyz.n);
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    ThreadCount t(threads);
    code = uvc_file_order(src.data, src.size, xyz.data, xyz.n, xyz.stride, perm, &st);
  }
  check(code, st);
}

// ---- the benchmark's C side (python/bench/overhead.py) ---------------------------------------
// The same C calls as encode() and decode() above, with the same allocations, timed here in C++:
// what a C++ caller pays. The difference from the same calls timed in Python is the module's cost.

template <class F>
py::list time_runs(int runs, F&& f) {
  std::vector<double> s;
  {
    py::gil_scoped_release unlocked;
    for (int r = 0; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      f();
      s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  py::list l;
  for (double x : s) l.append(x);
  return l;
}

py::list time_encode(const py::array& vectors, const py::dict& options, int runs) {
  const Vectors xyz = vectors_of(vectors);
  const uvc_encode_params p = params_from(options);
  uvc_code code = UVC_OK;
  uvc_status st;
  py::list s = time_runs(runs, [&] {
    const size_t bound = uvc_encode_bound(xyz.n, &p);
    std::unique_ptr<unsigned char[]> out(new unsigned char[bound]);
    size_t written = 0;
    code = uvc_encode(xyz.data, xyz.n, xyz.stride, &p, out.get(), bound, &written, nullptr, &st);
  });
  check(code, st);
  return s;
}

py::list time_decode(const py::array& data, uint32_t threads, int runs) {
  const Bytes src = bytes_of(data);
  uvc_code code = UVC_OK;
  uvc_status st;
  py::list s = time_runs(runs, [&] {
    ThreadCount t(threads);
    uvc_info i;
    i.struct_size = sizeof i;
    if ((code = uvc_inspect(src.data, src.size, &i, &st)) != UVC_OK) return;
    std::unique_ptr<float[]> out(new float[size_t(i.count) * 3]);
    code = uvc_decode(src.data, src.size, out.get(), 3 * sizeof(float), size_t(i.count), &st);
  });
  check(code, st);
  return s;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "libuvc's C API, as used by the uvcodec package (call uvcodec's functions, not these)";
  pthread_atfork(nullptr, nullptr, [] {
    if (g_threads_used.load()) g_forked_child.store(true);
  });
  m.attr("__version__") = uvc_version();
  m.attr("FORMAT_VERSION") = uvc_format_version();
  // The codes by their names in uvc.h (UVC_ERROR_ dropped), for uvcodec.Code.
  py::dict codes;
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
  codes["LIMIT"] = int(UVC_ERROR_LIMIT);
  m.attr("CODES") = codes;
  py::dict quantizers;
  quantizers[uvc_quantizer_name(UVC_QUANTIZER_OCT)] = int(UVC_QUANTIZER_OCT);
  quantizers[uvc_quantizer_name(UVC_QUANTIZER_SF)] = int(UVC_QUANTIZER_SF);
  m.attr("QUANTIZERS") = quantizers;
  m.def("code_string", [](int code) { return std::string(uvc_code_string(uvc_code(code))); }, py::arg("code"));
  m.def("encode", &encode, py::arg("xyz"), py::arg("options"), py::arg("permutation").none(true));
  m.def("info", &info, py::arg("data"));
  m.def("decode", &decode, py::arg("data"), py::arg("threads"), py::arg("max_count"));
  m.def("file_order", &file_order, py::arg("data"), py::arg("xyz"), py::arg("permutation"), py::arg("threads"));
  bind_images(m);
  bind_clouds(m);
  m.def("_c_seconds", [] { return std::exchange(t_c_seconds, 0.0); }, "seconds this thread spent in libuvc calls since the last call");
  m.def("_time_encode", &time_encode, py::arg("xyz"), py::arg("options"), py::arg("runs"));
  m.def("_time_decode", &time_decode, py::arg("data"), py::arg("threads"), py::arg("runs"));
}
