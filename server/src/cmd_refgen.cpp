// `jetsim refgen --robot DIR|SCENARIO.json --failed-jet NAME|none --out FILE.json [...]`: the offline reference
// generator (controller-spec §6): solves the hovering-posture NLP with Ipopt and writes "jetsim-references/1".
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"
#include "jetsim/optim/reference_generator.hpp"
#include "jetsim/scenario/scenario.hpp"

namespace jetsim::cli {

namespace {

double parseNumber(const std::string& flag, const std::string& text) {
  double v = 0.0;
  if (!parseFiniteNumber(text, v)) throwInputError("jetsim refgen: " + flag, "expected a number, got '" + text + "'");
  return v;
}

/// Robot files from a directory or from a scenario's robot section (refgen.json next to its jets file).
optim::ReferenceFiles robotFiles(const std::string& robot) {
  namespace fs = std::filesystem;
  if (fs::is_directory(robot)) return optim::referenceFilesInDirectory(robot);
  if (!fs::exists(robot)) throwInputError(robot, "no such robot directory or scenario file");
  const scenario::Scenario sc = scenario::loadScenario(robot);
  optim::ReferenceFiles f;
  f.urdf = sc.robot.urdf;
  f.jets = sc.robot.jets;
  f.joints = sc.robot.controlled_joints;
  f.posture = sc.initial.posture;
  f.config = (fs::path(sc.robot.jets).parent_path() / "refgen.json").string();
  if (!fs::exists(f.config))
    throwInputError(robot, "no refgen.json next to the robot's jets file (" + f.config + "); pass --config FILE");
  return f;
}

}  // namespace

int cmdRefgen(const std::vector<std::string>& args) {
  std::string robot, failed, out, urdf, config, posture;
  bool have_failed = false;
  std::string landing_flag;               // a landing option given (it needs --landing)
  std::string com_sole;                   // --landing-com-over-sole
  std::optional<double> com_sole_weight;  // --landing-com-sole-weight
  optim::ReferenceSettings settings;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throwInputError("jetsim refgen", std::string(flag) + " needs a value");
      return args[++i];
    };
    if (a == "--robot") {
      robot = value("--robot");
    } else if (a == "--failed-jet") {
      failed = value("--failed-jet");
      have_failed = true;
    } else if (a == "--out") {
      out = value("--out");
    } else if (a == "--urdf") {
      urdf = value("--urdf");
    } else if (a == "--config") {
      config = value("--config");
    } else if (a == "--initial-posture") {
      posture = value("--initial-posture");
    } else if (a == "--epsilon") {
      settings.epsilon = parseNumber(a, value("--epsilon"));
    } else if (a == "--regularization") {
      settings.regularization = parseNumber(a, value("--regularization"));
    } else if (a == "--thrust-margin") {
      settings.thrust_margin = parseNumber(a, value("--thrust-margin"));
    } else if (a == "--tilt-range-deg") {
      settings.tilt_range_rad = parseNumber(a, value("--tilt-range-deg")) * M_PI / 180.0;
    } else if (a == "--max-iter") {
      const std::string s = value("--max-iter");
      if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 9)
        throwInputError("jetsim refgen: --max-iter", "expected a non-negative integer, got '" + s + "'");
      settings.max_iterations = std::stoi(s);
    } else if (a == "--landing") {
      settings.landing = true;
    } else if (a == "--landing-com-box-m") {
      settings.landing_com_box_m = parseNumber(a, value("--landing-com-box-m"));
      landing_flag = a;
    } else if (a == "--landing-com-over-sole") {
      com_sole = value("--landing-com-over-sole");
      landing_flag = a;
    } else if (a == "--landing-sole-tilt-deg") {
      settings.landing_sole_tilt_rad = parseNumber(a, value("--landing-sole-tilt-deg")) * M_PI / 180.0;
      landing_flag = a;
    } else if (a == "--landing-com-sole-weight") {
      const std::string text = value("--landing-com-sole-weight");
      com_sole_weight = parseNumber(a, text);
      if (!(*com_sole_weight >= 0.0 && *com_sole_weight <= 1.0))
        throwInputError("jetsim refgen: --landing-com-sole-weight", "expected a weight in [0, 1], got '" + text + "'");
      landing_flag = a;
    } else if (a == "--verbose") {
      settings.print_level = 5;
    } else {
      throwInputError("jetsim refgen", "unknown argument '" + a + "'");
    }
  }
  if (robot.empty()) throwInputError("jetsim refgen", "missing --robot ROBOT_DIR_OR_SCENARIO");
  if (!have_failed) throwInputError("jetsim refgen", "missing --failed-jet JET_NAME (or none)");
  if (out.empty()) throwInputError("jetsim refgen", "missing --out FILE.json");
  if (!landing_flag.empty() && !settings.landing)
    throwInputError("jetsim refgen", landing_flag + " applies to a landing posture only: add --landing");
  if (com_sole.empty() && com_sole_weight)
    throwInputError("jetsim refgen", "--landing-com-sole-weight needs --landing-com-over-sole");
  if (!com_sole.empty()) {
    const double w = com_sole_weight.value_or(1.0);
    if (com_sole == settings.landing_soles[0]) {
      settings.landing_com_sole_weights = Eigen::Vector2d(w, 1.0 - w);
    } else if (com_sole == settings.landing_soles[1]) {
      settings.landing_com_sole_weights = Eigen::Vector2d(1.0 - w, w);
    } else {
      throwInputError("jetsim refgen: --landing-com-over-sole", "'" + com_sole + "' is not a landing sole (" +
                                                                    settings.landing_soles[0] + " or " +
                                                                    settings.landing_soles[1] + ")");
    }
  }
  settings.validate("jetsim refgen");

  optim::ReferenceFiles files = robotFiles(robot);
  if (!urdf.empty()) files.urdf = urdf;
  if (!config.empty()) files.config = config;
  if (!posture.empty()) files.posture = posture;
  const optim::ReferenceInputs in = optim::loadReferenceInputs(files);
  const std::optional<int> failed_jet = optim::jetByName(in.model, failed, "jetsim refgen: --failed-jet");

  optim::ReferenceProblem problem(in.model, in.config, failed_jet, in.s0, in.T0, settings);
  const optim::ReferenceSolution sol = optim::solveReference(problem);
  const std::string text = optim::referenceJson(problem, sol, in.robot_source);
  std::ofstream file(out);
  if (!file) throwInputError(out, "cannot open for writing");
  file << text;
  file.close();
  if (!file) throwInputError(out, "write failed");

  std::cout << "refgen " << in.model.name << ", failed jet " << (failed_jet ? failed : std::string("none")) << ": "
            << sol.status << " in " << sol.iterations << " iterations, " << std::setprecision(3) << sol.solve_time_s
            << " s\n  |L_dot| = " << sol.L_dot.norm() << ", clearances self " << sol.self_collision_min_m << " m, cone "
            << sol.exhaust_cone_min_m << " m, det(C C^T) " << sol.manipulability_initial << " -> "
            << sol.manipulability_final << "\n";
  if (settings.landing) {
    const auto geo = problem.landingGeometry(sol.x);
    std::cout << "  landing: sole tilts " << geo.sole_tilt_rad[0] * 180.0 / M_PI << " / "
              << geo.sole_tilt_rad[1] * 180.0 / M_PI << " deg, CoM offset " << geo.com_offset_m.x() << ", "
              << geo.com_offset_m.y() << " m\n";
  }
  std::cout << "  wrote " << out << "\n";
  return sol.success ? 0 : 4;
}

