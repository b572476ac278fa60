// The built-in dense capture: a synthetic actor performing the paper's corpus with the
// paper's dense layout, so that the whole pipeline can run (and be tested) without a capture
// file. Will, De Martino & Bezerra (STAG 2018), sections 3.1-3.4.
//
//   auto synth = optimark::synthesize_face();           // ~19 000 frames at 60 Hz
//   // synth.capture   positions [T, 3*M] mm, column 3*m + a; NaN = missing
//   // synth.regions   the six regions; synth.midline   markers on x = 0
//   // synth.sessions  which frames perform which expression
//
// Coordinate frame (mm): x lateral, pointing to the actor's LEFT, so the captured right half
// of the face has x <= 0 and the midline is x = 0; y up; z forward, out of the face toward a
// front camera. The origin is at the nose bridge, level with the eye centres (eye at
// x = -32). Landmarks at rest: forehead up to y = +66, eyebrow y ~ +20, nose tip (0, -44)
// about 20 mm in front of the cheeks, mouth line y = -72 (corner at x = -26), chin down to
// y = -125, jaw line out to x = -64. The skin is a height field z(x, y): an ellipsoidal head
// (it turns back toward the ears) plus bumps for nose, brow ridge, cheekbone, lips and chin
// and a dip for the eye socket (detail/synth_face.hpp).
//
// Dense layout: 141 markers about 10 mm apart on the right half and the midline, in the
// paper's regions and counts, region order eyebrow_forehead (25), eye (8), nose (15),
// cheek (56), mouth (14), chin (23). Names are a region prefix and a two-digit number:
// brow01..brow25, eye01..eye08, nose01..nose15, cheek01..cheek56, mouth01..mouth14,
// chin01..chin23. Within a region markers are numbered in reading order of the front view:
// row by row from the top, each row from medial (the midline, when the row starts on it)
// to lateral. A row that starts on the midline puts its first marker exactly on x = 0 at
// rest (brow01 at the hairline, nose01 on the bridge, mouth01 on the upper lip, chin01 below
// the lower lip, ...); `midline` lists all 20 of them.
//
// What moves the skin (detail/synth_muscles.hpp):
//  - Linear muscles in the style of Waters (1987): an attachment on bone under the skin and
//    an insertion in the skin. A skin point inside the muscle's cone (an angular fall-off
//    about the attachment-insertion axis) and its radial zone (rising from the attachment to
//    the insertion, falling off past it) is pulled toward the attachment. Frontalis (inner,
//    outer), corrugator, procerus, nasalis / levator labii alaeque nasi, levator labii,
//    zygomatic minor and major, risorius, depressor anguli oris, depressor labii, mentalis.
//  - Sphincters pull a ring of skin toward its centre and push it forward or back:
//    orbicularis oculi (pars orbitalis: cheek up, brow down) and orbicularis oris (pucker,
//    funnel, tighten, press, suck, lips apart).
//  - Bulges push soft tissue out from a point behind the skin: air in the cheek (buccinator),
//    cheeks sucked in (negative), the tongue in the cheek, the chin boss.
//  - The jaw rotates the lower face about the temporomandibular hinge (an x-parallel axis
//    behind the cheek); each marker follows with a blend weight: 1 on the chin and lower lip,
//    1/2 at the mouth corner, 0 on the upper lip, a long blend up the side of the cheek.
//  - The upper eyelid rotates down over the eyeball (blink, slit, closed) or up (raised); the
//    lower lid rises a little as the eye closes.
//  - The lips are one band: a bilateral muscle's pull on a mouth corner spreads along the lips.
// Muscles are modelled on the right side; the left side is their mirror image. Since the
// markers are on the right half, a left-only action (wink is right-eyed, but "left cheek
// inflated", "crooked to left", "left inner tongue") moves the midline markers a little and
// the right half hardly at all, as the paper's actor would have recorded it. Each muscle's
// zone is spatially coherent and zones overlap only at their edges, so markers in one zone
// move together (and correlate) while neighbouring zones differ: that is the structure the
// clustering is meant to find.
//
// The corpus (section 3.1; detail/synth_corpus.hpp): one session per region, in the region
// order above; each session starts with a neutral hold and then performs its expressions,
// each eased in (transition_seconds), held (~hold_seconds), eased out and followed by a
// neutral hold (~hold_seconds). The chin session repeats the mouth session's list.
//   eyebrow_forehead: raised, frowned, raised to the center
//   eye:   brow lowered, upper lid raised, cheek raised, lid tightened, slit, eyes closed,
//          blink (repeated blinks during the hold), wink (right eye)
//   nose:  nose wrinkle, crooked to right, crooked to left
//   cheek: inflated cheeks, inflated right cheek, open smile, closed smile, cheeks sucked,
//          left inner tongue, right inner tongue, blowing
//   mouth, chin: closed smile, open smile, right cheek inflated, left cheek inflated,
//          blowing, cheeks suck, upper lip raised, lip corner pulled, cheek puffed, lip
//          corner lowered, lower lip lowered, chin raised, lip puckered, lip stretched, lip
//          funneled, lip tightened, lip pressed, lips parts, jaw drop, mouth stretch, lip suck
// Every performance varies a little (intensity, per-muscle level, hold length, a slow wobble
// while held), as a real actor's repetitions do. Frame 0 is the neutral rest pose, which the
// method uses as the reference (docs/method.md step 7).
//
// Measurement: i.i.d. Gaussian sensor noise per coordinate; optional rigid head motion (as
// fixed cameras would see; head-mounted systems like the paper's remove it) and optional
// occlusion gaps (runs of NaN). Both options are off by default.
//
// Determinism: the same options give byte-identical positions on every platform (IEEE 754
// doubles with SSE2 or better): random numbers come from xoshiro256** seeded by SplitMix64,
// normals from Box-Muller with our own sin/cos/log, and the generator's arithmetic is
// compiled without fused multiply-adds (detail/synth_fp_begin.hpp). -ffast-math, and Clang's
// -ffp-contract=fast (which overrides the pragmas), void the promise. Noise, gaps, head motion
// and the performance each draw from their own stream, so turning on gaps does not change
// the noise, and changing the noise does not change the performance.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "detail/synth_corpus.hpp"
#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {

