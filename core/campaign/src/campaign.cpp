// Campaign files: strict parsing with key-path errors, deterministic expansion into named runs, shards.
#include "jetsim/campaign/campaign.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "jetsim/common/error.hpp"
#include "jetsim/scenario/json_reader.hpp"
#include "jetsim/scenario/scenario.hpp"

namespace jetsim::campaign {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string brief(const json& j) {
  return scenario::briefJson(j);
}

/// The campaign file's reader: the shared JsonReader plus names, seeds and override lists.
class Reader : public scenario::JsonReader {
 public:
  using JsonReader::JsonReader;

  std::string identifier(const json& j, const std::string& path) const {
    const std::string s = text(j, path);
    if (s.empty() ||
        s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos ||
        s.find("--") != std::string::npos)
      fail(path, "expected a name of letters, digits, '_' and single '-', got " + brief(j));
    return s;
  }
  std::uint64_t seed(const json& j, const std::string& path) const {
    if (!j.is_number_integer() || (j.is_number_integer() && !j.is_number_unsigned() && j.get<long long>() < 0))
      fail(path, "expected an integer ≥ 0, got " + brief(j));
    return j.get<std::uint64_t>();
  }
  std::vector<std::string> overrides(const json& j, const std::string& path) const {
    std::vector<std::string> out;
    array(j, path, false);
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string s = text(j[i], element(path, i));
      if (s.find('=') == std::string::npos || s.front() == '=')
        fail(element(path, i), "expected \"key.path=value\", got " + brief(j[i]));
      out.push_back(s);
    }
    return out;
  }
};

/// The nearest ancestor of `base_dir` in which `relative` exists, else `relative` as given.
std::string resolvePath(const std::string& relative, const std::string& base_dir) {
  const fs::path p(relative);
  if (p.is_absolute()) return p.lexically_normal().string();
  std::error_code ec;
  for (fs::path dir = fs::absolute(base_dir, ec); !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / p, ec)) return (dir / p).lexically_normal().string();
    if (dir == dir.parent_path()) break;
  }
  return fs::absolute(p, ec).lexically_normal().string();
}

/// A JSON value as the text of a --set override (strings bare, everything else as JSON).
std::string overrideValue(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

/// A sweep label from a value: strings as they are, numbers as JSON; characters unsafe in a directory
/// name become '_'.
std::string safeLabel(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '+') c = '_';
  return out;
}

/// report.envelope: the axes, each point's axis declared and numeric axes given values (docs/campaign.md).
void readEnvelope(const Reader& r, const json& env, Campaign& c) {
  r.object(env, "report.envelope", {"promise", "axes"});
  EnvelopeSettings& e = c.report.envelope;
  if (env.contains("promise")) e.promise = r.number(env["promise"], "report.envelope.promise", 0.0, 1.0);
  const json& axes = r.array(r.required(env, "report.envelope", "axes"), "report.envelope.axes", true);
  std::set<std::string> names;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const std::string path = Reader::element("report.envelope.axes", i);
    r.object(axes[i], path, {"name", "title", "unit", "nominal", "categorical"});
    EnvelopeAxis a;
    a.name = r.identifier(r.required(axes[i], path, "name"), path + ".name");
    if (!names.insert(a.name).second) r.fail(path + ".name", "duplicate axis '" + a.name + "'");
    a.title = axes[i].contains("title") ? r.text(axes[i]["title"], path + ".title") : a.name;
    if (axes[i].contains("unit")) a.unit = r.text(axes[i]["unit"], path + ".unit");
    if (axes[i].contains("categorical")) {
      if (!axes[i]["categorical"].is_boolean()) r.fail(path + ".categorical", "expected true or false");
      a.categorical = axes[i]["categorical"].get<bool>();
    }
    if (a.categorical == axes[i].contains("nominal"))
      r.fail(path, a.categorical ? "a categorical axis has no \"nominal\"" : "expected \"nominal\" (a number)");
    if (!a.categorical) a.nominal = r.number(axes[i]["nominal"], path + ".nominal", -1e9, 1e9);
    e.axes.push_back(std::move(a));
  }
  // every point on an axis names a declared one; numeric axes need values
  for (std::size_t si = 0; si < c.sweeps.size(); ++si)
    for (std::size_t pi = 0; pi < c.sweeps[si].points.size(); ++pi) {
      const SweepPoint& p = c.sweeps[si].points[pi];
      if (p.axis.empty()) continue;
      const std::string ppath = Reader::element(Reader::element("sweeps", si) + ".points", pi);
      const auto it =
          std::find_if(e.axes.begin(), e.axes.end(), [&](const EnvelopeAxis& a) { return a.name == p.axis; });
      if (it == e.axes.end()) r.fail(ppath + ".axis", "'" + p.axis + "' is not in report.envelope.axes");
      const bool has_value = p.value.has_value();
      if (!it->categorical && !has_value)
        r.fail(ppath + ".value", "a point on the numeric axis '" + p.axis + "' needs a value");
      if (it->categorical && has_value) r.fail(ppath + ".value", "the axis '" + p.axis + "' is categorical: no value");
    }
}

