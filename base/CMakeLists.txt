# base/: what every layer uses and that is not database code: the one exception type,
# run-time loading of the optional heavy libraries, planar geometry, the version.
file(GLOB PLACEKB_BASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_base STATIC ${PLACEKB_BASE_SOURCES})
target_link_libraries(placekb_base PUBLIC fmt::fmt ${CMAKE_DL_LIBS})
# The one version string lives in pack.pl (the pack system reads it there); CMake reads
# it from there into project() and into the generated base/version.h.
configure_file(version.h.in ${CMAKE_BINARY_DIR}/generated/base/version.h @ONLY)
target_include_directories(placekb_base PUBLIC ${CMAKE_BINARY_DIR}/generated)
