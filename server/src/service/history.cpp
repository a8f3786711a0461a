#include "history.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace jetsim::service {

namespace {

double at(const Eigen::VectorXd& v, int k) {
  return k < v.size() ? v[k] : std::nan("");
}

nlohmann::json number(double x) {
  if (!std::isfinite(x)) return nullptr;
  return std::round(x * 1e6) / 1e6;  // as the telemetry frame rounds (telemetry.cpp)
}

}  // namespace

void PlotHistory::push(const telemetry::TelemetryFrame& f, std::uint64_t run_id) {
  const int n = static_cast<int>(f.thrust_N.size());
  if (run_id != run_id_ || n != n_jets_) {
    run_id_ = run_id;
    n_jets_ = n;
    t_.assign(kCapacity, 0.0);
    v_.assign(kCapacity * width(), 0.0);
    start_ = size_ = 0;
  }
  if (size_ > 0 && !(f.t > t_[(start_ + size_ - 1) % kCapacity])) return;  // the same frame again (a pause)
  std::size_t i = 0;
  if (size_ < kCapacity) {
    i = (start_ + size_) % kCapacity;
    ++size_;
  } else {
    i = start_;
    start_ = (start_ + 1) % kCapacity;
  }
  t_[i] = f.t;
  double* row = &v_[i * width()];
  for (int k = 0; k < n; ++k) {  // the dashboard's ring order (web/js/plots.js columnsFor)
    row[k] = at(f.thrust_N, k);
    row[n + k] = at(f.rpm_meas, k);
    row[2 * n + k] = at(f.rpm_ref, k);
    row[3 * n + k] = k < f.status.size() ? f.status[k] : 0;
  }
  row[4 * n] = f.linear_momentum_error;
  row[4 * n + 1] = f.angular_momentum_error;
  row[4 * n + 2] = f.joint_error;
  row[4 * n + 3] = f.weight_momentum;
  row[4 * n + 4] = f.qp_solve_time_us;
}

nlohmann::json PlotHistory::toJson(double seconds) const {
  nlohmann::json columns = nlohmann::json::array();
  const int n = std::max(0, n_jets_);
  for (const char* what : {"thrust_N", "rpm_meas", "rpm_ref", "status"})
    for (int k = 1; k <= n; ++k) columns.push_back(std::string(what) + "_" + std::to_string(k));
  for (const char* what :
       {"linear_momentum_error", "angular_momentum_error", "joint_error_rad", "weight_momentum", "qp_solve_us"})
    columns.push_back(what);
  nlohmann::json out = {{"run_id", run_id_}, {"jets", n}, {"columns", columns}};
  nlohmann::json times = nlohmann::json::array(), rows = nlohmann::json::array();
  if (size_ > 0) {
    const double t_end = t_[(start_ + size_ - 1) % kCapacity];
    std::size_t first = 0;  // the oldest frame inside the window
    while (first < size_ && t_[(start_ + first) % kCapacity] < t_end - seconds - 1e-9) ++first;
    const std::size_t count = size_ - first;
    const std::size_t stride = (count + kMaxRows - 1) / kMaxRows;
    // thinned from the newest frame back, so that the last row is the latest frame
    std::vector<std::size_t> picked;
    for (std::size_t j = count; j-- > 0;) {
      if ((count - 1 - j) % stride == 0) picked.push_back(j);
    }
    std::reverse(picked.begin(), picked.end());
    for (std::size_t j : picked) {
      const std::size_t i = (start_ + first + j) % kCapacity;
      times.push_back(number(t_[i]));
      nlohmann::json row = nlohmann::json::array();
      for (std::size_t c = 0; c < width(); ++c) row.push_back(number(v_[i * width() + c]));
      rows.push_back(std::move(row));
    }
  }
  out["t_s"] = std::move(times);
  out["rows"] = std::move(rows);
  return out;
}

}  // namespace jetsim::service
