<?xml version="1.0"?>
<package format="2">
  <name>yaw_drake</name>
  <version>0.1.0</version>
  <description>SDF models of the yaw-drake rudder control linkage.</description>
  <maintainer email="yaw-drake@example.org">yaw-drake</maintainer>
  <license>MIT</license>
</package>
