// The built-in capture's anatomical model: what moves the skin. Users never include this file;
// optimark/synth.hpp explains the model in prose.
//
// A pose is a set of activations ("degrees of freedom", DOFs), one per muscle and side.
// Bilateral DOFs are modelled on the right side of the face; their left twin is the same
// geometry mirrored in x = 0, evaluated at the marker's own position (so a left-side muscle
// reaches the midline, and the right half only at the edge of its zone).
// Skin displacement = sum over DOFs of activation * field, where each field is the
// displacement at full activation computed once from the rest pose (Waters 1987 evaluates
// its zones on the current mesh; on the rest mesh the model stays linear in the activations
// and the generator costs a few multiply-adds per marker and frame). Two things are not
// linear: the jaw rotates the lower face about the temporomandibular hinge, and the upper
// eyelids rotate over the eyeball.
#pragma once

#include <cstddef>
#include <vector>

#include "synth_face.hpp"
#include "synth_fp_begin.hpp"

namespace optimark {
namespace detail {
namespace synth {

// ---- degrees of freedom ----------------------------------------------------------------------

enum Dof : int {
  // Bilateral (one activation per side, 0..1 unless noted).
  kFrontalisInner,    // inner brow raiser (AU1)
  kFrontalisOuter,    // outer brow raiser (AU2)
  kCorrugator,        // brow drawn down and in (AU4)
  kOrbicularisOculi,  // pars orbitalis: cheek up, brow down around the eye (AU6/AU7)
  kNoseWrinkle,       // nasalis + levator labii superioris alaeque nasi (AU9)
  kLevatorLabii,      // upper lip raiser (AU10)
  kZygomaticMinor,    // nasolabial deepener (AU11)
  kZygomaticMajor,    // lip corner puller (AU12)
  kRisorius,          // lip stretcher (AU20)
  kCheekInflate,      // buccinator relaxed, air in the cheek (AU33/34)
  kCheekSuck,         // buccinator pulled in (AU35)
  kDepressorAnguli,   // lip corner depressor (AU15)
  kDepressorLabii,    // lower lip depressor (AU16)
  kMentalis,          // chin raiser (AU17)
  kTongueCheek,       // tongue pushing the cheek from inside (AD36)
  kNoseCrook,         // nose tip pulled to this side
  kEyelid,            // upper lid: 1 = closed, 0 = rest, -1 = raised (AU5/AU43/AU45)
  kBilateralCount,
  // Central (one activation; the geometry is symmetric about x = 0).
  kProcerus = kBilateralCount,  // glabella pulled down
  kPucker,                      // orbicularis oris: lips forward and in (AU18)
  kFunnel,                      // lips forward and flared (AU22)
  kTighten,                     // lips narrowed, red rolled in (AU23)
  kPress,                       // lips pressed together (AU24)
  kSuck,                        // lips sucked in over the teeth (AU28)
  kLipsPart,                    // lips apart (AU25)
  kJaw,                         // jaw opening, in degrees (AU26/AU27)
  kJawSide,  // sideways deviation of the opening jaw, degrees (+ = toward the left)
  kDofCount
};
constexpr bool is_bilateral(int dof) { return dof < kBilateralCount; }

enum Side : int { kRight, kLeft, kBoth };

/// Activations of one pose. Bilateral DOFs use both entries; central DOFs use level[kRight].
struct Pose {
  double level[2][kDofCount] = {};
};

// ---- muscle and tissue tables (right side, or symmetric for central DOFs) --------------------
//
// Coordinates are the front-view (x, y) of the face frame in mm; a depth is how far under the
// skin the point lies. Gains are the displacement at full activation (mm).

/// Waters' linear muscle: attachment on bone, insertion in skin. A skin point P is moved
/// toward the attachment A by gain * angular(P) * radial(P):
///   angular: 1 on the A->I axis falling smoothly to 0 at the cone half-angle;
///   radial:  rises from 0 at A to 1 at distance |I - A| (the insertion), then falls to 0
///            `extent` mm further on (the fall-off zone past the insertion).
struct LinearMuscle {
  Dof dof;
  double ax, ay, depth;  // attachment (front view) and its depth under the skin
  double ix, iy;         // insertion (front view, on the skin)
  double cone_deg;       // half-angle of the influence cone
  double extent;         // fall-off length past the insertion (mm)
  double gain;           // mm at full activation, at the insertion
};

/// A sphincter (orbicularis): skin in an elliptical ring around a centre moves toward it
/// (gain_x, gain_y: mm toward the centre along each axis; negative = away) and forward
/// (gain_z, mm along +z). Weight rises from the inner radius to the peak and falls to 0 at the
/// outer radius; radii are along x, the ring is `y_scale` times as tall as wide.
struct Sphincter {
  Dof dof;
  double cx, cy;
  double r_inner, r_peak, r_outer, y_scale;
  double gain_x, gain_y, gain_z;
};

/// Soft tissue pushed outward (positive gain) or drawn in (negative) from a point `depth` mm
/// behind the skin at (cx, cy), with a smooth bump of radii (rx, ry) (mm).
struct Bulge {
  Dof dof;
  double cx, cy, depth, rx, ry;
  double gain;
};

/// Tissue carried along a fixed direction (dx, dy, dz in mm at full activation), weighted by
/// a smooth bump of radii (rx, ry) around (cx, cy).
struct Shift {
  Dof dof;
  double cx, cy, rx, ry;
  double dx, dy, dz;
};

// clang-format off
constexpr LinearMuscle kLinearMuscles[] = {
  //  dof                 attachment (x, y, depth)  insertion    cone  extent gain
  {kFrontalisInner,    -12, 115, 25,            -14,  20,     28,   16,  12.0},
  {kFrontalisOuter,    -44, 112, 30,            -46,  22,     28,   16,  11.0},
  {kCorrugator,         -6,  13,  8,            -34,  24,     34,   16,   6.0},
  {kProcerus,            0, -12,  6,              0,  18,     24,   16,   5.0},
  {kNoseWrinkle,       -12,   8,  6,            -19, -42,     28,   22,   6.0},
  {kNoseWrinkle,         0,  24,  6,              0, -22,     40,   14,   3.5},   // dorsum skin bunches up
  {kNoseWrinkle,       -16,  -6,  4,            -10, -48,     20,   10,   2.0},   // alar part
  {kLevatorLabii,      -28, -18,  6,            -14, -62,     24,   14,   9.0},
  {kZygomaticMinor,    -46, -24,  6,            -21, -64,     20,   12,   8.0},
  {kZygomaticMajor,    -64, -30, 10,            -26, -72,     26,   20,  14.0},
  {kRisorius,          -82, -78, 15,            -26, -72,     24,   12,  12.0},
  {kDepressorAnguli,   -48,-118,  6,            -26, -74,     22,   12,  10.0},
  {kDepressorLabii,    -28,-114,  6,             -9, -80,     22,   10,   9.0},
  {kMentalis,           -6, -96,  8,             -8,-120,     40,   12,   8.0},
};

constexpr Sphincter kSphincters[] = {
  //  dof                 centre       r_in r_peak r_out y_scale  toward x  toward y  fwd z
  {kOrbicularisOculi,  -32,   1,      6,   16,   46,   0.85,     4.0,     7.0,    3.0},
  {kPucker,              0, -72,      0,   10,   30,   0.7,      6.0,     2.0,    7.0},
  {kFunnel,              0, -72,      0,   10,   28,   0.7,      4.0,    -2.5,    8.0},
  {kTighten,             0, -72,      0,    6,   20,   0.7,      1.5,     2.5,   -3.0},
  {kPress,               0, -72,      0,    6,   22,   0.7,     -1.0,     3.0,   -1.5},
  {kSuck,                0, -72,      0,    6,   22,   0.7,      1.0,     4.0,   -6.0},
  {kLipsPart,            0, -72,      0,    6,   22,   0.7,      0.0,    -4.0,    0.5},
};

constexpr Bulge kBulges[] = {
  //  dof             centre (x, y)  depth  rx   ry   gain
  {kCheekInflate,   -50, -64,        24,   17,  15,  10.0},
  {kCheekSuck,      -40, -58,        15,   14,  14,  -7.0},
  {kTongueCheek,    -38, -80,        10,   12,  11,   8.0},
  {kMentalis,        -6,-112,        10,   14,  10,   2.5},   // chin boss bunches forward
};

constexpr Shift kShifts[] = {
  //  dof             centre (x, y)  rx   ry    move (x, y, z)
  {kZygomaticMajor, -50, -30,        18,  14,   -2.0,  5.0, 4.0},   // malar fat pad lifts and bunches
  {kNoseCrook,        0, -40,        14,  20,   -4.0,  0.8, 0.0},   // tip to the right
  {kTongueCheek,      0, -78,        22,  30,   -2.5,  0.0, 0.5},   // lips and chin follow the tongue
  {kCheekInflate,     0, -82,        26,  34,    2.5,  0.0, 0.0},   // one cheek full: mouth and chin
                                                                    // give way toward the other side
  {kDepressorLabii,   0, -82,        14,   8,    0.0, -1.5, 1.0},   // lower lip everts
  {kMentalis,         0, -80,        14,   7,    0.0,  2.0, 2.5},   // lower lip pushed up
};
// clang-format on

/// Lip ring: the lips are one band (orbicularis oris), so what a bilateral muscle does to a
/// mouth corner spreads along the lips toward the other corner, fading at the far corner.
constexpr double kLipCornerX = 26.0, kLipLineY = -72.0;
constexpr double kLipCoupling = 0.8;

// ---- fields ----------------------------------------------------------------------------------

/// Waters' zone weight for a skin point p (both radial and angular fall-offs, see above).
inline Vec3 linear_field(const LinearMuscle& mu, Vec3 p) {
  const Vec3 a = under_surface(mu.ax, mu.ay, mu.depth);
  const Vec3 i = on_surface(mu.ix, mu.iy);
  const Vec3 to_p = p - a, axis = i - a;
  const double dist = norm(to_p), rest_length = norm(axis);
  if (dist <= 0) return {};
  const double cos_angle = dot(to_p, axis) / (dist * rest_length);
  const double cos_cone = synth::cos(mu.cone_deg * kPi / 180.0);
  const double angular = smoothstep((cos_angle - cos_cone) / (1.0 - cos_cone));
  const double radial = dist <= rest_length ? smoothstep(dist / rest_length)
                                            : 1.0 - smoothstep((dist - rest_length) / mu.extent);
  return (mu.gain * angular * radial) * unit(a - p);
}

inline Vec3 sphincter_field(const Sphincter& s, Vec3 p) {
  const double dx = s.cx - p.x, dy = s.cy - p.y;
  const double r = std::sqrt(dx * dx + (dy / s.y_scale) * (dy / s.y_scale));
  const double rise =
      s.r_peak > s.r_inner ? smoothstep((r - s.r_inner) / (s.r_peak - s.r_inner)) : 1.0;
  const double w = rise * (1.0 - smoothstep((r - s.r_peak) / (s.r_outer - s.r_peak)));
  if (w <= 0) return {};
  const double len = std::sqrt(dx * dx + dy * dy);
  const double ux = len > 0 ? dx / len : 0.0, uy = len > 0 ? dy / len : 0.0;
  // The gains act on the unit direction to the centre, so the ring closes like a purse.
  return {w * s.gain_x * ux, w * s.gain_y * uy, w * s.gain_z};
}

inline Vec3 bulge_field(const Bulge& b, Vec3 p) {
  const double w = bump(p.x - b.cx, p.y - b.cy, b.rx, b.ry);
  if (w <= 0) return {};
  return (b.gain * w) * unit(p - under_surface(b.cx, b.cy, b.depth));
}

inline Vec3 shift_field(const Shift& s, Vec3 p) {
  const double w = bump(p.x - s.cx, p.y - s.cy, s.rx, s.ry);
  return {w * s.dx, w * s.dy, w * s.dz};
}

/// Displacement of skin point p (rest, mm) when `dof` is fully active on `side` (kRight or
/// kLeft; central DOFs ignore it), before the lip ring spreads it. Left = the right-side
/// geometry mirrored: evaluate at the mirrored point, mirror the result back.
inline Vec3 raw_field(int dof, Side side, Vec3 p) {
  const bool mirrored = is_bilateral(dof) && side == kLeft;
  const Vec3 q = mirrored ? mirror(p) : p;
  Vec3 d;
  for (const auto& m : kLinearMuscles)
    if (m.dof == dof) d += linear_field(m, q);
  for (const auto& s : kSphincters)
    if (s.dof == dof) d += sphincter_field(s, q);
  for (const auto& b : kBulges)
    if (b.dof == dof) d += bulge_field(b, q);
  for (const auto& s : kShifts)
    if (s.dof == dof) d += shift_field(s, q);
  return mirrored ? mirror(d) : d;
}

/// How much of each mouth corner's motion a lip point takes on: 0 at either corner, most at
/// the midline, fading with distance from the lip line.
inline void lip_ring_weights(Vec3 p, double& from_right, double& from_left) {
  from_right = from_left = 0.0;
  if (p.x < -kLipCornerX || p.x > kLipCornerX) return;
  const double band =
      1.0 - smoothstep(((p.y < kLipLineY ? kLipLineY - p.y : p.y - kLipLineY) - 6.0) / 12.0);
  const double u =
      (p.x + kLipCornerX) / (2.0 * kLipCornerX);  // 0 at the right corner, 1 at the left
  const double middle = 1.0 - (u < 0.5 ? 1.0 - 2.0 * u : 2.0 * u - 1.0);
  from_right = kLipCoupling * band * middle * (1.0 - u);
  from_left = kLipCoupling * band * middle * u;
}

/// Full-activation displacement of p for (dof, side), lip ring included.
inline Vec3 field(int dof, Side side, Vec3 p) {
  Vec3 d = raw_field(dof, side, p);
  if (!is_bilateral(dof)) return d;
  double wr, wl;
  lip_ring_weights(p, wr, wl);
  if (wr > 0) d += wr * raw_field(dof, side, on_surface(-kLipCornerX, kLipLineY));
  if (wl > 0) d += wl * raw_field(dof, side, on_surface(kLipCornerX, kLipLineY));
  return d;
}

// ---- jaw and eyelids -------------------------------------------------------------------------

/// Jaw hinge (temporomandibular joint), an axis parallel to x through this point.
constexpr double kJawHingeY = -14.0, kJawHingeZ = -82.0;

/// How fully a skin point follows the mandible: 1 on the chin and lower lip, 1/2 at the
/// mouth corner, 0 on the upper lip; on the side of the face a long blend from the
/// cheekbone (0) to the jaw line (1), where the cheek skin stretches.
inline double jaw_weight(Vec3 p) {
  const double ax = p.x < 0 ? -p.x : p.x;
  const double near_mouth = smoothstep((-67.0 - p.y) / 10.0);
  const double lateral = smoothstep((-30.0 - p.y) / 65.0);
  const double t = smoothstep((ax - 28.0) / 20.0);
  return near_mouth + t * (lateral - near_mouth);
}

/// Rotates p about the x-parallel axis through (y0, z0) by `angle` radians; positive angles
/// move points in front of the axis downward.
inline Vec3 rotate_about_x(Vec3 p, double y0, double z0, double angle) {
  double s, c;
  sincos(angle, s, c);
  const double dy = p.y - y0, dz = p.z - z0;
  return {p.x, y0 + dy * c - dz * s, z0 + dy * s + dz * c};
}

/// Rotates p about the y-parallel axis through (x0, z0) by `angle` radians; positive angles
/// move points in front of the axis toward +x (the actor's left).
inline Vec3 rotate_about_y(Vec3 p, double x0, double z0, double angle) {
  double s, c;
  sincos(angle, s, c);
  const double dx = p.x - x0, dz = p.z - z0;
  return {x0 + dx * c + dz * s, p.y, z0 + dz * c - dx * s};
}

/// The mandible opens by `degrees` about the hinge and swings `side_degrees` sideways (few
/// jaws open perfectly straight); a skin point follows with `weight`.
inline Vec3 apply_jaw(Vec3 p, double weight, double degrees, double side_degrees) {
  if (weight <= 0 || (degrees == 0 && side_degrees == 0)) return p;
  Vec3 moved = rotate_about_x(p, kJawHingeY, kJawHingeZ, degrees * kPi / 180.0);
  moved = rotate_about_y(moved, 0.0, kJawHingeZ, side_degrees * kPi / 180.0);
  return p + weight * (moved - p);
}

/// Eyeball centre (right eye) and lid travel.
constexpr double kEyeX = -32.0, kEyeY = 1.0, kEyeDepth = 12.0;
constexpr double kLidCloseDeg = 38.0;  // upper lid rotation from rest to closed
constexpr double kLidRaiseDeg = 12.0;  // upper lid rotation from rest to fully raised
constexpr double kLowerLidDeg = 9.0;   // lower lid rotation (up) when the eye closes
constexpr double kLidSweep = 1.0;      // mm the lid margins slide toward the nose on closing

enum class LidPart { kNone, kUpper, kCanthus, kLower };

/// Which part of the eyelid a rest point belongs to (eye region markers only).
inline LidPart lid_part(Vec3 rest) {
  const double dx = rest.x - kEyeX, dy = rest.y - kEyeY;
  if (dx * dx + dy * dy > 20.0 * 20.0) return LidPart::kNone;
  if (dy > 3.0) return LidPart::kUpper;
  if (dy < -3.0) return LidPart::kLower;
  return LidPart::kCanthus;
}

/// Moves an eyelid point for lid activation `lid` (1 closed, -1 raised). The lids slide over
/// the eyeball: rotations about its centre, largest mid-lid (the upper lid far more than the
/// lower), with the margins sweeping a little toward the nose as they close.
inline Vec3 apply_eyelid(Vec3 p, Vec3 rest, LidPart part, double lid) {
  if (lid == 0 || part == LidPart::kNone) return p;
  const double dx = rest.x - kEyeX;
  const double mid = 1.0 - 0.25 * smoothstep((dx < 0 ? -dx : dx) / 8.0);  // less at the lid ends
  const double eye_z = surface_z(kEyeX, kEyeY) - kEyeDepth;
  const double closing = lid > 0 ? lid : 0.0;
  const Vec3 sweep{kLidSweep * closing, 0.0, 0.0};
  switch (part) {
    case LidPart::kUpper: {
      const double deg = lid > 0 ? lid * kLidCloseDeg : lid * kLidRaiseDeg;
      return rotate_about_x(p, kEyeY, eye_z, mid * deg * kPi / 180.0) + sweep;
    }
    case LidPart::kLower:
      return rotate_about_x(p, kEyeY, eye_z, -mid * closing * kLowerLidDeg * kPi / 180.0) + sweep;
    case LidPart::kCanthus:
      return p + Vec3{0.5 * kLidSweep * closing, 0.0, -0.4 * closing};
    default:
      return p;
  }
}

}  // namespace synth
}  // namespace detail
}  // namespace optimark

#include "synth_fp_end.hpp"
