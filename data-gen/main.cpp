// uvc-datagen: the command line over generators.hpp. Parsing, validation and writing only.
#include "cloud_data.hpp"
#include "clouds.hpp"
#include "generators.hpp"
#include "image_io.hpp"
#include "normal_maps.hpp"
#include "vector_io.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace {

using namespace uvc;

const char kContract[] =
    "Contract: the same subcommand, parameters and --seed give byte-identical output on every\n"
    "platform (any compiler or C/C++ library with IEEE-754 float and double). The PRNG is\n"
    "xoshiro256** seeded by SplitMix64; sampling, sin and cos are written out in the tool (no libm\n"
    "trigonometry, no std:: distributions), so files can be regenerated instead of stored.\n"
    "Algorithms and every generator's definition: data-gen/README.md. Output: .npy (float32, shape\n"
    "(N, 3)) or raw little-endian float32 xyz (.f32, .bin), written atomically.\n"
    "Exit status: 0 on success, non-zero with a message on stderr otherwise.";

// Whole decimal numbers only (CLI11 would take "-1" as 2^64-1 and "010" as octal).
bool parse_decimal(const std::string& s, uint64_t max, uint64_t& out, std::string& why) {
  if (s.empty()) return why = "needs a whole number", false;
  if (s[0] == '-') return why = "must not be negative (got " + s + ")", false;
  uint64_t v = 0;
  for (char ch : s) {
    if (ch < '0' || ch > '9') return why = "is not a whole decimal number (got '" + s + "')", false;
    const uint64_t d = uint64_t(ch - '0');
    if (v > (max - d) / 10) return why = "is more than " + std::to_string(max) + " (got " + s + ")", false;
    v = v * 10 + d;
  }
  out = v;
  return true;
}

CLI::Validator decimal(uint64_t min, uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& s) -> std::string {
        uint64_t v;
        std::string why;
        if (!parse_decimal(s, max, v, why)) return why;
        if (v < min) return "must be at least " + std::to_string(min) + " (got " + s + ")";
        return "";
      },
      "");
}

uint64_t to_u64(const std::string& s) {
  uint64_t v = 0;
  std::string why;
  parse_decimal(s, std::numeric_limits<uint64_t>::max(), v, why);  // already validated
  return v;
}

struct Common {
  std::string seed = "1";
  std::string output;
};

void add_common(CLI::App* sub, Common& c) {
  sub->add_option("--seed", c.seed, "PRNG seed, a whole number 0..2^64-1 (default 1)")
      ->check(decimal(0, std::numeric_limits<uint64_t>::max()))
      ->type_name("UINT");
  sub->add_option("-o,--output", c.output, "file to write: .npy (float32 (N, 3)), or .f32/.bin (raw little-endian float32 xyz)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            if (io::ends_with(s, ".npy") || io::ends_with(s, ".f32") || io::ends_with(s, ".bin")) return "";
            return "'" + s + "' needs the extension .npy, .f32 or .bin (it picks the format)";
          },
          ""))
      ->type_name("PATH");
}

void to_little_endian(std::vector<float>& xyz) {
  const uint32_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  if (first == 1) return;
  for (float& f : xyz) {
    unsigned char b[4];
    std::memcpy(b, &f, 4);
    std::swap(b[0], b[3]);
    std::swap(b[1], b[2]);
    std::memcpy(&f, b, 4);
  }
}

int write(std::vector<float> xyz, const Common& c, const std::string& what) {
  const size_t count = xyz.size() / 3;
  to_little_endian(xyz);
  // An empty vector's data() may be null, which io::write_file_atomic would hand to fwrite (UB).
  static const float kNone[3] = {0, 0, 0};
  io::write_vectors(c.output, count ? xyz.data() : kNone, count);
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(c.output, ec);
  std::cout << "wrote " << count << " vectors to " << c.output << " ("
            << (io::ends_with(c.output, ".npy") ? "npy float32" : "raw float32 xyz");
  if (!ec) std::cout << ", " << bytes << " bytes";
  std::cout << "): " << what << ", seed " << c.seed << "\n";
  return 0;
}

