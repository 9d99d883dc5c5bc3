file(GLOB PLACEKB_LEARNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_learner STATIC ${PLACEKB_LEARNER_SOURCES} ${CMAKE_SOURCE_DIR}/db/empty.cpp)
target_link_libraries(placekb_learner PUBLIC placekb_db placekb_reasoner Eigen3::Eigen PkgConfig::CAIRO)
