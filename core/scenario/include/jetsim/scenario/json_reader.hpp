// A strict reader of one JSON document, shared by the scenario and campaign parsers: every error is an
// InputError "source: key.path: what", with the key path of the offending value ("cases[0].variants[1]").
// Include it only from sources that link nlohmann_json.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "jetsim/common/error.hpp"

namespace jetsim::scenario {

/// The value as JSON text, cut to 60 characters, for error messages (invalid UTF-8 shown as U+FFFD).
inline std::string briefJson(const nlohmann::json& j) {
  std::string s = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

/// The value's JSON type ("a string", "an object", …): what an error may say of a value it must not show.
inline std::string jsonTypeOf(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    case nlohmann::json::value_t::binary:
      return "binary data";
    case nlohmann::json::value_t::discarded:
      return "nothing";
    default:
      return "a number";
  }
}

class JsonReader {
 public:
  using json = nlohmann::json;

  /// `set_paths`: key paths that came from `--set` overrides; an error under one of them says so.
  explicit JsonReader(std::string source, std::vector<std::string> set_paths = {})
      : source_(std::move(source)), set_paths_(std::move(set_paths)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    std::string msg = what;
    for (const std::string& p : set_paths_)
      if (path == p || path.rfind(p + ".", 0) == 0 || path.rfind(p + "[", 0) == 0) {
        msg += " (set by --set " + p + ")";
        break;
      }
    throwInputError(source_ + (path.empty() ? "" : ": " + path), msg);
  }

  static std::string child(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string element(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

  /// An object whose keys are all in `allowed`.
  void object(const json& j, const std::string& path, const std::vector<std::string>& allowed) const {
    if (!j.is_object()) fail(path, "expected an object, got " + brief(j));
    for (const auto& item : j.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(child(path, item.key()), "unknown key (expected one of: " + list + ")");
      }
    }
  }
  void object(const json& j, const std::string& path, std::initializer_list<const char*> allowed) const {
    object(j, path, std::vector<std::string>(allowed.begin(), allowed.end()));
  }
  const json& required(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) fail(child(path, key), "missing (required)");
    return obj.at(key);
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number, got " + brief(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number");
    return v;
  }
  /// A finite number in [lo, hi] ((lo, hi] with lo_open).
  double number(const json& j, const std::string& path, double lo, double hi, bool lo_open = false) const {
    const double v = number(j, path);
    if (v < lo || v > hi || (lo_open && v == lo)) {
      std::ostringstream s;
      s << "value ";
      if (!redact_values_) s << v << " ";
      s << "out of range (expected " << (lo_open ? "> " : "≥ ") << lo;
      if (hi < std::numeric_limits<double>::max()) s << " and ≤ " << hi;
      s << ")";
      fail(path, s.str());
    }
    return v;
  }
  long long integer(const json& j, const std::string& path, long long lo, long long hi) const {
    if (!j.is_number_integer() && !j.is_number_unsigned()) fail(path, "expected an integer, got " + brief(j));
    const long long v = j.is_number_unsigned() ? static_cast<long long>(std::min<std::uint64_t>(
                                                     j.get<std::uint64_t>(), std::numeric_limits<long long>::max()))
                                               : j.get<long long>();
    if (v < lo || v > hi)
      fail(path, "value " + (redact_values_ ? std::string() : std::to_string(v) + " ") + "out of range (expected " +
                     std::to_string(lo) + " to " +
                     std::to_string(hi) + ")");
    return v;
  }
  bool boolean(const json& j, const std::string& path) const {
    if (!j.is_boolean()) fail(path, "expected true or false, got " + brief(j));
    return j.get<bool>();
  }
  std::string text(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string, got " + brief(j));
    return j.get<std::string>();
  }
  const json& array(const json& j, const std::string& path, bool non_empty) const {
    if (!j.is_array()) fail(path, "expected an array, got " + brief(j));
    if (non_empty && j.empty()) fail(path, "expected at least one element");
    return j;
  }

  /// Runs a Settings::validate() and re-throws its message under this file and key path.
  template <typename Settings>
  void validated(const Settings& settings, const std::string& path) const {
    try {
      settings.validate();
    } catch (const InputError& e) {
      fail(path, e.what());
    }
  }

  const std::string& source() const { return source_; }

  /// Errors then name key paths and types, never values: for a file an untrusted client cannot read
  /// (docs/server.md "Security").
  void redactValues(bool on) { redact_values_ = on; }
  bool redactsValues() const { return redact_values_; }
  /// The value for an error message: briefJson, or only its type when values are redacted.
  std::string brief(const json& j) const { return redact_values_ ? jsonTypeOf(j) : briefJson(j); }

 private:
  std::string source_;
  std::vector<std::string> set_paths_;
  bool redact_values_ = false;
};

}  // namespace jetsim::scenario
