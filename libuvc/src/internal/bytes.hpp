// Little-endian loads and stores that are safe at any alignment.
#pragma once

#include <cstdint>
#include <cstring>

namespace uvc::detail {

inline uint64_t load_le(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= uint64_t(p[i]) << (8 * i);
  return v;
}
inline void store_le(uint8_t* p, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline uint64_t load_u64(const uint8_t* p) {  // the host is little-endian (checked in container.cpp)
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
inline void store_u64(uint8_t* p, uint64_t v) { std::memcpy(p, &v, 8); }
inline double load_f64(const uint8_t* p) {
  const uint64_t b = load_le(p, 8);
  double d;
  std::memcpy(&d, &b, 8);
  return d;
}
inline void store_f64(uint8_t* p, double d) {
  uint64_t b;
  std::memcpy(&b, &d, 8);
  store_le(p, b, 8);
}

}  // namespace uvc::detail