// normal-map: the tangent map as 8-bit RGB, the render pass as half RGB with a zero background.
int write_normal_map(const std::string& kind, uint64_t seed, uint32_t w, uint32_t h, double grain, double strength, uint32_t bumps,
                     uint32_t cracks, uint32_t spheres, const std::string& path) {
  const bool tangent = kind == "tangent";
  const bool exr = io::ends_with(path, ".exr");
  if (tangent == exr || !(exr || io::ends_with(path, ".png") || io::ends_with(path, ".tif") || io::ends_with(path, ".tiff"))) {
    std::cerr << "uvc-datagen: error: '" << path << "': --kind tangent writes .png or .tif, --kind render writes .exr\n";
    return 2;
  }
  io::ImageLayout layout;
  layout.width = layout.full_width = int(w);
  layout.height = layout.full_height = int(h);
  std::vector<float> xyz;
  std::vector<uint8_t> state;
  if (tangent) {
    datagen::TangentMap p;
    p.width = w, p.height = h, p.grain_steps = grain, p.strength = strength, p.bumps = bumps, p.cracks = cracks;
    const std::vector<uint8_t> rgb = datagen::tangent_map(seed, p);
    xyz.resize(rgb.size());
    for (size_t i = 0; i < rgb.size(); ++i) xyz[i] = float(2.0 * rgb[i] / 255.0 - 1.0);  // written back as exactly rgb[i]
    io::write_normal_image(path, layout, xyz.data(), nullptr, io::PixelType::uint8, false);
  } else {
    datagen::RenderPass p;
    p.width = w, p.height = h, p.spheres = spheres;
    datagen::RenderPassImage img = datagen::render_pass(seed, p);
    for (uint8_t m : img.mask) state.push_back(m ? io::kPixelNormal : io::kPixelZero);
    io::write_normal_image(path, layout, img.xyz.data(), state.data(), io::PixelType::half, false);
  }
  std::cout << "wrote " << w << "x" << h << " " << kind << " normal map to " << path << ", seed " << seed << "\n";
  return 0;
}

