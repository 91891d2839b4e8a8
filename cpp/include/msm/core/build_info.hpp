#pragma once
#include <string>

namespace msm {
/// Version and every component compiled into this build (the libraries and the optional
/// packages: cell, visp, pcl, tetgen, cholmod, openmp, proxsuite, the Viper drivers), e.g.
/// "msm 0.1.0 (core, proxsuite, cell, visp, pcl, tetgen, cholmod, openmp)".
std::string build_info();
}  // namespace msm
