find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB _binding_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core ${_binding_srcs})
target_link_libraries(_core PRIVATE msm::core msm::cell $<TARGET_NAME_IF_EXISTS:msm::visp> $<TARGET_NAME_IF_EXISTS:msm::pcl>)
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS _core LIBRARY DESTINATION msmpy)