/// report.roc: one of the campaign's sweeps, the healthy cases (≥ 1, each a case of the campaign, no repeats) and
/// the detection window (docs/campaign.md "Detection").
void readRoc(const Reader& r, const json& roc, Campaign& c) {
  r.object(roc, "report.roc", {"sweep", "healthy_cases", "detect_within_s"});
  RocSettings& s = c.report.roc;
  s.sweep = r.text(r.required(roc, "report.roc", "sweep"), "report.roc.sweep");
  if (std::none_of(c.sweeps.begin(), c.sweeps.end(), [&](const Sweep& w) { return w.name == s.sweep; })) {
    std::string names;
    for (const Sweep& w : c.sweeps) names += (names.empty() ? "" : ", ") + w.name;
    r.fail("report.roc.sweep", "'" + s.sweep + "' is not a sweep of the campaign (sweeps: " +
                                   (names.empty() ? std::string("none") : names) + ")");
  }
  const json& cases = r.array(r.required(roc, "report.roc", "healthy_cases"), "report.roc.healthy_cases", true);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string path = Reader::element("report.roc.healthy_cases", i);
    const std::string name = r.text(cases[i], path);
    if (std::none_of(c.cases.begin(), c.cases.end(), [&](const Case& k) { return k.name == name; }))
      r.fail(path, "'" + name + "' is not a case of the campaign");
    if (std::find(s.healthy_cases.begin(), s.healthy_cases.end(), name) != s.healthy_cases.end())
      r.fail(path, "duplicate case '" + name + "'");
    s.healthy_cases.push_back(name);
  }
  if (roc.contains("detect_within_s"))
    s.detect_within_s = r.number(roc["detect_within_s"], "report.roc.detect_within_s", 0.0, 1e3, true);
}

}  // namespace

