# The README's two commands. Both install what is missing (scripts/install-deps.sh is
# idempotent and skips apt when everything is present), configure with CMake and build.
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLACEKB_WERROR=ON

.PHONY: all deps configure build test test-asan demo format clean fuzz fuzz-smoke ros test-ros

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The whole suite, plunit included, under AddressSanitizer + UBSan. The plunit tests
# preload the ASan runtime into swipl (see tests/CMakeLists.txt).
test-asan: deps
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DPLACEKB_WERROR=ON -DPLACEKB_SANITIZE=ON >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
	  ctest --output-on-failure -j $(JOBS)

# libFuzzer targets (clang, build-fuzz): `make fuzz FUZZ_SECONDS=600` runs each parser's
# target for that long; fuzz-smoke runs each for 20 s (scripts/fuzz.sh), as CI does.
FUZZ_SECONDS ?= 300
fuzz:
	@bash scripts/install-deps.sh fuzz
	@bash scripts/fuzz.sh $(FUZZ_SECONDS)

fuzz-smoke:
	@bash scripts/install-deps.sh fuzz
	@bash scripts/fuzz.sh 20

# placekb-ros (ros/, SPEC §10): the ROS 1 node, built into $(BUILD) with -DPLACEKB_ROS=ON
# once Debian's ROS packages are there; test-ros serves a learned thesis store to a rospy
# client (tests/ros/test_ros.sh). The core build and `make test` never need ROS.
ros:
	@bash scripts/install-deps.sh ros
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) -DPLACEKB_ROS=ON >/dev/null
	@cmake --build $(BUILD) -j $(JOBS) --target placekb placekb-ros placekb-ros-bench

test-ros: ros
	@bash tests/ros/test_ros.sh $(BUILD)

demo: build
	@bash scripts/demo.sh $(BUILD)

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	rm -rf $(BUILD)
