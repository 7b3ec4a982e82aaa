// `stride-sim stepping-map --out MAP.png [--delta M] [--width M] [--coman] [--robot robot.yaml]
//                          [--half M] [--pixels N] [--csv MAP.csv]`
//
// Colours each point P of a square around the stance (top view: forward up, left to the left)
// by the action the stepping strategy (control/stepping_strategy) chooses for a target point P:
// c1 one left step (blue), c2 one right step (red), c3 left then right (light blue), c4 right
// then left (orange); the soles are drawn in black, the centre of the support polygon in white,
// and a key of the four colours (c1..c4, left to right) in the top left corner.
// --coman: the paper's sector (42 deg, 0.14, 0.245 m) without this robot's stepping limits;
// otherwise the robot config's stepping_strategy and stepping_limits. --width: the feet side by
// side this far apart (default l_max, the paper's stance). --delta overrides the penalty.
// The PNG is written by hand (stored deflate blocks): no image library needed.
#include "stepping_map.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "stride/control/stepping_strategy.hpp"
#include "stride/firmware/config.hpp"
#include "stride/sim/scenario.hpp"

namespace {

using stride::control::SteppingAction;

std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t crc = 0xffffffffu) {
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return crc;
}

void put32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>(x >> s));
}

void chunk(std::vector<std::uint8_t>& png, const char* type,
           const std::vector<std::uint8_t>& data) {
  put32(png, static_cast<std::uint32_t>(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png.insert(png.end(), body.begin(), body.end());
  put32(png, crc32(body.data(), body.size()) ^ 0xffffffffu);
}

// RGB rows to a PNG file: zlib stream of stored (uncompressed) deflate blocks.
bool write_png(const std::string& path, int w, int h, const std::vector<std::uint8_t>& rgb) {
  std::vector<std::uint8_t> raw;
  for (int r = 0; r < h; ++r) {
    raw.push_back(0);  // filter: none
    raw.insert(raw.end(), rgb.begin() + r * w * 3, rgb.begin() + (r + 1) * w * 3);
  }
  std::vector<std::uint8_t> z{0x78, 0x01};
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  for (std::size_t off = 0; off < raw.size() || off == 0;) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - off);
    z.push_back(off + n == raw.size() ? 1 : 0);
    z.push_back(n & 0xff);
    z.push_back(n >> 8);
    z.push_back(~n & 0xff);
    z.push_back((~n >> 8) & 0xff);
    z.insert(z.end(), raw.begin() + off, raw.begin() + off + n);
    off += n;
    if (n == 0) break;
  }
  put32(z, (b << 16) | a);
  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(w));
  put32(ihdr, static_cast<std::uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bit, RGB
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", {});
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  return static_cast<bool>(f);
}

constexpr std::array<std::array<std::uint8_t, 3>, 4> kColour{{
    {40, 90, 200},    // c1
    {200, 40, 40},    // c2
    {140, 190, 250},  // c3
    {250, 160, 60},   // c4
}};

int usage(const char* why) {
  if (why) std::fprintf(stderr, "stride-sim stepping-map: %s\n", why);
  std::fprintf(stderr,
               "usage: stride-sim stepping-map --out MAP.png [--delta M] [--width M] [--coman]\n"
               "                  [--robot robot.yaml] [--half M] [--pixels N] [--csv MAP.csv]\n");
  return 2;
}

}  // namespace

