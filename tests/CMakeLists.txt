find_package(GTest REQUIRED)
include(GoogleTest)

# tests/cpp/<area>/test_*.cpp -> one GoogleTest binary per area.
file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*)
foreach(_dir ${_areas})
  if(IS_DIRECTORY ${_dir})
    get_filename_component(_area ${_dir} NAME)
    file(GLOB _srcs CONFIGURE_DEPENDS ${_dir}/test_*.cpp)
    if(_area STREQUAL "visp" AND NOT TARGET msm_visp)
      set(_srcs "")  # the ViSP stages' tests: only with ViSP
    endif()
    if(_area STREQUAL "pcl" AND NOT TARGET msm_pcl)
      set(_srcs "")  # the PCL stages' tests: only with PCL
    endif()
    if(_srcs)
      add_executable(test_${_area} ${_srcs})
      target_include_directories(test_${_area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
      target_compile_definitions(test_${_area} PRIVATE MSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      target_link_libraries(test_${_area} PRIVATE msm::core $<TARGET_NAME_IF_EXISTS:msm::cell>
                            $<TARGET_NAME_IF_EXISTS:msm::visp> $<TARGET_NAME_IF_EXISTS:msm::pcl> GTest::gmock
                            GTest::gtest_main)
      if(_area STREQUAL "cell")  # reads the HDF5 logs back; tests the cell's internal stop_signals.hpp
        target_include_directories(test_${_area} PRIVATE ${HDF5_C_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/cpp/src/cell)
        target_link_libraries(test_${_area} PRIVATE ${HDF5_C_LIBRARIES})
      endif()
      gtest_discover_tests(test_${_area} PROPERTIES LABELS cpp DISCOVERY_TIMEOUT 60)
    endif()
  endif()
endforeach()

# pytest, registered so that one `ctest` runs everything; needs the msmpy package installed
# in the interpreter CMake found (scripts/setup.sh does this).
if(MSM_BUILD_PYTHON)
  add_test(NAME pytest COMMAND ${Python_EXECUTABLE} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(pytest PROPERTIES LABELS python)
endif()
