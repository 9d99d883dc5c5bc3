# examples/ holds sample episodes, the demonstration generator's sources live in
# examples/generator (linked into the CLI as `placekb generate`) and the Prolog planner.
file(GLOB PLACEKB_GEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/generator/*.cpp)
if(PLACEKB_GEN_SOURCES)
  add_library(placekb_generator STATIC ${PLACEKB_GEN_SOURCES})
  target_link_libraries(placekb_generator PUBLIC fmt::fmt placekb_db)
endif()
