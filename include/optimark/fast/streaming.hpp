// Streaming statistics for method.md step 3: mergeable, numerically stable accumulators of the
// per-axis means and co-moments of a region, so that a capture can be processed in chunks that
// never all sit in memory, and partial results from several machines combine exactly.
//
//   optimark::CorrelationAccumulator<double> acc(m);       // m markers
//   for (each block of frames) acc.add(block);             // block size = [frames, 3*m], mm
//   other.merge(acc);                                      // Chan et al. parallel merge
//   std::string bytes = acc.serialize();                   // send / store a partial result
//   auto back = optimark::CorrelationAccumulator<double>::deserialize(bytes);
//   optimark::AxisCorrelations<double> r = acc.correlation();
//
// Every column is shifted by the first value it ever saw (K_j): per chunk, the shifted mean
// and the centred co-moment M2 = sum_t (x_t - mean)(x_t - mean)^T are formed two-pass (the
// chunk is in memory), in double; chunks combine with the pairwise update of Chan, Golub &
// LeVeque (1979), on shifted means (a partial result with another shift is re-shifted by the
// exact difference of the two shifts, so 1e6 mm offsets cost no digits in delta):
//   n = na + nb, delta = mean_b - mean_a, mean = mean_a + delta nb / n,
//   M2 = M2a + M2b + delta delta^T na nb / n,
// which never forms sum x sum y - n sum xy, so millimetre offsets cost no digits. Merging is
// exact in exact arithmetic and associative up to rounding. The zero-variance rule is kept
// exactly: each column remembers its first value and whether every later value equalled it.
// A block row holding a non-finite value (a missing sample) is dropped (listwise deletion,
// method.md step 1) and counted in dropped(); choosing every stride-th frame is the caller's.
//
// Serialised form: a line-oriented text ("optimark-correlation-accumulator 1", sizes, then
// every number as a C99 hexadecimal float), exact and platform-independent.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "../correlation.hpp"
#include "../errors.hpp"
#include "../sample.hpp"

namespace optimark {

/// Mergeable per-axis means and co-moments of m markers. Scalar is the precision of the
/// correlation it returns; accumulation is always double.
template <typename Scalar = double>
class CorrelationAccumulator {
 public:
  explicit CorrelationAccumulator(Index markers = 0) : m_(markers) {
    if (markers < 0)
      throw invalid_input("streaming.markers", "CorrelationAccumulator: marker count must be >= 0, got " +
                                                   std::to_string(markers));
    for (int a = 0; a < 3; ++a) {
      mean_[a] = Eigen::VectorXd::Zero(m_);
      m2_[a] = Eigen::MatrixXd::Zero(m_, m_);
      first_[a] = Eigen::VectorXd::Zero(m_);
      constant_[a] = Eigen::Matrix<unsigned char, Eigen::Dynamic, 1>::Ones(m_);
    }
  }

  Index markers() const { return m_; }
  /// Frames accumulated (N).
  Index count() const { return n_; }
  /// Block rows dropped because they held a non-finite value.
  Index dropped() const { return dropped_; }

