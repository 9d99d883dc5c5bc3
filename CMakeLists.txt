cmake_minimum_required(VERSION 3.25)
# The version is written once, in pack.pl (see base/CMakeLists.txt).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/pack.pl PLACEKB_PACK_VERSION REGEX "^version\\('")
string(REGEX REPLACE "^version\\('([^']*)'\\).*" "\\1" PLACEKB_PACK_VERSION "${PLACEKB_PACK_VERSION}")
project(placekb VERSION ${PLACEKB_PACK_VERSION} LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the libraries also go into the swipl foreign .so

# pack_install (pack.pl) runs this build with SWIPL_PACK_VERSION set: it then builds only
# what library(placekb) needs (the libraries and placekb4pl.so, no CLI, tests or
# benchmarks, so its test step finds no CTestTestfile), and warnings are not errors on a
# user's compiler. tests/pack_install_test.sh checks that such a build has no warning.
if(DEFINED ENV{SWIPL_PACK_VERSION})
  set(PLACEKB_PACK_BUILD ON)
  set(PLACEKB_WERROR_DEFAULT OFF)
else()
  set(PLACEKB_PACK_BUILD OFF)
  set(PLACEKB_WERROR_DEFAULT ON)
endif()
option(PLACEKB_WERROR "Treat warnings as errors" ${PLACEKB_WERROR_DEFAULT})
option(PLACEKB_SANITIZE "Build with ASan + UBSan" OFF)
option(PLACEKB_ROS "Build placekb-ros, the ROS 1 node (ros/, SPEC 10; needs install-deps.sh ros)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(PLACEKB_WERROR)
  add_compile_options(-Werror)
endif()
if(PLACEKB_SANITIZE)
  # -O1 after the Debug build's -O0: Eigen at -O0 made the arrangement fits in the test
  # suite 50x slower than optimised code, minutes per test under ASan.
  # GCC 12's -Wmaybe-uninitialized misfires on std::function inside std::regex when
  # optimising sanitised code (GCC documents false positives under -fsanitize); the
  # warning stays on in every other build.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -O1
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(RAPTOR2 REQUIRED IMPORTED_TARGET raptor2)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(simdjson REQUIRED)
find_package(Threads REQUIRED)
if(NOT PLACEKB_PACK_BUILD)
  find_package(Catch2 2 REQUIRED)
  find_package(benchmark QUIET)
endif()

find_program(SWIPL swipl REQUIRED)
execute_process(COMMAND ${SWIPL} --dump-runtime-variables
  OUTPUT_VARIABLE SWIPL_VARS)
string(REGEX MATCH "PLBASE=\"([^\"]*)\"" _ "${SWIPL_VARS}")
set(SWIPL_HOME "${CMAKE_MATCH_1}")
string(REGEX MATCH "PLARCH=\"([^\"]*)\"" _ "${SWIPL_VARS}")
set(SWIPL_ARCH "${CMAKE_MATCH_1}")
set(SWIPL_INCLUDE_DIR "${SWIPL_HOME}/include")
find_library(SWIPL_LIBRARY swipl HINTS "${SWIPL_HOME}/lib/${SWIPL_ARCH}" REQUIRED)

include_directories(${CMAKE_SOURCE_DIR})

# Library areas, layered (docs/architecture.md, checked by tests/architecture_test):
# base <- db <- ingest, reasoner, learner <- prolog, cli; the generator uses base only.
add_subdirectory(base)
add_subdirectory(db)
add_subdirectory(ingest)
add_subdirectory(reasoner)
add_subdirectory(learner)
add_subdirectory(prolog)
if(PLACEKB_PACK_BUILD)
  return()
endif()
add_subdirectory(generator)
add_subdirectory(cli)
if(PLACEKB_ROS)  # the ROS 1 node (ros/CMakeLists.txt), optional
  add_subdirectory(ros)
endif()
if(PLACEKB_FUZZ)  # libFuzzer targets, clang only (fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

enable_testing()
add_subdirectory(tests)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
