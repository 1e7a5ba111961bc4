#pragma once
// Shared by the libFuzzer targets (fuzz/README.md): what an input may end in. quadstep's promise
// for bad input is an InputError with a one-line message (the command line prints it and exits
// with code 2); anything else — another exception, a multi-line message, a crash, a leak or a
// hang — is a finding, and the target aborts so that libFuzzer keeps the input.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "quadstep/core/error.h"

namespace quadstep::fuzz {

// Runs `body`; an InputError must carry one non-empty line, any other exception aborts.
template <typename Body>
void expect_input_errors_only(Body&& body) {
  try {
    body();
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.empty() || what.find('\n') != std::string::npos) {
      std::fprintf(stderr, "fuzz: an input error that is not one line: [%s]\n", what.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: an exception other than InputError: %s\n", e.what());
    std::abort();
  }
}

}  // namespace quadstep::fuzz