/// Settings of the built-in capture. Defaults reproduce the paper's protocol.
struct SynthOptions {
  /// Seed of every random choice (noise, variation, head motion, gaps). default = 1.
  std::uint64_t seed = 1;
  /// Frames per second (Hz), (0, 2000]. default = 60 (the paper's Vicon Cara).
  double frame_rate = 60.0;
  /// Length of each expression hold and each neutral hold (s), (0, 60]; each varies by
  /// +-timing_variation. default = 2 (the paper's "pause of about two seconds").
  double hold_seconds = 2.0;
  /// Length of each eased transition between neutral and an expression (s), [0, 60]
  /// (at least one frame). default = 0.4.
  double transition_seconds = 0.4;
  /// Sensor noise: standard deviation per coordinate and sample (mm), >= 0. default = 0.3.
  double noise_mm = 0.3;
  /// Per-performance intensity variation, as a fraction, [0, 0.5]: each performance's
  /// intensity is scaled by 1 +- this and each muscle's level by 1 +- half of it.
  /// default = 0.15.
  double intensity_variation = 0.15;
  /// Variation of hold lengths, as a fraction, [0, 0.5]. default = 0.1.
  double timing_variation = 0.1;
  /// Rigid head motion (smooth sway about a pivot behind the face, as fixed cameras see
  /// it). default = false.
  bool head_motion = false;
  /// Head motion: amplitude of the rotation about each axis (degrees), [0, 30]. default = 3.
  double head_rotation_degrees = 3.0;
  /// Head motion: amplitude of the translation along each axis (mm), [0, 100]. default = 3.
  double head_translation_mm = 3.0;
  /// Occlusion gaps: expected gaps per marker per minute of capture, >= 0; each gap is a run
  /// of frames where the marker's three coordinates are NaN. Frame 0 never has a gap.
  /// default = 0 (no gaps).
  double gap_rate = 0.0;
  /// Occlusion gaps: shortest and longest gap (s), 0 < min <= max; lengths are uniform in
  /// between (at least one frame). default = 0.05 and 0.5.
  double gap_min_seconds = 0.05;
  double gap_max_seconds = 0.5;
};

