cmake_minimum_required(VERSION 3.20)
project(quadstep VERSION 0.1 LANGUAGES CXX C)

# Release by default: the hot paths (WBC tick, physics, map update) are what users measure.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(QUADSTEP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QUADSTEP_BENCH "Build the Google Benchmarks in bench/" ON)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Math without errno or trap semantics (nothing here reads errno after a math call): sqrt and the
# like compile to single instructions the CPU overlaps, with the same results (the coupled
# planner's plans are bit-identical; plan-only stairs 8 % faster per cost evaluation).
add_compile_options(-fno-math-errno -fno-trapping-math)
if(QUADSTEP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The fuzz build (fuzz/README.md, `make fuzz`): clang's libFuzzer with ASan and UBSan; every
# library instrumented for coverage, only the fuzz targets linked with libFuzzer's main.
option(QUADSTEP_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(QUADSTEP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QUADSTEP_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  set(QUADSTEP_BENCH OFF CACHE BOOL "" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(mujoco REQUIRED)
find_package(octomap REQUIRED)
find_package(GTest REQUIRED)
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(tinyxml2 REQUIRED)  # the scene assembly parses the robot's MJCF (sim::assemble_scene)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_library(ALGLIB_LIB NAMES alglib REQUIRED)
find_path(ALGLIB_INCLUDE_DIR ap.h PATH_SUFFIXES libalglib REQUIRED)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# OctoMap's config gives variables, not targets: wrapped in one imported target under the name
# the installed quadstepConfig.cmake defines too, so the exported link interface names a target
# and no absolute library path of this machine.
add_library(quadstep::octomap INTERFACE IMPORTED)
set_target_properties(quadstep::octomap PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${OCTOMAP_INCLUDE_DIRS}"
                                                   INTERFACE_LINK_LIBRARIES "${OCTOMAP_LIBRARIES}")

# Where data_root() looks for models/, terrains/ and config/ (include/quadstep/core/paths.h has
# the rule): the source tree when run from the build tree, the data folder of an install
# (relative to the executable or, for a consumer of the package, to the installed package).
# Only src/core/paths.cc reads these, so only it is recompiled when they change.
set(QUADSTEP_DATA_SUBDIR ${CMAKE_INSTALL_DATADIR}/quadstep)
file(RELATIVE_PATH QUADSTEP_BIN_TO_DATA /${CMAKE_INSTALL_BINDIR} /${QUADSTEP_DATA_SUBDIR})
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/paths.cc PROPERTIES COMPILE_DEFINITIONS
  "QUADSTEP_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\";QUADSTEP_BIN_TO_DATA=\"${QUADSTEP_BIN_TO_DATA}\";QUADSTEP_CONFIGURED_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/quadstep\"")

enable_testing()
include(GoogleTest)
# Shared test helpers (the allocation counter), linked into every test binary.
file(GLOB TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/support/*.cc)

# One library per module: src/<name>/**/*.cc (a module may have sub-folders, e.g. planners/coupled), public headers in include/quadstep/<name>/,
# tests in tests/<name>/*_test.cc (one test binary per module). A module without sources yet
# is skipped, so modules can land one at a time. DEPS lists what the layer table of DESIGN.md
# allows it to use.
function(quadstep_module name)
  cmake_parse_arguments(M "" "" "DEPS;TEST_DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cc)
  if(NOT srcs)
    return()
  endif()
  add_library(quadstep_${name} STATIC ${srcs})
  # Installed and exported as quadstep::<name> (the alias gives the build tree the same name).
  add_library(quadstep::${name} ALIAS quadstep_${name})
  set_target_properties(quadstep_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(quadstep_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                              PRIVATE ${CMAKE_SOURCE_DIR}/src)
  set_property(GLOBAL APPEND PROPERTY QUADSTEP_MODULES quadstep_${name})
  # A module that has not landed yet is not linked (modules arrive one at a time).
  set(deps)
  foreach(d ${M_DEPS})
    if(NOT d MATCHES "^quadstep_" OR TARGET ${d})
      list(APPEND deps ${d})
    endif()
  endforeach()
  target_link_libraries(quadstep_${name} PUBLIC ${deps})
  file(GLOB_RECURSE tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${name}/*_test.cc)
  if(tests)
    add_executable(${name}_tests ${tests} ${TEST_SUPPORT_SOURCES})
    target_include_directories(${name}_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
    target_link_libraries(${name}_tests PRIVATE quadstep_${name} ${M_TEST_DEPS} GTest::gtest_main)
    gtest_discover_tests(${name}_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                         DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

set(ALGLIB_TARGET alglib_imported)
add_library(alglib_imported INTERFACE)
target_include_directories(alglib_imported INTERFACE ${ALGLIB_INCLUDE_DIR})
target_link_libraries(alglib_imported INTERFACE ${ALGLIB_LIB})

quadstep_module(core     DEPS Eigen3::Eigen yaml-cpp)
quadstep_module(optim    DEPS quadstep_core TEST_DEPS alglib_imported)
quadstep_module(robot    DEPS quadstep_core mujoco::mujoco)
quadstep_module(terrain  DEPS quadstep_core TEST_DEPS mujoco::mujoco)
quadstep_module(viz      DEPS quadstep_core PkgConfig::STB)
quadstep_module(plan     DEPS quadstep_core)
quadstep_module(mapping  DEPS quadstep_terrain quadstep_viz mujoco::mujoco quadstep::octomap)
quadstep_module(planners DEPS quadstep_optim quadstep_plan quadstep_terrain quadstep_robot)
quadstep_module(control  DEPS quadstep_optim quadstep_robot quadstep_plan quadstep_terrain)
quadstep_module(estimation DEPS quadstep_core quadstep_robot quadstep_terrain)  # the state estimator (paper Sec. VII)
quadstep_module(sim      DEPS quadstep_control quadstep_planners quadstep_mapping quadstep_estimation quadstep_viz mujoco::mujoco
                                glfw OpenGL::GL tinyxml2::tinyxml2)
quadstep_module(eval     DEPS quadstep_sim nlohmann_json::nlohmann_json PkgConfig::STB)

# A consumer of the installed package is compiled with the package's data folder, which
# paths.h hands to data_root() (relocatable: $<INSTALL_PREFIX> is the prefix the package is
# found under, not the one it was configured with).
target_compile_definitions(quadstep_core INTERFACE
  "$<INSTALL_INTERFACE:QUADSTEP_INSTALL_DATA_DIR=\"$<INSTALL_PREFIX>/${QUADSTEP_DATA_SUBDIR}\">")

# The command-line front end.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/apps/*.cc)
if(app_srcs AND TARGET quadstep_eval)
  add_executable(quadstep ${app_srcs})
  target_include_directories(quadstep PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(quadstep PRIVATE quadstep_eval CLI11::CLI11)
  set_target_properties(quadstep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  # CLI tests run the binary itself (bad input → exit 2, subcommands, outputs).
  file(GLOB app_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/apps/*_test.cc)
  if(app_tests)
    add_executable(apps_tests ${app_tests})
    target_compile_definitions(apps_tests PRIVATE QUADSTEP_BIN="$<TARGET_FILE:quadstep>")
    target_link_libraries(apps_tests PRIVATE quadstep_eval GTest::gtest_main)
    add_dependencies(apps_tests quadstep)
    gtest_discover_tests(apps_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                         DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endif()

# Fuzz targets: one binary per fuzz/fuzz_*.cc, with only the libraries (and, for the scene, the
# one source file) it reads, so that the fuzz build compiles a fraction of the project.
if(QUADSTEP_FUZZ)
  add_executable(fuzz_terrain_yaml fuzz/fuzz_terrain_yaml.cc)
  target_link_libraries(fuzz_terrain_yaml PRIVATE quadstep_terrain)
  add_executable(fuzz_config fuzz/fuzz_config.cc)
  target_link_libraries(fuzz_config PRIVATE quadstep_core)
  add_executable(fuzz_mjcf fuzz/fuzz_mjcf.cc src/sim/scene.cc)
  target_link_libraries(fuzz_mjcf PRIVATE quadstep_terrain mujoco::mujoco tinyxml2::tinyxml2)
  foreach(t fuzz_terrain_yaml fuzz_config fuzz_mjcf)
    target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/fuzz)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  endforeach()
endif()

# Benchmarks: one binary per bench/*_bench.cc, linked against everything it may touch.
if(QUADSTEP_BENCH AND NOT QUADSTEP_SANITIZE)
  find_package(benchmark REQUIRED)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*_bench.cc)
  foreach(b ${bench_srcs})
    get_filename_component(bname ${b} NAME_WE)
    add_executable(${bname} ${b})
    target_include_directories(${bname} PRIVATE ${CMAKE_SOURCE_DIR}/include)
    set(libs)
    foreach(m core optim robot terrain viz plan mapping planners control estimation sim eval)
      if(TARGET quadstep_${m})
        list(APPEND libs quadstep_${m})
      endif()
    endforeach()
    target_link_libraries(${bname} PRIVATE ${libs} alglib_imported benchmark::benchmark)
    set_target_properties(${bname} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endforeach()
endif()

# The package (`cmake --install build --prefix P`): every module's static library and the public
# headers, the quadstep binary, the data folders under P/share/quadstep, and the exported targets
# quadstep::<module> with quadstepConfig.cmake for find_package(quadstep). Tests and benchmarks
# are not installed.
get_property(quadstep_modules GLOBAL PROPERTY QUADSTEP_MODULES)
set(quadstep_install_targets ${quadstep_modules})
if(TARGET quadstep)
  list(APPEND quadstep_install_targets quadstep)
endif()
install(TARGETS ${quadstep_install_targets} EXPORT quadstepTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/quadstep DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/models ${CMAKE_SOURCE_DIR}/terrains ${CMAKE_SOURCE_DIR}/config
        DESTINATION ${QUADSTEP_DATA_SUBDIR})
set(QUADSTEP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/quadstep)
install(EXPORT quadstepTargets NAMESPACE quadstep:: DESTINATION ${QUADSTEP_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/quadstepConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/quadstepConfig.cmake
                              INSTALL_DESTINATION ${QUADSTEP_CMAKE_DIR}
                              PATH_VARS QUADSTEP_DATA_SUBDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/quadstepConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/quadstepConfig.cmake ${CMAKE_BINARY_DIR}/quadstepConfigVersion.cmake
        DESTINATION ${QUADSTEP_CMAKE_DIR})
