// Light grids and their quadrature weights (lightgrid.hpp).
#include "panorelight/math/lightgrid.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string_view>

#include "panorelight/core/error.hpp"

namespace pano {
namespace {

constexpr double kPi = std::numbers::pi;

glm::dvec3 from_angles(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Fejér's first rule on [−1, 1] in t = cosθ with nodes θ_j = (j+1/2)π/n: weights in dt.
std::vector<double> fejer1(int n) {
  std::vector<double> w(n);
  for (int j = 0; j < n; ++j) {
    double th = (j + 0.5) * kPi / n, sum = 0.0;
    for (int m = 1; m <= n / 2; ++m) sum += std::cos(2.0 * m * th) / (4.0 * m * m - 1.0);
    w[j] = (2.0 / n) * (1.0 - 2.0 * sum);
  }
  return w;
}

// P_n(t) and its derivative P_n'(t) by the three-term recurrence.
void legendre_with_derivative(int n, double t, double& pn, double& dpn) {
  double p0 = 1.0, p1 = t;
  for (int k = 2; k <= n; ++k) {
    double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  pn = (n == 0) ? 1.0 : p1;
  double pn1 = (n <= 1) ? 1.0 : p0;
  dpn = n * (t * pn - pn1) / (t * t - 1.0);
}

// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n, double precision).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.resize(n);
  w.resize(n);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (n + 0.5)), pn, dp;
    for (int it = 0; it < 100; ++it) {
      legendre_with_derivative(n, t, pn, dp);
      double dt = pn / dp;
      t -= dt;
      if (std::abs(dt) < 1e-16) break;
    }
    legendre_with_derivative(n, t, pn, dp);
    x[i] = t;
    w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
  }
}

// At most kMaxLights directions, checked before anything is built (found by fuzz_spec:
// "gauss:822" used to build 1.35 M directions before being refused).
constexpr size_t kMaxLights = 65536;
void check_count(const std::string& spec, size_t n) {
  if (n > kMaxLights)
    throw_usage("bad light grid '{}': {} lights, more than {}", spec, n, kMaxLights);
}

// A ring count or Gauss order (1..4096), or a Fibonacci grid's light count (1..kMaxLights).
int parse_count(std::string_view s, const std::string& spec, int max = 4096) {
  if (s.empty() || s.size() > 5) throw_usage("bad light grid '{}': expected a size", spec);
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') throw_usage("bad light grid '{}': '{}' is not a number", spec, s);
    v = v * 10 + (c - '0');
  }
  if (v < 1 || v > max)
    throw_usage("bad light grid '{}': size {} out of range 1..{}", spec, v, max);
  return v;
}

void parse_pair(std::string_view s, const std::string& spec, int& a, int& b) {
  size_t x = s.find('x');
  if (x == std::string_view::npos) throw_usage("bad light grid '{}': expected NTHETAxNPHI", spec);
  a = parse_count(s.substr(0, x), spec);
  b = parse_count(s.substr(x + 1), spec);
}

void ring_grid(LightGrid& g, const std::vector<double>& thetas, const std::vector<double>& wt) {
  for (size_t j = 0; j < thetas.size(); ++j)
    for (int i = 0; i < g.n_phi; ++i) {
      double phi = 2.0 * kPi * (i + 0.5) / g.n_phi;
      g.dirs.push_back(from_angles(thetas[j], phi));
      g.weights.push_back(wt[j] * 2.0 * kPi / g.n_phi);
    }
}

}  // namespace

std::string LightGrid::spec() const {
  switch (kind) {
    case GridKind::LatLong:
      return fmt::format("latlong:{}x{}", n_theta, n_phi);
    case GridKind::HemiLatLong:
      return fmt::format("hemi-latlong:{}x{}", n_theta, n_phi);
    case GridKind::Gauss:
      return fmt::format("gauss:{}", n_theta);
    case GridKind::Fibonacci:
      return fmt::format("fibonacci:{}", n_theta);
  }
  return "";
}

int LightGrid::exact_band() const {
  switch (kind) {
    case GridKind::LatLong: {
      // Fejér-1 with n nodes integrates polynomials in cosθ of degree ≤ n−1; products of
      // band ≤ L have degree 2L; azimuthally n_φ points integrate e^{imφ} for |m| < n_φ.
      int lt = (n_theta - 1) / 2, lp = (n_phi - 1) / 2;
      return std::min(lt, lp);
    }
    case GridKind::Gauss:
      return std::min(n_theta - 1, (n_phi - 1) / 2);
    default:
      return -1;
  }
}

