<?xml version="1.0"?>
<package format="2">
  <name>grasp_transfer_sdf</name>
  <version>0.1.0</version>
  <description>Data of the grasp-transfer project (sdf/), reached by package://grasp_transfer_sdf/ URLs.</description>
  <maintainer email="grasp-transfer@localhost">grasp-transfer developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
