// The built-in capture's face: a height-field skin surface and the dense 141-marker layout
// on its right half and midline (optimark/synth.hpp documents the frame and the rules).
// Users never include this file.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "synth_fp_begin.hpp"
#include "synth_random.hpp"

namespace optimark {
namespace detail {
namespace synth {

/// A point or displacement in the face frame (mm). Plain doubles, not Eigen: the generator's
/// arithmetic must stay a fixed sequence of IEEE operations (see synth_fp_begin.hpp).
struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3& operator+=(Vec3& a, Vec3 b) { return a = a + b; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 unit(Vec3 a) {
  const double n = norm(a);
  return n > 0 ? (1.0 / n) * a : Vec3{};
}
/// Mirror image in the midline plane x = 0 (right half <-> left half).
inline Vec3 mirror(Vec3 a) { return {-a.x, a.y, a.z}; }

inline double clamp01(double t) { return t < 0 ? 0.0 : (t > 1 ? 1.0 : t); }
/// 0 for t <= 0, 1 for t >= 1, C1-smooth in between (3t^2 - 2t^3).
inline double smoothstep(double t) {
  t = clamp01(t);
  return t * t * (3.0 - 2.0 * t);
}
/// Gaussian bump exp(-(dx^2/rx^2 + dy^2/ry^2) / 2), with our own exp-free evaluation:
/// a smooth compact bump (1 - q/9)^4 for q = dx^2/rx^2 + dy^2/ry^2 < 9, close to the Gaussian
/// out to 3 radii and exactly 0 beyond (no std::exp, see synth_random.hpp).
inline double bump(double dx, double dy, double rx, double ry) {
  const double q = (dx * dx) / (rx * rx) + (dy * dy) / (ry * ry);
  if (q >= 9.0) return 0.0;
  const double u = 1.0 - q / 9.0;
  const double u2 = u * u;
  return u2 * u2;
}

// ---- skin surface ----------------------------------------------------------------------------
//
// z(x, y) = ellipsoidal head (semi-axes 82 x 125 x 90 mm, front at z = 0 for x = 0, y = -25)
//         + nose ridge + brow ridge + cheekbone + lips + chin - eye socket.
// The features are compact bumps; the nose ridge grows from the bridge to the tip (y = -44)
// and ends at the subnasale, which is what makes the nose protrude in a side view.
inline double head_z(double x, double y) {
  const double qx = x / 82.0, qy = (y + 25.0) / 125.0;
  const double q = 1.0 - qx * qx - qy * qy;
  return 90.0 * (std::sqrt(q > 0.02 ? q : 0.02) - 1.0);
}
inline double nose_z(double x, double y) {
  if (y > 14.0 || y < -54.0) return 0.0;
  // Height along the ridge: 4 mm at the bridge rising to 21 mm at the tip, then a quick drop.
  const double height = y > -44.0 ? 4.0 + 17.0 * smoothstep((12.0 - y) / 56.0)
                                  : 21.0 * (1.0 - smoothstep((-44.0 - y) / 10.0));
  const double width = 6.0 + 6.0 * smoothstep((4.0 - y) / 48.0);  // alae are wider than the bridge
  return height * bump(x, 0.0, width, 1.0);
}
inline double surface_z(double x, double y) {
  return head_z(x, y) + nose_z(x, y)                  //
         - 8.0 * bump(x + 32.0, y - 1.0, 9.0, 7.0)    // eye socket
         + 4.0 * bump(x + 30.0, y - 15.0, 12.0, 4.0)  // brow ridge
         + 4.0 * bump(x + 52.0, y + 28.0, 10.0, 9.0)  // cheekbone
         + 6.0 * bump(x, y + 72.0, 14.0, 7.0)         // lips
         + 9.0 * bump(x, y + 110.0, 16.0, 10.0);      // chin
}
inline Vec3 on_surface(double x, double y) { return {x, y, surface_z(x, y)}; }
/// A point `depth` mm under the skin at (x, y): where muscles attach to bone.
inline Vec3 under_surface(double x, double y, double depth) {
  return {x, y, surface_z(x, y) - depth};
}

// ---- dense marker layout ---------------------------------------------------------------------

enum RegionId : int { kBrowForehead, kEye, kNose, kCheek, kMouth, kChin, kRegionCount };

struct RegionInfo {
  const char* name;    // region name in the RegionMap
  const char* prefix;  // marker name prefix: prefix + two-digit number
  int count;           // markers in the region (the paper's Table 1)
};
constexpr RegionInfo kRegions[kRegionCount] = {
    {"eyebrow_forehead", "brow", 25}, {"eye", "eye", 8},      {"nose", "nose", 15},
    {"cheek", "cheek", 56},           {"mouth", "mouth", 14}, {"chin", "chin", 23},
};

/// `count` markers evenly spaced from (x0, y0) to (x1, y1) in the front (x-y) view, lifted
/// onto the skin. Strips are rows: listed top to bottom, each from medial (x near 0) to
/// lateral, so a region's marker numbers follow that reading order. A strip starting at
/// x0 = 0 puts its first marker on the midline.
struct Strip {
  RegionId region;
  int count;
  double x0, y0, x1, y1;
};

// clang-format off
constexpr Strip kLayout[] = {
  // eyebrow_forehead (25): four forehead rows up to the hairline, then the eyebrow.
  {kBrowForehead, 5,   0,  66, -44,  64},
  {kBrowForehead, 5,   0,  54, -48,  53},
  {kBrowForehead, 5,   0,  42, -52,  41},
  {kBrowForehead, 5,   0,  30, -56,  30},
  {kBrowForehead, 1,   0,  18,   0,  18},   // glabella
  {kBrowForehead, 4, -14,  20, -56,  21},   // eyebrow, head to tail
  // eye (8): upper lid, the two canthi, lower lid, around the eye at (-32, 1).
  {kEye,          3, -25,   7, -39,   7},
  {kEye,          2, -18,   1, -47,   2},   // inner and outer canthus
  {kEye,          3, -25,  -7, -39,  -7},
  // nose (15): bridge to tip on the midline, side wall, ala, subnasale.
  {kNose,         1,   0,   6,   0,   6},
  {kNose,         2,   0,  -4,  -9,  -3},
  {kNose,         2,   0, -14, -10, -14},
  {kNose,         2,   0, -24, -11, -24},
  {kNose,         3,   0, -34, -20, -35},
  {kNose,         3,   0, -44, -20, -44},   // tip, side, ala
  {kNose,         2,   0, -52, -11, -52},   // subnasale, nostril base
  // cheek (56): eight rows between the lower lid and the jaw, nose/mouth to the side.
  {kCheek,        7, -26, -16, -70, -14},
  {kCheek,        7, -29, -26, -74, -24},
  {kCheek,        7, -31, -36, -76, -35},
  {kCheek,        7, -32, -46, -76, -46},
  {kCheek,        7, -32, -56, -75, -57},
  {kCheek,        7, -40, -66, -74, -68},
  {kCheek,        7, -43, -76, -72, -79},
  {kCheek,        7, -31, -87, -66, -92},
  // mouth (14): upper lip skin, upper vermilion, corner + modiolus, lower vermilion, lower lip skin.
  {kMouth,        3,   0, -60, -20, -63},
  {kMouth,        3,   0, -67, -17, -69},
  {kMouth,        2, -25, -72, -33, -73},
  {kMouth,        3,   0, -77, -17, -75},
  {kMouth,        3,   0, -86, -20, -82},
  // chin (23): below the lower lip down to the chin's lower edge, out along the jaw line.
  {kChin,         5,   0, -95, -40, -96},
  {kChin,         6,   0,-105, -54,-103},
  {kChin,         6,   0,-115, -52,-111},
  {kChin,         5,   0,-125, -44,-119},
  {kChin,         1, -64,-100, -64,-100},   // jaw line, toward the angle
};
// clang-format on

struct MarkerSite {
  std::string name;
  RegionId region;
  Vec3 rest;  // mm, on the skin
};

/// The 141 markers, grouped by region in kRegions order, numbered within each region in
/// kLayout order (brow01 ... chin23).
inline std::vector<MarkerSite> marker_sites() {
  std::vector<MarkerSite> sites;
  int number[kRegionCount] = {};
  for (int r = 0; r < kRegionCount; ++r)
    for (const Strip& s : kLayout) {
      if (s.region != r) continue;
      for (int i = 0; i < s.count; ++i) {
        const double t = s.count == 1 ? 0.0 : static_cast<double>(i) / (s.count - 1);
        const double x = s.x0 + t * (s.x1 - s.x0), y = s.y0 + t * (s.y1 - s.y0);
        const int n = ++number[r];
        std::string name = kRegions[r].prefix;
        name += static_cast<char>('0' + n / 10);
        name += static_cast<char>('0' + n % 10);
        sites.push_back({name, static_cast<RegionId>(r), on_surface(x, y)});
      }
    }
  return sites;
}

}  // namespace synth
}  // namespace detail
}  // namespace optimark

#include "synth_fp_end.hpp"
