# One library per DESIGN.md box. Lower boxes never link higher ones.
set(_core_private "")
if(MSM_WITH_TETGEN)
  list(APPEND _core_private ${TETGEN_LIBRARY})
endif()
if(MSM_WITH_OPENMP AND OpenMP_CXX_FOUND)
  list(APPEND _core_private OpenMP::OpenMP_CXX)
endif()
if(MSM_WITH_CHOLMOD)
  list(APPEND _core_private ${CHOLMOD_LIBRARY})
endif()
msm_add_library(core DEPS Eigen3::Eigen PRIVATE_DEPS ${_core_private})
# core is built from the stages that need Eigen only, in their layer order:
# cpp/src/{model,jacobian,estimation,sensor,perception,features,controller,safety,robots}.
set(_core_areas model jacobian estimation sensor perception features controller safety robots)
set(_model_srcs "")
foreach(_a ${_core_areas})
  file(GLOB _s CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/src/${_a}/*.cpp)
  list(APPEND _model_srcs ${_s})
endforeach()
target_sources(msm_core PRIVATE ${_model_srcs})
# The component list in build_info.cpp alone (a change rebuilds one file).
set_source_files_properties(${PROJECT_SOURCE_DIR}/cpp/src/core/build_info.cpp PROPERTIES
                            COMPILE_DEFINITIONS "MSM_COMPONENTS=\"${MSM_COMPONENTS_TEXT}\"")
# ProxQP's headers (header-only) for cpp/src/controller/mpc.cpp; nothing of it is exported.
target_include_directories(msm_core SYSTEM PRIVATE
                           $<BUILD_INTERFACE:$<TARGET_PROPERTY:proxsuite::proxsuite,INTERFACE_INCLUDE_DIRECTORIES>>)
if(MSM_WITH_TETGEN)
  target_include_directories(msm_core PRIVATE ${TETGEN_INCLUDE_DIR})
  target_compile_definitions(msm_core PUBLIC MSM_HAVE_TETGEN=1 PRIVATE TETLIBRARY)
endif()
if(MSM_WITH_OPENMP AND OpenMP_CXX_FOUND)
  target_compile_definitions(msm_core PRIVATE MSM_HAVE_OPENMP=1)
endif()
if(MSM_WITH_CHOLMOD)
  # CHOLMOD's header in the one file that factorises (cpp/src/model/stiffness.cpp).
  target_include_directories(msm_core SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_compile_definitions(msm_core PRIVATE MSM_HAVE_CHOLMOD=1)
endif()

if(MSM_BUILD_CELL)
  set(_cell_private yaml-cpp ${HDF5_C_LIBRARIES} nlohmann_json::nlohmann_json)
  if(MSM_WITH_OPENMP AND OpenMP_CXX_FOUND)
    list(APPEND _cell_private OpenMP::OpenMP_CXX)  # the FEM plant's force pass
  endif()
  msm_add_library(cell DEPS msm::core PRIVATE_DEPS ${_cell_private})
  # cell: the wiring, with the log and the simulated world (sim/, the only holder of the truth).
  file(GLOB _log_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/src/log/*.cpp ${PROJECT_SOURCE_DIR}/cpp/src/sim/*.cpp)
  target_sources(msm_cell PRIVATE ${_log_srcs})
  target_include_directories(msm_cell PRIVATE ${HDF5_C_INCLUDE_DIRS})
  if(MSM_WITH_OPENMP AND OpenMP_CXX_FOUND)
    target_compile_definitions(msm_cell PRIVATE MSM_HAVE_OPENMP=1)
  endif()
endif()

# visp: the ViSP part, a plugin of the cell: its stages register in the cell's registries
# (register_visp_stages). ViSP's headers are in msm/visp/feature.hpp and cpp/src/visp only.
if(MSM_WITH_VISP AND MSM_BUILD_CELL)
  msm_add_library(visp DEPS msm::core msm::cell ${VISP_LIBRARIES})
  if(TARGET msm_visp)
    target_include_directories(msm_visp SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
    target_compile_definitions(msm_visp PUBLIC MSM_HAVE_VISP=1)
    if(MSM_APRILTAG)
      target_link_libraries(msm_visp PRIVATE apriltag::apriltag)
      target_compile_definitions(msm_visp PRIVATE MSM_HAVE_APRILTAG=1)
    endif()
  endif()
endif()
# pcl: the PCL part, a plugin of the cell like visp: perception.type cloud registers in the
# cell's registry (register_pcl_stages). PCL's headers are in cpp/src/pcl only.
if(MSM_WITH_PCL AND MSM_BUILD_CELL)
  msm_add_library(pcl DEPS msm::core msm::cell PRIVATE_DEPS ${PCL_COMMON_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_IO_LIBRARIES}
                  ${PCL_SEARCH_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_FEATURES_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES}
                  ${PCL_SEGMENTATION_LIBRARIES} ${PCL_SURFACE_LIBRARIES})
  if(TARGET msm_pcl)
    target_include_directories(msm_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_compile_definitions(msm_pcl PUBLIC MSM_HAVE_PCL=1 PRIVATE ${PCL_DEFINITIONS})
    # The one file that calls PCL, compiled as PCL is (generic x86-64, Eigen's 16-byte
    # alignment): cpp/src/pcl/pcl_bridge.hpp says why.
    set_source_files_properties(${PROJECT_SOURCE_DIR}/cpp/src/pcl/pcl_bridge.cpp PROPERTIES
                                COMPILE_DEFINITIONS "EIGEN_MAX_ALIGN_BYTES=16;EIGEN_MAX_STATIC_ALIGN_BYTES=16"
                                COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-march=x86-64;-mtune=generic>")
  endif()
endif()
