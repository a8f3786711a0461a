// Errors raised at input boundaries (URDF, jets files, scenarios, HTTP bodies). The message always names
// where the problem is (file, element, key) and what was expected.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace jetsim {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "where: what" — helper so that every boundary formats its messages the same way.
[[noreturn]] inline void throwInputError(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

/// A file that a scenario key names (robot.urdf, robot.jets, …) cannot be used. what() is the whole message for
/// the command line; publicMessage() names the key and, when known, the line and column, never the file's bytes
/// or its resolved path: the service answers with it (docs/server.md "Security").
class FileInputError : public InputError {
 public:
  FileInputError(const std::string& detail, std::string public_message)
      : InputError(detail), public_message_(std::move(public_message)) {}
  const std::string& publicMessage() const { return public_message_; }

 private:
  std::string public_message_;
};

/// A scenario read through the service named a file outside its data roots; the message names the key only.
class PathNotAllowedError : public InputError {
 public:
  PathNotAllowedError(const std::string& message, std::string key) : InputError(message), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// " (line L, column C)" taken from a parser's message ("... at line 3, column 7: ..."), digits only; "" when it
/// has none.
std::string lineColumnOf(const std::string& parser_message);
/// A JSON parser's message without the input it quotes ("last read: '…'"): errors never echo file contents.
std::string withoutQuotedInput(const std::string& parser_message);

/// Throws FileInputError: what() = `where: key: detail`, publicMessage() = `where: key: the WHAT is not valid
/// (line L, column C)`.
[[noreturn]] void throwFileInputError(const std::string& where, const std::string& key, const std::string& what,
                                      const std::string& detail);

/// Throws FileInputError: what() = e.what(), publicMessage() as throwFileInputError's.
[[noreturn]] void rethrowAsFileInputError(const InputError& e, const std::string& where, const std::string& key,
                                          const std::string& what);

/// Runs load(); an InputError out of it becomes a FileInputError for the file at scenario key `key`.
template <class Load>
auto loadFileFor(const std::string& where, const std::string& key, const std::string& what, Load&& load)
    -> decltype(load()) {
  try {
    return load();
  } catch (const FileInputError&) {
    throw;
  } catch (const InputError& e) {
    rethrowAsFileInputError(e, where, key, what);
  }
}

/// The text an untrusted client may see for an exception: publicMessage() for a FileInputError, else what().
std::string publicMessage(const std::exception& e);

}  // namespace jetsim
