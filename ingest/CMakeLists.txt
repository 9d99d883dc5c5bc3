file(GLOB PLACEKB_INGEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_ingest STATIC ${PLACEKB_INGEST_SOURCES})
target_link_libraries(placekb_ingest PUBLIC placekb_db simdjson::simdjson)
# raptor2's headers only: the library is loaded on first use (base/dynlib.h).
target_include_directories(placekb_ingest PRIVATE ${RAPTOR2_INCLUDE_DIRS})
