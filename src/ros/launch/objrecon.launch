<?xml version="1.0"?>
<!-- objrecon_node on a registered RGB-D camera. The default topics are those of the RealSense
     and Azure Kinect drivers with depth aligned to colour; remap them with the *_topic args.
     Outputs: /objects/points (sensor_msgs/PointCloud2), /objects/labels (MarkerArray). -->
<launch>
  <arg name="color_topic" default="/camera/color/image_raw"/>
  <arg name="depth_topic" default="/camera/aligned_depth_to_color/image_raw"/>
  <arg name="info_topic" default="/camera/color/camera_info"/>
  <arg name="segmenter" default="geometric"/>  <!-- geometric | yolact -->
  <arg name="model" default=""/>               <!-- yolact: .yolact file; empty = shipped model -->
  <arg name="score_threshold" default="0.3"/>
  <arg name="depth" default="surface"/>        <!-- raw | recover | surface -->
  <arg name="points" default="stride"/>        <!-- stride | contour | all -->
  <arg name="bcc" default="cluster"/>          <!-- cluster | paper | none -->
  <arg name="lambda" default="2.5"/>
  <arg name="neighbor_fraction" default="0.02"/>
  <arg name="depth_units_per_metre" default="1000"/>  <!-- 16UC1 depth: 1000 = millimetres -->
  <arg name="sync" default="approximate"/>     <!-- approximate | exact -->
  <arg name="queue_size" default="5"/>
  <arg name="threads" default="2"/>
  <arg name="output" default="screen"/>
  <!-- play: a recording (YCB-Video scene, TUM sequence, plain folder) that objrecon_play publishes
       on the three input topics at play_rate Hz; empty = a real camera driver publishes them. -->
  <arg name="play" default=""/>
  <arg name="play_rate" default="5"/>
  <arg name="play_loop" default="false"/>

  <node pkg="objrecon" type="objrecon_node" name="objrecon" output="$(arg output)" required="true">
    <remap from="color/image_raw" to="$(arg color_topic)"/>
    <remap from="depth/image_raw" to="$(arg depth_topic)"/>
    <remap from="color/camera_info" to="$(arg info_topic)"/>
    <param name="segmenter" type="str" value="$(arg segmenter)"/>
    <param name="model" type="str" value="$(arg model)"/>
    <param name="score_threshold" type="double" value="$(arg score_threshold)"/>
    <param name="depth" type="str" value="$(arg depth)"/>
    <param name="points" type="str" value="$(arg points)"/>
    <param name="bcc" type="str" value="$(arg bcc)"/>
    <param name="lambda" type="double" value="$(arg lambda)"/>
    <param name="neighbor_fraction" type="double" value="$(arg neighbor_fraction)"/>
    <param name="depth_units_per_metre" type="double" value="$(arg depth_units_per_metre)"/>
    <param name="sync" type="str" value="$(arg sync)"/>
    <param name="queue_size" type="int" value="$(arg queue_size)"/>
    <param name="threads" type="int" value="$(arg threads)"/>
  </node>

  <node if="$(eval arg('play') != '')" pkg="objrecon" type="objrecon_play" name="objrecon_play"
        output="$(arg output)">
    <remap from="color/image_raw" to="$(arg color_topic)"/>
    <remap from="depth/image_raw" to="$(arg depth_topic)"/>
    <remap from="color/camera_info" to="$(arg info_topic)"/>
    <param name="input" type="str" value="$(arg play)"/>
    <param name="rate" type="double" value="$(arg play_rate)"/>
    <param name="loop" type="bool" value="$(arg play_loop)"/>
  </node>
</launch>
