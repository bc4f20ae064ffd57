#include "internal/morton.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define UVC_X86 1
#endif

namespace uvc::detail {

namespace {
uint32_t gather_bits(uint32_t v) {  // even positions of 32 -> 16 bits
  v &= 0x55555555u;
  v = (v | (v >> 1)) & 0x33333333u;
  v = (v | (v >> 2)) & 0x0F0F0F0Fu;
  v = (v | (v >> 4)) & 0x00FF00FFu;
  v = (v | (v >> 8)) & 0x0000FFFFu;
  return v;
}

bool initial_bmi2() {
  const char* env = std::getenv("UVC_MORTON");
  if (env && std::strcmp(env, "portable") == 0) return false;
  return cpu_has_bmi2();
}
std::atomic<bool>& use_bmi2() {
  static std::atomic<bool> flag{initial_bmi2()};
  return flag;
}
}  // namespace

void morton_decode_portable(uint32_t code, uint32_t& x, uint32_t& y) {
  x = gather_bits(code);
  y = gather_bits(code >> 1);
}

#ifdef UVC_X86
bool cpu_has_bmi2() { return __builtin_cpu_supports("bmi2"); }
__attribute__((target("bmi2"))) uint32_t morton_encode_bmi2(uint32_t x, uint32_t y) {
  return _pdep_u32(x, 0x55555555u) | _pdep_u32(y, 0xAAAAAAAAu);
}
__attribute__((target("bmi2"))) void morton_decode_bmi2(uint32_t code, uint32_t& x, uint32_t& y) {
  x = _pext_u32(code, 0x55555555u);
  y = _pext_u32(code, 0xAAAAAAAAu);
}
#else
bool cpu_has_bmi2() { return false; }
uint32_t morton_encode_bmi2(uint32_t x, uint32_t y) { return morton_encode_portable(x, y); }
void morton_decode_bmi2(uint32_t code, uint32_t& x, uint32_t& y) { morton_decode_portable(code, x, y); }
#endif

bool set_morton_path(MortonPath path) {
  switch (path) {
    case MortonPath::portable: use_bmi2() = false; return true;
    case MortonPath::bmi2:
      if (!cpu_has_bmi2()) return false;
      use_bmi2() = true;
      return true;
    case MortonPath::automatic: use_bmi2() = cpu_has_bmi2(); return true;
  }
  return false;
}

bool morton_uses_bmi2() { return use_bmi2().load(std::memory_order_relaxed); }

uint32_t morton_encode(uint32_t x, uint32_t y) {
  return morton_uses_bmi2() ? morton_encode_bmi2(x, y) : morton_encode_portable(x, y);
}

void morton_decode(uint32_t code, uint32_t& x, uint32_t& y) {
  if (morton_uses_bmi2()) morton_decode_bmi2(code, x, y);
  else morton_decode_portable(code, x, y);
}

}  // namespace uvc::detail
