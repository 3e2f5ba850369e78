// The sun's position (sun_position.hpp states the formulas and their source).
#include "panorelight/math/sun_position.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pano {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

double rad(double d) {
  return d * kRad;
}
double deg(double r) {
  return r / kRad;
}
double mod360(double x) {
  return x - 360.0 * std::floor(x / 360.0);
}

bool leap(int y) {
  return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

int days_in_month(int y, int m) {
  static const int n[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && leap(y) ? 29 : n[m - 1];
}

}  // namespace

bool valid_date(const CivilDate& d) {
  return d.year >= 1901 && d.year <= 2099 && d.month >= 1 && d.month <= 12 && d.day >= 1 &&
         d.day <= days_in_month(d.year, d.month);
}

bool parse_date(const std::string& s, CivilDate& out) {
  if (s.size() != 10 || s[4] != '-' || s[7] != '-') return false;
  for (size_t i : {0, 1, 2, 3, 5, 6, 8, 9})
    if (s[i] < '0' || s[i] > '9') return false;
  CivilDate d;
  d.year = std::stoi(s.substr(0, 4));
  d.month = std::stoi(s.substr(5, 2));
  d.day = std::stoi(s.substr(8, 2));
  if (!valid_date(d)) return false;
  out = d;
  return true;
}

double julian_date(const CivilDate& d, double utc_hours) {
  int y = d.year, m = d.month;
  if (m <= 2) {
    y -= 1;
    m += 12;
  }
  const int a = y / 100, b = 2 - a + a / 4;
  return std::floor(365.25 * (y + 4716)) + std::floor(30.6001 * (m + 1)) + d.day + b - 1524.5 +
         utc_hours / 24.0;
}

double refraction_deg(double h) {
  double r = 0;  // arc-seconds
  if (h > 85.0) {
    r = 0;
  } else if (h > 5.0) {
    const double t = std::tan(rad(h));
    r = 58.1 / t - 0.07 / (t * t * t) + 0.000086 / (t * t * t * t * t);
  } else if (h > -0.575) {
    r = 1735.0 + h * (-518.2 + h * (103.4 + h * (-12.79 + h * 0.711)));
  } else {
    r = -20.772 / std::tan(rad(h));
  }
  return r / 3600.0;
}

SunPosition sun_position(const CivilDate& date, double utc_hours, double lat, double lon) {
  const double jd = julian_date(date, utc_hours);
  const double jc = (jd - 2451545.0) / 36525.0;
  const double l0 = mod360(280.46646 + jc * (36000.76983 + jc * 0.0003032));
  const double m = 357.52911 + jc * (35999.05029 - 0.0001537 * jc);
  const double e = 0.016708634 - jc * (0.000042037 + 0.0000001267 * jc);
  const double c = std::sin(rad(m)) * (1.914602 - jc * (0.004817 + 0.000014 * jc)) +
                   std::sin(rad(2 * m)) * (0.019993 - 0.000101 * jc) +
                   std::sin(rad(3 * m)) * 0.000289;
  const double omega = 125.04 - 1934.136 * jc;
  const double lambda = l0 + c - 0.00569 - 0.00478 * std::sin(rad(omega));
  const double eps0 =
      23.0 + (26.0 + (21.448 - jc * (46.815 + jc * (0.00059 - jc * 0.001813))) / 60.0) / 60.0;
  const double eps = eps0 + 0.00256 * std::cos(rad(omega));
  const double decl = deg(std::asin(std::sin(rad(eps)) * std::sin(rad(lambda))));
  const double yv = std::tan(rad(eps / 2)) * std::tan(rad(eps / 2));
  const double eot =
      4.0 * deg(yv * std::sin(2 * rad(l0)) - 2 * e * std::sin(rad(m)) +
                4 * e * yv * std::sin(rad(m)) * std::cos(2 * rad(l0)) -
                0.5 * yv * yv * std::sin(4 * rad(l0)) - 1.25 * e * e * std::sin(2 * rad(m)));
  const double day_min = utc_hours * 60.0;
  double tst = std::fmod(day_min + eot + 4.0 * lon, 1440.0);
  if (tst < 0) tst += 1440.0;
  const double ha = tst / 4.0 < 0 ? tst / 4.0 + 180.0 : tst / 4.0 - 180.0;
  const double cz = std::sin(rad(lat)) * std::sin(rad(decl)) +
                    std::cos(rad(lat)) * std::cos(rad(decl)) * std::cos(rad(ha));
  const double zen = deg(std::acos(std::clamp(cz, -1.0, 1.0)));
  const double den = std::cos(rad(lat)) * std::sin(rad(zen));
  double az = 0;
  if (std::fabs(den) > 1e-12) {
    const double ca = (std::sin(rad(lat)) * std::cos(rad(zen)) - std::sin(rad(decl))) / den;
    const double a = deg(std::acos(std::clamp(ca, -1.0, 1.0)));
    az = ha > 0 ? mod360(a + 180.0) : mod360(540.0 - a);
  }
  SunPosition p;
  p.geometric_elevation_deg = 90.0 - zen;
  p.elevation_deg = p.geometric_elevation_deg + refraction_deg(p.geometric_elevation_deg);
  p.azimuth_deg = az;
  p.declination_deg = decl;
  p.equation_of_time_min = eot;
  return p;
}

}  // namespace pano
