file(GLOB PLACEKB_DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_db STATIC ${PLACEKB_DB_SOURCES})
target_link_libraries(placekb_db PUBLIC placekb_base PkgConfig::SQLITE3 fmt::fmt Threads::Threads)
