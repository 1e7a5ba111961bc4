# quadstep: two commands on a fresh Debian 12 machine.
#   make demo   installs what is missing, builds, runs the main scenario and prints its result
#   make test   installs, builds, runs every test (Release, then ASan+UBSan)
JOBS ?= $(shell nproc)
BUILD ?= build
ASAN_BUILD ?= build-asan
SANITIZE ?= 1

.PHONY: deps build build-asan test test-release test-asan test-install fuzz fuzz-smoke demo bench format clean

deps:
	@bash scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The sanitizer build at -O1 with line tables only (-g1: function names and lines in the reports'
# stack traces, no type information): AddressSanitizer's recommended level, and the build that
# took 13 of CI's 25 minutes at RelWithDebInfo's -O2 -g.
$(ASAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
	  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DQUADSTEP_SANITIZE=ON -DQUADSTEP_BENCH=OFF

build-asan: deps $(ASAN_BUILD)/CMakeCache.txt
	cmake --build $(ASAN_BUILD) -j $(JOBS)

# Release tests run under a virtual display when xvfb-run exists, so the offscreen renderer is
# exercised too (the ASan run has no display: Mesa's software GL trips the sanitizer, and the
# renderer tests then skip).
XVFB := $(shell command -v xvfb-run >/dev/null 2>&1 && echo 'xvfb-run -a -s "-screen 0 1280x720x24"')

test-release: build test-install
	cd $(BUILD) && $(XVFB) ctest --output-on-failure -j $(JOBS)

# The package: installs the Release build into a scratch prefix, builds examples/plan_course
# against it alone (find_package(quadstep), CMAKE_PREFIX_PATH = that prefix) and runs the example
# and the installed binary without QUADSTEP_ROOT from a folder outside the source tree. Fails
# unless the data root they use is the prefix's share/quadstep: the example prints it; the
# installed `quadstep terrains` must list a terrain that exists only in the prefix. Also fails if
# the installed CMake files point into the source tree. About 30 s (the example's compile).
INSTALL_TEST := $(abspath $(BUILD))/install-test
INSTALL_PREFIX := $(INSTALL_TEST)/prefix
INSTALL_DATA := $(INSTALL_PREFIX)/share/quadstep

test-install: build
	rm -rf $(INSTALL_TEST)
	cmake --install $(BUILD) --prefix $(INSTALL_PREFIX) > /dev/null
	@if grep -rqE '$(CURDIR)/(include|src)|QUADSTEP_SOURCE_DIR' --include='*.cmake' $(INSTALL_PREFIX); then \
	  echo "test-install: the installed CMake files point into the source tree" >&2; exit 1; fi
	cmake -S examples/plan_course -B $(INSTALL_TEST)/example -DCMAKE_PREFIX_PATH=$(INSTALL_PREFIX) > /dev/null
	cmake --build $(INSTALL_TEST)/example -j $(JOBS)
	cp $(INSTALL_DATA)/terrains/flat.yaml $(INSTALL_DATA)/terrains/only_in_the_prefix.yaml
	mkdir -p $(INSTALL_TEST)/run
	cd /tmp && env -u QUADSTEP_ROOT $(INSTALL_TEST)/example/plan_course stepping_stones \
	  > $(INSTALL_TEST)/run/example.txt; s=$$?; cat $(INSTALL_TEST)/run/example.txt; \
	  [ $$s -eq 0 ] || { echo "test-install: plan_course exited with $$s" >&2; exit 1; }
	@grep -qxF 'data root: $(INSTALL_DATA)' $(INSTALL_TEST)/run/example.txt || { \
	  echo "test-install: the example did not use the installed data ($(INSTALL_DATA))" >&2; exit 1; }
	cd /tmp && env -u QUADSTEP_ROOT $(INSTALL_PREFIX)/bin/quadstep terrains > $(INSTALL_TEST)/run/terrains.txt
	@grep -q '^only_in_the_prefix ' $(INSTALL_TEST)/run/terrains.txt || { \
	  echo "test-install: the installed quadstep did not use the installed data ($(INSTALL_DATA))" >&2; exit 1; }
	@echo "test-install: OK (installed package, data root $(INSTALL_DATA))"

# The sanitizer run skips the long runs of the coupled planner (the plan-only obstacle courses,
# gap25 with and without the covariance carry-over or the polished retry, the stones with and
# without the forward-run skip, the stones and stairs with and without the retry repair, each at
# three seeds, the flat-ground speed at three more seeds, the gap (exact and sensed) and
# stepping-stone closed loops, every closed loop on the sensed map, and the CLI's default run and
# demo across the sensed stones: over 10 minutes under ASan on 2 cores, the same code paths as the
# exact flat, pallet and stairs closed loops it keeps), and the report's browser and determinism
# tests (ten short closed loops in child processes and two headless Chromium starts: the suite
# code they share with the kept Report tests runs there), and the decoupled planner's closed loops
# but the gap (the same reference source and foothold checks on a shorter course), and the long
# sensed-map sweeps (the stall on an uncrossable gap through the library and the CLI, the family
# suite through the CLI, the map's accuracy on the built-in terrains and on family instances:
# 30-100 s each under ASan; the mapping and stall code they run is kept by the shorter sensed-map
# and mapping tests), and the state estimator's two closed loops (10 m of flat ground, the stones:
# the estimator's code runs in its unit tests on synthetic streams); the Release run has them all.
ASAN_SKIP := CoupledPlanner.PlansTheCourse|CoupledPlanner.CarriedCovarianceNeedsFewerRetries|CoupledPlanner.ForwardRunIsSkippedWhenTheWarmSolutionLeads|CoupledPlanner.PlansFlatGroundAtTheCommandedSpeedWithOtherSeeds|CoupledPlanner.RepairedRetrySkipsTheColdSearch|CoupledPlanner.PolishedRetryStopsAtItsFirstFeasibleSample|CoupledClosedLoop.CrossesTheTwentyFive|CoupledClosedLoop.CrossesTheStepping|CoupledClosedLoop.[A-Za-z]*OnTheSensedMap|Cli.RunWithNoOptionCrossesTheSteppingStones|Cli.DemoCrossesTheStonesAndNamesItsPictures|DecoupledClosedLoop.(WalksFlatGround|CrossesTheSteppingStones|CrossesThePallet|ClimbsTheStairs.*|.*OnTheSensedMap)|Report.OpensInHeadlessChromiumWithARowPerCourseAndPlanner|Report.SerialParallelAndMergedShardsGiveTheSameFigures|FamilySuite.SensedRunOnAnUncrossableGapEndsStalledWithin30SecondsOfItsLastProgress|CliFamily.RunOnAnUncrossableGapEndsStalledWithin30SecondsOfItsLastProgress|CliFamily.BenchClassifiesTheFailuresOfEachFamily|TerrainMap.HeightsWithinOneCentimetreOnBuiltinTerrains|MapAccuracy.FamilyInstancesNeverPriceAnEdgeOrGapCellCheaper|Friction.LowFrictionGroundIsCrossedWithoutSlip|Friction.AnIcyPatchIsSteppedAround|ModelError.FlatGroundIsCrossedWithAnUnknownPayloadAndUnderAPush|StateEstimation.OpenLoopOverTenMetresOfFlatGroundStaysWithinTheBars|StateEstimation.TheEstimateDrivesTheRobotAcrossTheSteppingStones

test-asan: build-asan
	cd $(ASAN_BUILD) && env -u DISPLAY ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) -E '$(ASAN_SKIP)'

# The libFuzzer targets (fuzz/README.md): the terrain and family YAML, the config files with
# --set overrides, the scene assembly and its MuJoCo load; clang with ASan and UBSan, in
# build-fuzz (core, terrain and the scene only: ~30 s to build). `make test` runs each 60 s,
# side by side; `make fuzz` 30 minutes each (FUZZ_SECONDS), the issue's bar.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 1800

fuzz-smoke: deps
	bash scripts/fuzz.sh 60 $(FUZZ_BUILD)

fuzz: deps
	bash scripts/fuzz.sh $(FUZZ_SECONDS) $(FUZZ_BUILD)

ifeq ($(SANITIZE),1)
test: test-release test-asan fuzz-smoke
else
test: test-release fuzz-smoke
endif

demo: build
	@bash scripts/demo.sh $(BUILD)

bench: build
	@for b in $(BUILD)/bench/*_bench; do echo "== $$b"; $$b --benchmark_min_time=0.2; done

format:
	clang-format -i $$(git ls-files '*.h' '*.cc')

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD)
