// How deeply JSON text nests, checked before it is parsed: nlohmann::json parses any depth, but copying,
// printing and comparing a value recurse once per level, so a small deeply nested input can exhaust the stack.
#pragma once

#include <cstddef>
#include <string_view>

namespace jetsim {

/// Deepest nesting of arrays and objects any input file or message of jetsim needs is far below this.
inline constexpr std::size_t kMaxJsonDepth = 64;

/// The deepest nesting of arrays and objects in `text` (brackets inside strings do not count), counted up to
/// `limit` + 1 at most. The text need not be valid JSON: the parser judges that.
std::size_t jsonNestingDepth(std::string_view text, std::size_t limit = kMaxJsonDepth);

}  // namespace jetsim
