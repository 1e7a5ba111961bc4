#pragma once
// Errors that reach the user. An InputError is bad input (file, field, value): the CLI prints
// its one-line message and exits with code 2. Anything else is a bug or a runtime failure.
#include <stdexcept>
#include <string>

#include "quadstep/core/installed_data.h"

namespace quadstep {

class InputError : public std::runtime_error {
 public:
  // The message as one line: control characters (a line break in a value quoted back, in a
  // library's message such as MuJoCo's two-line XML errors) become visible escapes (one_line).
  explicit InputError(const std::string& msg) : std::runtime_error(one_line(msg)) {}

  // `s` on one line: trailing line breaks and spaces dropped, "; " between the lines of a multi-line
  // message, "\t", "\r" and "\xHH" for the other control characters.
  static std::string one_line(const std::string& s);
};

// "file:line: field: problem" — the one format every input error uses. line <= 0 omits it.
std::string input_error_message(const std::string& file, int line, const std::string& field,
                                const std::string& problem);

[[noreturn]] void throw_input_error(const std::string& file, int line, const std::string& field,
                                    const std::string& problem);

}  // namespace quadstep
