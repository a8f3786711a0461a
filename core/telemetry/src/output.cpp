#include "jetsim/telemetry/csv_log.hpp"
#include "jetsim/telemetry/summary.hpp"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "jetsim/common/error.hpp"

namespace jetsim::telemetry {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

nlohmann::ordered_json optionalNumber(const std::optional<double>& t) {
  return t ? nlohmann::ordered_json(*t) : nlohmann::ordered_json(nullptr);
}
}  // namespace

CsvLog::CsvLog(const std::string& path, const model::RobotModel& robot, double gravity)
    : CsvLog(path, static_cast<int>(robot.jets.size()), robot.totalMass() * gravity, [&] {
        std::vector<std::string> names;
        for (const model::Joint& j : robot.joints) names.push_back(j.name);
        return names;
      }()) {}

CsvLog::CsvLog(const std::string& path, int n_jets, double weight_N, const std::vector<std::string>& joint_names)
    : path_(path),
      joint_names_(joint_names),
      n_jets_(n_jets),
      n_joints_(static_cast<int>(joint_names.size())),
      weight_N_(weight_N) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throwInputError(path, "cannot open the log file for writing");
  writeHeader();
}

void CsvLog::writeHeader() {
  std::fputs("t_s", file_);
  for (int k = 1; k <= n_jets_; ++k)
    std::fprintf(file_, ",thrust_N_%d,thrust_rate_cmd_Nps_%d,rpm_meas_%d,rpm_ref_%d,window_mean_rpm_%d,status_%d", k, k,
                 k, k, k, k);
  std::fputs(
      ",linear_momentum_error,angular_momentum_error,joint_error_rad,com_x_m,com_y_m,com_z_m,com_ref_x_m,com_ref_y_m,"
      "com_ref_z_m,roll_deg,pitch_deg,yaw_deg,roll_ref_deg,pitch_ref_deg,yaw_ref_deg,weight_momentum,qp_status,"
      "qp_iterations,qp_solve_us,controller_step_us,base_x_m,base_y_m,base_z_m",
      file_);
  for (int k = 1; k <= n_jets_; ++k) std::fprintf(file_, ",thrust_true_N_%d", k);
  for (const std::string& name : joint_names_) std::fprintf(file_, ",q_%s_rad", name.c_str());
  for (const std::string& name : joint_names_) std::fprintf(file_, ",q_ref_%s_rad", name.c_str());
  std::fputs(
      ",contact_phase,landing,takeoff,sole_clearance_m,sole_tilt_l_deg,sole_tilt_r_deg,com_sole_l_dx_m,com_sole_l_dy_m,"
      "com_sole_r_dx_m,com_sole_r_dy_m",
      file_);
  for (const char* source : {"", "cmd_"})
    for (const char* foot : {"l", "r"})
      std::fprintf(file_,
                   ",foot_%s_%sfx_N,foot_%s_%sfy_N,foot_%s_%sfz_N,foot_%s_%stx_Nm,foot_%s_%sty_Nm,foot_%s_%stz_Nm",
                   foot, source, foot, source, foot, source, foot, source, foot, source, foot, source);
  std::fputs(",shared_settle,settle_sigma,contact_row_violation,contact_row_violation_cmd,landing_posture_jet", file_);
  std::fputs(",wrench_est_fx_N,wrench_est_fy_N,wrench_est_fz_N,wrench_est_tx_Nm,wrench_est_ty_Nm,wrench_est_tz_Nm",
             file_);
  for (int k = 1; k <= n_jets_; ++k) std::fprintf(file_, ",capacity_%d", k);
  std::fputs(",sole_load_fraction_left,sole_load_fraction_right", file_);
  std::fputc('\n', file_);
}

CsvLog::~CsvLog() {
  close();
}

void CsvLog::close() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

void CsvLog::rotateAt(std::size_t max_bytes) {
  max_bytes_ = max_bytes;
  const std::string::size_type dot = path_.rfind(".csv");
  rotated_path_ = (dot != std::string::npos && dot + 4 == path_.size() ? path_.substr(0, dot) : path_) + ".1.csv";
}

void CsvLog::rotate() {
  std::fclose(file_);
  std::rename(path_.c_str(), rotated_path_.c_str());  // replaces the part before
  file_ = std::fopen(path_.c_str(), "w");
  ++rotations_;
  rows_ = 0;
  if (file_) writeHeader();
}

