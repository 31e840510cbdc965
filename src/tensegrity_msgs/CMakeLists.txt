cmake_minimum_required(VERSION 3.8)
project(tensegrity_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/MuscleSensors.msg"
  "msg/MuscleForces.msg"
  "msg/Demand.msg"
  "msg/ValveCommand.msg"
  "msg/ControllerState.msg"
  "msg/ValveState.msg"
  "msg/PredictionError.msg"
  "msg/StructureState.msg"
  "msg/AirUse.msg"
  "srv/FormFind.srv"
  "srv/SetValves.srv"
  "srv/Kinematics.srv"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
