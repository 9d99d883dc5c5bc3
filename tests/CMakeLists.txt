# One Catch2 executable per tests/*_test.cpp; one ctest entry per plunit file tests/prolog/*.pl.
# Tests find the shared data through PLACEKB_SHARED_DATA; a test whose data is absent
# reports itself as skipped (ctest SKIP_RETURN_CODE 77 / a visible Catch2 WARN).
include(Catch)
add_library(placekb_catch_main OBJECT catch_main.cpp)
target_link_libraries(placekb_catch_main PUBLIC Catch2::Catch2)

get_filename_component(PLACEKB_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

# Under ASan the foreign library needs the sanitizer runtime loaded before swipl's own
# allocations: preload it into swipl (and only there, not into python used by tests).
set(PLACEKB_PLUNIT_PRELOAD "")
if(PLACEKB_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
    OUTPUT_VARIABLE _asan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
    OUTPUT_VARIABLE _ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(PLACEKB_PLUNIT_PRELOAD "LD_PRELOAD=${_asan}:${_ubsan};ASAN_OPTIONS=detect_leaks=0:use_sigaltstack=0")
  # C++ tests that start swipl (placekb query, the concurrency test) start this wrapper
  # instead, through PLACEKB_SWIPL, so that swipl gets the same preload.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/swipl-asan
    "#!/bin/sh\nLD_PRELOAD='${_asan}:${_ubsan}' ASAN_OPTIONS='detect_leaks=0:use_sigaltstack=0' exec '${SWIPL}' \"$@\"\n")
  file(CHMOD ${CMAKE_CURRENT_BINARY_DIR}/swipl-asan PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  # Leaks inside third-party libraries that we cannot fix are listed, with their
  # reason, in lsan.supp; the CLI processes the tests start inherit it.
  set(PLACEKB_LSAN "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
  set(PLACEKB_CXX_TEST_ENV ";PLACEKB_SWIPL=${CMAKE_CURRENT_BINARY_DIR}/swipl-asan;${PLACEKB_LSAN}")
endif()

file(GLOB PLACEKB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${PLACEKB_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} $<TARGET_OBJECTS:placekb_catch_main>)
  target_link_libraries(${name} PRIVATE placekb_learner placekb_reasoner placekb_ingest placekb_db
    placekb_generator Catch2::Catch2 PkgConfig::LIBXML2)
  if(name STREQUAL "render_test" OR name STREQUAL "placement_query_test")
    target_link_libraries(${name} PRIVATE PkgConfig::CAIRO)  # reads the PNGs back
  endif()
  target_compile_definitions(${name} PRIVATE
    PLACEKB_SHARED_DATA="${PLACEKB_SHARED_DATA}"
    PLACEKB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    PLACEKB_BUILD_DIR="${CMAKE_BINARY_DIR}"
    PLACEKB_PYTHON="/usr/bin/python3")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "PLACEKB_SHARED_DATA=${PLACEKB_SHARED_DATA}${PLACEKB_CXX_TEST_ENV}")
endforeach()


file(GLOB PLACEKB_PLUNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/prolog/*_test.pl)
foreach(src ${PLACEKB_PLUNIT_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME plunit_${name}
    COMMAND ${SWIPL} -q -p library=${CMAKE_SOURCE_DIR}/prolog -p foreign=${CMAKE_BINARY_DIR}/lib
            -g plunit_main -t "halt(1)" ${CMAKE_CURRENT_SOURCE_DIR}/prolog/plunit_run.pl ${src})
  set_tests_properties(plunit_${name} PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "PLACEKB_SHARED_DATA=${PLACEKB_SHARED_DATA};PLACEKB_BUILD_DIR=${CMAKE_BINARY_DIR};PLACEKB_SOURCE_DIR=${CMAKE_SOURCE_DIR};${PLACEKB_PLUNIT_PRELOAD}")
endforeach()

# Installs the checkout as a SWI-Prolog pack (pack_install from a file:// URL, offline),
# attaches it and runs a query through it (issue 15).
add_test(NAME pack_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pack_install_test.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(pack_install PROPERTIES TIMEOUT 1200)

# Every shell command and swipl session of README.md, run against this build in a
# temporary directory (issue 15): a README that tells users something that fails is a bug.
add_test(NAME readme COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.py
  ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${PLACEKB_SHARED_DATA})
set_tests_properties(readme PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
  ENVIRONMENT "PLACEKB_SHARED_DATA=${PLACEKB_SHARED_DATA}${PLACEKB_CXX_TEST_ENV}")
