# One executable per apps/<name>.cpp, linked to the msm libraries that exist.
file(GLOB _apps CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_src ${_apps})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE msm::core)
  install(TARGETS ${_name} RUNTIME DESTINATION bin)
endforeach()
