file(GLOB PLACEKB_REASONER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_reasoner STATIC ${PLACEKB_REASONER_SOURCES})
target_link_libraries(placekb_reasoner PUBLIC placekb_db)
