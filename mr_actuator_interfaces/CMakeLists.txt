cmake_minimum_required(VERSION 3.16)
project(mr_actuator_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "action/Calibrate.action"
  DEPENDENCIES action_msgs)

# The ROS 2 wheels on PyPI export the Python include path of the machine that built them
# (/opt/python/...): an imported target's include directory that does not exist here is replaced
# by this interpreter's. On a ROS install every path exists and nothing changes.
get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target IN LISTS _imported)
  get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _dirs)
    continue()
  endif()
  set(_kept "")
  set(_missing FALSE)
  foreach(_dir IN LISTS _dirs)
    if(_dir MATCHES "^/" AND NOT EXISTS "${_dir}")
      set(_missing TRUE)
    else()
      list(APPEND _kept "${_dir}")
    endif()
  endforeach()
  if(_missing)
    list(APPEND _kept ${Python3_INCLUDE_DIRS})
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
