// House rule 1: the per-step jet functions (turbine step, fault applyDue, RPM read, truth fill) and
// copy-assignment of the signal value types allocate nothing after construction.
//
// Allocations are counted by the shared malloc counter (tests/support/allocation_counter.hpp); the jet loop
// test also checks that every Eigen output kept its storage (data pointers unchanged) and passes fixed-size
// commands (Eigen::Ref, no temporary). The jet code itself works on scalars only.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <new>

#include "allocation_counter.hpp"
#include "jetsim/signals/signals.hpp"
#include "jetsim/sim/fault_injector.hpp"
#include "test_support.hpp"

using namespace jetsim;
using namespace jetsim::sim;

namespace {

std::vector<model::Jet> fourJets() {
  return test::paperJets();
}

signals::FaultEvent event(double t, int jet, signals::FaultKind kind) {
  signals::FaultEvent e;
  e.t = t;
  e.jet = jet;
  e.kind = kind;
  e.fraction = 0.5;
  return e;
}

}  // namespace

TEST(TurbineNoAllocation, JetLoopAllocatesNothing) {
  for (TurbineModel model : {TurbineModel::Ideal, TurbineModel::Engine}) {
    TurbineSettings ts;
    ts.model = model;
    TurbineBank bank(ts, fourJets());
    RpmSensorSettings rs;
    rs.noise_std_rpm = 200.0;
    RpmSensor rpm(rs, fourJets());
    FaultInjector injector(bank, rpm);
    injector.schedule(event(0.0105, 1, signals::FaultKind::Shutdown));
    injector.schedule(event(0.02, 2, signals::FaultKind::Partial));
    injector.schedule(event(0.03, 3, signals::FaultKind::Stuck));
    injector.schedule(event(0.04, 0, signals::FaultKind::RpmSensor));
    injector.schedule(event(0.05, 0, signals::FaultKind::Clear));
    bank.reset(Eigen::VectorXd::Constant(4, 80.0));
    signals::ActuatorCommand cmd(23, 4);
    signals::SensorReadings readings(23, 4);
    signals::PlantTruth truth(4);
    cmd.thrust_rate_Nps << 10.0, -5.0, 20.0, 0.0;

    const Eigen::Vector4d fixed_cmd(10.0, -5.0, 20.0, 0.0);  // Eigen::Ref: no temporary VectorXd
    const double* const storage[] = {readings.thrust_N.data(),
                                     readings.rpm.data(),
                                     truth.thrust_N.data(),
                                     truth.thrust_dot_Nps.data(),
                                     truth.thrust_rate_applied_Nps.data(),
                                     truth.throttle.data(),
                                     truth.rpm_true.data()};
    const void* const fault_storage = truth.fault.data();
    const long before = test::heapAllocations();
    double sink = 0.0;
    for (int k = 0; k < 100; ++k) {
      if (k % 10 == 0) {
        bank.measureThrust(readings.thrust_N);
        rpm.read(readings.thrust_N, readings.rpm);
        if (k % 20 == 0)
          bank.setThrustRateCommand(cmd.thrust_rate_Nps);
        else
          bank.setThrustRateCommand(fixed_cmd);
      }
      injector.applyDue(k * 0.001);
      bank.step(0.001);
      fillPlantTruth(bank, rpm, truth);
      sink += truth.thrust_N.sum() + readings.rpm.sum();
    }
    EXPECT_EQ(test::heapAllocations() - before, 0) << toString(model);
    const double* const storage_after[] = {readings.thrust_N.data(),
                                           readings.rpm.data(),
                                           truth.thrust_N.data(),
                                           truth.thrust_dot_Nps.data(),
                                           truth.thrust_rate_applied_Nps.data(),
                                           truth.throttle.data(),
                                           truth.rpm_true.data()};
    for (std::size_t i = 0; i < std::size(storage); ++i) EXPECT_EQ(storage[i], storage_after[i]) << i;
    EXPECT_EQ(fault_storage, static_cast<const void*>(truth.fault.data()));
    EXPECT_EQ(injector.pending(), 0u);
    EXPECT_TRUE(std::isfinite(sink));
  }
  // the counter itself works
  const long mark = test::heapAllocations();
  int* volatile probe = new int(3);
  delete probe;
  EXPECT_EQ(test::heapAllocations() - mark, 1);
}

TEST(SignalsNoAllocation, CopyIntoSameSizedObjectsAllocatesNothing) {
  signals::SensorReadings a(23, 4), b(23, 4);
  signals::ActuatorCommand c(23, 4), d(23, 4);
  signals::PlantTruth p(4), q(4);
  a.s.setConstant(0.3);
  c.thrust_rate_Nps.setConstant(7.0);
  p.fault[2] = signals::FaultKind::Stuck;
  const double* const b_storage = b.s.data();
  const double* const d_storage = d.thrust_rate_Nps.data();
  const double* const q_storage = q.rpm_true.data();
  const long before = test::heapAllocations();
  b = a;
  d = c;
  q = p;
  EXPECT_EQ(test::heapAllocations() - before, 0);  // std::vector members
  EXPECT_EQ(b.s.data(), b_storage);                // Eigen members reuse their storage
  EXPECT_EQ(d.thrust_rate_Nps.data(), d_storage);
  EXPECT_EQ(q.rpm_true.data(), q_storage);
  EXPECT_EQ(b.s[22], 0.3);
  EXPECT_EQ(d.thrust_rate_Nps[3], 7.0);
  EXPECT_EQ(q.fault[2], signals::FaultKind::Stuck);
}