/// One performed expression in the built-in capture: frames [first, last] (inclusive), of
/// which [hold_first, hold_last] is the held part; before it the onset, after it the offset.
struct SynthExpression {
  std::string name;  // the corpus name, e.g. "closed smile"
  Index first = 0, hold_first = 0, hold_last = 0, last = 0;
};

/// One capture session (one per region): frames [first, last] (inclusive), beginning and
/// ending with a neutral hold.
struct SynthSession {
  std::string region;  // the region the session was recorded for, e.g. "mouth"
  Index first = 0, last = 0;
  std::vector<SynthExpression> expressions;  // in performance order
};

/// The built-in capture and what is known about it.
struct SynthCapture {
  /// positions size = [T, 3*M] mm, column 3*m + a = marker m, axis a (0 x, 1 y, 2 z);
  /// NaN = missing (gaps only). frame_rate as asked; source = "built-in"; no residuals.
  /// All sessions back to back; frame 0 is the neutral rest pose (plus noise).
  Capture capture;
  /// The six regions, in the order eyebrow_forehead, eye, nose, cheek, mouth, chin.
  RegionMap regions;
  /// Names of the markers on the midline plane x = 0 at rest.
  std::vector<std::string> midline;
  /// Noise-free rest positions, size = [M, 3] mm, row m = marker m (capture order).
  Eigen::MatrixXd rest;
  /// The sessions in performance order (= region order), with their expressions' frames.
  std::vector<SynthSession> sessions;

  /// The session recorded for `region`, or nullptr.
  const SynthSession* session(const std::string& region) const {
    for (const auto& s : sessions)
      if (s.region == region) return &s;
    return nullptr;
  }
};

}  // namespace optimark

#include "detail/synth_fp_begin.hpp"

