// The moving capture as the viewer page stores it: every position quantised to 16 bits per
// axis over the capture's bounds, frame by frame, base64 in the page.
//
// Why 16 bits: a 35,709-vertex x 67-frame capture is 57 MB as doubles and 14.4 MB as 16-bit
// codes (19 MB in base64), and over a face's 200 mm the step is 0.003 mm, far below any
// marker's noise. The page states the largest error (half a step per axis, in mm).
// Code 65535 marks a missing sample (a NaN in the capture): the page leaves it undrawn, never
// at zero. A capture of more than `max_frames` frames, or whose codes would pass `max_bytes`,
// keeps every k-th frame (the page says which), so that a long take still opens: the built-in
// capture's 19,095 frames at 60 Hz become 796 (every 24th), 0.56 MB.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {
namespace html {

struct QuantisedFrames {
  static constexpr std::uint16_t missing = 65535;
  static constexpr std::uint16_t top = 65534;  // the largest code of a present sample
  Index markers = 0;
  Index frames = 0;        // frames stored
  Index frame_stride = 1;  // every frame_stride-th capture frame, from frame 0
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), step = Eigen::Vector3d::Zero();  // mm; x = lo + code * step
  /// size = [frames * markers * 3]: frame-major, then marker, then axis.
  std::vector<std::uint16_t> codes;
  /// Half a step of the widest axis: no decoded coordinate is further than this from the capture's.
  double max_error_mm() const { return 0.5 * step.maxCoeff(); }
  /// The decoded coordinate (mm) of frame f, marker m, axis a; NaN for a missing sample.
  double decode(Index f, Index m, int a) const {
    const std::uint16_t c = codes[std::size_t((f * markers + m) * 3 + a)];
    return c == missing ? std::nan("") : lo(a) + double(c) * step(a);
  }
};

/// `capture`'s positions quantised (see the top). A sample is missing when any of its three
/// coordinates is NaN. Throws invalid_input "html.empty_capture" for a capture with no frame or
/// marker, and "html.no_positions" when no sample is present.
inline QuantisedFrames quantise_frames(const Capture& capture, Index max_frames = 800,
                                       std::size_t max_bytes = std::size_t(24) << 20) {
  QuantisedFrames q;
  q.markers = capture.markers();
  const Index t = capture.frames();
  if (t == 0 || q.markers == 0)
    throw invalid_input("html.empty_capture", "capture '" + capture.source + "' has no frame or no marker to draw");
  const std::size_t per_frame = std::size_t(q.markers) * 3 * sizeof(std::uint16_t);
  if (max_frames < 1) throw invalid_input("html.max_frames", "the page needs at least 1 frame, got " + std::to_string(max_frames));
  const Index fit = std::max<Index>(1, std::min(max_frames, Index(max_bytes / per_frame)));
  q.frame_stride = (t + fit - 1) / fit;
  q.frames = (t + q.frame_stride - 1) / q.frame_stride;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  for (Index f = 0; f < t; f += q.frame_stride)
    for (Index m = 0; m < q.markers; ++m)
      if (capture.present(f, m)) {
        const Eigen::Vector3d p = capture.point(f, m);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  if (!(lo(0) <= hi(0)))
    throw invalid_input("html.no_positions", "capture '" + capture.source + "' has no present sample to draw");
  q.lo = lo;
  for (int a = 0; a < 3; ++a) q.step(a) = hi(a) > lo(a) ? (hi(a) - lo(a)) / double(QuantisedFrames::top) : 1.0;
  q.codes.resize(std::size_t(q.frames * q.markers * 3));
  std::size_t at = 0;
  for (Index f = 0; f < t; f += q.frame_stride)
    for (Index m = 0; m < q.markers; ++m) {
      const bool present = capture.present(f, m);
      const Eigen::Vector3d p = present ? capture.point(f, m) : Eigen::Vector3d::Zero();
      for (int a = 0; a < 3; ++a) {
        const double c = std::round((p(a) - lo(a)) / q.step(a));
        q.codes[at++] = present ? std::uint16_t(std::clamp(c, 0.0, double(QuantisedFrames::top)))
                                : QuantisedFrames::missing;
      }
    }
  return q;
}

/// Standard base64 (RFC 4648, with padding) of `bytes` bytes at `data`.
inline std::string base64(const void* data, std::size_t bytes) {
  static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes; i += 3) {
    const std::uint32_t v = (std::uint32_t(p[i]) << 16) | (std::uint32_t(p[i + 1]) << 8) | p[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += table[(v >> s) & 63];
  }
  if (i < bytes) {
    std::uint32_t v = std::uint32_t(p[i]) << 16;
    if (i + 1 < bytes) v |= std::uint32_t(p[i + 1]) << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

/// Little-endian bytes of `values` (the page reads them with a DataView, whatever the host).
template <typename T>
std::string little_endian_base64(const std::vector<T>& values) {
  static_assert(std::is_trivially_copyable<T>::value, "plain numbers only");
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  const bool little = first == 1;
  std::vector<unsigned char> bytes(values.size() * sizeof(T));
  for (std::size_t i = 0; i < values.size(); ++i) {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &values[i], sizeof(T));
    for (std::size_t k = 0; k < sizeof(T); ++k) bytes[i * sizeof(T) + k] = raw[little ? k : sizeof(T) - 1 - k];
  }
  return base64(bytes.data(), bytes.size());
}

}  // namespace html
}  // namespace optimark
