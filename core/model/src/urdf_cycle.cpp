#include "urdf_cycle.hpp"

#include <tinyxml.h>

#include <map>
#include <utility>
#include <vector>

namespace jetsim::model::detail {

std::optional<std::string> findJointCycle(const std::string& urdf_xml) {
  // the same reading of the text as urdf::parseURDF's: <robot>'s <joint> children, their parent and child links
  TiXmlDocument doc;
  doc.Parse(urdf_xml.c_str());
  if (doc.Error()) return std::nullopt;
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) return std::nullopt;
  std::map<std::string, std::vector<std::string>> children;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* p = parent ? parent->Attribute("link") : nullptr;
    const char* c = child ? child->Attribute("link") : nullptr;
    if (p && c) children[p].push_back(c);
  }

  // depth-first search with an explicit stack (a long chain of links must not exhaust the call stack)
  enum class Mark { Unseen, OnPath, Done };
  std::map<std::string, Mark> mark;
  for (const auto& [start, unused] : children) {
    if (mark[start] != Mark::Unseen) continue;
    std::vector<std::pair<std::string, std::size_t>> path = {{start, 0}};  // link, next child to visit
    mark[start] = Mark::OnPath;
    while (!path.empty()) {
      auto& [link, next] = path.back();
      const auto it = children.find(link);
      if (it == children.end() || next == it->second.size()) {
        mark[link] = Mark::Done;
        path.pop_back();
        continue;
      }
      const std::string child = it->second[next++];
      if (mark[child] == Mark::OnPath) {
        std::string text;
        bool on_cycle = false;
        for (const auto& step : path) {
          on_cycle = on_cycle || step.first == child;
          if (on_cycle) text += step.first + " → ";
        }
        return text + child;
      }
      if (mark[child] == Mark::Unseen) {
        mark[child] = Mark::OnPath;
        path.emplace_back(child, 0);
      }
    }
  }
  return std::nullopt;
}

}  // namespace jetsim::model::detail
