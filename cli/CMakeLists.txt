# Every cmd_*.cpp registers its subcommand through cli/command.h, so adding a command
# never touches main.cpp.
file(GLOB PLACEKB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(placekb ${PLACEKB_CLI_SOURCES})
target_link_libraries(placekb PRIVATE placekb_learner placekb_reasoner placekb_ingest placekb_db
  placekb_generator fmt::fmt)
target_compile_definitions(placekb PRIVATE
  PLACEKB_SOURCE_DIR="${CMAKE_SOURCE_DIR}" PLACEKB_BUILD_DIR="${CMAKE_BINARY_DIR}" PLACEKB_SWIPL="${SWIPL}")
set_target_properties(placekb PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
