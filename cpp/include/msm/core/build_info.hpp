#pragma once
#include <string>

namespace msm {
/// Version and optional components compiled into this build, e.g. "msm 0.1.0 (tetgen, openmp)".
std::string build_info();
}  // namespace msm
