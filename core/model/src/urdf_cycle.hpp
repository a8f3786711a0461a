// A look at a URDF's joint graph before urdfdom builds its tree: urdfdom holds each link's children by
// shared_ptr, so joints that form a directed cycle leak every link on it, also when it then rejects the file.
#pragma once

#include <optional>
#include <string>

namespace jetsim::model::detail {

/// The links of a directed cycle of parent → child joints ("a → b → a"), or nullopt when there is none. Text
/// that is not XML with a <robot> element has none: urdfdom reports what is wrong with it.
std::optional<std::string> findJointCycle(const std::string& urdf_xml);

}  // namespace jetsim::model::detail