Campaign parseCampaign(const std::string& json_text, const std::string& source, const std::string& base_dir,
                       const std::vector<std::string>& extra_set, bool check_scenarios) {
  Reader r(source);
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {
    throwInputError(source, std::string("invalid JSON: ") + withoutQuotedInput(e.what()));
  }
  r.object(doc, "", {"format", "name", "description", "cases", "seeds", "set", "sweeps", "report"});
  Campaign c;
  c.source = source;
  const std::string format = r.text(r.required(doc, "", "format"), "format");
  if (format != "jetsim-campaign/1") r.fail("format", "expected \"jetsim-campaign/1\", got \"" + format + "\"");
  c.name = doc.contains("name") ? r.identifier(doc["name"], "name") : fs::path(source).stem().string();
  if (doc.contains("description")) r.text(doc["description"], "description");

  const json& cases = r.array(r.required(doc, "", "cases"), "cases", true);
  std::set<std::string> case_names;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string path = Reader::element("cases", i);
    r.object(cases[i], path, {"name", "title", "variants"});
    Case k;
    k.name = r.identifier(r.required(cases[i], path, "name"), path + ".name");
    if (!case_names.insert(k.name).second) r.fail(path + ".name", "duplicate case name '" + k.name + "'");
    k.title = cases[i].contains("title") ? r.text(cases[i]["title"], path + ".title") : k.name;
    const json& variants = r.array(r.required(cases[i], path, "variants"), path + ".variants", true);
    std::set<std::string> variant_names;
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const std::string vpath = Reader::element(path + ".variants", v);
      r.object(variants[v], vpath, {"name", "title", "scenario", "set"});
      Variant var;
      var.name = r.identifier(r.required(variants[v], vpath, "name"), vpath + ".name");
      if (!variant_names.insert(var.name).second)
        r.fail(vpath + ".name", "duplicate variant name '" + var.name + "' in case '" + k.name + "'");
      var.title = variants[v].contains("title") ? r.text(variants[v]["title"], vpath + ".title") : var.name;
      const std::string scen = r.text(r.required(variants[v], vpath, "scenario"), vpath + ".scenario");
      var.scenario = resolvePath(scen, base_dir);
      if (!fs::exists(var.scenario)) r.fail(vpath + ".scenario", "file not found: '" + scen + "'");
      if (variants[v].contains("set")) var.set = r.overrides(variants[v]["set"], vpath + ".set");
      k.variants.push_back(std::move(var));
    }
    c.cases.push_back(std::move(k));
  }

  const json& seeds = r.required(doc, "", "seeds");
  if (seeds.is_array()) {
    r.array(seeds, "seeds", true);
    for (std::size_t i = 0; i < seeds.size(); ++i) c.seeds.push_back(r.seed(seeds[i], Reader::element("seeds", i)));
  } else if (seeds.is_object()) {
    r.object(seeds, "seeds", {"from", "to"});
    const std::uint64_t from = r.seed(r.required(seeds, "seeds", "from"), "seeds.from");
    const std::uint64_t to = r.seed(r.required(seeds, "seeds", "to"), "seeds.to");
    if (to < from) r.fail("seeds.to", "expected ≥ seeds.from");
    if (to - from >= 100000) r.fail("seeds", "more than 100000 seeds");
    for (std::uint64_t s = from; s <= to; ++s) c.seeds.push_back(s);
  } else {
    r.fail("seeds", "expected an array of integers or {\"from\": A, \"to\": B}, got " + brief(seeds));
  }
  {
    std::set<std::uint64_t> unique(c.seeds.begin(), c.seeds.end());
    if (unique.size() != c.seeds.size()) r.fail("seeds", "duplicate seeds");
  }

  if (doc.contains("set")) c.set = r.overrides(doc["set"], "set");
  for (const std::string& s : extra_set) {
    if (s.find('=') == std::string::npos || s.front() == '=')
      throwInputError("--set", "expected \"key.path=value\", got '" + s + "'");
    c.set.push_back(s);
  }

  if (doc.contains("sweeps")) {
    const json& sweeps = r.array(doc["sweeps"], "sweeps", false);
    std::set<std::string> names;
    for (std::size_t i = 0; i < sweeps.size(); ++i) {
      const std::string path = Reader::element("sweeps", i);
      r.object(sweeps[i], path, {"name", "key", "values", "points"});
      Sweep s;
      s.name = r.identifier(r.required(sweeps[i], path, "name"), path + ".name");
      if (!names.insert(s.name).second) r.fail(path + ".name", "duplicate sweep name '" + s.name + "'");
      const bool by_key = sweeps[i].contains("key") || sweeps[i].contains("values");
      if (by_key == sweeps[i].contains("points")) r.fail(path, "expected either \"key\" with \"values\" or \"points\"");
      std::set<std::string> labels;
      if (by_key) {
        const std::string key = r.text(r.required(sweeps[i], path, "key"), path + ".key");
        if (key.empty() || key.find('=') != std::string::npos) r.fail(path + ".key", "expected a key path");
        const json& values = r.array(r.required(sweeps[i], path, "values"), path + ".values", true);
        for (std::size_t v = 0; v < values.size(); ++v) {
          if (values[v].is_null()) r.fail(Reader::element(path + ".values", v), "expected a value, got null");
          SweepPoint p;
          p.label = safeLabel(overrideValue(values[v]));
          p.set = {key + "=" + overrideValue(values[v])};
          if (!labels.insert(p.label).second)
            r.fail(Reader::element(path + ".values", v), "duplicate value (label '" + p.label + "')");
          s.points.push_back(std::move(p));
        }
      } else {
        const json& points = r.array(sweeps[i]["points"], path + ".points", true);
        for (std::size_t v = 0; v < points.size(); ++v) {
          const std::string ppath = Reader::element(path + ".points", v);
          r.object(points[v], ppath, {"label", "set", "axis", "value", "nominal"});
          SweepPoint p;
          p.label = r.identifier(r.required(points[v], ppath, "label"), ppath + ".label");
          if (points[v].contains("axis")) p.axis = r.identifier(points[v]["axis"], ppath + ".axis");
          if (points[v].contains("value")) {
            if (p.axis.empty()) r.fail(ppath + ".value", "a value needs an \"axis\"");
            p.value = r.number(points[v]["value"], ppath + ".value", -1e9, 1e9);
          }
          if (points[v].contains("nominal")) {
            if (!points[v]["nominal"].is_boolean()) r.fail(ppath + ".nominal", "expected true or false");
            p.nominal = points[v]["nominal"].get<bool>();
            if (p.nominal && !p.axis.empty())
              r.fail(ppath + ".nominal", "a nominal point sits on every axis: drop \"axis\"");
          }
          if (!labels.insert(p.label).second) r.fail(ppath + ".label", "duplicate label '" + p.label + "'");
          const json& set = r.required(points[v], ppath, "set");
          if (!set.is_object() || set.empty())
            r.fail(ppath + ".set", "expected an object of key paths and values, got " + brief(set));
          for (const auto& item : set.items()) {
            if (item.key().empty() || item.value().is_null())
              r.fail(Reader::child(ppath + ".set", item.key()), "expected a key path and a value");
            p.set.push_back(item.key() + "=" + overrideValue(item.value()));
          }
          s.points.push_back(std::move(p));
        }
      }
      c.sweeps.push_back(std::move(s));
    }
  }

  if (doc.contains("report")) {
    const json& rep = doc["report"];
    auto optionalNumber = [&](const json& obj, const std::string& path, const char* key, double& field, double lo,
                              double hi) {
      if (obj.contains(key)) field = r.number(obj[key], Reader::child(path, key), lo, hi);
    };
    r.object(rep, "report",
             {"post_fault_window_s", "paper", "detection_tolerance_s", "shutdown_tolerance_s", "envelope",
              "group_figures", "roc"});
    if (rep.contains("group_figures")) {
      if (!rep["group_figures"].is_boolean()) r.fail("report.group_figures", "expected true or false");
      c.report.group_figures = rep["group_figures"].get<bool>();
    }
    if (rep.contains("envelope")) readEnvelope(r, rep["envelope"], c);
    if (rep.contains("roc")) readRoc(r, rep["roc"], c);
    optionalNumber(rep, "report", "post_fault_window_s", c.report.post_fault_window_s, 0.01, 1e6);
    optionalNumber(rep, "report", "detection_tolerance_s", c.report.detection_tolerance_s, 0, 1e3);
    optionalNumber(rep, "report", "shutdown_tolerance_s", c.report.shutdown_tolerance_s, 0, 1e3);
    if (rep.contains("paper")) {
      const json& p = rep["paper"];
      r.object(p, "report.paper", {"detection_s", "shutdown_s", "survival_rate"});
      optionalNumber(p, "report.paper", "detection_s", c.report.paper_detection_s, 0, 1e3);
      optionalNumber(p, "report.paper", "shutdown_s", c.report.paper_shutdown_s, 0, 1e3);
      optionalNumber(p, "report.paper", "survival_rate", c.report.paper_survival_rate, 0, 1);
    }
  }

  if (check_scenarios) {
    // Load every distinct scenario/override combination once (the seed does not change validity).
    std::set<std::string> checked;
    for (const Run& run : expand(c)) {
      std::vector<std::string> ov(run.overrides.begin(), run.overrides.end() - 1);  // without the seed
      std::string key = run.scenario;
      for (const std::string& o : ov) key += "\n" + o;
      if (!checked.insert(key).second) continue;
      try {
        if (scenario::loadScenario(run.scenario, run.overrides).openEnded())
          throwInputError(run.scenario + ": duration_s",
                          "the scenario is open-ended: a campaign's runs need a duration (\"set\": "
                          "[\"duration_s=SECONDS\"])");
      } catch (const InputError& e) {
        throwInputError(source + ": run " + run.name, e.what());
      }
    }
  }
  return c;
}

