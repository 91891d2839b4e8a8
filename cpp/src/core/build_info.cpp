#include "msm/core/build_info.hpp"

#ifndef MSM_COMPONENTS
#error "MSM_COMPONENTS is set by CMake (the components this build compiles)"
#endif

namespace msm {
std::string build_info() { return std::string("msm 0.1.0 (") + MSM_COMPONENTS + ")"; }
}  // namespace msm
