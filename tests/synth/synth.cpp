// Tests of optimark/synth.hpp: the built-in dense capture.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optimark/synth/face.hpp>
#include <set>
#include <string>
#include <vector>

namespace {

using optimark::Index;
using optimark::SynthCapture;
using optimark::SynthOptions;

// One default capture shared by the read-only tests (generating it takes a fraction of a second).
const SynthCapture& default_capture() {
  static const SynthCapture synth = optimark::synthesize_face();
  return synth;
}

SynthOptions noiseless() {
  SynthOptions o;
  o.noise_mm = 0.0;
  return o;
}

const optimark::SynthExpression& find_expression(const SynthCapture& s, const std::string& session,
                                                 const std::string& name) {
  const auto* ses = s.session(session);
  REQUIRE(ses != nullptr);
  for (const auto& e : ses->expressions)
    if (e.name == name) return e;
  FAIL("no expression '" << name << "' in session " << session);
  return ses->expressions.front();
}

Eigen::Vector3d rest_of(const SynthCapture& s, const std::string& name) {
  const Index m = s.capture.find(name);
  REQUIRE(m >= 0);
  return s.rest.row(m).transpose();
}

Eigen::Vector3d displacement(const SynthCapture& s, Index t, const std::string& name) {
  const Index m = s.capture.find(name);
  REQUIRE(m >= 0);
  return s.capture.point(t, m) - s.rest.row(m).transpose();
}

/// The marker whose rest position is nearest to (x, y) in the front view, within `region`.
std::string nearest(const SynthCapture& s, const std::string& region, double x, double y) {
  std::string best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& r : s.regions.regions) {
    if (r.name != region) continue;
    for (const auto& n : r.markers) {
      const auto p = rest_of(s, n);
      const double d = std::hypot(p.x() - x, p.y() - y);
      if (d < best_d) best_d = d, best = n;
    }
  }
  return best;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma),
        sbb += (b[i] - mb) * (b[i] - mb);
  return sab / std::sqrt(saa * sbb);
}