namespace {
const CommandRegistration kRegistration{
    {"refgen",
     "  refgen --robot ROBOT_DIR|SCENARIO.json --failed-jet JET_NAME|none --out FILE.json\n"
     "         [--urdf FILE] [--config REFGEN.json] [--initial-posture FILE] [--epsilon E]\n"
     "         [--regularization W] [--thrust-margin M]\n"
     "         [--tilt-range-deg D] [--max-iter N] [--verbose]\n"
     "         [--landing [--landing-com-box-m B] [--landing-sole-tilt-deg D] [--landing-com-over-sole SOLE\n"
     "                    [--landing-com-sole-weight W]]]\n"
     "      offline reference generator: hovering posture, attitude and thrusts with one jet lost (or none),\n"
     "      solved with Ipopt; ROBOT_DIR holds model.urdf (or --urdf), jets.json, joints.json, refgen.json;\n"
     "      --thrust-margin M: healthy jets T <= (1 - M) T_max (default 0.1; 0 = the spec's T_max), so that the\n"
     "      controller keeps thrust authority; --tilt-range-deg D: roll, pitch within D of the initial guess (50)\n"
     "      --landing: a landing posture: both soles level (within D, 0.5 deg) and at one height, the CoM\n"
     "      within B (0.01 m) of the soles' centre along x and y, the legs over 0.9 of their range;\n"
     "      --landing-com-over-sole SOLE (l_sole or r_sole): the CoM over that sole's centre instead, or with\n"
     "      --landing-com-sole-weight W over W c_SOLE + (1 - W) c_other (W in [0, 1], default 1)\n"
     "      exit code 0 solved, 4 Ipopt did not succeed (the file is written anyway), 1 bad input\n",
     cmdRefgen, 30}};
}  // namespace

}  // namespace jetsim::cli
