file(GLOB PLACEKB_INGEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_ingest STATIC ${PLACEKB_INGEST_SOURCES} ${CMAKE_SOURCE_DIR}/db/empty.cpp)
target_link_libraries(placekb_ingest PUBLIC placekb_db simdjson::simdjson PkgConfig::RAPTOR2)