int stepping_map_main(int argc, char** argv) {
  std::string out, csv, robot = stride::sim::default_robot_config_path();
  std::optional<double> delta, width;
  bool coman = false;
  double half = 0.6;
  int pixels = 400;
  try {
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      const auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--out") {
        out = value();
      } else if (a == "--csv") {
        csv = value();
      } else if (a == "--robot") {
        robot = value();
      } else if (a == "--delta") {
        delta = std::stod(value());
      } else if (a == "--width") {
        width = std::stod(value());
      } else if (a == "--half") {
        half = std::stod(value());
      } else if (a == "--pixels") {
        pixels = std::stoi(value());
      } else if (a == "--coman") {
        coman = true;
      } else {
        return usage(("unknown argument '" + a + "'").c_str());
      }
    }
  } catch (const std::exception& e) {
    return usage(e.what());
  }
  if (out.empty()) return usage("--out MAP.png is required");
  if (!(half > 0.0) || pixels < 16 || pixels > 4000) return usage("bad --half or --pixels");

  stride::control::SteppingStrategyParams p;
  std::optional<stride::control::SteppingLimits> limits;
  if (!coman) {
    try {
      const stride::firmware::RobotConfig c = stride::firmware::load_robot_config(robot);
      if (!c.control) return usage("the robot config has no control section");
      p = c.control->walking.stepping_strategy;
      limits.emplace(c.control->walking.limits);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "stride-sim stepping-map: %s\n", e.what());
      return 2;
    }
  }
  if (delta) p.delta_m = *delta;
  if (const char* e = stride::control::validate(p); e[0] != '\0') return usage(e);
  const double w = width.value_or(p.l_max_m);
  const stride::control::StanceFeet feet = stride::control::feet_side_by_side({0, 0, 0}, w);
  const stride::control::SteppingLimits* lim = limits ? &*limits : nullptr;

  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(pixels) * pixels * 3);
  std::FILE* f = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
  if (f) std::fprintf(f, "px_m,py_m,action\n");
  std::array<int, 4> count{};
  const double step = 2.0 * half / (pixels - 1);
  for (int r = 0; r < pixels; ++r) {
    for (int c = 0; c < pixels; ++c) {
      // Top view: forward (x) up, left (y) to the left.
      const Eigen::Vector2d P(half - r * step, half - c * step);
      const SteppingAction a = stride::control::decide_steps_toward(feet, P, lim, p).action;
      ++count[static_cast<int>(a)];
      std::copy(kColour[static_cast<int>(a)].begin(), kColour[static_cast<int>(a)].end(),
                rgb.begin() + (r * pixels + c) * 3);
      if (f) std::fprintf(f, "%.4f,%.4f,c%d\n", P.x(), P.y(), static_cast<int>(a) + 1);
    }
  }
  if (f) std::fclose(f);
  const auto paint = [&](double x, double y, std::array<std::uint8_t, 3> colour) {
    const int r = static_cast<int>(std::lround((half - x) / step));
    const int c = static_cast<int>(std::lround((half - y) / step));
    if (r < 0 || r >= pixels || c < 0 || c >= pixels) return;
    std::copy(colour.begin(), colour.end(), rgb.begin() + (r * pixels + c) * 3);
  };
  // The soles (this robot's 0.22 x 0.11 m, or COMAN-sized with --coman) and x0.
  const double fl = lim ? lim->params().foot_length_m : 0.15,
               fw = lim ? lim->params().foot_width_m : 0.08;
  for (const stride::control::Pose2* s : {&feet.left, &feet.right}) {
    for (double u = -0.5; u <= 0.5; u += step / fl * 0.5) {
      paint(s->x_m + u * fl, s->y_m + 0.5 * fw, {0, 0, 0});
      paint(s->x_m + u * fl, s->y_m - 0.5 * fw, {0, 0, 0});
    }
    for (double u = -0.5; u <= 0.5; u += step / fw * 0.5) {
      paint(s->x_m + 0.5 * fl, s->y_m + u * fw, {0, 0, 0});
      paint(s->x_m - 0.5 * fl, s->y_m + u * fw, {0, 0, 0});
    }
  }
  for (int k = -2; k <= 2; ++k) {
    paint(k * step, 0.0, {255, 255, 255});
    paint(0.0, k * step, {255, 255, 255});
  }
  const int key = std::max(4, pixels / 25);
  for (int a = 0; a < 4; ++a) {
    for (int r = 2; r < 2 + key; ++r) {
      for (int c = 2 + a * (key + 2); c < 2 + a * (key + 2) + key; ++c) {
        std::copy(kColour[a].begin(), kColour[a].end(), rgb.begin() + (r * pixels + c) * 3);
      }
    }
  }
  if (!write_png(out, pixels, pixels, rgb)) {
    std::fprintf(stderr, "stride-sim stepping-map: cannot write %s\n", out.c_str());
    return 1;
  }
  std::printf(
      "stepping map: stance %.3f m, delta %.3f m (l_max - l_min %.3f m), %s; cells c1 %d c2 %d "
      "c3 %d c4 %d -> %s\n",
      w, p.delta_m, p.l_max_m - p.l_min_m, lim ? "with the robot's stepping limits" : "sector only",
      count[0], count[1], count[2], count[3], out.c_str());
  return 0;
}