void CsvLog::write(const TelemetryFrame& f) {
  if (!file_) return;

  std::fprintf(file_, "%.3f", f.t);
  for (int k = 0; k < n_jets_; ++k)
    std::fprintf(file_, ",%.6g,%.6g,%.6g,%.6g,%.6g,%d", f.thrust_N[k], f.thrust_rate_cmd_Nps[k], f.rpm_meas[k],
                 f.rpm_ref[k], f.window_mean_rpm[k], f.status[k]);
  std::fprintf(file_, ",%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g", f.linear_momentum_error,
               f.angular_momentum_error, f.joint_error, f.com.x(), f.com.y(), f.com.z(), f.com_ref.x(), f.com_ref.y(),
               f.com_ref.z());
  std::fprintf(file_, ",%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%.3f,%.3f", f.rpy[0] * kRadToDeg, f.rpy[1] * kRadToDeg,
               f.rpy[2] * kRadToDeg, f.rpy_ref[0] * kRadToDeg, f.rpy_ref[1] * kRadToDeg, f.rpy_ref[2] * kRadToDeg,
               f.weight_momentum, f.qp_status, f.qp_iterations, f.qp_solve_time_us, f.controller_step_us);
  std::fprintf(file_, ",%.9g,%.9g,%.9g", f.base_position.x(), f.base_position.y(), f.base_position.z());
  for (int k = 0; k < n_jets_; ++k) std::fprintf(file_, ",%.6g", k < f.thrust_true_N.size() ? f.thrust_true_N[k] : 0.0);
  for (int j = 0; j < n_joints_; ++j)
    std::fprintf(file_, ",%.9g", j < f.joint_positions.size() ? f.joint_positions[j] : 0.0);
  for (int j = 0; j < n_joints_; ++j)
    std::fprintf(file_, ",%.9g", j < f.joint_references.size() ? f.joint_references[j] : 0.0);
  std::fprintf(file_, ",%d,%d,%d,%.6g,%.4g,%.4g,%.5g,%.5g,%.5g,%.5g", f.contact_phase, f.landing ? 1 : 0,
               f.takeoff ? 1 : 0, f.sole_clearance_m, f.sole_tilt_deg[0], f.sole_tilt_deg[1], f.com_sole_offset_m[0],
               f.com_sole_offset_m[1], f.com_sole_offset_m[2], f.com_sole_offset_m[3]);
  for (int i = 0; i < 2; ++i)
    for (int c = 0; c < 6; ++c) std::fprintf(file_, ",%.6g", f.foot_wrench[static_cast<std::size_t>(i)][c]);
  for (int c = 0; c < 12; ++c) std::fprintf(file_, ",%.6g", f.foot_wrench_cmd[c]);
  std::fprintf(file_, ",%d,%.3f,%.4g,%.4g,%d", f.shared_settle ? 1 : 0, f.settle_sigma, f.row_violation_meas,
               f.row_violation_cmd, f.landing_posture_jet);
  for (int c = 0; c < 6; ++c) std::fprintf(file_, ",%.6g", f.wrench_estimate[c]);
  for (int k = 0; k < n_jets_; ++k) std::fprintf(file_, ",%.4g", k < f.capacity.size() ? f.capacity[k] : 1.0);
  for (const Vec6& w : f.foot_wrench) std::fprintf(file_, ",%.5g", weight_N_ > 0.0 ? w[2] / weight_N_ : 0.0);
  std::fputc('\n', file_);
  // bounded: the size is looked at every kRowsPerSizeCheck rows (a seek each), so a part ends within that many
  // rows past the cap
  if (max_bytes_ > 0 && ++rows_ % kRowsPerSizeCheck == 0 && std::ftell(file_) >= static_cast<long>(max_bytes_))
    rotate();
}

