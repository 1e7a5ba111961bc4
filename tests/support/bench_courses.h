#pragma once
// The closed-loop tests' courses: config/bench.yaml bench.courses by terrain name (one place for
// the coupled and the decoupled planners' closed-loop tests).
#include <gtest/gtest.h>

#include <string>

#include "quadstep/core/config.h"
#include "quadstep/eval/course_run.h"

namespace quadstep::test_support {

// The course of config/bench.yaml for `terrain` (a test failure if it is not one).
inline eval::BenchCourse bench_course(const std::string& terrain) {
  const Config cfg = Config::load_default();
  for (const eval::BenchCourse& c : eval::load_bench_courses(cfg))
    if (c.terrain == terrain) return c;
  ADD_FAILURE() << terrain << " is not a course of config/bench.yaml";
  return {};
}

}  // namespace quadstep::test_support
