file(GLOB PLACEKB_LEARNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(placekb_learner STATIC ${PLACEKB_LEARNER_SOURCES})
target_link_libraries(placekb_learner PUBLIC placekb_db Eigen3::Eigen)
# cairo's headers only: the library is loaded on first use (base/dynlib.h).
target_include_directories(placekb_learner PRIVATE ${CAIRO_INCLUDE_DIRS})
target_link_libraries(placekb_learner PUBLIC Threads::Threads)
# The hot loops (silhouette distances, E-step) call sqrt/exp; without errno semantics GCC
# can vectorise them. No -ffast-math: results must stay IEEE-exact for the sklearn checks.
set_source_files_properties(silhouette.cpp gmm.cpp kmeans.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-O3")