  /// Adds a block of frames: size = [frames, 3*m], mm, column 3j + a = marker j, axis a (the
  /// Capture::positions layout). Throws invalid_input "streaming.size" on a width mismatch.
  template <typename Derived>
  void add(const Eigen::MatrixBase<Derived>& block) {
    if (block.cols() != 3 * m_)
      throw invalid_input("streaming.size", "CorrelationAccumulator::add: block has " +
                                                std::to_string(block.cols()) + " columns, expected 3 * " +
                                                std::to_string(m_) + " markers = " + std::to_string(3 * m_));
    std::vector<Index> keep;
    for (Index t = 0; t < block.rows(); ++t) {
      bool finite = true;
      for (Index c = 0; c < block.cols(); ++c) finite = finite && std::isfinite(double(block(t, c)));
      if (finite) keep.push_back(t);
      else ++dropped_;
    }
    if (keep.empty()) return;
    CorrelationAccumulator part(m_);
    part.n_ = Index(keep.size());
    const double nb = double(part.n_);
    Eigen::MatrixXd xc(part.n_, m_);
    for (int a = 0; a < 3; ++a) {
      for (Index j = 0; j < m_; ++j) {
        const double first = double(block(keep[0], 3 * j + a));
        double s = 0;
        for (std::size_t i = 0; i < keep.size(); ++i) s += double(block(keep[i], 3 * j + a)) - first;
        const double mu = s / nb;  // shifted mean
        bool constant = true;
        for (std::size_t i = 0; i < keep.size(); ++i) {
          const double v = double(block(keep[i], 3 * j + a));
          xc(Index(i), j) = (v - first) - mu;
          constant = constant && v == first;
        }
        part.mean_[a](j) = mu;
        part.first_[a](j) = first;
        part.constant_[a](j) = constant ? 1 : 0;
      }
      part.m2_[a].setZero();
      part.m2_[a].template selfadjointView<Eigen::Lower>().rankUpdate(xc.transpose());
      part.m2_[a].template triangularView<Eigen::StrictlyUpper>() = part.m2_[a].transpose();
    }
    merge(part);
  }

  /// Adds the kept frames of a region sample (axis[a] size = [N, m], mm).
  template <typename S>
  void add(const RegionSample<S>& sample) {
    Eigen::MatrixXd block(sample.axis[0].rows(), 3 * m_);
    for (Index j = 0; j < m_; ++j)
      for (int a = 0; a < 3; ++a) block.col(3 * j + a) = sample.axis[std::size_t(a)].col(j).template cast<double>();
    add(block);
  }

  /// Combines another partial result of the same markers (Chan et al.). Throws invalid_input
  /// "streaming.size" when the marker counts differ.
  void merge(const CorrelationAccumulator& other) {
    if (other.m_ != m_)
      throw invalid_input("streaming.size", "CorrelationAccumulator::merge: " + std::to_string(m_) +
                                                " markers here, " + std::to_string(other.m_) + " in the other");
    if (other.n_ == 0) {
      dropped_ += other.dropped_;
      return;
    }
    if (n_ == 0) {
      const Index d = dropped_;
      *this = other;
      dropped_ += d;
      return;
    }
    const double na = double(n_), nb = double(other.n_), n = na + nb;
    for (int a = 0; a < 3; ++a) {
      // other's shifted means re-shifted to this shift (first_ - other.first_ is exact for
      // nearby values), then the difference of means
      const Eigen::VectorXd delta = (other.mean_[a] + (other.first_[a] - first_[a])) - mean_[a];
      m2_[a] += other.m2_[a] + (na * nb / n) * (delta * delta.transpose());
      mean_[a] += delta * (nb / n);
      for (Index j = 0; j < m_; ++j)
        constant_[a](j) = (constant_[a](j) && other.constant_[a](j) && first_[a](j) == other.first_[a](j)) ? 1 : 0;
    }
    n_ += other.n_;
    dropped_ += other.dropped_;
  }

  /// Column means of axis a (0 = x, 1 = y, 2 = z), size = [m], mm.
  Eigen::VectorXd mean(int a) const { return first_[check_axis(a)] + mean_[a]; }
  /// All three: mean()[a](j), mm.
  std::array<Eigen::VectorXd, 3> mean() const { return {mean(0), mean(1), mean(2)}; }
  /// Population covariance of axis a, size = [m, m], mm^2.
  Eigen::MatrixXd covariance(int a) const { return m2_[check_axis(a)] / double(n_); }

  /// Pearson correlation of axis a with the zero-variance rule and clamping (as pearson()).
  Matrix<Scalar> correlation(int a) const {
    check_axis(a);
    Eigen::VectorXd inv(m_);
    for (Index j = 0; j < m_; ++j) {
      const double v = m2_[a](j, j);
      inv(j) = (constant_[a](j) || !(v > 0)) ? 0.0 : 1.0 / std::sqrt(v);
    }
    Matrix<Scalar> r(m_, m_);
    for (Index j = 0; j < m_; ++j)
      for (Index i = 0; i < m_; ++i)
        r(i, j) = i == j ? Scalar(1) : Scalar(std::clamp(m2_[a](i, j) * inv(i) * inv(j), -1.0, 1.0));
    return r;
  }
  /// r^x, r^y, r^z.
  AxisCorrelations<Scalar> correlation() const { return {correlation(0), correlation(1), correlation(2)}; }

