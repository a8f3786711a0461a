// The scenario file's settings schema, inside core/scenario: every key declared once (fields.cpp) with its
// type, range, unit and doc; the loader reads the plain settings through it (readSection), `jetsim keys` and
// docs/scenario-keys.md list it (keys.hpp). Keys whose reading needs code (files, arrays of faults and
// maneuvers) are declared here too, as Custom, and read by scenario.cpp.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "jetsim/scenario/json_reader.hpp"
#include "jetsim/scenario/scenario.hpp"

namespace jetsim::scenario::detail {

/// The scenario file's reader: the shared JsonReader plus the scenario's value shapes and where its files may be.
class Reader : public JsonReader {
 public:
  Reader(std::string source, std::vector<std::string> set_paths, const FileAccess& access = {})
      : JsonReader(std::move(source), std::move(set_paths)), access_(access) {
    redactValues(access.redact_values);
  }
  const FileAccess& access() const { return access_; }

  double nonNegative(const json& j, const std::string& path) const;
  double positive(const json& j, const std::string& path) const;
  Vec3 vec3(const json& j, const std::string& path) const;
  Vec3 positiveVec3(const json& j, const std::string& path) const;
  Vec3 nonNegativeVec3(const json& j, const std::string& path) const;

 private:
  FileAccess access_;
};

enum class Type { Number, Integer, Boolean, Text, Choice, Vec3, Vector, Object, Custom };
enum class Bound { Any, NonNegative, Positive, Interval };

struct Field {
  const char* path;  ///< "controller.weight_momentum"; array items as "faults[].t_s"
  Type type;
  Bound bound = Bound::Any;
  double lo = 0.0, hi = 0.0;  ///< Interval: [lo, hi] ((lo, hi] with lo_open)
  bool lo_open = false;
  const char* unit = "";
  const char* doc = "";
  double& (*number)(Scenario&) = nullptr;
  int& (*integer)(Scenario&) = nullptr;
  bool& (*boolean)(Scenario&) = nullptr;
  std::string& (*text)(Scenario&) = nullptr;
  Vec3& (*vec3)(Scenario&) = nullptr;
  Eigen::VectorXd& (*vector)(Scenario&) = nullptr;
  /// Choice: sets the value named `name`, false when there is none; `choices` lists them, `noun` names them.
  /// Custom: `choices` is the range as shown, `noun` the type.
  bool (*choose)(Scenario&, const std::string& name) = nullptr;
  std::string (*chosen)(const Scenario&) = nullptr;
  const char* choices = "";
  const char* noun = "";
  const char* default_text = nullptr;  ///< Custom (and derived defaults): the default as shown
};

/// Every key, in file order (the order of the "expected one of" lists).
const std::vector<Field>& fields();

/// The keys directly under `path` ("" for the top level, "faults[]" for a fault), in schema order.
std::vector<std::string> childrenOf(const std::string& path);

/// Checks that `j` is an object with keys of the schema only, and reads every non-Custom key under `path`
/// into `sc` (objects recursively); Custom keys are left to the caller.
void readSection(const Reader& r, const nlohmann::json& j, const std::string& path, Scenario& sc);

/// The Scenario every file starts from (the flight defaults: no ground, ideal turbines).
Scenario defaultScenario();

}  // namespace jetsim::scenario::detail
