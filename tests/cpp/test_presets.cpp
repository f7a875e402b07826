// The C++ presets (presets.hpp) equal the vehicle files the Python package loads
// (python/auvtrack/data/vehicles/*.toml): a minimal line parser reads the few keys those files
// use, the test applies the loader's rules (auvtrack.vehicles.parameters_from_mapping) and
// compares every parameter, exactly in double. A key the parser does not know fails the test, so
// a new parameter in a file cannot be silently ignored here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "auvtrack/presets.hpp"

namespace auvtrack {
namespace {

/// The folder of the vehicle files: $AUVTRACK_VEHICLE_DIR, else found from this source file's
/// path (CMake compiles test sources by absolute path).
std::string vehicle_dir() {
  if (const char* env = std::getenv("AUVTRACK_VEHICLE_DIR")) return env;
  std::string here = __FILE__;
  const auto slash = here.find_last_of('/');
  here = slash == std::string::npos ? std::string(".") : here.substr(0, slash);
  return here + "/../../python/auvtrack/data/vehicles";
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

/// "section.key" -> numbers (a scalar is a list of one); booleans are kept apart.
struct Toml {
  std::map<std::string, std::vector<double>> numbers;
  std::map<std::string, bool> booleans;
  std::set<std::string> strings;
  std::vector<std::string> errors;

  bool has(const std::string& key) const { return numbers.count(key) || booleans.count(key); }
  double scalar(const std::string& key) {
    const auto it = numbers.find(key);
    if (it == numbers.end() || it->second.size() != 1) {
      errors.push_back("expected a number at " + key);
      return std::nan("");
    }
    return it->second[0];
  }
  std::vector<double> list(const std::string& key, std::size_t n) {
    const auto it = numbers.find(key);
    if (it == numbers.end() || it->second.size() != n) {
      errors.push_back("expected " + std::to_string(n) + " numbers at " + key);
      return std::vector<double>(n, std::nan(""));
    }
    return it->second;
  }
};

bool parse_number(const std::string& text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);  // correctly rounded, like Python's float()
  return end == t.c_str() + t.size();
}

Toml parse_toml(const std::string& path) {
  Toml toml;
  std::ifstream in(path);
  if (!in) {
    toml.errors.push_back("cannot open " + path);
    return toml;
  }
  std::string line, section;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    // Strip a comment that is not inside a string.
    bool in_string = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '"') in_string = !in_string;
      if (line[i] == '#' && !in_string) {
        line.resize(i);
        break;
      }
    }
    line = trim(line);
    if (line.empty()) continue;
    // The [thrusters] section describes actuators, which VehicleParameters does not hold; its
    // lines (multi-line arrays included) are skipped up to the next model section.
    static const std::set<std::string> model_sections = {"rigid_body", "added_mass", "damping",
                                                         "hydrostatics", "thrusters"};
    if (line.front() == '[' && model_sections.count(trim(line.substr(1, line.size() - 2)))) {
      section = trim(line.substr(1, line.size() - 2));
      continue;
    }
    if (section == "thrusters") continue;
    if (line.front() == '[') {
      toml.errors.push_back(where + ": bad or unknown section header " + line);
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      toml.errors.push_back(where + ": not a key = value line");
      continue;
    }
    const std::string key = (section.empty() ? "" : section + ".") + trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    if (value.front() == '"') {
      toml.strings.insert(key);
    } else if (value == "true" || value == "false") {
      toml.booleans[key] = value == "true";
    } else if (value.front() == '[') {
      if (value.back() != ']') {
        toml.errors.push_back(where + ": arrays must close on their line (minimal parser)");
        continue;
      }
      std::vector<double> xs;
      std::stringstream items(value.substr(1, value.size() - 2));
      std::string item;
      while (std::getline(items, item, ',')) {
        double x = 0;
        if (!parse_number(item, x)) toml.errors.push_back(where + ": not a number: " + item);
        xs.push_back(x);
      }
      toml.numbers[key] = xs;
    } else {
      double x = 0;
      if (!parse_number(value, x)) toml.errors.push_back(where + ": not a number: " + value);
      toml.numbers[key] = {x};
    }
  }
  const std::set<std::string> known = {"name",
                                       "source",
                                       "M",
                                       "rigid_body.mass",
                                       "rigid_body.inertia",
                                       "rigid_body.r_g",
                                       "added_mass.diagonal",
                                       "damping.linear",
                                       "damping.quadratic",
                                       "hydrostatics.gravity",
                                       "hydrostatics.neutral",
                                       "hydrostatics.buoyancy",
                                       "hydrostatics.water_density",
                                       "hydrostatics.displaced_volume",
                                       "hydrostatics.r_b"};
  auto check_known = [&](const std::string& key) {
    if (!known.count(key)) toml.errors.push_back(path + ": key '" + key + "' unknown to this test");
  };
  for (const auto& kv : toml.numbers) check_known(kv.first);
  for (const auto& kv : toml.booleans) check_known(kv.first);
  for (const auto& key : toml.strings) check_known(key);
  return toml;
}

Matrix3<double> skew(const Vector3<double>& x) {
  return so3::hat<double>(x);
}

Vector3<double> vec3(const std::vector<double>& xs) {
  return Vector3<double>(xs[0], xs[1], xs[2]);
}