LightGrid make_grid(const std::string& spec) {
  size_t colon = spec.find(':');
  if (colon == std::string::npos)
    throw_usage(
        "bad light grid '{}': expected KIND:SIZE (latlong:16x32, fibonacci:512, "
        "gauss:8, hemi-latlong:8x32)",
        spec);
  std::string kind = spec.substr(0, colon);
  std::string_view rest = std::string_view(spec).substr(colon + 1);
  LightGrid g;
  if (kind == "latlong" || kind == "hemi-latlong") {
    g.kind = kind == "latlong" ? GridKind::LatLong : GridKind::HemiLatLong;
    parse_pair(rest, spec, g.n_theta, g.n_phi);
    check_count(spec, size_t(g.n_theta) * size_t(g.n_phi));
    std::vector<double> w = fejer1(g.n_theta), th(g.n_theta);
    for (int j = 0; j < g.n_theta; ++j) th[j] = (j + 0.5) * kPi / g.n_theta;
    if (g.kind == GridKind::HemiLatLong) {
      // Map θ ∈ [0, π] → [0, π/2] through t = cosθ ∈ [−1, 1] → t' = (t + 1)/2 ∈ [0, 1]:
      // Fejér nodes in t' on [0, 1] with weights halved (dt' = dt/2).
      for (int j = 0; j < g.n_theta; ++j) {
        double t = (std::cos(th[j]) + 1.0) * 0.5;
        th[j] = std::acos(t);
        w[j] *= 0.5;
      }
    }
    ring_grid(g, th, w);
  } else if (kind == "gauss") {
    g.kind = GridKind::Gauss;
    g.n_theta = parse_count(rest, spec);
    g.n_phi = 2 * g.n_theta;
    check_count(spec, size_t(g.n_theta) * size_t(g.n_phi));
    std::vector<double> x, w, th(g.n_theta);
    gauss_legendre(g.n_theta, x, w);
    for (int j = 0; j < g.n_theta; ++j) th[j] = std::acos(x[j]);
    ring_grid(g, th, w);
  } else if (kind == "fibonacci") {
    g.kind = GridKind::Fibonacci;
    g.n_theta = parse_count(rest, spec, int(kMaxLights));
    g.n_phi = 1;
    check_count(spec, size_t(g.n_theta));
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    int n = g.n_theta;
    for (int i = 0; i < n; ++i) {
      double z = 1.0 - (2.0 * i + 1.0) / n;
      double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      double phi = golden * i;
      g.dirs.push_back({r * std::cos(phi), r * std::sin(phi), z});
      g.weights.push_back(4.0 * kPi / n);
    }
  } else {
    throw_usage(
        "bad light grid '{}': unknown kind '{}' (latlong, fibonacci, gauss, "
        "hemi-latlong)",
        spec, kind);
  }
  return g;
}

nlohmann::ordered_json grid_to_json(const LightGrid& g) {
  nlohmann::ordered_json j;
  const char* kinds[] = {"latlong", "gauss", "fibonacci", "hemi-latlong"};
  j["kind"] = kinds[int(g.kind)];
  j["spec"] = g.spec();
  j["count"] = g.size();
  j["exact_band"] = g.exact_band();
  auto dirs = nlohmann::ordered_json::array();
  for (const auto& d : g.dirs) dirs.push_back({d.x, d.y, d.z});
  j["directions"] = dirs;
  j["weights"] = g.weights;
  return j;
}

LightGrid grid_from_json(const nlohmann::ordered_json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("spec") || !j["spec"].is_string())
    throw_input(file, "light grid: missing 'spec'");
  LightGrid g;
  try {
    g = make_grid(j["spec"].get<std::string>());
  } catch (const Error& e) {
    throw_input(file, "light grid: {}", e.what());
  }
  // The stored directions and weights must be the ones the spec defines.
  if (!j.contains("directions") || !j.contains("weights") || !j["directions"].is_array() ||
      !j["weights"].is_array() || j["directions"].size() != g.size() ||
      j["weights"].size() != g.size())
    throw_input(file, "light grid: directions/weights do not match '{}'", g.spec());
  for (size_t i = 0; i < g.size(); ++i) {
    const auto& d = j["directions"][i];
    const auto& w = j["weights"][i];
    if (!d.is_array() || d.size() != 3 || !w.is_number())
      throw_input(file, "light grid: entry {} malformed", i);
    glm::dvec3 v(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
    if (std::abs(v.x - g.dirs[i].x) + std::abs(v.y - g.dirs[i].y) + std::abs(v.z - g.dirs[i].z) >
        1e-9)
      throw_input(file, "light grid: direction {} does not match '{}'", i, g.spec());
  }
  return g;
}

}  // namespace pano
