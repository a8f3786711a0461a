#include "jetsim/common/error.hpp"

#include <cctype>

namespace jetsim {

namespace {

/// The digits right after the first occurrence of `word` (case-insensitive) in `text`, "" when none.
std::string numberAfter(const std::string& text, const std::string& word, std::size_t from, std::size_t* end) {
  for (std::size_t i = from; i + word.size() <= text.size(); ++i) {
    bool match = true;
    for (std::size_t k = 0; k < word.size() && match; ++k)
      match = std::tolower(static_cast<unsigned char>(text[i + k])) == word[k];
    if (!match) continue;
    std::size_t j = i + word.size();
    while (j < text.size() && (text[j] == ' ' || text[j] == '=' || text[j] == ':')) ++j;
    std::size_t k = j;
    while (k < text.size() && k - j < 9 && std::isdigit(static_cast<unsigned char>(text[k]))) ++k;
    if (k > j) {
      if (end) *end = k;
      return text.substr(j, k - j);
    }
  }
  return "";
}

}  // namespace

std::string lineColumnOf(const std::string& parser_message) {
  std::size_t end = 0;
  const std::string line = numberAfter(parser_message, "line", 0, &end);
  if (line.empty()) return "";
  const std::string column = numberAfter(parser_message, "column", end, nullptr);
  return " (line " + line + (column.empty() ? "" : ", column " + column) + ")";
}

std::string withoutQuotedInput(const std::string& parser_message) {
  const std::size_t cut = parser_message.find("; last read:");
  return cut == std::string::npos ? parser_message : parser_message.substr(0, cut);
}

namespace {

std::string publicFileMessage(const std::string& where, const std::string& key, const std::string& what,
                              const std::string& detail) {
  return (where.empty() ? "" : where + ": ") + key + ": the " + what + " is not valid" + lineColumnOf(detail) +
         "; run the scenario with `jetsim run` to see why";
}

}  // namespace

void throwFileInputError(const std::string& where, const std::string& key, const std::string& what,
                         const std::string& detail) {
  throw FileInputError((where.empty() ? "" : where + ": ") + key + ": " + detail,
                       publicFileMessage(where, key, what, detail));
}

void rethrowAsFileInputError(const InputError& e, const std::string& where, const std::string& key,
                             const std::string& what) {
  throw FileInputError(e.what(), publicFileMessage(where, key, what, e.what()));
}

std::string publicMessage(const std::exception& e) {
  if (const auto* f = dynamic_cast<const FileInputError*>(&e)) return f->publicMessage();
  return e.what();
}

}  // namespace jetsim