namespace optimark {
namespace detail {
namespace synth {

inline void require(bool ok, const char* id, const std::string& what) {
  if (!ok) throw invalid_input(id, "synthesize_face: " + what);
}
inline bool finite_in(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}

inline void validate(const SynthOptions& o) {
  const auto got = [](double v) { return ", got " + std::to_string(v); };
  require(finite_in(o.frame_rate, 0, 2000) && o.frame_rate > 0, "synth.frame_rate",
          "frame_rate must be in (0, 2000] Hz" + got(o.frame_rate));
  require(finite_in(o.hold_seconds, 0, 60) && o.hold_seconds > 0, "synth.hold_seconds",
          "hold_seconds must be in (0, 60] s" + got(o.hold_seconds));
  require(finite_in(o.transition_seconds, 0, 60), "synth.transition_seconds",
          "transition_seconds must be in [0, 60] s" + got(o.transition_seconds));
  require(finite_in(o.noise_mm, 0, std::numeric_limits<double>::max()), "synth.noise_mm",
          "noise_mm must be a finite number >= 0 mm" + got(o.noise_mm));
  require(finite_in(o.intensity_variation, 0, 0.5), "synth.intensity_variation",
          "intensity_variation must be in [0, 0.5]" + got(o.intensity_variation));
  require(finite_in(o.timing_variation, 0, 0.5), "synth.timing_variation",
          "timing_variation must be in [0, 0.5]" + got(o.timing_variation));
  require(finite_in(o.head_rotation_degrees, 0, 30), "synth.head_rotation_degrees",
          "head_rotation_degrees must be in [0, 30]" + got(o.head_rotation_degrees));
  require(finite_in(o.head_translation_mm, 0, 100), "synth.head_translation_mm",
          "head_translation_mm must be in [0, 100] mm" + got(o.head_translation_mm));
  require(finite_in(o.gap_rate, 0, std::numeric_limits<double>::max()), "synth.gap_rate",
          "gap_rate must be a finite number >= 0 gaps per marker per minute" + got(o.gap_rate));
  require(finite_in(o.gap_min_seconds, 0, 60) && o.gap_min_seconds > 0 &&
              finite_in(o.gap_max_seconds, o.gap_min_seconds, 60),
          "synth.gap_seconds",
          "gap lengths must satisfy 0 < gap_min_seconds <= gap_max_seconds <= 60 s, got " +
              std::to_string(o.gap_min_seconds) + " and " + std::to_string(o.gap_max_seconds));
}

// Independent random streams (see Rng::stream).
enum Stream : std::uint64_t { kStreamPerformance, kStreamNoise, kStreamHead, kStreamGaps };

/// Full-activation displacement fields, one per (side, DOF), each of size M.
struct Fields {
  std::vector<Vec3> data;
  std::size_t markers = 0;
  const Vec3* at(int side, int dof) const {
    return data.data() + (static_cast<std::size_t>(side) * kDofCount + dof) * markers;
  }
};

inline Fields precompute_fields(const std::vector<MarkerSite>& sites) {
  Fields f;
  f.markers = sites.size();
  f.data.resize(2 * kDofCount * sites.size());
  for (int side = 0; side < 2; ++side)
    for (int dof = 0; dof < kDofCount; ++dof) {
      if (dof == kEyelid || dof == kJaw || dof == kJawSide) continue;  // rotations, not fields
      if (!is_bilateral(dof) && side == kLeft) continue;
      Vec3* out = f.data.data() + (static_cast<std::size_t>(side) * kDofCount + dof) * sites.size();
      for (std::size_t m = 0; m < sites.size(); ++m)
        out[m] = field(dof, static_cast<Side>(side), sites[m].rest);
    }
  return f;
}

/// Marker positions for one pose (noise-free, face frame).
inline void pose_markers(const Pose& pose, const std::vector<MarkerSite>& sites,
                         const Fields& fields, const std::vector<double>& jaw_w,
                         const std::vector<LidPart>& lids, std::vector<Vec3>& out) {
  const std::size_t n = sites.size();
  for (std::size_t m = 0; m < n; ++m) out[m] = sites[m].rest;
  for (int side = 0; side < 2; ++side)
    for (int dof = 0; dof < kDofCount; ++dof) {
      const double a = pose.level[side][dof];
      if (a == 0 || dof == kEyelid || dof == kJaw || dof == kJawSide) continue;
      const Vec3* f = fields.at(side, dof);
      for (std::size_t m = 0; m < n; ++m) out[m] += a * f[m];
    }
  const double jaw = pose.level[kRight][kJaw], jaw_side = pose.level[kRight][kJawSide];
  for (std::size_t m = 0; m < n; ++m) {
    out[m] = apply_jaw(out[m], jaw_w[m], jaw, jaw_side);
    out[m] = apply_eyelid(out[m], sites[m].rest, lids[m], pose.level[kRight][kEyelid]);
  }
}

/// Smooth sway: sum of two sinusoids per channel, shifted so every channel is 0 at t = 0
/// (frame 0 stays the rest pose).
struct HeadSway {
  double amp[6][2], freq[6][2], phase[6][2];  // channels: pitch, yaw, roll (deg), tx, ty, tz (mm)

