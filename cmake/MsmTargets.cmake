# msm_add_library(<area> DEPS <targets...>): one library per DESIGN.md box, built from
# cpp/src/<area>/*.cpp, exported as msm::<area>. A box with no sources yet is skipped, so
# later work only adds files.
function(msm_add_library area)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/src/${area}/*.cpp)
  if(NOT _srcs)
    message(STATUS "msm::${area}: no sources yet, target not created")
    return()
  endif()
  add_library(msm_${area} ${_srcs})
  add_library(msm::${area} ALIAS msm_${area})
  set_target_properties(msm_${area} PROPERTIES EXPORT_NAME ${area} OUTPUT_NAME msm_${area})
  target_include_directories(msm_${area} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include> $<INSTALL_INTERFACE:include>)
  # msm_compile_options is PUBLIC: every TU that shares Eigen types with libmsm must use the
  # same -march, or fixed-size Eigen types disagree on alignment.
  target_link_libraries(msm_${area} PUBLIC ${ARG_DEPS} msm_compile_options PRIVATE ${ARG_PRIVATE_DEPS})
  if(NOT SKBUILD)
    install(TARGETS msm_${area} EXPORT msmTargets)
  endif()
endfunction()

add_library(msm_compile_options INTERFACE)
target_compile_options(msm_compile_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>
  # GCC 12 reports false positives inside its own AVX-512 intrinsics used by Eigen.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>
  # `omp simd` hints in the kernels (no OpenMP runtime needed).
  $<$<CXX_COMPILER_ID:GNU,Clang>:-fopenmp-simd>
  # sqrt need not set errno: lets the compiler inline and vectorise it.
  $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>
  # Hidden symbols: an executable that exports its Eigen instantiations (compiled with
  # -march=native, up to 64-byte alignment and Eigen's own aligned malloc) lets them preempt
  # the generic ones of a shared library such as PCL's, whose memory they then free wrongly
  # (a heap corruption in PCL's RANSAC, seen with msm_build_model).
  $<$<CXX_COMPILER_ID:GNU,Clang>:-fvisibility=hidden -fvisibility-inlines-hidden>)
if(MSM_NATIVE_ARCH)
  target_compile_options(msm_compile_options INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-march=native>)
endif()
if(NOT SKBUILD)
  install(TARGETS msm_compile_options EXPORT msmTargets)
endif()
