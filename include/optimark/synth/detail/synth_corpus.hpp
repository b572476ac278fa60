// The built-in capture's performance: the paper's corpus (section 3.1) as muscle activations,
// and the timeline that alternates each expression with the neutral pose. Users never include
// this file; optimark/synth.hpp describes the corpus.
#pragma once

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "../../errors.hpp"
#include "synth_fp_begin.hpp"
#include "synth_muscles.hpp"

namespace optimark {
namespace detail {
namespace synth {

/// One DOF of an expression: which, on which side (kBoth for central DOFs), how strongly
/// (0..1; the jaw in degrees; the eyelid -1..1).
struct Activation {
  int dof = kDofCount;  // kDofCount: unused slot
  Side side = kBoth;
  double level = 0.0;
};

/// How the activations unfold over the held part of an expression.
enum class Pattern {
  kHold,   // ease in, hold ~2 s, ease out
  kBlink,  // the eyelids blink repeatedly (fast close-open) while the rest is held
};

struct ExpressionDef {
  const char* name;
  Pattern pattern;
  Activation acts[6];
};

// The expressions, named as the paper's corpus names them (FACS action units in comments).
// Left/right are the actor's. Markers sit on the right half, so left-only actions reach the
// capture only near the midline.
// clang-format off
constexpr ExpressionDef kExpressions[] = {
  // eyebrow and forehead
  {"raised",               Pattern::kHold,  {{kFrontalisInner, kBoth, 1.0}, {kFrontalisOuter, kBoth, 1.0}, {kEyelid, kBoth, -0.25}}},  // AU1+2
  {"frowned",              Pattern::kHold,  {{kCorrugator, kBoth, 1.0}, {kProcerus, kBoth, 0.7}, {kOrbicularisOculi, kBoth, 0.2}}},    // AU4
  {"raised to the center", Pattern::kHold,  {{kFrontalisInner, kBoth, 1.0}, {kCorrugator, kBoth, 0.4}}},                               // AU1+4
  // eyes
  {"brow lowered",         Pattern::kHold,  {{kCorrugator, kBoth, 0.8}, {kProcerus, kBoth, 0.6}, {kOrbicularisOculi, kBoth, 0.3}}},    // AU4
  {"upper lid raised",     Pattern::kHold,  {{kEyelid, kBoth, -1.0}, {kFrontalisInner, kBoth, 0.2}, {kFrontalisOuter, kBoth, 0.2}}},   // AU5
  {"cheek raised",         Pattern::kHold,  {{kOrbicularisOculi, kBoth, 0.9}, {kZygomaticMajor, kBoth, 0.2}, {kEyelid, kBoth, 0.2}}},   // AU6
  {"lid tightened",        Pattern::kHold,  {{kOrbicularisOculi, kBoth, 0.5}, {kEyelid, kBoth, 0.35}}},                                 // AU7
  {"slit",                 Pattern::kHold,  {{kEyelid, kBoth, 0.75}, {kOrbicularisOculi, kBoth, 0.3}}},                                 // AU42
  {"eyes closed",          Pattern::kHold,  {{kEyelid, kBoth, 1.0}, {kOrbicularisOculi, kBoth, 0.15}}},                                 // AU43
  {"blink",                Pattern::kBlink, {{kEyelid, kBoth, 1.0}, {kOrbicularisOculi, kBoth, 0.1}}},                                  // AU45
  {"wink",                 Pattern::kHold,  {{kEyelid, kRight, 1.0}, {kOrbicularisOculi, kRight, 0.7}, {kZygomaticMajor, kRight, 0.3},
                                             {kLevatorLabii, kRight, 0.2}}},                                                             // AU46R
  // nose
  {"nose wrinkle",         Pattern::kHold,  {{kNoseWrinkle, kBoth, 1.0}, {kProcerus, kBoth, 0.5}, {kLevatorLabii, kBoth, 0.3},
                                             {kOrbicularisOculi, kBoth, 0.2}}},                                                          // AU9
  {"crooked to right",     Pattern::kHold,  {{kNoseCrook, kRight, 1.0}, {kNoseWrinkle, kRight, 0.5}, {kLevatorLabii, kRight, 0.2}}},
  {"crooked to left",      Pattern::kHold,  {{kNoseCrook, kLeft, 1.0}, {kNoseWrinkle, kLeft, 0.5}, {kLevatorLabii, kLeft, 0.2}}},
  // cheeks
  {"inflated cheeks",      Pattern::kHold,  {{kCheekInflate, kBoth, 1.0}, {kPress, kBoth, 0.4}}},                                       // AU34
  {"inflated right cheek", Pattern::kHold,  {{kCheekInflate, kRight, 1.0}, {kPress, kBoth, 0.3}}},
  {"open smile",           Pattern::kHold,  {{kZygomaticMajor, kBoth, 1.0}, {kZygomaticMinor, kBoth, 0.3}, {kOrbicularisOculi, kBoth, 0.35},
                                             {kLevatorLabii, kBoth, 0.2}, {kLipsPart, kBoth, 0.4}, {kJaw, kBoth, 7.0}}},                 // AU6+12+25+26
  {"closed smile",         Pattern::kHold,  {{kZygomaticMajor, kBoth, 0.9}, {kOrbicularisOculi, kBoth, 0.25}, {kRisorius, kBoth, 0.2},
                                             {kPress, kBoth, 0.2}}},                                                                     // AU6+12
  {"cheeks sucked",        Pattern::kHold,  {{kCheekSuck, kBoth, 1.0}, {kPucker, kBoth, 0.3}, {kJaw, kBoth, 3.0}}},                     // AU35
  {"left inner tongue",    Pattern::kHold,  {{kTongueCheek, kLeft, 1.0}}},                                                               // AD36L
  {"right inner tongue",   Pattern::kHold,  {{kTongueCheek, kRight, 1.0}}},                                                              // AD36R
  {"blowing",              Pattern::kHold,  {{kCheekInflate, kBoth, 0.7}, {kPucker, kBoth, 0.6}, {kLipsPart, kBoth, 0.2}}},             // AD33+18
  // mouth and chin
  {"right cheek inflated", Pattern::kHold,  {{kCheekInflate, kRight, 1.0}, {kPress, kBoth, 0.3}}},
  {"left cheek inflated",  Pattern::kHold,  {{kCheekInflate, kLeft, 1.0}, {kPress, kBoth, 0.3}}},
  {"cheeks suck",          Pattern::kHold,  {{kCheekSuck, kBoth, 1.0}, {kPucker, kBoth, 0.3}, {kJaw, kBoth, 3.0}}},                     // AU35
  {"upper lip raised",     Pattern::kHold,  {{kLevatorLabii, kBoth, 1.0}, {kNoseWrinkle, kBoth, 0.25}, {kZygomaticMinor, kBoth, 0.3}}},  // AU10
  {"lip corner pulled",    Pattern::kHold,  {{kZygomaticMajor, kBoth, 1.0}}},                                                            // AU12
  {"cheek puffed",         Pattern::kHold,  {{kCheekInflate, kBoth, 0.6}, {kPress, kBoth, 0.6}}},                                       // AU34
  {"lip corner lowered",   Pattern::kHold,  {{kDepressorAnguli, kBoth, 1.0}, {kMentalis, kBoth, 0.2}}},                                 // AU15
  {"lower lip lowered",    Pattern::kHold,  {{kDepressorLabii, kBoth, 1.0}, {kLipsPart, kBoth, 0.3}, {kJaw, kBoth, 2.0}}},              // AU16
  {"chin raised",          Pattern::kHold,  {{kMentalis, kBoth, 1.0}, {kPress, kBoth, 0.2}}},                                           // AU17
  {"lip puckered",         Pattern::kHold,  {{kPucker, kBoth, 1.0}}},                                                                    // AU18
  {"lip stretched",        Pattern::kHold,  {{kRisorius, kBoth, 1.0}, {kDepressorAnguli, kBoth, 0.2}, {kJaw, kBoth, 2.0}}},             // AU20
  {"lip funneled",         Pattern::kHold,  {{kFunnel, kBoth, 1.0}, {kJaw, kBoth, 4.0}}},                                               // AU22
  {"lip tightened",        Pattern::kHold,  {{kTighten, kBoth, 1.0}}},                                                                   // AU23
  {"lip pressed",          Pattern::kHold,  {{kPress, kBoth, 1.0}, {kMentalis, kBoth, 0.3}}},                                           // AU24
  {"lips parts",           Pattern::kHold,  {{kLipsPart, kBoth, 1.0}, {kJaw, kBoth, 3.0}}},                                             // AU25
  {"jaw drop",             Pattern::kHold,  {{kJaw, kBoth, 12.0}, {kLipsPart, kBoth, 0.3}}},                                            // AU26
  {"mouth stretch",        Pattern::kHold,  {{kJaw, kBoth, 22.0}, {kRisorius, kBoth, 0.4}, {kLipsPart, kBoth, 0.5},
                                             {kDepressorLabii, kBoth, 0.3}}},                                                            // AU27
  {"lip suck",             Pattern::kHold,  {{kSuck, kBoth, 1.0}}},                                                                      // AU28
};

// One session per region, in the region order; each lists its expressions in performance order.
constexpr const char* kBrowSession[] = {"raised", "frowned", "raised to the center"};
constexpr const char* kEyeSession[] = {"brow lowered", "upper lid raised", "cheek raised", "lid tightened",
                                       "slit", "eyes closed", "blink", "wink"};
constexpr const char* kNoseSession[] = {"nose wrinkle", "crooked to right", "crooked to left"};
constexpr const char* kCheekSession[] = {"inflated cheeks", "inflated right cheek", "open smile", "closed smile",
                                         "cheeks sucked", "left inner tongue", "right inner tongue", "blowing"};
constexpr const char* kMouthSession[] = {  // the chin session is the same ("Chin: same as mouth")
    "closed smile", "open smile", "right cheek inflated", "left cheek inflated", "blowing", "cheeks suck",
    "upper lip raised", "lip corner pulled", "cheek puffed", "lip corner lowered", "lower lip lowered",
    "chin raised", "lip puckered", "lip stretched", "lip funneled", "lip tightened", "lip pressed",
    "lips parts", "jaw drop", "mouth stretch", "lip suck"};
// clang-format on

struct SessionDef {
  const char* const* expressions;
  std::size_t count;
};
constexpr SessionDef kSessions[kRegionCount] = {
    {kBrowSession, sizeof kBrowSession / sizeof *kBrowSession},
    {kEyeSession, sizeof kEyeSession / sizeof *kEyeSession},
    {kNoseSession, sizeof kNoseSession / sizeof *kNoseSession},
    {kCheekSession, sizeof kCheekSession / sizeof *kCheekSession},
    {kMouthSession, sizeof kMouthSession / sizeof *kMouthSession},
    {kMouthSession, sizeof kMouthSession / sizeof *kMouthSession},
};

inline const ExpressionDef& expression_def(const char* name) {
  for (const auto& e : kExpressions)
    if (std::strcmp(e.name, name) == 0) return e;
  OPTIMARK_ASSERT(false && "session lists an expression missing from kExpressions");
  return kExpressions[0];
}

// ---- timeline --------------------------------------------------------------------------------

/// One performance of an expression: frames [first, last], held on [hold_first, hold_last]
/// (onset before, offset after), reaching `target` (variation already applied).
struct Occurrence {
  const ExpressionDef* def;
  int session;
  long first, hold_first, hold_last, last;
  Pose target;
  double drift_period_s, drift_phase;  // slow wobble while held
};

/// Timing and variation settings the timeline needs (a subset of SynthOptions).
struct TimelineSettings {
  double frame_rate, hold_seconds, transition_seconds;
  double intensity_variation, timing_variation;
};

struct Timeline {
  long frames = 0;
  long session_first[kRegionCount] = {}, session_last[kRegionCount] = {};
  std::vector<Occurrence> occurrences;
};

inline long seconds_to_frames(double seconds, double frame_rate, long at_least) {
  const long n = static_cast<long>(std::floor(seconds * frame_rate + 0.5));
  return n < at_least ? at_least : n;
}

/// Left-right imbalance of a symmetric expression (fraction) and sideways swing of an opening
/// jaw (degrees per degree of opening), at most: no actor is perfectly symmetric.
constexpr double kAsymmetry = 0.06, kJawSwing = 0.15;

/// The target pose of one performance: the definition's levels times a per-performance
/// intensity, a per-muscle jitter and, for muscles acting on both sides, a small imbalance
/// between the sides; an opening jaw also swings a little sideways. All of it scales with
/// `variation` (0: every performance exactly as defined, perfectly symmetric).
inline Pose vary(const ExpressionDef& def, double variation, Rng& rng) {
  const double intensity = 1.0 + variation * rng.uniform(-1.0, 1.0);
  const double scale = variation / 0.15;  // the asymmetries are sized for the default variation
  Pose pose;
  for (const Activation& a : def.acts) {
    if (a.dof >= kDofCount) continue;
    const double level = a.level * intensity * (1.0 + 0.5 * variation * rng.uniform(-1.0, 1.0));
    if (!is_bilateral(a.dof)) {
      pose.level[kRight][a.dof] = level;
      if (a.dof == kJaw)
        pose.level[kRight][kJawSide] = level * kJawSwing * scale * rng.uniform(-1.0, 1.0);
      continue;
    }
    const double imbalance = a.side == kBoth ? kAsymmetry * scale * rng.uniform(-1.0, 1.0) : 0.0;
    if (a.side != kLeft) pose.level[kRight][a.dof] = level * (1.0 + imbalance);
    if (a.side != kRight) pose.level[kLeft][a.dof] = level * (1.0 - imbalance);
  }
  return pose;
}

/// Lays out the sessions: neutral, then (onset, hold, offset, neutral) per expression.
inline Timeline make_timeline(const TimelineSettings& s, Rng& rng) {
  Timeline tl;
  const double fps = s.frame_rate;
  const auto jittered = [&](double seconds) {
    return seconds_to_frames(seconds * (1.0 + s.timing_variation * rng.uniform(-1.0, 1.0)), fps, 1);
  };
  const long transition = seconds_to_frames(s.transition_seconds, fps, 1);
  long t = 0;
  for (int r = 0; r < kRegionCount; ++r) {
    tl.session_first[r] = t;
    t += jittered(s.hold_seconds);  // opening neutral hold
    for (std::size_t i = 0; i < kSessions[r].count; ++i) {
      Occurrence o;
      o.def = &expression_def(kSessions[r].expressions[i]);
      o.session = r;
      o.first = t;
      o.hold_first = t + transition;
      o.hold_last = o.hold_first + jittered(s.hold_seconds) - 1;
      o.last = o.hold_last + transition;
      o.target = vary(*o.def, s.intensity_variation, rng);
      o.drift_period_s = rng.uniform(0.8, 1.6);
      o.drift_phase = rng.uniform(0.0, 2.0 * kPi);
      tl.occurrences.push_back(o);
      t = o.last + 1 + jittered(s.hold_seconds);  // neutral hold after it
    }
    tl.session_last[r] = t - 1;
  }
  tl.frames = t;
  return tl;
}

/// Smootherstep 6u^5 - 15u^4 + 10u^3: zero velocity and acceleration at both ends.
inline double ease(double u) {
  u = clamp01(u);
  return u * u * u * (u * (6.0 * u - 15.0) + 10.0);
}

/// 0..1 envelope of an occurrence at frame t (onset, hold with a slight wobble, offset).
inline double envelope(const Occurrence& o, long t, double frame_rate) {
  if (t < o.hold_first)
    return ease(static_cast<double>(t - o.first + 1) / (o.hold_first - o.first + 1));
  if (t > o.hold_last)
    return ease(static_cast<double>(o.last + 1 - t) / (o.last - o.hold_last + 1));
  // A held face is never still: a 4 % wobble, tapered to 0 at both ends of the hold so the
  // envelope stays continuous.
  const double seconds = static_cast<double>(t - o.hold_first) / frame_rate;
  const double taper = synth::sin(kPi * static_cast<double>(t - o.hold_first + 1) /
                                  static_cast<double>(o.hold_last - o.hold_first + 2));
  return 1.0 + 0.04 * taper * synth::sin(2.0 * kPi * seconds / o.drift_period_s + o.drift_phase);
}

/// Eyelid closure 0..1 of repeated blinks from the onset on: every 0.7 s a blink that closes
/// in 0.1 s, stays shut 0.05 s and opens in 0.15 s; only blinks that end by `last` happen.
inline double blink_train(const Occurrence& o, long t, double frame_rate) {
  const double since = static_cast<double>(t - o.first) / frame_rate;
  const double phase = since - 0.7 * std::floor(since / 0.7);
  const double duration = static_cast<double>(o.last - o.first) / frame_rate;
  if (since - phase + 0.30 > duration) return 0.0;
  if (phase < 0.1) return ease(phase / 0.1);
  if (phase < 0.15) return 1.0;
  if (phase < 0.30) return ease((0.30 - phase) / 0.15);
  return 0.0;
}

/// The pose of occurrence o at frame t (first <= t <= last).
inline Pose pose_at(const Occurrence& o, long t, double frame_rate) {
  const double e = envelope(o, t, frame_rate);
  Pose p;
  for (int side = 0; side < 2; ++side)
    for (int d = 0; d < kDofCount; ++d) p.level[side][d] = e * o.target.level[side][d];
  if (o.def->pattern == Pattern::kBlink)
    for (int side = 0; side < 2; ++side)
      p.level[side][kEyelid] = o.target.level[side][kEyelid] * blink_train(o, t, frame_rate);
  return p;
}

}  // namespace synth
}  // namespace detail
}  // namespace optimark

#include "synth_fp_end.hpp"
