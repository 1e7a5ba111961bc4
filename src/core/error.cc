#include "quadstep/core/error.h"

namespace quadstep {

std::string input_error_message(const std::string& file, int line, const std::string& field,
                                const std::string& problem) {
  std::string msg = file;
  if (line > 0) {
    msg += ':';  // (`":" + std::to_string(line)` trips GCC 12's false -Wrestrict)
    msg += std::to_string(line);
  }
  if (!field.empty()) msg += ": " + field;
  msg += ": " + problem;
  return msg;
}

void throw_input_error(const std::string& file, int line, const std::string& field,
                       const std::string& problem) {
  throw InputError(input_error_message(file, line, field, problem));
}

}  // namespace quadstep