std::uint64_t fnv1a(const Eigen::MatrixXd& m) {
  std::uint64_t h = 1469598103934665603ull;
  const auto* bytes = reinterpret_cast<const unsigned char*>(m.data());
  for (std::size_t i = 0; i < sizeof(double) * static_cast<std::size_t>(m.size()); ++i) {
    h ^= bytes[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

TEST_SUITE("synth") {
  TEST_CASE("regions have the paper's counts - in order - with readable unique names") {
    const auto& s = default_capture();
    const std::vector<std::pair<std::string, std::string>> expected = {
        {"eyebrow_forehead", "brow"}, {"eye", "eye"},     {"nose", "nose"},
        {"cheek", "cheek"},           {"mouth", "mouth"}, {"chin", "chin"}};
    const std::vector<std::size_t> counts = {25, 8, 15, 56, 14, 23};
    REQUIRE(s.regions.regions.size() == 6);
    std::size_t total = 0;
    for (std::size_t r = 0; r < 6; ++r) {
      const auto& region = s.regions.regions[r];
      CHECK(region.name == expected[r].first);
      REQUIRE(region.markers.size() == counts[r]);
      for (std::size_t i = 0; i < region.markers.size(); ++i) {
        const std::string number = (i + 1 < 10 ? "0" : "") + std::to_string(i + 1);
        CHECK(region.markers[i] == expected[r].second + number);
      }
      total += region.markers.size();
    }
    CHECK(total == 141);
    CHECK(s.capture.markers() == 141);
    const std::set<std::string> unique(s.capture.marker_names.begin(),
                                       s.capture.marker_names.end());
    CHECK(unique.size() == 141);
    CHECK_NOTHROW(optimark::validate_capture(s.capture));
    CHECK(s.capture.source == "built-in");
    CHECK(s.capture.positions.cols() == 3 * 141);
  }

  TEST_CASE("midline markers lie on x = 0 and the rest on the right half (x < 0)") {
    const auto& s = default_capture();
    const std::set<std::string> midline(s.midline.begin(), s.midline.end());
    CHECK(midline.size() >= 12);
    for (const std::string prefix : {"brow", "nose", "mouth", "chin"})
      CHECK(std::any_of(s.midline.begin(), s.midline.end(),
                        [&](const std::string& n) { return n.rfind(prefix, 0) == 0; }));
    const double tolerance = 6 * 0.3;  // six noise standard deviations
    for (Index m = 0; m < s.capture.markers(); ++m) {
      const std::string& name = s.capture.marker_names[std::size_t(m)];
      CAPTURE(name);
      if (midline.count(name)) {
        CHECK(s.rest(m, 0) == 0.0);
        CHECK(std::abs(s.capture.positions(0, 3 * m)) < tolerance);
      } else {
        CHECK(s.rest(m, 0) < -5.0);
        CHECK(s.capture.positions(0, 3 * m) < 0.0);
      }
    }
  }

  TEST_CASE("the layout looks like half a face seen from the front") {
    const auto& s = default_capture();
    const auto mean_y = [&](const std::string& region) {
      double sum = 0;
      const auto* r = &s.regions.regions[0];
      for (const auto& reg : s.regions.regions)
        if (reg.name == region) r = &reg;
      for (const auto& n : r->markers) sum += rest_of(s, n).y();
      return sum / static_cast<double>(r->markers.size());
    };
    CHECK(mean_y("eyebrow_forehead") > mean_y("eye"));
    CHECK(mean_y("eye") > mean_y("nose"));
    CHECK(mean_y("nose") > mean_y("mouth"));
    CHECK(mean_y("mouth") > mean_y("chin"));
    // The nose tip protrudes: it is the most forward marker.
    const std::string tip = nearest(s, "nose", 0, -44);
    for (Index m = 0; m < s.capture.markers(); ++m)
      CHECK(s.rest(m, 2) <= s.rest(s.capture.find(tip), 2));
    CHECK(rest_of(s, tip).z() - rest_of(s, nearest(s, "cheek", -50, -40)).z() > 15.0);
  }

  TEST_CASE("neighbouring markers are about 10 mm apart") {
    const auto& s = default_capture();
    std::vector<double> nn;
    for (Index i = 0; i < s.rest.rows(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (Index j = 0; j < s.rest.rows(); ++j)
        if (i != j) best = std::min(best, (s.rest.row(i) - s.rest.row(j)).norm());
      nn.push_back(best);
    }
    std::sort(nn.begin(), nn.end());
    const double median = nn[nn.size() / 2];
    CHECK(median > 7.0);
    CHECK(median < 13.0);
    CHECK(nn.front() > 4.0);  // no two markers on top of each other
    CHECK(nn.back() < 20.0);  // no isolated marker
  }

  TEST_CASE("same options give identical positions - another seed gives other noise") {
    SynthOptions o;
    o.hold_seconds = 0.5;
    const auto a = optimark::synthesize_face(o);
    const auto b = optimark::synthesize_face(o);
    CHECK(a.capture.positions.rows() == b.capture.positions.rows());
    CHECK(std::memcmp(a.capture.positions.data(), b.capture.positions.data(),
                      sizeof(double) * std::size_t(a.capture.positions.size())) == 0);
    o.seed = 2;
    const auto c = optimark::synthesize_face(o);
    REQUIRE(c.capture.positions.rows() > 0);
    // The frame-0 noise differs everywhere, by about the noise level.
    const Eigen::ArrayXd diff =
        (a.capture.positions.row(0) - c.capture.positions.row(0)).transpose().array();
    CHECK((diff != 0).all());
    CHECK(std::sqrt(diff.square().mean()) == doctest::Approx(0.3 * std::sqrt(2.0)).epsilon(0.25));
  }

  TEST_CASE("positions are pinned bit for bit (platform-independent generator)") {
    // If this fails after a deliberate change of the model, update the value; if it fails
    // on a new platform or compiler, the determinism promise is broken (e.g. -ffast-math, or
    // Clang's -ffp-contract=fast, which overrides the pragmas in detail/synth_fp_begin.hpp).
    const auto& s = default_capture();
    CHECK(s.capture.frames() == 19093);
    CHECK(fnv1a(s.capture.positions) == 0xea2ff55e18987411ull);
  }

  TEST_CASE("frame 0 and the start of every session are the neutral rest pose") {
    const auto s = optimark::synthesize_face(noiseless());
    for (Index m = 0; m < s.capture.markers(); ++m)
      for (int a = 0; a < 3; ++a) CHECK(s.capture.positions(0, 3 * m + a) == s.rest(m, a));
    for (const auto& session : s.sessions) {
      CAPTURE(session.region);
      const Eigen::RowVectorXd first = s.capture.positions.row(session.first);
      const Eigen::RowVectorXd last = s.capture.positions.row(session.last);
      CHECK((first - s.capture.positions.row(0)).cwiseAbs().maxCoeff() == 0.0);
      CHECK((last - s.capture.positions.row(0)).cwiseAbs().maxCoeff() == 0.0);
    }
    // With noise, frame 0 is rest plus noise of the requested size.
    const auto& n = default_capture();
    Eigen::ArrayXd e(3 * n.capture.markers());
    for (Index m = 0; m < n.capture.markers(); ++m)
      for (int a = 0; a < 3; ++a) e(3 * m + a) = n.capture.positions(0, 3 * m + a) - n.rest(m, a);
    CHECK(std::sqrt(e.square().mean()) == doctest::Approx(0.3).epsilon(0.2));
  }

  TEST_CASE("sessions follow the paper's corpus - one per region - ~2 s holds") {
    const auto& s = default_capture();
    const std::vector<std::vector<std::string>> corpus = {
        {"raised", "frowned", "raised to the center"},
        {"brow lowered", "upper lid raised", "cheek raised", "lid tightened", "slit", "eyes closed",
         "blink", "wink"},
        {"nose wrinkle", "crooked to right", "crooked to left"},
        {"inflated cheeks", "inflated right cheek", "open smile", "closed smile", "cheeks sucked",
         "left inner tongue", "right inner tongue", "blowing"},
        {"closed smile",
         "open smile",
         "right cheek inflated",
         "left cheek inflated",
         "blowing",
         "cheeks suck",
         "upper lip raised",
         "lip corner pulled",
         "cheek puffed",
         "lip corner lowered",
         "lower lip lowered",
         "chin raised",
         "lip puckered",
         "lip stretched",
         "lip funneled",
         "lip tightened",
         "lip pressed",
         "lips parts",
         "jaw drop",
         "mouth stretch",
         "lip suck"}};
    REQUIRE(s.sessions.size() == 6);
    Index next = 0;
    for (std::size_t r = 0; r < 6; ++r) {
      const auto& session = s.sessions[r];
      CAPTURE(session.region);
      CHECK(session.region == s.regions.regions[r].name);
      CHECK(session.first == next);
      const auto& names = corpus[r < 5 ? r : 4];  // the chin session repeats the mouth's
      REQUIRE(session.expressions.size() == names.size());
      Index previous_last = session.first;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const auto& e = session.expressions[i];
        CAPTURE(e.name);
        CHECK(e.name == names[i]);
        CHECK(e.first > previous_last);  // a neutral hold before each expression
        CHECK(e.first < e.hold_first);
        CHECK(e.hold_first <= e.hold_last);
        CHECK(e.hold_last < e.last);
        const double hold_s = double(e.hold_last - e.hold_first + 1) / s.capture.frame_rate;
        const double neutral_s =
            double(e.first - previous_last - (i == 0 ? 0 : 1)) / s.capture.frame_rate;
        CHECK(hold_s == doctest::Approx(2.0).epsilon(0.15));
        CHECK(neutral_s == doctest::Approx(2.0).epsilon(0.15));
        CHECK(double(e.hold_first - e.first) / s.capture.frame_rate ==
              doctest::Approx(0.4).epsilon(0.05));
        previous_last = e.last;
      }
      CHECK(session.last - previous_last >
            Index(1.5 * s.capture.frame_rate));  // closing neutral hold
      next = session.last + 1;
    }
    CHECK(next == s.capture.frames());
  }

  TEST_CASE("frame rate and durations follow the options") {
    SynthOptions o;
    o.frame_rate = 120.0;
    o.hold_seconds = 1.0;
    o.transition_seconds = 0.25;
    o.timing_variation = 0.0;
    const auto s = optimark::synthesize_face(o);
    CHECK(s.capture.frame_rate == 120.0);
    const auto& e = find_expression(s, "mouth", "jaw drop");
    CHECK(e.hold_last - e.hold_first + 1 == 120);
    CHECK(e.hold_first - e.first == 30);
    // 64 expressions, each with onset + hold + offset + neutral, plus six opening holds.
    CHECK(s.capture.frames() == 64 * (30 + 120 + 30 + 120) + 6 * 120);
  }

  TEST_CASE("no missing samples by default - gaps are NaN runs - never in frame 0") {
    CHECK(default_capture().capture.positions.allFinite());
    SynthOptions o;
    o.hold_seconds = 0.5;
    const auto clean = optimark::synthesize_face(o);
    o.gap_rate = 6.0;
    o.gap_min_seconds = 0.1;
    o.gap_max_seconds = 0.3;
    const auto gappy = optimark::synthesize_face(o);
    const auto& c = gappy.capture;
    REQUIRE(c.positions.rows() == clean.capture.positions.rows());
    Index gaps = 0, partial = 0, disturbed = 0, short_runs = 0, long_runs = 0;
    for (Index m = 0; m < c.markers(); ++m) {
      CHECK(c.present(0, m));
      Index run = 0;
      for (Index t = 0; t < c.frames(); ++t) {
        const bool any_nan = std::isnan(c.positions(t, 3 * m)) ||
                             std::isnan(c.positions(t, 3 * m + 1)) ||
                             std::isnan(c.positions(t, 3 * m + 2));
        if (any_nan) {
          // All three coordinates go together.
          partial += !(std::isnan(c.positions(t, 3 * m)) && std::isnan(c.positions(t, 3 * m + 1)) &&
                       std::isnan(c.positions(t, 3 * m + 2)));
          ++run;
          continue;
        }
        for (int a = 0; a < 3; ++a)  // gaps do not disturb the other samples
          disturbed += c.positions(t, 3 * m + a) != clean.capture.positions(t, 3 * m + a);
        if (run > 0) {
          ++gaps;
          short_runs += run < 6;  // 0.1 s at 60 Hz
          long_runs += run > 18;  // 0.3 s
          run = 0;
        }
      }
    }
    CHECK(partial == 0);
    CHECK(disturbed == 0);
    CHECK(short_runs == 0);
    CHECK(long_runs == 0);
    // Expected about 6 per marker per minute.
    const double minutes = double(c.frames()) / c.frame_rate / 60.0;
    const double per_marker_minute = double(gaps) / double(c.markers()) / minutes;
    CHECK(per_marker_minute > 4.0);
    CHECK(per_marker_minute < 7.0);
  }

  TEST_CASE("head motion is off by default - on - it moves markers no muscle moves") {
    SynthOptions o = noiseless();
    const auto still = optimark::synthesize_face(o);
    o.head_motion = true;
    const auto swaying = optimark::synthesize_face(o);
    const auto* nose = still.session("nose");
    REQUIRE(nose != nullptr);
    // The top of the forehead hardly moves during the nose session, unless the head does.
    const std::string top = "brow01";
    double still_max = 0, sway_max = 0;
    for (Index t = nose->first; t <= nose->last; ++t) {
      still_max = std::max(still_max, displacement(still, t, top).norm());
      sway_max = std::max(sway_max, displacement(swaying, t, top).norm());
    }
    CHECK(still_max < 1.5);
    CHECK(sway_max > 3.0);
    CHECK(sway_max < 25.0);  // a few degrees and millimetres
    // Frame 0 is still the rest pose, and head motion leaves the performance's timing alone.
    CHECK(
        (swaying.capture.positions.row(0) - still.capture.positions.row(0)).cwiseAbs().maxCoeff() ==
        0.0);
    CHECK(swaying.capture.frames() == still.capture.frames());
  }

  TEST_CASE("a closed smile moves the zygomatic zone together - jaw drop opens the chin") {
    const auto& s = default_capture();
    const auto& smile = find_expression(s, "mouth", "closed smile");
    // Markers around the zygomaticus major's line from the mouth corner up to the cheekbone.
    const std::vector<std::string> zone = {
        nearest(s, "mouth", -26, -72), nearest(s, "mouth", -33, -73), nearest(s, "cheek", -40, -66),
        nearest(s, "cheek", -43, -56), nearest(s, "cheek", -39, -66)};
    std::vector<std::vector<double>> dy(zone.size());
    for (Index t = smile.first - 30; t <= smile.last + 30; ++t)
      for (std::size_t k = 0; k < zone.size(); ++k)
        dy[k].push_back(displacement(s, t, zone[k]).y());
    for (std::size_t i = 0; i < zone.size(); ++i) {
      const Index mid = (smile.hold_first + smile.hold_last) / 2;
      CAPTURE(zone[i]);
      CHECK(displacement(s, mid, zone[i]).y() > 2.0);  // the corner and cheek go up
      for (std::size_t j = i + 1; j < zone.size(); ++j) CHECK(pearson(dy[i], dy[j]) > 0.9);
    }
    // The forehead does not take part.
    CHECK(std::abs(displacement(s, (smile.hold_first + smile.hold_last) / 2, "brow01").y()) < 1.5);

    const auto& drop = find_expression(s, "chin", "jaw drop");
    const Index mid = (drop.hold_first + drop.hold_last) / 2;
    // Every chin marker goes down and back with the mandible; the front of the chin by far.
    for (const auto& region : s.regions.regions) {
      if (region.name != "chin") continue;
      for (const auto& n : region.markers) {
        CAPTURE(n);
        CHECK(displacement(s, mid, n).y() < 0.0);
        CHECK(displacement(s, mid, n).z() < 0.0);
        CHECK(displacement(s, mid, n).norm() > 8.0);
      }
    }
    CHECK(displacement(s, mid, nearest(s, "chin", 0, -115)).y() < -10.0);
    // The upper lip stays (nearly) where it is while the lower lip goes down with the jaw.
    CHECK(displacement(s, mid, nearest(s, "mouth", 0, -67)).y() > -4.0);
    CHECK(displacement(s, mid, nearest(s, "mouth", 0, -77)).y() < -8.0);
  }

  TEST_CASE("eyelids close for eyes closed and blink repeatedly for blink") {
    const auto s = optimark::synthesize_face(noiseless());
    const std::string upper = nearest(s, "eye", -32, 7), lower = nearest(s, "eye", -32, -7);
    const auto& closed = find_expression(s, "eye", "eyes closed");
    const Index mid = (closed.hold_first + closed.hold_last) / 2;
    CHECK(displacement(s, mid, upper).y() < -5.0);
    CHECK(displacement(s, mid, lower).y() > 0.5);
    const auto& blink = find_expression(s, "eye", "blink");
    int closures = 0;
    bool shut = false;
    for (Index t = blink.first; t <= blink.last; ++t) {
      const bool now = displacement(s, t, upper).y() < -4.0;
      if (now && !shut) ++closures;
      shut = now;
    }
    CHECK(closures >= 2);
    CHECK(!shut);  // the eye is open again when the blink expression ends
    CHECK(std::abs(displacement(s, blink.last + 1, upper).y()) < 1e-9);
  }

  TEST_CASE("asymmetric actions: left-side ones move the midline - hardly the right half") {
    const auto s = optimark::synthesize_face(noiseless());
    const auto mid_hold = [&](const std::string& session, const std::string& name) {
      const auto& e = find_expression(s, session, name);
      return (e.hold_first + e.hold_last) / 2;
    };
    const std::string tip = nearest(s, "nose", 0, -44);
    CHECK(displacement(s, mid_hold("nose", "crooked to right"), tip).x() < -2.0);
    CHECK(displacement(s, mid_hold("nose", "crooked to left"), tip).x() > 2.0);
    const std::string cheek = nearest(s, "cheek", -50, -64);
    const double right = displacement(s, mid_hold("mouth", "right cheek inflated"), cheek).norm();
    const double left = displacement(s, mid_hold("mouth", "left cheek inflated"), cheek).norm();
    CHECK(right > 5.0);
    CHECK(left < 0.5);
    const std::string lips = nearest(s, "mouth", 0, -77);
    CHECK(displacement(s, mid_hold("cheek", "left inner tongue"), lips).x() > 1.0);
    CHECK(displacement(s, mid_hold("cheek", "right inner tongue"), lips).x() < -1.0);
  }

  TEST_CASE("without variation - symmetric expressions keep the midline on x = 0") {
    SynthOptions o = noiseless();
    o.intensity_variation = 0.0;
    o.timing_variation = 0.0;
    const auto s = optimark::synthesize_face(o);
    for (const std::string name : {"raised", "frowned"}) {
      const auto& e = find_expression(s, "eyebrow_forehead", name);
      for (const auto& m : s.midline)
        for (Index t = e.first; t <= e.last; t += 7)
          CHECK(std::abs(s.capture.point(t, s.capture.find(m)).x()) < 1e-9);
    }
    const auto& smile = find_expression(s, "mouth", "open smile");
    for (const auto& m : s.midline)
      CHECK(std::abs(
                s.capture.point((smile.hold_first + smile.hold_last) / 2, s.capture.find(m)).x()) <
            1e-9);
  }

  TEST_CASE("every marker moves in the corpus - and markers of a region do not all move alike") {
    const auto s = optimark::synthesize_face(noiseless());
    for (Index m = 0; m < s.capture.markers(); ++m) {
      double d = 0;
      for (Index t = 0; t < s.capture.frames(); t += 5)
        d = std::max(d, (s.capture.point(t, m) - s.rest.row(m).transpose()).norm());
      CAPTURE(s.capture.marker_names[std::size_t(m)]);
      CHECK(d > 1.5);  // mm; the least mobile, at the temple, moves ~2 mm
    }
    // In every region some markers move together and some differently: over the whole
    // corpus, the summed per-axis correlation (docs/method.md steps 3-4, in [-3, 3]) spans a
    // range instead of sitting at 3 for every pair.
    for (const auto& region : s.regions.regions) {
      CAPTURE(region.name);
      std::vector<std::vector<std::vector<double>>> p(
          3, std::vector<std::vector<double>>(region.markers.size()));
      for (std::size_t k = 0; k < region.markers.size(); ++k)
        for (Index t = 0; t < s.capture.frames(); t += 5)
          for (int a = 0; a < 3; ++a)  // a tiny ramp keeps axes that never move defined
            p[a][k].push_back(displacement(s, t, region.markers[k])(a) + 1e-6 * double(t));
      double lowest = 3.0, highest = -3.0;
      for (std::size_t i = 0; i < region.markers.size(); ++i)
        for (std::size_t j = i + 1; j < region.markers.size(); ++j) {
          const double r =
              pearson(p[0][i], p[0][j]) + pearson(p[1][i], p[1][j]) + pearson(p[2][i], p[2][j]);
          lowest = std::min(lowest, r);
          highest = std::max(highest, r);
        }
      CHECK(highest > 2.5);
      CHECK(lowest < 2.0);
    }
  }

  TEST_CASE("session_capture cuts one session out") {
    const auto& s = default_capture();
    const auto nose = optimark::session_capture(s, "nose");
    const auto* ses = s.session("nose");
    REQUIRE(ses != nullptr);
    CHECK(nose.frames() == ses->last - ses->first + 1);
    CHECK(nose.marker_names == s.capture.marker_names);
    CHECK(nose.positions.row(0) == s.capture.positions.row(ses->first));
    CHECK(nose.frame_rate == s.capture.frame_rate);
    CHECK_THROWS_WITH_AS(optimark::session_capture(s, "ears"),
                         doctest::Contains("[optimark.synth.session]"), optimark::invalid_input);
  }

  TEST_CASE("bad options are rejected by id") {
    const auto rejects = [](const SynthOptions& o, const std::string& id) {
      try {
        optimark::synthesize_face(o);
      } catch (const optimark::invalid_input& e) {
        CHECK(e.id() == id);
        CHECK(std::string(e.what()).find("[optimark." + id + "]") == 0);
        return;
      }
      FAIL("no exception, expected " << id);
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (double v : {0.0, -60.0, nan, inf, 5000.0}) {
      SynthOptions o;
      o.frame_rate = v;
      rejects(o, "synth.frame_rate");
    }
    for (double v : {0.0, -1.0, nan, 100.0}) {
      SynthOptions o;
      o.hold_seconds = v;
      rejects(o, "synth.hold_seconds");
    }
    for (double v : {-0.1, nan}) {
      SynthOptions o;
      o.transition_seconds = v;
      rejects(o, "synth.transition_seconds");
    }
    for (double v : {-0.3, nan, inf}) {
      SynthOptions o;
      o.noise_mm = v;
      rejects(o, "synth.noise_mm");
    }
    for (double v : {-0.1, 0.6, nan}) {
      SynthOptions o;
      o.intensity_variation = v;
      rejects(o, "synth.intensity_variation");
      SynthOptions p;
      p.timing_variation = v;
      rejects(p, "synth.timing_variation");
    }
    for (double v : {-1.0, 45.0, nan}) {
      SynthOptions o;
      o.head_rotation_degrees = v;
      rejects(o, "synth.head_rotation_degrees");
    }
    {
      SynthOptions o;
      o.head_translation_mm = -1.0;
      rejects(o, "synth.head_translation_mm");
    }
    for (double v : {-1.0, nan, inf}) {
      SynthOptions o;
      o.gap_rate = v;
      rejects(o, "synth.gap_rate");
    }
    {
      SynthOptions o;
      o.gap_min_seconds = 0.0;
      rejects(o, "synth.gap_seconds");
      o.gap_min_seconds = 0.6;
      o.gap_max_seconds = 0.5;
      rejects(o, "synth.gap_seconds");
    }
  }

  TEST_CASE("deterministic elementary functions match the C library") {
    namespace ds = optimark::detail::synth;
    for (int i = -2000; i <= 2000; ++i) {
      const double x = 0.01234567 * i;  // about -25 .. 25 rad
      CHECK(std::abs(ds::sin(x) - std::sin(x)) <= 2e-16 * (1 + std::abs(x)));
      CHECK(std::abs(ds::cos(x) - std::cos(x)) <= 2e-16 * (1 + std::abs(x)));
    }
    for (double x :
         {1e-300, 1e-20, 0.001, 0.3, 0.7071, 0.99999, 1.0, 1.00001, 2.0, 10.0, 12345.678, 1e300}) {
      CAPTURE(x);
      CHECK(std::abs(ds::log(x) - std::log(x)) <= 4e-16 * std::max(1.0, std::abs(std::log(x))));
    }
    CHECK(ds::log(1.0) == 0.0);
  }

  TEST_CASE("the random generator: fixed sequence - uniform and normal moments") {
    namespace ds = optimark::detail::synth;
    ds::Rng a(1), b(1), c(2);
    for (int i = 0; i < 10; ++i) {
      const auto x = a.next();
      CHECK(x == b.next());
      CHECK(x != c.next());
    }
    ds::Rng r(42);
    const int n = 200000;
    double su = 0, sn = 0, sn2 = 0;
    long lo = 0, outside = 0;
    for (int i = 0; i < n; ++i) {
      const double u = r.uniform();
      outside += !(u >= 0.0 && u < 1.0);
      su += u;
      const double z = r.normal();
      sn += z;
      sn2 += z * z;
      lo += r.uniform_int(3, 5) == 3;
    }
    CHECK(outside == 0);
    CHECK(su / n == doctest::Approx(0.5).epsilon(0.01));
    CHECK(sn / n == doctest::Approx(0.0).epsilon(0.01).scale(1.0));
    CHECK(sn2 / n == doctest::Approx(1.0).epsilon(0.02));
    CHECK(double(lo) / n == doctest::Approx(1.0 / 3.0).epsilon(0.02));
  }
}
