// msm_calibrate PAIRS.txt --out cMf.txt: eye-to-hand calibration of one arm (the camera
// fixed, a marker on the arm's effector) from recorded pairs (fMe, cMo), with ViSP's
// vpHandEyeCalibration; writes cMf as robots.arms[].base_file reads it and prints eMo and
// the residuals.
// msm_calibrate --simulate CONFIG.yaml --arm I [--poses N] [--noise M RAD] --out PAIRS.txt:
// a simulated session: arm I of CONFIG (robots.type viper) moved through N poses, the
// simulated camera seeing a marker 5 cm out on its effector.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#ifdef MSM_HAVE_VISP
#include <fstream>

#include "msm/cell/config.hpp"
#include "msm/core/check.hpp"
#include "msm/sim/world.hpp"
#include "msm/visp/arms.hpp"
#include "msm/visp/calibration.hpp"
#include "msm/visp/servo.hpp"
#endif

namespace {
int usage(FILE* f) {
  std::fprintf(f,
               "usage: msm_calibrate PAIRS.txt --out cMf.txt\n"
               "       msm_calibrate --simulate CONFIG.yaml --arm I [--poses N] [--noise M RAD] --out PAIRS.txt\n"
               "  PAIRS.txt: per pair the 16 numbers of fMe then the 16 of cMo (rows, '#' comments).\n"
               "  Exit status: 0 done, 2 bad usage or input (one line naming it).\n");
  return f == stdout ? 0 : 2;
}
}  // namespace

int main(int argc, char** argv) {
#ifndef MSM_HAVE_VISP
  (void)argc;
  (void)argv;
  std::fprintf(stderr, "msm_calibrate: built without ViSP (configure with -DMSM_WITH_VISP=ON)\n");
  return 2;
#else
  std::string input, out, simulate;
  int arm = 0, poses = 12;
  double noise_m = 0.0005, noise_rad = 0.002;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") return usage(stdout);
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--simulate" && i + 1 < argc) {
      simulate = argv[++i];
    } else if (a == "--arm" && i + 1 < argc) {
      arm = std::stoi(argv[++i]);
    } else if (a == "--poses" && i + 1 < argc) {
      poses = std::stoi(argv[++i]);
    } else if (a == "--noise" && i + 2 < argc) {
      noise_m = std::stod(argv[++i]);
      noise_rad = std::stod(argv[++i]);
    } else if (!a.empty() && a[0] != '-' && input.empty()) {
      input = a;
    } else {
      std::fprintf(stderr, "msm_calibrate: unexpected argument '%s'\n", a.c_str());
      return usage(stderr);
    }
  }
  if (out.empty() || (input.empty() == simulate.empty())) return usage(stderr);
  try {
    if (!simulate.empty()) {
      msm::register_visp_stages();
      const msm::CellConfig c = msm::load_config(simulate);
      MSM_CHECK_ARG(c.robot == "viper" && arm >= 0 && arm < static_cast<int>(c.arms.size()), "--simulate: '", simulate,
                    "' has ", c.arms.size(), " arms (robots.type viper), arm ", arm, " asked");
      const msm::Cell cell = msm::build_cell(c);
      const msm::ViperArms arms(std::make_shared<msm::KinematicTools>(cell.world), c.arms, c.tools, cell.clock.period(),
                                c.max_joint_speed);
      Eigen::Matrix4d eMo = Eigen::Matrix4d::Identity();
      eMo.topRightCorner<3, 1>() << 0.05, 0.0, 0.1;  // a marker 5 cm out, 10 cm along the flange
      std::vector<Eigen::Matrix4d> fMe, cMo;
      arms.calibration_session(arm, eMo, poses, noise_m, noise_rad, 1, fMe, cMo);
      std::ofstream f(out);
      MSM_CHECK_ARG(f.good(), "cannot write '", out, "'");
      f.precision(17);
      f << "# " << poses << " pairs (fMe, then cMo) of arm " << arm << " of " << simulate << ", noise " << noise_m
        << " m, " << noise_rad << " rad\n";
      for (size_t k = 0; k < fMe.size(); ++k) {
        for (const Eigen::Matrix4d* M : {&fMe[k], &cMo[k]})
          for (int i = 0; i < 4; ++i) f << (*M)(i, 0) << ' ' << (*M)(i, 1) << ' ' << (*M)(i, 2) << ' ' << (*M)(i, 3) << '\n';
        f << '\n';
      }
      std::printf("%d pairs written to %s (true cMf: the config's base of arm %d)\n", poses, out.c_str(), arm);
      return 0;
    }
    std::vector<Eigen::Matrix4d> fMe, cMo;
    msm::read_calibration_pairs(input, fMe, cMo);
    const msm::EyeToHandResult r = msm::calibrate_eye_to_hand(fMe, cMo);
    msm::write_transform(r.cMf, out, "cMf from " + std::to_string(fMe.size()) + " pairs of " + input +
                                         " (msm_calibrate); rms residual " + std::to_string(1e3 * r.rms_position) +
                                         " mm, " + std::to_string(r.rms_rotation * 180 / 3.14159265358979) + " deg");
    std::printf("cMf written to %s\neMo translation: %.6f %.6f %.6f m\nresiduals: rms %.3f mm, %.4f deg over %zu pairs\n",
                out.c_str(), r.eMo(0, 3), r.eMo(1, 3), r.eMo(2, 3), 1e3 * r.rms_position,
                r.rms_rotation * 180 / 3.14159265358979, fMe.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "msm_calibrate: error: %s\n", e.what());
    return 2;
  }
#endif
}