  HeadSway(double degrees, double mm, Rng& rng) {
    for (int c = 0; c < 6; ++c)
      for (int k = 0; k < 2; ++k) {
        const double scale = c < 3 ? degrees : mm;
        amp[c][k] = scale * (k == 0 ? 0.6 : 0.4) * rng.uniform(0.7, 1.0);
        freq[c][k] = rng.uniform(0.04, 0.25);  // Hz: slow
        phase[c][k] = rng.uniform(0.0, 2.0 * kPi);
      }
  }
  double channel(int c, double seconds) const {
    double v = 0;
    for (int k = 0; k < 2; ++k)
      v += amp[c][k] *
           (synth::sin(2.0 * kPi * freq[c][k] * seconds + phase[c][k]) - synth::sin(phase[c][k]));
    return v;
  }
};

/// Pivot of the head sway: the head's centre, behind the face and below the eyes.
constexpr double kHeadPivotY = -40.0, kHeadPivotZ = -95.0;

/// Applies the rigid motion at `seconds` to every point: about the pivot, pitch (x axis),
/// then yaw (y), then roll (z), then the translation.
inline void apply_head(const HeadSway& sway, double seconds, std::vector<Vec3>& points) {
  double sp, cp, sy, cy, sr, cr;
  sincos(sway.channel(0, seconds) * kPi / 180.0, sp, cp);
  sincos(sway.channel(1, seconds) * kPi / 180.0, sy, cy);
  sincos(sway.channel(2, seconds) * kPi / 180.0, sr, cr);
  const Vec3 shift{sway.channel(3, seconds), sway.channel(4, seconds), sway.channel(5, seconds)};
  const Vec3 pivot{0.0, kHeadPivotY, kHeadPivotZ};
  for (Vec3& p : points) {
    const Vec3 q = p - pivot;
    const Vec3 a{q.x, cp * q.y - sp * q.z, sp * q.y + cp * q.z};  // pitch
    const Vec3 b{cy * a.x + sy * a.z, a.y, cy * a.z - sy * a.x};  // yaw
    const Vec3 c{cr * b.x - sr * b.y, sr * b.x + cr * b.y, b.z};  // roll
    p += (c - q) + shift;  // as a displacement: exactly p when the pose is the identity
  }
}

/// Punches occlusion gaps (NaN runs) into positions, never in frame 0, at least one present
/// frame between two gaps of a marker.
inline void punch_gaps(const SynthOptions& o, Rng& rng, Eigen::MatrixXd& positions) {
  const long frames = static_cast<long>(positions.rows());
  const long markers = static_cast<long>(positions.cols() / 3);
  const double start_probability = o.gap_rate / (60.0 * o.frame_rate);
  const long shortest = seconds_to_frames(o.gap_min_seconds, o.frame_rate, 1);
  const long longest = seconds_to_frames(o.gap_max_seconds, o.frame_rate, shortest);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (long m = 0; m < markers; ++m)
    for (long t = 1; t < frames; ++t) {
      if (!(rng.uniform() < start_probability)) continue;
      const long length = rng.uniform_int(shortest, longest);
      const long end = t + length < frames ? t + length : frames;
      for (long g = t; g < end; ++g) positions.block<1, 3>(g, 3 * m).setConstant(nan);
      t = end;  // the loop's ++t leaves frame `end` present
    }
}

inline std::vector<SynthSession> describe_sessions(const Timeline& tl) {
  std::vector<SynthSession> sessions(kRegionCount);
  for (int r = 0; r < kRegionCount; ++r) {
    sessions[r].region = kRegions[r].name;
    sessions[r].first = tl.session_first[r];
    sessions[r].last = tl.session_last[r];
  }
  for (const Occurrence& o : tl.occurrences)
    sessions[o.session].expressions.push_back(
        {o.def->name, o.first, o.hold_first, o.hold_last, o.last});
  return sessions;
}

inline void describe_layout(const std::vector<MarkerSite>& sites, SynthCapture& out) {
  out.capture.marker_names.clear();
  out.rest.resize(static_cast<Index>(sites.size()), 3);
  out.regions.regions.clear();
  for (int r = 0; r < kRegionCount; ++r)
    out.regions.regions.push_back(Region{kRegions[r].name, {}});
  for (std::size_t m = 0; m < sites.size(); ++m) {
    const MarkerSite& s = sites[m];
    out.capture.marker_names.push_back(s.name);
    out.regions.regions[static_cast<std::size_t>(s.region)].markers.push_back(s.name);
    out.rest.row(static_cast<Index>(m)) << s.rest.x, s.rest.y, s.rest.z;
    if (s.rest.x == 0.0) out.midline.push_back(s.name);
  }
}

/// The generator proper. Never inlined into its caller: GCC applies the caller's
/// floating-point contraction to inlined code (see synth_fp_begin.hpp).
#if defined(__GNUC__) || defined(__clang__)
__attribute__((noinline))
#endif
inline SynthCapture
generate(const SynthOptions& o) {
  validate(o);
  const std::vector<MarkerSite> sites = marker_sites();
  const std::size_t n = sites.size();
  SynthCapture out;
  describe_layout(sites, out);

  Rng performance = Rng::stream(o.seed, kStreamPerformance);
  const Timeline tl = make_timeline({o.frame_rate, o.hold_seconds, o.transition_seconds,
                                     o.intensity_variation, o.timing_variation},
                                    performance);
  out.sessions = describe_sessions(tl);

  const Fields fields = precompute_fields(sites);
  std::vector<double> jaw_w(n);
  std::vector<LidPart> lids(n);
  for (std::size_t m = 0; m < n; ++m) {
    jaw_w[m] = jaw_weight(sites[m].rest);
    lids[m] = sites[m].region == kEye ? lid_part(sites[m].rest) : LidPart::kNone;
  }

  Rng noise = Rng::stream(o.seed, kStreamNoise);
  Rng head_rng = Rng::stream(o.seed, kStreamHead);
  const HeadSway sway(o.head_rotation_degrees, o.head_translation_mm, head_rng);

  Eigen::MatrixXd& positions = out.capture.positions;
  positions.resize(tl.frames, static_cast<Index>(3 * n));
  std::vector<Vec3> points(n);
  std::size_t next = 0;  // the occurrence at or after frame t
  for (long t = 0; t < tl.frames; ++t) {
    while (next < tl.occurrences.size() && tl.occurrences[next].last < t) ++next;
    const bool performing = next < tl.occurrences.size() && tl.occurrences[next].first <= t;
    const Pose pose = performing ? pose_at(tl.occurrences[next], t, o.frame_rate) : Pose{};
    pose_markers(pose, sites, fields, jaw_w, lids, points);
    if (o.head_motion) apply_head(sway, static_cast<double>(t) / o.frame_rate, points);
    for (std::size_t m = 0; m < n; ++m) {
      const double xyz[3] = {points[m].x, points[m].y, points[m].z};
      for (int a = 0; a < 3; ++a)
        positions(t, static_cast<Index>(3 * m) + a) =
            o.noise_mm > 0 ? xyz[a] + o.noise_mm * noise.normal() : xyz[a];
    }
  }
  if (o.gap_rate > 0) {
    Rng gaps = Rng::stream(o.seed, kStreamGaps);
    punch_gaps(o, gaps, positions);
  }
  out.capture.frame_rate = o.frame_rate;
  out.capture.source = "built-in";
  return out;
}

}  // namespace synth
}  // namespace detail
}  // namespace optimark

