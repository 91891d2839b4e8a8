#include "msm/core/build_info.hpp"

namespace msm {
std::string build_info() {
  std::string s = "msm 0.1.0 (";
  const char* sep = "";
#ifdef MSM_HAVE_TETGEN
  s += sep; s += "tetgen"; sep = ", ";
#endif
#ifdef MSM_HAVE_OPENMP
  s += sep; s += "openmp"; sep = ", ";
#endif
  s += ")";
  return s;
}
}  // namespace msm
