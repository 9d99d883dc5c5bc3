# The demonstration generator (docs/generator.md): product code behind `placekb generate`,
# `placekb demo`, `placekb evaluate` and the benchmarks. It writes files in the input
# formats of SPEC §1 and knows nothing of the store.
file(GLOB PLACEKB_GEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_generator STATIC ${PLACEKB_GEN_SOURCES})
target_link_libraries(placekb_generator PUBLIC placekb_base)
