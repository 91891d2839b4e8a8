# One executable per apps/<name>.cpp (target app_<name>, file <name>), linked to the msm
# libraries that exist.
file(GLOB _apps CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_src ${_apps})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(app_${_name} ${_src})
  set_target_properties(app_${_name} PROPERTIES OUTPUT_NAME ${_name})
  target_link_libraries(app_${_name} PRIVATE msm::core $<TARGET_NAME_IF_EXISTS:msm::cell> $<TARGET_NAME_IF_EXISTS:msm::visp> $<TARGET_NAME_IF_EXISTS:msm::pcl>)
  install(TARGETS app_${_name} RUNTIME DESTINATION bin)
endforeach()