std::string kinds_text(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// cloud: a binary PLY of x y z nx ny nz (float), and with --surfels red green blue (uchar) radius (float).
int write_cloud(const datagen::ScanCloud& s, const std::string& path, const std::string& what) {
  io::CloudData c;
  c.count = s.positions.size() / 3;
  c.comments = "comment uvc-datagen cloud: " + what + "\n";
  const auto column = [&](const char* name, uint8_t type, const void* src, size_t stride, size_t offset) {
    io::CloudColumn col{name, type, std::vector<uint8_t>(size_t(c.count) * io::scalar_bytes(type))};
    const size_t e = io::scalar_bytes(type);
    for (size_t i = 0; i < size_t(c.count); ++i) std::memcpy(col.values.data() + i * e, static_cast<const uint8_t*>(src) + (i * stride + offset) * e, e);
    c.columns.push_back(std::move(col));
  };
  const char* pn[3] = {"x", "y", "z"};
  const char* nn[3] = {"nx", "ny", "nz"};
  const char* cn[3] = {"red", "green", "blue"};
  for (size_t k = 0; k < 3; ++k) column(pn[k], io::kFloat32, s.positions.data(), 3, k);
  for (size_t k = 0; k < 3; ++k) column(nn[k], io::kFloat32, s.normals.data(), 3, k);
  if (!s.radius.empty()) {
    for (size_t k = 0; k < 3; ++k) column(cn[k], io::kUint8, s.rgb.data(), 3, k);
    column("radius", io::kFloat32, s.radius.data(), 1, 0);
  }
  const std::vector<uint8_t> bytes = io::ply_cloud_bytes(c);
  io::write_file_atomic(path, bytes.data(), bytes.size());
  std::cout << "wrote " << c.count << " points to " << path << " (binary PLY): " << what << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uvc-datagen: seeded, reproducible sets of 3D unit vectors for testing and benchmarking uvc"};
  app.require_subcommand(1);
  app.footer(kContract);
  app.set_version_flag("--version", "uvc-datagen 0.1.0");

  Common cu;
  std::string u_count;
  auto* uni = app.add_subcommand("uniform", "uniform random unit vectors (z uniform in [-1, 1), phi uniform): the benchmark set");
  uni->add_option("-n,--count", u_count, "how many vectors")->required()->check(decimal(0, datagen::kMaxCount))->type_name("UINT");
  add_common(uni, cu);

  Common cr;
  std::string r_kind, r_count, r_width, r_height;
  double r_fov = 60.0;
  bool r_jitter = false;
  auto* rays = app.add_subcommand("rays", "ray directions: camera primary rays, or cosine-weighted bounce rays of a small scene");
  rays->add_option("--kind", r_kind, "camera (one ray per pixel, row-major, looking down -z) or bounce")
      ->required()
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            return s == "camera" || s == "bounce" ? "" : "unknown rays kind '" + s + "' (kinds: camera, bounce)";
          },
          ""))
      ->type_name("KIND");
  rays->add_option("--width", r_width, "camera: image width in pixels")->check(decimal(1, 1000000))->type_name("UINT");
  rays->add_option("--height", r_height, "camera: image height in pixels")->check(decimal(1, 1000000))->type_name("UINT");
  rays->add_option("--fov", r_fov, "camera: vertical field of view in degrees, in (0, 180); default 60")
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            double v = 0;
            std::istringstream is(s);
            is >> v;
            if (!is || !is.eof() || !(v > 0.0 && v < 180.0)) return "must be a number of degrees more than 0 and less than 180 (got " + s + ")";
            return "";
          },
          ""))
      ->type_name("DEG");
  rays->add_flag("--jitter", r_jitter, "camera: a random point in each pixel instead of its centre");
  rays->add_option("-n,--count", r_count, "bounce: how many rays")->check(decimal(0, datagen::kMaxCount))->type_name("UINT");
  add_common(rays, cr);

  Common ca;
  std::string a_kind, a_count = "10000";
  const auto& names = datagen::adversarial_names();
  auto* adv = app.add_subcommand("adversarial", "sets built to break naive codecs: " + kinds_text(names));
  adv->add_option("--kind", a_kind, "one of: " + kinds_text(names))
      ->required()
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            try {
              datagen::parse_adversarial(s);
              return "";
            } catch (const std::invalid_argument& e) {
              return e.what();
            }
          },
          ""))
      ->type_name("KIND");
  adv->add_option("-n,--count", a_count, "how many vectors (default 10000; kinds built from fixed groups are cut to fit)")
      ->check(decimal(0, datagen::kMaxCount))
      ->type_name("UINT");
  add_common(adv, ca);

  std::string m_kind, m_seed = "1", m_output, m_width = "512", m_height = "512", m_bumps = "40", m_cracks = "6", m_spheres = "7";
  double m_grain = 0.0, m_strength = 1.0;
  auto* nmap = app.add_subcommand("normal-map", "normal maps: tangent (8-bit PNG from a height field) or render (world-space half EXR pass)");
  nmap->add_option("--kind", m_kind, "tangent or render")
      ->required()
      ->check(CLI::IsMember({"tangent", "render"}))
      ->type_name("KIND");
  nmap->add_option("--width", m_width, "image width (default 512)")->check(decimal(1, 32768))->type_name("UINT");
  nmap->add_option("--height", m_height, "image height (default 512)")->check(decimal(1, 32768))->type_name("UINT");
  nmap->add_option("--grain", m_grain, "tangent: noise in 8-bit steps (standard deviation; default 0)")->check(CLI::Range(0.0, 255.0));
  nmap->add_option("--strength", m_strength, "tangent: slope scale of the height field (default 1)")->check(CLI::Range(0.0, 100.0));
  nmap->add_option("--bumps", m_bumps, "tangent: round bumps (default 40)")->check(decimal(0, 100000))->type_name("UINT");
  nmap->add_option("--cracks", m_cracks, "tangent: cracks (default 6)")->check(decimal(0, 100000))->type_name("UINT");
  nmap->add_option("--spheres", m_spheres, "render: spheres (default 7)")->check(decimal(0, 1000))->type_name("UINT");
  nmap->add_option("--seed", m_seed, "PRNG seed, a whole number 0..2^64-1 (default 1)")
      ->check(decimal(0, std::numeric_limits<uint64_t>::max()))
      ->type_name("UINT");
  nmap->add_option("-o,--output", m_output, "image to write: .png or .tif (tangent, 8-bit RGB), .exr (render, half RGB)")
      ->required()
      ->type_name("PATH");

  // CLI11 reports an unknown subcommand only as "a subcommand is required"; name it instead.
  if (argc > 1 && argv[1][0] != '-' && std::strcmp(argv[1], "uniform") != 0 && std::strcmp(argv[1], "rays") != 0 &&
      std::strcmp(argv[1], "adversarial") != 0 && std::strcmp(argv[1], "normal-map") != 0 && std::strcmp(argv[1], "cloud") != 0) {
    std::cerr << "uvc-datagen: unknown subcommand '" << argv[1] << "' (subcommands: uniform, rays, adversarial, normal-map, cloud)\n"
              << "Run with --help for more information.\n";
    return 2;
  }
  // ---- cloud (clouds.hpp) ----
  Common cc;
  std::string c_count = "100000", c_shapes = "torus,sphere,ground", c_output;
  double c_noise = 2e-4;
  bool c_surfels = false;
  auto* cloud = app.add_subcommand("cloud", "a scanned point cloud (binary PLY): analytic shapes with exact normals, in scanner order");
  cloud->add_option("-n,--count", c_count, "points (default 100000)")->check(decimal(0, datagen::kMaxCount))->type_name("UINT");
  cloud->add_option("--shapes", c_shapes, "comma-separated: sphere, torus, ground, cylinder (default torus,sphere,ground)");
  cloud->add_option("--noise", c_noise, "position noise, standard deviation per coordinate (default 2e-4)")->check(CLI::Range(0.0, 0.5));
  cloud->add_flag("--surfels", c_surfels, "add a colour (red green blue) and a disc radius per point");
  cloud->add_option("--seed", cc.seed, "PRNG seed, a whole number 0..2^64-1 (default 1)")->check(decimal(0, std::numeric_limits<uint64_t>::max()))->type_name("UINT");
  cloud->add_option("-o,--output", c_output, "the .ply to write")->required()->type_name("PATH");

  CLI11_PARSE(app, argc, argv);

  try {
    if (*uni) {
      const uint64_t n = to_u64(u_count);
      return write(datagen::uniform(to_u64(cu.seed), n), cu, "uniform");
    }
    if (*rays) {
      if (r_kind == "camera") {
        if (r_width.empty() || r_height.empty())
          return app.exit(CLI::ValidationError("rays --kind camera", "needs --width and --height"));
        if (!r_count.empty()) return app.exit(CLI::ValidationError("rays --kind camera", "takes --width and --height, not --count"));
        datagen::Camera cam;
        cam.width = uint32_t(to_u64(r_width));
        cam.height = uint32_t(to_u64(r_height));
        cam.fov_deg = r_fov;
        cam.jitter = r_jitter;
        std::ostringstream what;
        what << "camera rays " << cam.width << "x" << cam.height << ", fov " << cam.fov_deg << (cam.jitter ? ", jittered" : ", pixel centres");
        return write(datagen::camera_rays(to_u64(cr.seed), cam), cr, what.str());
      }
      if (r_count.empty()) return app.exit(CLI::ValidationError("rays --kind bounce", "needs --count"));
      if (!r_width.empty() || !r_height.empty() || rays->count("--fov") || r_jitter)
        return app.exit(CLI::ValidationError("rays --kind bounce", "takes --count only (--width, --height, --fov and --jitter are for --kind camera)"));
      return write(datagen::bounce_rays(to_u64(cr.seed), to_u64(r_count)), cr, "bounce rays");
    }
    if (*nmap) return write_normal_map(m_kind, to_u64(m_seed), uint32_t(to_u64(m_width)), uint32_t(to_u64(m_height)), m_grain,
                                       m_strength, uint32_t(to_u64(m_bumps)), uint32_t(to_u64(m_cracks)),
                                       uint32_t(to_u64(m_spheres)), m_output);
    if (*cloud) {
      datagen::ScanParams sp;
      sp.count = to_u64(c_count);
      sp.noise = c_noise;
      sp.surfels = c_surfels;
      sp.shapes.clear();
      std::stringstream list(c_shapes);
      for (std::string s; std::getline(list, s, ',');) sp.shapes.push_back(datagen::parse_shape(s));
      std::ostringstream what;
      what << c_shapes << (c_surfels ? " surfels" : "") << ", noise " << c_noise << ", seed " << cc.seed;
      return write_cloud(datagen::scan_cloud(to_u64(cc.seed), sp), c_output, what.str());
    }
    if (*adv) {
      const datagen::Adversarial kind = datagen::parse_adversarial(a_kind);
      return write(datagen::adversarial(kind, to_u64(ca.seed), to_u64(a_count)), ca, "adversarial " + a_kind);
    }
  } catch (const std::bad_alloc&) {
    std::cerr << "uvc-datagen: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "uvc-datagen: error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
