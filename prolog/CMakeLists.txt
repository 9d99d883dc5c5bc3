# The foreign library that placekb.pl loads with use_foreign_library(foreign(placekb4pl)).
# It is written to the build tree's foreign path: build/lib/placekb4pl.so, so that
#   swipl -p library=prolog -p foreign=build/lib
# loads library(placekb) from a build tree. placekb4pl.cpp is its entry point and lists
# what each of the other files holds.
add_library(placekb4pl MODULE
  placekb4pl.cpp
  pl_support.cpp
  store4pl.cpp
  ingest4pl.cpp
  knowrob4pl.cpp
  knowrob_rdf4pl.cpp
  knowrob_join4pl.cpp
  knowrob_poses4pl.cpp
  learn4pl.cpp
  costmap4pl.cpp
  arrangement4pl.cpp)
set_target_properties(placekb4pl PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(placekb4pl PRIVATE ${SWIPL_INCLUDE_DIR})
target_link_libraries(placekb4pl PRIVATE placekb_learner placekb_reasoner placekb_ingest placekb_db)

# Built by pack_install (pack.pl, pack_version 2): `cmake --install` puts the module
# where the pack system looks for it, <pack>/lib/<arch>/.
if(DEFINED ENV{SWIPL_MODULE_DIR})
  set(PLACEKB_PACK_MODULE_DIR "$ENV{SWIPL_MODULE_DIR}")
elseif(DEFINED ENV{PACKSODIR})
  set(PLACEKB_PACK_MODULE_DIR "$ENV{PACKSODIR}")
endif()
if(PLACEKB_PACK_MODULE_DIR)
  install(TARGETS placekb4pl LIBRARY DESTINATION ${CMAKE_SOURCE_DIR}/${PLACEKB_PACK_MODULE_DIR})
endif()
