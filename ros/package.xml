<?xml version="1.0"?>
<!-- placekb-ros as a ROS package, so that roslaunch finds the node and its launch file
     through ROS_PACKAGE_PATH=BUILD/ros/pkg (ros/CMakeLists.txt copies this there). -->
<package format="2">
  <name>placekb_ros</name>
  <version>0.0.0</version>
  <description>placekb's drop-in for the costmap_learning node (services get_costmap, get_symbolic_location)</description>
  <maintainer email="placekb@localhost">placekb</maintainer>
  <license>MIT</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>geometry_msgs</depend>
</package>