/// The loader's rules (python/auvtrack/vehicles.py, parameters_from_mapping), in its order.
VehicleParameters<double> parameters_from_toml(Toml& toml) {
  VehicleParameters<double> p;
  const double mass = toml.scalar("rigid_body.mass");
  const Vector3<double> r_g =
      toml.has("rigid_body.r_g") ? vec3(toml.list("rigid_body.r_g", 3)) : Vector3<double>::Zero();
  p.M.setZero();
  if (toml.has("M")) {
    const auto d = toml.list("M", 6);
    for (int i = 0; i < 6; ++i) p.M(i, i) = d[i];
  } else {
    const auto inertia = toml.list("rigid_body.inertia", 3);
    p.M.topLeftCorner<3, 3>() = mass * Matrix3<double>::Identity();
    p.M.topRightCorner<3, 3>() = -mass * skew(r_g);
    p.M.bottomLeftCorner<3, 3>() = mass * skew(r_g);
    for (int i = 0; i < 3; ++i) p.M(3 + i, 3 + i) = inertia[i];
    if (toml.has("added_mass.diagonal")) {
      const auto a = toml.list("added_mass.diagonal", 6);
      for (int i = 0; i < 6; ++i) p.M(i, i) = p.M(i, i) + a[i];
    }
  }
  const auto linear = toml.list("damping.linear", 6), quadratic = toml.list("damping.quadratic", 6);
  p.D_linear.setZero();
  for (int i = 0; i < 6; ++i) {
    p.D_linear(i, i) = linear[i];
    p.D_quadratic[i] = quadratic[i];
  }
  const double gravity = toml.scalar("hydrostatics.gravity");
  p.W = mass * gravity;
  if (toml.booleans.count("hydrostatics.neutral")) {
    if (!toml.booleans["hydrostatics.neutral"]) toml.errors.push_back("neutral must be true");
    p.B = p.W;
  } else if (toml.has("hydrostatics.buoyancy")) {
    p.B = toml.scalar("hydrostatics.buoyancy");
  } else {
    p.B = toml.scalar("hydrostatics.water_density") * gravity *
          toml.scalar("hydrostatics.displaced_volume");
  }
  p.r_g = r_g;
  p.r_b = toml.has("hydrostatics.r_b") ? vec3(toml.list("hydrostatics.r_b", 3))
                                       : Vector3<double>::Zero();
  return p;
}

VehicleParameters<double> from_file(const std::string& stem) {
  Toml toml = parse_toml(vehicle_dir() + "/" + stem + ".toml");
  const VehicleParameters<double> p = parameters_from_toml(toml);
  for (const auto& e : toml.errors) ADD_FAILURE() << e;
  return p;
}

void expect_equal(const VehicleParameters<double>& preset, const VehicleParameters<double>& file) {
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      EXPECT_EQ(preset.M(r, c), file.M(r, c)) << "M(" << r << "," << c << ")";
      EXPECT_EQ(preset.D_linear(r, c), file.D_linear(r, c)) << "D_linear(" << r << "," << c << ")";
    }
    EXPECT_EQ(preset.D_quadratic[r], file.D_quadratic[r]) << "D_quadratic[" << r << "]";
  }
  EXPECT_EQ(preset.W, file.W);
  EXPECT_EQ(preset.B, file.B);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(preset.r_g[i], file.r_g[i]) << "r_g[" << i << "]";
    EXPECT_EQ(preset.r_b[i], file.r_b[i]) << "r_b[" << i << "]";
  }
  EXPECT_EQ(preset.check(), nullptr);
}

/// The float preset is the double one rounded (to a few ulp: float sums round differently).
void expect_close(const VehicleParameters<float>& f, const VehicleParameters<double>& d) {
  auto near = [](float a, double b) {
    return std::abs(double(a) - b) <= 4e-7 * std::abs(b) + 1e-12;
  };
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      EXPECT_TRUE(near(f.M(r, c), d.M(r, c))) << "M(" << r << "," << c << ")";
      EXPECT_TRUE(near(f.D_linear(r, c), d.D_linear(r, c)));
    }
    EXPECT_TRUE(near(f.D_quadratic[r], d.D_quadratic[r]));
  }
  EXPECT_TRUE(near(f.W, d.W));
  EXPECT_TRUE(near(f.B, d.B));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(near(f.r_b[i], d.r_b[i]) && near(f.r_g[i], d.r_g[i]));
  EXPECT_EQ(f.check(), nullptr);
}

TEST(Presets, OdinSurrogateEqualsOdinToml) {
  const auto file = from_file("odin");
  expect_equal(odin_surrogate<double>(), file);
  expect_close(odin_surrogate<float>(), file);
  EXPECT_EQ(file.M(0, 0), 189.0);  // the parser really read the file
}

TEST(Presets, Fossen1994EqualsFossen1994Toml) {
  const auto file = from_file("fossen1994");
  expect_equal(fossen1994<double>(), file);
  expect_close(fossen1994<float>(), file);
  EXPECT_EQ(file.M(4, 4), 80.0);
}

TEST(Presets, BlueRov2HeavyEqualsBlueRov2HeavyToml) {
  const auto file = from_file("bluerov2_heavy");
  expect_equal(bluerov2_heavy<double>(), file);
  expect_close(bluerov2_heavy<float>(), file);
  EXPECT_LT(file.B, file.W);  // B = 131.45 N < W = 132.44 N: about 1 N heavy in water
  EXPECT_EQ(file.r_b.z(), -0.01);
}

TEST(Presets, TheParserRejectsWhatItCannotRead) {
  // A key the test does not know must be reported, not skipped.
  const std::string path = ::testing::TempDir() + "auvtrack_preset_probe.toml";
  {
    std::ofstream out(path);
    out << "[rigid_body]\nmass = 1.0\nvolume = 2.0 # unknown\n[damping]\nlinear = [1, 2\n";
  }
  const Toml toml = parse_toml(path);
  EXPECT_EQ(toml.errors.size(), 2u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace auvtrack