std::string summaryJson(const Summary& s) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["seed"] = s.seed;
  j["engine"] = s.engine;
  j["sim_duration_s"] = s.sim_duration_s;
  j["wall_time_s"] = s.wall_time_s;
  j["realtime_factor"] = s.realtime_factor;
  j["survived"] = s.survived;
  j["failure_reason"] = s.failure_reason ? nlohmann::ordered_json(*s.failure_reason) : nlohmann::ordered_json(nullptr);
  {
    const Summary::Survival& v = s.survival;
    auto criterion = [](double limit, double worst) {
      return nlohmann::ordered_json{{"limit", limit}, {"worst", worst}};
    };
    j["survival"] = {
        {"attitude_error_deg", criterion(v.limits.attitude_error_deg, v.attitude_error_deg)},
        {"angular_rate_radps", criterion(v.limits.angular_rate_radps, v.angular_rate_radps)},
        {"com_error_m", criterion(v.limits.com_error_m, v.com_error_m)},
        {"tilt_deg", criterion(v.limits.tilt_deg, v.tilt_deg)},
        {"com_drop_m", criterion(v.limits.com_drop_m, v.com_drop_m)},
        {"body_contact", v.body_contact ? nlohmann::ordered_json(*v.body_contact) : nlohmann::ordered_json(nullptr)},
        {"failed_criterion",
         v.failed_criterion ? nlohmann::ordered_json(*v.failed_criterion) : nlohmann::ordered_json(nullptr)},
        {"failed_at_s", v.failed_at_s ? nlohmann::ordered_json(*v.failed_at_s) : nlohmann::ordered_json(nullptr)},
    };
  }
  {
    const Summary::Perturbation& p = s.perturbation;
    auto triple = [](const double* v) { return nlohmann::ordered_json::array({v[0], v[1], v[2]}); };
    j["perturbation"] = {{"mass_scale", p.mass_scale},
                         {"com_offset_m", triple(p.com_offset_m)},
                         {"inertia_scale", p.inertia_scale},
                         {"jet_thrust_gain", p.jet_thrust_gain},
                         {"jet_axis_tilt_deg", p.jet_axis_tilt_deg},
                         {"sensor_delay_steps", p.sensor_delay_steps},
                         {"gyro_bias_radps", triple(p.gyro_bias_radps)}};
  }
  j["faults"] = nlohmann::ordered_json::array();
  for (const FaultRecord& f : s.faults) j["faults"].push_back({{"jet", f.jet}, {"kind", f.kind}, {"t_s", f.t_s}});
  j["detection"] = nlohmann::ordered_json::array();
  for (const DetectionRecord& d : s.detection) {
    nlohmann::ordered_json e;
    e["jet"] = d.jet;
    e["status1_t_s"] = optionalNumber(d.status1_t_s);
    e["status2_t_s"] = optionalNumber(d.status2_t_s);
    e["latency_s"] = optionalNumber(d.status1_t_s ? std::optional<double>(*d.status1_t_s - d.onset_s) : std::nullopt);
    e["off_latency_s"] =
        optionalNumber(d.status2_t_s ? std::optional<double>(*d.status2_t_s - d.onset_s) : std::nullopt);
    e["status"] = d.first_status;
    e["final_status"] = d.final_status;
    e["estimated_capacity_fraction"] = optionalNumber(d.estimated_capacity_fraction);
    j["detection"].push_back(e);
  }
  j["false_alarms"] = s.false_alarms;
  j["momentum_error"] = {{"max_after_fault", s.momentum_error_max_after_fault},
                         {"mean_last_10s", s.momentum_error_mean_last_10s}};
  j["joint_error"] = {{"max_after_fault", s.joint_error_max_after_fault},
                      {"mean_last_10s", s.joint_error_mean_last_10s}};
  j["com_error_max_m"] = s.com_error_max_m;
  j["attitude_error_max_deg"] = s.attitude_error_max_deg;
  j["qp"] = {
      {"solves", s.qp_solves}, {"failures", s.qp_failures}, {"median_us", s.qp_median_us}, {"p99_us", s.qp_p99_us}};
  j["controller_step_median_us"] = s.controller_step_median_us;
  if (s.ground.enabled) {
    const Summary::Ground& g = s.ground;
    j["ground"] = {
        {"started_on_ground", g.started_on_ground},
        {"liftoff_t_s", optionalNumber(g.liftoff_t_s)},
        {"feet_slip_before_liftoff_m", g.feet_slip_before_liftoff_m},
        {"touchdown_t_s", optionalNumber(g.touchdown_t_s)},
        {"touchdown_speed_mps", g.touchdown_t_s ? nlohmann::ordered_json(g.touchdown_speed_mps) : nullptr},
        {"touchdown_sole_tilt_deg",
         g.touchdown_t_s ? nlohmann::ordered_json({g.touchdown_sole_tilt_deg[0], g.touchdown_sole_tilt_deg[1]})
                         : nullptr},
        {"touchdown_com_offset_m", g.touchdown_t_s ? nlohmann::ordered_json(g.touchdown_com_offset_m) : nullptr},
        {"touchdown_com_sole_distance_m", g.touchdown_t_s ? nlohmann::ordered_json({g.touchdown_com_sole_distance_m[0],
                                                                                    g.touchdown_com_sole_distance_m[1]})
                                                          : nullptr},
        {"max_contact_row_violation_cmd", g.max_row_violation_cmd},
        {"max_contact_row_violation_meas", g.max_row_violation_meas},
        {"after_touchdown_s", g.touchdown_t_s ? nlohmann::ordered_json({{"flight", g.after_touchdown_phase_s[0]},
                                                                        {"one_foot", g.after_touchdown_phase_s[1]},
                                                                        {"both_feet", g.after_touchdown_phase_s[2]}})
                                              : nullptr},
        {"final_sole_load_fraction", g.final_sole_load_fraction},
        {"sole_load_split", {{"left", g.sole_load_split[0]}, {"right", g.sole_load_split[1]}}},
        {"final_jet_thrust_fraction_max", optionalNumber(g.final_jet_thrust_fraction_max)},
        {"final_com_speed_mps", g.final_com_speed_mps},
        {"airborne_after_touchdown_s",
         g.touchdown_t_s ? nlohmann::ordered_json(g.after_touchdown_phase_s[0]) : nullptr},
        {"landed", g.landed},
        {"landed_window_s",
         g.touchdown_t_s ? nlohmann::ordered_json({g.landed_window_s[0], g.landed_window_s[1]}) : nullptr}};
  }
  return j.dump(2) + "\n";
}

}  // namespace jetsim::telemetry
