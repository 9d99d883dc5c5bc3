file(GLOB PLACEKB_DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER PLACEKB_DB_SOURCES EXCLUDE REGEX "empty.cpp$")
add_library(placekb_db STATIC ${PLACEKB_DB_SOURCES})
target_link_libraries(placekb_db PUBLIC PkgConfig::SQLITE3 fmt::fmt Threads::Threads ${CMAKE_DL_LIBS})