Campaign loadCampaign(const std::string& path, const std::vector<std::string>& extra_set) {
  std::ifstream in(path);
  if (!in) throwInputError(path, "cannot open the campaign file");
  std::stringstream text;
  text << in.rdbuf();
  std::error_code ec;
  const std::string dir = fs::absolute(fs::path(path), ec).parent_path().string();
  return parseCampaign(text.str(), path, dir, extra_set);
}

std::vector<Run> expand(const Campaign& campaign) {
  std::vector<Run> runs;
  // Cartesian product of the sweep points, first sweep slowest.
  std::vector<std::vector<std::size_t>> combos{{}};
  for (const Sweep& s : campaign.sweeps) {
    std::vector<std::vector<std::size_t>> next;
    for (const auto& prefix : combos)
      for (std::size_t p = 0; p < s.points.size(); ++p) {
        auto c = prefix;
        c.push_back(p);
        next.push_back(std::move(c));
      }
    combos = std::move(next);
  }
  int width = 2;
  for (std::uint64_t s : campaign.seeds) width = std::max(width, static_cast<int>(std::to_string(s).size()));
  for (const Case& k : campaign.cases)
    for (const auto& combo : combos)
      for (const Variant& v : k.variants)
        for (std::uint64_t seed : campaign.seeds) {
          Run r;
          r.index = static_cast<int>(runs.size());
          r.case_name = k.name;
          r.variant = v.name;
          r.seed = seed;
          r.scenario = v.scenario;
          r.group = k.name;
          r.overrides = campaign.set;
          for (std::size_t i = 0; i < combo.size(); ++i) {
            const Sweep& s = campaign.sweeps[i];
            const SweepPoint& p = s.points[combo[i]];
            r.sweep_labels.push_back(s.name + "=" + p.label);
            r.group += "--" + s.name + "=" + p.label;
            r.overrides.insert(r.overrides.end(), p.set.begin(), p.set.end());
          }
          r.overrides.insert(r.overrides.end(), v.set.begin(), v.set.end());
          r.overrides.push_back("seed=" + std::to_string(seed));
          std::string seed_text = std::to_string(seed);
          seed_text.insert(0, static_cast<std::size_t>(width) - seed_text.size(), '0');
          r.name = r.group + "--" + v.name + "--seed" + seed_text;
          runs.push_back(std::move(r));
        }
  return runs;
}

Shard parseShard(const std::string& text, const std::string& where) {
  const auto slash = text.find('/');
  auto integer = [&](const std::string& s) -> long {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
      throwInputError(where, "expected I/N with integers 0 ≤ I < N, got '" + text + "'");
    return std::stol(s);
  };
  if (slash == std::string::npos) throwInputError(where, "expected I/N with integers 0 ≤ I < N, got '" + text + "'");
  const long i = integer(text.substr(0, slash)), n = integer(text.substr(slash + 1));
  if (n < 1 || i >= n) throwInputError(where, "expected 0 ≤ I < N and N ≥ 1, got '" + text + "'");
  return {static_cast<int>(i), static_cast<int>(n)};
}

std::vector<Run> shardRuns(const std::vector<Run>& runs, Shard shard) {
  std::vector<Run> out;
  for (const Run& r : runs)
    if (r.index % shard.count == shard.index) out.push_back(r);
  return out;
}

const char* toString(RunStatus status) {
  switch (status) {
    case RunStatus::Pending:
      return "pending";
    case RunStatus::Survived:
      return "survived";
    case RunStatus::Failed:
      return "failed";
    case RunStatus::Error:
      return "error";
  }
  return "pending";
}

}  // namespace jetsim::campaign