#include "detail/synth_fp_end.hpp"

namespace optimark {

/// Synthesizes the built-in dense capture: 141 markers on the right half and midline of a
/// synthetic face performing the paper's corpus, one session per region (see the top of
/// this file for the model, the frame and the naming rule).
/// Returns positions size = [T, 3*M] mm (column 3*m + a), with regions, midline names, rest
/// positions and the session/expression frame ranges.
/// Throws invalid_input ("synth.frame_rate", "synth.hold_seconds", "synth.transition_seconds",
/// "synth.noise_mm", "synth.intensity_variation", "synth.timing_variation",
/// "synth.head_rotation_degrees", "synth.head_translation_mm", "synth.gap_rate",
/// "synth.gap_seconds") when an option is out of its documented range.
inline SynthCapture synthesize_face(const SynthOptions& options = {}) {
  return detail::synth::generate(options);
}

/// The frames of one session as a capture of its own (what the paper analysed per region):
/// rows [first, last] of the built-in capture, same markers. Throws invalid_input
/// ("synth.session") when no session was recorded for `region`.
inline Capture session_capture(const SynthCapture& synth, const std::string& region) {
  const SynthSession* s = synth.session(region);
  if (!s)
    throw invalid_input("synth.session", "session_capture: no session for region '" + region + "'");
  Capture c;
  c.marker_names = synth.capture.marker_names;
  c.positions = synth.capture.positions.middleRows(s->first, s->last - s->first + 1);
  c.frame_rate = synth.capture.frame_rate;
  c.source = synth.capture.source + ":" + region;
  return c;
}

}  // namespace optimark
