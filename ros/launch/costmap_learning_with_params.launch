<!-- placekb's equivalent of costmap_learning's costmap_learning_with_params.launch:
     one node serving /get_costmap and /get_symbolic_location. The reference's params
     name its CSV and columns; here the store holds what was learned from it (placekb
     import-csv, then placekb learn). Start it with the build's package directory on
     ROS_PACKAGE_PATH (README, section ROS); roslaunch starts a master when none runs:
       roslaunch placekb_ros costmap_learning_with_params.launch db:=/path/to/thesis.db -->
<launch>
  <arg name="db" default="$(env PWD)/placekb.db" doc="the placekb store (opened read-only)"/>
  <arg name="model" default="thesis" doc="the placement model: thesis (SPEC section 5)"/>
  <arg name="name" default="learning_vr" doc="the node's name"/>
  <node pkg="placekb_ros" type="placekb-ros" name="$(arg name)" output="screen" required="true">
    <param name="db" value="$(arg db)"/>
    <param name="model" value="$(arg model)"/>
  </node>
</launch>
