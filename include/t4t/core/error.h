#pragma once
// One exception type for every error a user can cause: bad files, bad values, bad settings.
// The message names what was wrong (the file, the value) and what was expected; the CLI prints it
// as one line and exits non-zero.
#include <stdexcept>
#include <string>

namespace t4t {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// Throws t4t::Error with the message when the condition is false.
inline void check(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

}  // namespace t4t
