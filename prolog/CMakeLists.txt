# The foreign library that placekb.pl loads with use_foreign_library(foreign(placekb4pl)).
# It is written next to placekb.pl's expected foreign path in the build tree: build/lib/placekb4pl.so
file(GLOB PLACEKB_PL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(PLACEKB_PL_SOURCES)
  add_library(placekb4pl MODULE ${PLACEKB_PL_SOURCES})
  set_target_properties(placekb4pl PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  target_include_directories(placekb4pl PRIVATE ${SWIPL_INCLUDE_DIR})
  target_link_libraries(placekb4pl PRIVATE placekb_learner placekb_reasoner placekb_ingest placekb_db)
  if(TARGET placekb_generator)
    target_link_libraries(placekb4pl PRIVATE placekb_generator)
  endif()
endif()
