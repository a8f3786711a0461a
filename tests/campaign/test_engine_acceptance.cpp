// Issue 29's acceptance on the identified engine model (turbine.model engine; docs/testing.md "Seeded acceptance
// tests"): healthy flights without a false alarm, the paper's two shutdowns detected within 0.4 s and survived, a
// partial loss flown at its estimated capacity, a stuck turbine found within 1 s, and a failed RPM sensor told
// from a healthy turbine. A run counts as a success only when it survives and meets every property of its case;
// each case states the rate it promises and checks the lower 95 % Wilson bound over its runs (test seeds from
// 1001; the promises come from tuning seeds 131-190, docs/decisions/022-engine-aware-detection.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "jetsim/campaign/rates.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

constexpr int kFirstTestSeed = 1001;

struct EngineCase {
  const char* name;
  const char* scenario;
  std::vector<std::string> set;  ///< overrides after turbine.model=engine
  int runs;
  double promise;              ///< lower Wilson bound promised for the success rate
  int expected_status = 0;     ///< 0: a healthy flight (no flag at all); else the first status of the faulty jet
  double latency_max_s = 0.0;  ///< first flag of the faulty jet within this of the fault
  double fraction = 0.0;       ///< partial: the capacity estimate within 10 % of it 2 s after the fault
  bool keeps_thrust = false;   ///< the faulty jet's true thrust stays above half its pre-fault value
  bool jet_by_seed = false;    ///< the faulty jet is seed mod 4 (all four jets in turn)
};

void PrintTo(const EngineCase& c, std::ostream* os) {
  *os << c.name;
}

class EngineAcceptance : public testing::TestWithParam<EngineCase> {};

TEST_P(EngineAcceptance, SuccessRateOnTestSeeds) {
  const EngineCase& c = GetParam();
  long successes = 0;
  for (int seed = kFirstTestSeed; seed < kFirstTestSeed + c.runs; ++seed) {
    std::vector<std::string> o{"seed=" + std::to_string(seed), "turbine.model=engine"};
    o.insert(o.end(), c.set.begin(), c.set.end());
    if (c.jet_by_seed) o.push_back("faults.0.jet=" + std::to_string(seed % 4));
    const scenario::Scenario sc = scenario::loadScenario(test::sourcePath(std::string("scenarios/") + c.scenario), o);
    const bool healthy = c.expected_status == 0;
    const int jet = healthy ? -1 : sc.faults.front().jet;
    const double t_f = healthy ? 1e9 : sc.faults.front().t;
    double first_flag_t = -1.0, pre_fault_thrust = 0.0, min_thrust_after = 1e9, capacity_at_2s = -1.0;
    int first_status = 0;
    bool lost = false;
    session::Session s(sc);
    s.run([&](const telemetry::TelemetryFrame& f) {
      if (healthy) return;
      const int st = f.status[jet];
      if (f.t < t_f - 1e-9) pre_fault_thrust = f.thrust_true_N[jet];
      if (f.t >= t_f - 1e-9) {
        if (st != 0 && first_flag_t < 0.0) {
          first_flag_t = f.t;
          first_status = st;
        }
        lost = lost || st == 1 || st == 2;
        if (f.t > t_f + 0.5) min_thrust_after = std::min(min_thrust_after, f.thrust_true_N[jet]);
        if (std::abs(f.t - (t_f + 2.0)) < 1e-6) capacity_at_2s = f.capacity[jet];
      }
    });
    const telemetry::Summary sum = s.summary();
    std::string why;
    if (!sum.survived) why += " fell: " + sum.failure_reason.value_or("");
    if (sum.false_alarms > 0) why += " false alarms: " + std::to_string(sum.false_alarms);
    if (!healthy) {
      if (first_status != c.expected_status)
        why += " first status " + std::to_string(first_status) + " (expected " + std::to_string(c.expected_status) + ")";
      if (first_flag_t < 0.0 || first_flag_t - t_f > c.latency_max_s + 1e-9)
        why += " latency " + std::to_string(first_flag_t < 0.0 ? -1.0 : first_flag_t - t_f) + " s";
      if (c.fraction > 0.0 && !(std::abs(capacity_at_2s - c.fraction) <= 0.1 * c.fraction))
        why += " capacity " + std::to_string(capacity_at_2s);
      if (c.fraction > 0.0 && lost) why += " declared lost";
      if (c.keeps_thrust && !(min_thrust_after > 0.5 * pre_fault_thrust))
        why += " thrust fell to " + std::to_string(min_thrust_after) + " N";
    }
    if (why.empty()) ++successes;
    else std::printf("[%s] seed %d:%s\n", c.name, seed, why.c_str());
  }
  const campaign::Rate r = campaign::wilson(successes, c.runs);
  std::printf("[%s] %ld/%ld [%.3f, %.3f], promised %.2f\n", c.name, r.k, r.n, r.lo, r.hi, c.promise);
  RecordProperty("successes", static_cast<int>(successes));
  EXPECT_GE(r.lo, c.promise) << successes << " of " << c.runs;
}

std::string caseName(const testing::TestParamInfo<EngineCase>& info) {
  return info.param.name;
}

EngineCase healthy(const char* name, const char* scenario, int runs) {
  return {name, scenario, {}, runs, 0.90};
}

EngineCase faulty(const char* name, std::vector<std::string> set, int runs, double promise, int status, double latency) {
  EngineCase c{name, "paper-right-arm-fault.json", std::move(set), runs, promise};
  c.expected_status = status;
  c.latency_max_s = latency;
  return c;
}

std::vector<EngineCase> cases() {
  std::vector<EngineCase> v;
  // 100 healthy flights: hover and the nominal flight with its maneuvers
  v.push_back(healthy("hover", "hover.json", 50));
  v.push_back(healthy("nominal_flight", "nominal-flight.json", 50));
  // the paper's two shutdowns, full timeline
  v.push_back(faulty("right_arm_shutdown", {}, 40, 0.90, 1, 0.4));
  EngineCase lb = faulty("left_back_shutdown", {}, 40, 0.90, 1, 0.4);
  lb.scenario = "paper-left-back-fault.json";
  v.push_back(lb);
  // half the thrust of each jet in turn, 5 s after the fault
  EngineCase p = faulty("partial_half_each_jet", {"faults.0.kind=partial", "faults.0.fraction=0.5", "duration_s=20"}, 40,
                        0.90, 4, 0.4);
  p.fraction = 0.5;
  p.jet_by_seed = true;
  v.push_back(p);
  // stuck as the climb begins (the command moves away at once)
  v.push_back(faulty("stuck_at_climb", {"faults.0.kind=stuck", "faults.0.t_s=5", "duration_s=20"}, 40, 0.90, 5, 1.0));
  EngineCase z = faulty("rpm_sensor_zero", {"faults.0.kind=rpm_sensor", "faults.0.rpm_mode=zero", "duration_s=20"}, 40,
                        0.90, 3, 0.5);
  z.keeps_thrust = true;
  v.push_back(z);
  EngineCase fr = faulty("rpm_sensor_freeze_at_climb",
                         {"faults.0.kind=rpm_sensor", "faults.0.rpm_mode=freeze", "faults.0.t_s=5", "duration_s=20"}, 40,
                         0.90, 3, 0.5);
  fr.keeps_thrust = true;
  v.push_back(fr);
  return v;
}

INSTANTIATE_TEST_SUITE_P(Engine, EngineAcceptance, testing::ValuesIn(cases()), caseName);

}  // namespace
