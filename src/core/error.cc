#include "quadstep/core/error.h"

#include <cstdio>

namespace quadstep {

std::string InputError::one_line(const std::string& s) {
  // Trailing line breaks and spaces dropped; any other break joins two lines with "; ".
  size_t end = s.size();
  while (end > 0 && (s[end - 1] == '\n' || s[end - 1] == '\r' || s[end - 1] == ' ')) --end;
  std::string out;
  out.reserve(end);
  for (size_t i = 0; i < end; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '\n') {
      out += "; ";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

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
