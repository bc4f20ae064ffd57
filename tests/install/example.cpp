// The README's example, built by tests/cli/install.sh against the installed package.
#include <uvc/uvc.h>

#include <cstdio>
#include <vector>

int main() {
  std::vector<float> xyz = {0, 0, 1, 0.6f, 0.8f, 0, -1, 0, 0};  // three unit vectors
  uvc_encode_params p;
  uvc_encode_params_init(&p);  // oct, 16 bits, uniform mapping on
  std::vector<unsigned char> file(uvc_encode_bound(3, &p));
  size_t size = 0;
  uvc_status st;
  if (uvc_encode(xyz.data(), 3, 12, &p, file.data(), file.size(), &size, nullptr, &st) != UVC_OK) return std::printf("%s\n", st.message), 1;
  std::vector<float> back(9);
  if (uvc_decode(file.data(), size, back.data(), 12, 3, &st) != UVC_OK) return std::printf("%s\n", st.message), 1;
  std::printf("3 vectors in %zu bytes; first decoded: %.3f %.3f %.3f\n", size, back[0], back[1], back[2]);
}
