// panorelight — the sun's position in the sky for a site and a UTC date-time.
//
// Source: NOAA Global Monitoring Laboratory's solar calculator (the "NOAA_Solar_Calculations"
// spreadsheet, gml.noaa.gov/grad/solcalc/calcdetails.html), which implements the low-precision
// formulas of J. Meeus, "Astronomical Algorithms" (2nd ed., 1998, ch. 25 and 28). NOAA states
// them accurate to about one arc-minute (0.017°) for dates 1901–2099 and latitudes within
// ±72°; ΔT (TT − UT, ~70 s) is ignored, as there. In Julian centuries JC from J2000.0:
//   JD (Meeus ch. 7, Gregorian calendar), JC = (JD − 2451545) / 36525
//   L0 = 280.46646 + JC(36000.76983 + 0.0003032 JC)      geometric mean longitude (deg)
//   M  = 357.52911 + JC(35999.05029 − 0.0001537 JC)       mean anomaly (deg)
//   e  = 0.016708634 − JC(0.000042037 + 0.0000001267 JC)  orbital eccentricity
//   C  = sin M (1.914602 − JC(0.004817 + 0.000014 JC)) + sin 2M (0.019993 − 0.000101 JC)
//        + 0.000289 sin 3M                                equation of the centre
//   λ  = L0 + C − 0.00569 − 0.00478 sin(125.04 − 1934.136 JC)   apparent longitude
//   ε  = 23° 26′ (21.448 − JC(46.815 + JC(0.00059 − 0.001813 JC)))″
//        + 0.00256 cos(125.04 − 1934.136 JC)              corrected obliquity
//   δ  = asin(sin ε sin λ)                                declination
//   EoT (minutes) = 4·deg(y sin 2L0 − 2e sin M + 4ey sin M cos 2L0 − ½y² sin 4L0
//                   − 1.25e² sin 2M), y = tan²(ε/2)
//   true solar time (min) = UTC minutes of the day + EoT + 4·longitude (east positive);
//   hour angle H = tst/4 − 180°; cos z = sin φ sin δ + cos φ cos δ cos H (φ latitude);
//   azimuth A clockwise from north (east = 90°), from cos A' = (sin φ cos z − sin δ)/(cos φ sin z):
//   A = A' + 180° for H > 0 (afternoon), 540° − A' otherwise, mod 360°.
//   Atmospheric refraction R (NOAA's, in arc-seconds, of the geometric elevation h°):
//   h > 85: 0; 5 < h ≤ 85: 58.1/tan h − 0.07/tan³ h + 0.000086/tan⁵ h;
//   −0.575 < h ≤ 5: 1735 + h(−518.2 + h(103.4 + h(−12.79 + 0.711h))); else −20.772/tan h.
// The apparent elevation (h + R) is where the sun is seen and what lights a scene.
//
// Checked (test_sun_position) against Reda & Andreas 2004 ("Solar Position Algorithm for Solar
// Radiation Applications", NREL/TP-560-34302, table A4.1): 2003-10-17 12:30:30 at UTC −7 h,
// latitude 39.742476°, longitude −105.1786°: topocentric zenith 50.11162°, azimuth 194.34024°;
// this formula gives both within 0.02° (stated tolerance).
//
// Conventions: latitude north positive, longitude east positive, degrees; UTC as a calendar
// date and fractional hours (which may run past 0..24: the day rolls over).
#pragma once

#include <string>

namespace pano {

struct CivilDate {
  int year = 2000, month = 1, day = 1;
};

// True for a Gregorian date in 1901..2099 (the formula's stated range) that exists.
bool valid_date(const CivilDate& d);
// Parses "YYYY-MM-DD"; false when malformed or not valid_date.
bool parse_date(const std::string& s, CivilDate& out);

// Julian date of `d` at `utc_hours` past its 0h UTC (Meeus ch. 7).
double julian_date(const CivilDate& d, double utc_hours);

struct SunPosition {
  double azimuth_deg = 0;    // clockwise from north, [0, 360)
  double elevation_deg = 0;  // apparent: geometric + refraction
  double geometric_elevation_deg = 0;
  double declination_deg = 0;
  double equation_of_time_min = 0;
  double zenith_deg() const { return 90.0 - elevation_deg; }
};

// The sun seen from (latitude, longitude) at UTC date-time (NOAA, above).
SunPosition sun_position(const CivilDate& utc_date, double utc_hours, double latitude_deg,
                         double longitude_deg);

// NOAA's refraction correction (degrees) for a geometric elevation (degrees).
double refraction_deg(double geometric_elevation_deg);

}  // namespace pano