  /// The partial result as text (exact: hexadecimal floats).
  std::string serialize() const {
    std::string out = "optimark-correlation-accumulator 1\n";
    out += std::to_string(m_) + " " + std::to_string(n_) + " " + std::to_string(dropped_) + "\n";
    char buf[40];
    auto put = [&](double v) {
      std::snprintf(buf, sizeof buf, "%a ", v);
      out += buf;
    };
    for (int a = 0; a < 3; ++a) {
      for (Index j = 0; j < m_; ++j) put(mean_[a](j));
      out += "\n";
      for (Index j = 0; j < m_; ++j) put(first_[a](j));
      out += "\n";
      for (Index j = 0; j < m_; ++j) out += constant_[a](j) ? "1 " : "0 ";
      out += "\n";
      for (Index j = 0; j < m_; ++j)
        for (Index i = 0; i <= j; ++i) put(m2_[a](i, j));
      out += "\n";
    }
    return out;
  }

  /// Reads serialize()'s text. Throws parse_error "streaming.parse" naming what was expected.
  static CorrelationAccumulator deserialize(const std::string& text) {
    std::istringstream in(text);
    std::string magic;
    int version = 0;
    std::getline(in, magic, ' ');
    in >> version;
    if (magic != "optimark-correlation-accumulator" || version != 1)
      throw parse_error("streaming.parse", "<accumulator text>", "byte 0",
                        "expected 'optimark-correlation-accumulator 1'");
    long long m = -1, n = -1, dropped = -1;
    in >> m >> n >> dropped;
    if (!in || m < 0 || n < 0 || dropped < 0)
      throw parse_error("streaming.parse", "<accumulator text>", "line 2",
                        "expected marker count, frame count and dropped count (non-negative)");
    CorrelationAccumulator acc{Index(m)};
    acc.n_ = Index(n);
    acc.dropped_ = Index(dropped);
    std::string token;
    auto get = [&](const char* what) {
      if (!(in >> token))
        throw parse_error("streaming.parse", "<accumulator text>", "byte " + std::to_string(text.size()),
                          std::string("text ends before ") + what);
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0')
        throw parse_error("streaming.parse", "<accumulator text>", "token '" + token + "'",
                          std::string("expected a number for ") + what);
      return v;
    };
    for (int a = 0; a < 3; ++a) {
      for (Index j = 0; j < acc.m_; ++j) acc.mean_[a](j) = get("a mean");
      for (Index j = 0; j < acc.m_; ++j) acc.first_[a](j) = get("a first value");
      for (Index j = 0; j < acc.m_; ++j) acc.constant_[a](j) = get("a constant flag") != 0 ? 1 : 0;
      for (Index j = 0; j < acc.m_; ++j)
        for (Index i = 0; i <= j; ++i) acc.m2_[a](i, j) = acc.m2_[a](j, i) = get("a co-moment");
    }
    return acc;
  }

 private:
  int check_axis(int a) const {
    if (a < 0 || a > 2)
      throw invalid_input("streaming.axis", "CorrelationAccumulator: axis must be 0, 1 or 2, got " + std::to_string(a));
    return a;
  }

  Index m_ = 0, n_ = 0, dropped_ = 0;
  std::array<Eigen::VectorXd, 3> mean_;     // size = [m], mm: mean - first_ (shifted)
  std::array<Eigen::MatrixXd, 3> m2_;       // size = [m, m], mm^2: centred co-moments
  std::array<Eigen::VectorXd, 3> first_;    // size = [m], mm: first value seen, the shift K
                                            // (and the zero-variance rule's reference)
  std::array<Eigen::Matrix<unsigned char, Eigen::Dynamic, 1>, 3> constant_;  // all == first
};

}  // namespace optimark
