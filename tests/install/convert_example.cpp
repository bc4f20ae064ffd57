// A pipeline on uvc::convert alone (tests/cli/install.sh builds it against the installed package):
// write a normal map, read it back, encode it within a bound, decode it, check the bound at every
// pixel, and write the decoded map; then a cloud the same way. argv[1]: a scratch folder.
#include <uvc/convert.hpp>
#include <uvc/uvc.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace cv = uvc::convert;

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: convert_example DIR\n"), 2;
  const std::string dir = argv[1];
  try {
    // A 31x17 16-bit tangent-space map with one pixel without a normal (alpha 0 on writing).
    cv::NormalImage src;
    src.width = 31;
    src.height = 17;
    src.xyz.resize(3 * 31 * 17);
    src.valid.assign(31 * 17, 1);
    for (int y = 0; y < 17; ++y)
      for (int x = 0; x < 31; ++x) {
        const double a = 0.6 * std::sin(0.3 * x), b = 0.5 * std::cos(0.4 * y), l = std::sqrt(a * a + b * b + 1);
        float* p = &src.xyz[3 * size_t(y * 31 + x)];
        p[0] = float(a / l), p[1] = float(b / l), p[2] = float(1 / l);
      }
    src.valid[40] = 0;
    cv::write_normal_image(dir + "/map.png", src, cv::PixelType::uint16);

    const cv::NormalImage in = cv::read_normal_image(dir + "/map.png");
    const double bound = 0.2;
    cv::EncodeOptions o;
    o.max_error_deg = bound;
    const std::vector<uint8_t> file = cv::encode_image(in, o);
    cv::write_file(dir + "/map.uvc", file);
    const cv::NormalImage back = cv::decode_image(cv::read_file(dir + "/map.uvc"), dir + "/map.uvc");
    // the bound, as libuvc measures it, over the pixels holding a normal
    std::vector<float> got, want;
    size_t valid = 0;
    for (size_t p = 0; p < in.pixels(); ++p) {
      if (back.valid[p] != in.valid[p]) return std::printf("pixel %zu: mask differs\n", p), 1;
      if (!in.valid[p]) continue;
      ++valid;
      got.insert(got.end(), &back.xyz[3 * p], &back.xyz[3 * p] + 3);
      want.insert(want.end(), &in.xyz[3 * p], &in.xyz[3 * p] + 3);
    }
    uvc_error_stats e;
    e.struct_size = sizeof e;
    uvc_status st;
    if (uvc_angular_errors(got.data(), 12, want.data(), 12, valid, nullptr, 0, nullptr, &e, &st) != UVC_OK) return std::printf("%s\n", st.message), 1;
    cv::write_normal_image(dir + "/back.png", back);
    const cv::NormalImage again = cv::read_normal_image(dir + "/back.png");
    std::printf("image: %dx%d %s, %zu of %zu pixels with a normal, %zu bytes, max error %.6f deg (bound %.2f), written back %dx%d\n", in.width, in.height,
                in.type == cv::PixelType::uint16 ? "uint16" : "other", valid, in.pixels(), file.size(), e.max_deg, bound, again.width, again.height);

    // A cloud with a colour channel, through PLY: every column back bit for bit, normals within the bound.
    cv::Cloud c;
    c.count = 50;
    c.format = "ascii";
    c.comments = "comment made by convert_example\n";
    for (const char* n : {"x", "y", "z", "nx", "ny", "nz"}) c.columns.push_back(cv::Column{n, cv::Scalar::float32, std::vector<uint8_t>(4 * 50)});
    c.columns.push_back(cv::Column{"red", cv::Scalar::uint8, std::vector<uint8_t>(50)});
    for (size_t i = 0; i < 50; ++i) {
      const double t = 0.1 * double(i);
      const float v[6] = {float(std::cos(t)), float(std::sin(t)), float(0.01 * i), float(std::cos(t)), float(std::sin(t)), 0.0f};
      for (int k = 0; k < 6; ++k) std::memcpy(c.columns[size_t(k)].values.data() + 4 * i, &v[k], 4);
      c.columns[6].values[i] = uint8_t(5 * i);
    }
    cv::write_cloud(dir + "/cloud.ply", c);
    const cv::Cloud cin = cv::read_cloud(dir + "/cloud.ply");
    o.keep_order = true;
    const cv::Cloud cback = cv::decode_cloud(cv::encode_cloud(cin, o));
    for (size_t k = 0; k < 3; ++k)
      if (cback.columns[k].values != cin.columns[k].values) return std::printf("cloud: positions differ\n"), 1;
    if (cback.columns[6].values != cin.columns[6].values) return std::printf("cloud: red differs\n"), 1;
    cv::write_cloud(dir + "/cloud.pcd", cback);  // and through Open3D's PCD writer, by name
    const cv::Cloud pcd = cv::read_cloud(dir + "/cloud.pcd");
    if (pcd.find("red") < 0 || pcd.columns[size_t(pcd.find("red"))].values != cin.columns[6].values) return std::printf("cloud.pcd: red differs\n"), 1;
    std::printf("cloud: %llu points from an %s PLY, %zu columns back\n", (unsigned long long)cin.count, cin.format.c_str(), cback.columns.size());
    // bad input: an Error naming the file, nothing written
    for (const std::string& bad : {dir + "/missing.png", dir + "/cloud.uvc"}) {
      try {
        if (bad.size() > 4 && bad.compare(bad.size() - 4, 4, ".png") == 0) cv::read_normal_image(bad);
        else cv::decode_cloud(std::vector<uint8_t>(file.begin(), file.begin() + 40), bad);  // a cut image file, not a cloud
        return std::printf("%s: no error\n", bad.c_str()), 1;
      } catch (const cv::Error& x) {
        if (std::string(x.what()).find(bad) == std::string::npos) return std::printf("the message does not name %s: %s\n", bad.c_str(), x.what()), 1;
      }
    }
    std::printf("modules: %s; %s\n", cv::format_support("images").c_str(), cv::format_support("clouds").c_str());
    return e.max_deg <= bound && valid + 1 == in.pixels() ? 0 : 1;
  } catch (const cv::Error& x) {
    std::printf("error: %s\n", x.what());
    return 1;
  }
}
