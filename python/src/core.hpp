// What every part of uvcodec._core shares (module.cpp: sets, image.cpp: images, cloud.cpp:
// clouds): failures as uvcodec.Error, the GIL released around each C call, the call's thread
// count, and bytes objects written in place by the library.
#pragma once

#include <uvc/uvc.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <string>

namespace uvcodec_py {

namespace py = pybind11;

// Raises uvcodec.Error(code, message). Needs the GIL.
[[noreturn]] inline void raise(uvc_code code, const std::string& message) {
  py::object cls = py::module_::import("uvcodec._errors").attr("Error");
  py::object e = cls(int(code), message);
  PyErr_SetObject(cls.ptr(), e.ptr());
  throw py::error_already_set();
}

inline void check(uvc_code code, const uvc_status& st) {
  if (code != UVC_OK) raise(code, st.message);
}

// A file held by Python, as a C-contiguous uint8 array (uvcodec/__init__.py's _as_bytes).
struct Bytes {
  const unsigned char* data;
  size_t size;
};

inline Bytes bytes_of(const py::array& a) {
  if (!py::isinstance<py::array_t<uint8_t>>(a) || a.ndim() != 1 || !(a.flags() & py::array::c_style))
    raise(UVC_ERROR_ARGUMENT, "data must be a contiguous uint8 array");
  return {static_cast<const unsigned char*>(a.data()), size_t(a.shape(0))};
}

// libgomp cannot start threads in a process forked after it started some (a multiprocessing "fork"
// pool): such a child hangs at its first parallel region. So a child forked after a call that may
// have run threads runs every call on one thread (module.cpp registers the fork handler).
inline std::atomic<bool> g_threads_used{false}, g_forked_child{false};

inline uint32_t effective_threads(uint32_t threads) {
  if (g_forked_child.load()) return 1;
  if (threads != 1) g_threads_used.store(true);
  return threads;
}

// For the calls that take no thread count (uvc_inspect, uvc_decode, uvc_file_order and the
// inspect functions of the layouts), which run with OpenMP's default team size of the calling
// thread: set it for the call.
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
inline thread_local double t_c_seconds = 0;

struct CCall {
  py::gil_scoped_release unlocked;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~CCall() { t_c_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

// A bytes object of `capacity` bytes for the library to write into, then shrunk to what it wrote.
class OutBytes {
 public:
  explicit OutBytes(size_t capacity) : obj_(PyBytes_FromStringAndSize(nullptr, Py_ssize_t(capacity))) {
    if (!obj_) throw py::error_already_set();
  }
  ~OutBytes() { Py_XDECREF(obj_); }
  OutBytes(const OutBytes&) = delete;
  OutBytes& operator=(const OutBytes&) = delete;
  char* data() { return PyBytes_AS_STRING(obj_); }
  py::bytes finish(size_t written) {
    PyObject* o = obj_;
    obj_ = nullptr;
    if (_PyBytes_Resize(&o, Py_ssize_t(written)) != 0) throw py::error_already_set();
    return py::reinterpret_steal<py::bytes>(o);
  }

 private:
  PyObject* obj_;
};

// The library's names, "unknown" for a value it does not know (as `uvc stat` prints them).
inline std::string name_or_unknown(const char* name) { return name ? name : "unknown"; }

// The header fields every layout's `uvc stat --json` starts with.
inline uvc_info inspect(const Bytes& src, uint32_t threads) {
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    ThreadCount t(threads);
    code = uvc_inspect(src.data, src.size, &info, &st);
  }
  check(code, st);
  return info;
}

inline std::string format_version(const uvc_info& i) { return std::to_string(i.format_major) + "." + std::to_string(i.format_minor); }

// The layouts' parts of _core and of info().
void bind_images(py::module_& m);
void bind_clouds(py::module_& m);
py::dict image_info(const Bytes& src, const uvc_info& i);
py::dict cloud_info(const Bytes& src, const uvc_info& i);

}  // namespace uvcodec_py
