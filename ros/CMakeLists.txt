# placekb-ros (SPEC §10): the optional ROS 1 node, built with -DPLACEKB_ROS=ON (`make ros`)
# against Debian's ROS packages (scripts/install-deps.sh ros). No catkin: the C++ message
# headers are generated here with gencpp from srv/*.srv, and roscpp comes via pkg-config.
#
# Outputs, in ${CMAKE_CURRENT_BINARY_DIR}:
#   pkg/placekb_ros/          a ROS package directory (package.xml, the launch file, the
#                             placekb-ros executable) for roslaunch via ROS_PACKAGE_PATH
#   gen/costmap_learning/*.h  the generated message headers
#   placekb-ros-bench         the in-process answer timed without ROS (bench/ros.sh)

pkg_check_modules(ROSCPP REQUIRED IMPORTED_TARGET roscpp geometry_msgs)

# The generator and its templates, from the python3-gencpp package's file list.
execute_process(COMMAND dpkg -L python3-gencpp OUTPUT_VARIABLE _gencpp_files
                ERROR_QUIET RESULT_VARIABLE _dpkg_rc)
string(REGEX MATCH "[^\n]*/gen_cpp\\.py" GENCPP_SCRIPT "${_gencpp_files}")
string(REGEX MATCH "[^\n]*/msg\\.h\\.template" _gencpp_template "${_gencpp_files}")
if(NOT GENCPP_SCRIPT OR NOT _gencpp_template)
  message(FATAL_ERROR "placekb-ros: gencpp not found (dpkg -L python3-gencpp); "
                      "run scripts/install-deps.sh ros")
endif()
get_filename_component(GENCPP_TEMPLATES "${_gencpp_template}" DIRECTORY)
# Debian's python3 modules (genmsg, gencpp), not a python3 that may come first on PATH.
find_program(PLACEKB_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(GEOMETRY_MSGS_DIR /usr/share/geometry_msgs/msg)
set(STD_MSGS_DIR /usr/share/std_msgs/msg)
foreach(_d ${GEOMETRY_MSGS_DIR} ${STD_MSGS_DIR})
  if(NOT IS_DIRECTORY ${_d})
    message(FATAL_ERROR "placekb-ros: ${_d} missing; run scripts/install-deps.sh ros")
  endif()
endforeach()

set(_srv_dir ${CMAKE_CURRENT_SOURCE_DIR}/srv)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(_headers)
foreach(_srv GetCostmap GetSymbolicLocation)
  set(_out ${_gen_dir}/costmap_learning/${_srv}.h ${_gen_dir}/costmap_learning/${_srv}Request.h
           ${_gen_dir}/costmap_learning/${_srv}Response.h)
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${PLACEKB_ROS_PYTHON} ${GENCPP_SCRIPT} ${_srv_dir}/${_srv}.srv -p costmap_learning
            -o ${_gen_dir}/costmap_learning -e ${GENCPP_TEMPLATES}
            -I costmap_learning:${_srv_dir} -I geometry_msgs:${GEOMETRY_MSGS_DIR}
            -I std_msgs:${STD_MSGS_DIR}
    DEPENDS ${_srv_dir}/${_srv}.srv ${GENCPP_SCRIPT}
    COMMENT "gencpp costmap_learning/${_srv}"
    VERBATIM)
  list(APPEND _headers ${_out})
endforeach()
add_custom_target(placekb_ros_messages DEPENDS ${_headers})

# The answers without ROS (ros/answers.h).
add_library(placekb_ros_answers STATIC answers.cpp)
target_link_libraries(placekb_ros_answers PUBLIC placekb_learner placekb_db placekb_base)

set(_pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/pkg/placekb_ros)
add_executable(placekb-ros learning_vr.cpp ${_headers})
add_dependencies(placekb-ros placekb_ros_messages)
target_include_directories(placekb-ros SYSTEM PRIVATE ${_gen_dir})
target_link_libraries(placekb-ros PRIVATE placekb_ros_answers PkgConfig::ROSCPP)
# roscpp 1.15's serialization needs std::allocator::rebind, gone in C++20; the node's one
# file is C++17 and sees the core only through ros/answers.h.
set_target_properties(placekb-ros PROPERTIES CXX_STANDARD 17 RUNTIME_OUTPUT_DIRECTORY ${_pkg_dir})
configure_file(package.xml ${_pkg_dir}/package.xml COPYONLY)
configure_file(launch/costmap_learning_with_params.launch
               ${_pkg_dir}/launch/costmap_learning_with_params.launch COPYONLY)

add_executable(placekb-ros-bench bench_inprocess.cpp)
target_link_libraries(placekb-ros-bench PRIVATE placekb_ros_answers)
