// qp::Problem: storage, named slices and validation.
#include "jetsim/qp/problem.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "jetsim/common/error.hpp"

namespace jetsim::qp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kWhere = "qp::Problem";

[[noreturn]] void fail(const std::string& what) {
  throwInputError(kWhere, what);
}

std::string sizeText(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "×" + std::to_string(cols);
}

// "x_7 (slice 's_dot'[3])" for messages.
std::string variableName(const std::vector<Slice>& slices, int j) {
  std::string text = "x_" + std::to_string(j);
  for (const Slice& s : slices) {
    if (j >= s.offset && j < s.offset + s.size) {
      text += " (slice '" + s.name + "'[" + std::to_string(j - s.offset) + "])";
      break;
    }
  }
  return text;
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

void Problem::resize(int n, int m) {
  if (n < 0 || m < 0) fail("resize(" + std::to_string(n) + ", " + std::to_string(m) + "): sizes must be ≥ 0");
  n_ = n;
  m_ = m;
  H.resize(n, n);
  g.resize(n);
  lb.resize(n);
  ub.resize(n);
  A.resize(m, n);
  lA.resize(m);
  uA.resize(m);
  resetData();
}

void Problem::resetData() {
  H.setZero();
  g.setZero();
  lb.setConstant(-kInf);
  ub.setConstant(kInf);
  A.setZero();
  lA.setConstant(-kInf);
  uA.setConstant(kInf);
}

void Problem::addSlice(std::string name, int offset, int size) {
  if (name.empty()) fail("addSlice: empty slice name");
  if (hasSlice(name)) fail("addSlice: duplicate slice name '" + name + "'");
  if (offset < 0 || size < 0 || offset + size > n_) {
    fail("addSlice('" + name + "', " + std::to_string(offset) + ", " + std::to_string(size) +
         "): block outside [0, n = " + std::to_string(n_) + ")");
  }
  slices_.push_back(Slice{std::move(name), offset, size});
}

bool Problem::hasSlice(std::string_view name) const {
  for (const Slice& s : slices_)
    if (s.name == name) return true;
  return false;
}

const Slice& Problem::slice(std::string_view name) const {
  for (const Slice& s : slices_)
    if (s.name == name) return s;
  fail("no slice named '" + std::string(name) + "'");
}

void Problem::validate() const {
  // sizes
  if (H.rows() != n_ || H.cols() != n_) fail("H is " + sizeText(H.rows(), H.cols()) + ", expected " + sizeText(n_, n_));
  if (g.size() != n_) fail("g has size " + std::to_string(g.size()) + ", expected n = " + std::to_string(n_));
  if (lb.size() != n_) fail("lb has size " + std::to_string(lb.size()) + ", expected n = " + std::to_string(n_));
  if (ub.size() != n_) fail("ub has size " + std::to_string(ub.size()) + ", expected n = " + std::to_string(n_));
  if (A.rows() != m_ || A.cols() != n_) fail("A is " + sizeText(A.rows(), A.cols()) + ", expected " + sizeText(m_, n_));
  if (lA.size() != m_) fail("lA has size " + std::to_string(lA.size()) + ", expected m = " + std::to_string(m_));
  if (uA.size() != m_) fail("uA has size " + std::to_string(uA.size()) + ", expected m = " + std::to_string(m_));
  // finite data
  double max_abs_H = 0.0;
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < n_; ++i) {
      if (!std::isfinite(H(i, j)))
        fail("H(" + std::to_string(i) + ", " + std::to_string(j) + ") = " + number(H(i, j)) + ", expected finite");
      max_abs_H = std::max(max_abs_H, std::abs(H(i, j)));
    }
  }
  for (int j = 0; j < n_; ++j)
    if (!std::isfinite(g[j])) fail("g[" + std::to_string(j) + "] = " + number(g[j]) + ", expected finite");
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < m_; ++i) {
      if (!std::isfinite(A(i, j)))
        fail("A(" + std::to_string(i) + ", " + std::to_string(j) + ") = " + number(A(i, j)) + ", expected finite");
    }
  }
  // symmetry
  const double symmetry_tolerance = 1e-9 * std::max(1.0, max_abs_H);
  for (int j = 0; j < n_; ++j) {
    for (int i = j + 1; i < n_; ++i) {
      if (std::abs(H(i, j) - H(j, i)) > symmetry_tolerance) {
        fail("H is not symmetric: H(" + std::to_string(i) + ", " + std::to_string(j) + ") = " + number(H(i, j)) +
             " but H(" + std::to_string(j) + ", " + std::to_string(i) + ") = " + number(H(j, i)));
      }
    }
  }
  // bounds
  for (int j = 0; j < n_; ++j) {
    const std::string v = variableName(slices_, j);
    if (std::isnan(lb[j]) || std::isnan(ub[j])) fail("NaN bound on " + v);
    if (lb[j] == kInf) fail("lb of " + v + " is +inf");
    if (ub[j] == -kInf) fail("ub of " + v + " is -inf");
    if (lb[j] > ub[j]) fail("lb = " + number(lb[j]) + " > ub = " + number(ub[j]) + " on " + v);
  }
  for (int i = 0; i < m_; ++i) {
    const std::string r = "row " + std::to_string(i);
    if (std::isnan(lA[i]) || std::isnan(uA[i])) fail("NaN bound on " + r);
    if (lA[i] == kInf) fail("lA of " + r + " is +inf");
    if (uA[i] == -kInf) fail("uA of " + r + " is -inf");
    if (lA[i] > uA[i]) fail("lA = " + number(lA[i]) + " > uA = " + number(uA[i]) + " on " + r);
  }
  for (const Slice& s : slices_) {
    if (s.offset < 0 || s.size < 0 || s.offset + s.size > n_)
      fail("slice '" + s.name + "' lies outside [0, n = " + std::to_string(n_) + ")");
  }
}

bool Problem::isWellFormed() const noexcept {
  if (n_ < 0 || m_ < 0) return false;
  if (H.rows() != n_ || H.cols() != n_ || g.size() != n_ || lb.size() != n_ || ub.size() != n_) return false;
  if (A.rows() != m_ || A.cols() != n_ || lA.size() != m_ || uA.size() != m_) return false;
  if (!H.allFinite() || !g.allFinite() || !A.allFinite()) return false;
  for (int j = 0; j < n_; ++j) {
    if (std::isnan(lb[j]) || std::isnan(ub[j]) || lb[j] == kInf || ub[j] == -kInf || lb[j] > ub[j]) return false;
  }
  for (int i = 0; i < m_; ++i) {
    if (std::isnan(lA[i]) || std::isnan(uA[i]) || lA[i] == kInf || uA[i] == -kInf || lA[i] > uA[i]) return false;
  }
  return true;
}

}  // namespace jetsim::qp
