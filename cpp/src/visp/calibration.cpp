#include "msm/visp/calibration.hpp"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/vision/vpHandEyeCalibration.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "msm/core/check.hpp"

namespace msm {

namespace {

vpHomogeneousMatrix to_visp(const Eigen::Matrix4d& m) {
  vpHomogeneousMatrix M;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) M[i][j] = m(i, j);
  return M;
}

Eigen::Matrix4d to_eigen(const vpHomogeneousMatrix& M) {
  Eigen::Matrix4d m;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) m(i, j) = M[i][j];
  return m;
}

Eigen::Matrix4d inverse_rigid(const Eigen::Matrix4d& m) {
  Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
  inv.topLeftCorner<3, 3>() = m.topLeftCorner<3, 3>().transpose();
  inv.topRightCorner<3, 1>() = -inv.topLeftCorner<3, 3>() * m.topRightCorner<3, 1>();
  return inv;
}

void check_rigid(const Eigen::Matrix4d& m, const std::string& what) {
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  MSM_CHECK_ARG(m.allFinite(), what, ": a non-finite entry");
  MSM_CHECK_ARG((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0, what,
                ": the rotation is not orthonormal with det +1");
  MSM_CHECK_ARG(m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12), what, ": the last row must be 0 0 0 1");
}

double rotation_angle(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

}  // namespace

EyeToHandResult calibrate_eye_to_hand(const std::vector<Eigen::Matrix4d>& fMe, const std::vector<Eigen::Matrix4d>& cMo,
                                      int min_pairs, double min_rotation) {
  MSM_CHECK_ARG(min_pairs >= 3, "calibration: at least 3 pairs are needed to be asked for, got ", min_pairs);
  MSM_CHECK_ARG(fMe.size() == cMo.size(), "calibration: ", fMe.size(), " arm poses (fMe) but ", cMo.size(),
                " marker poses (cMo)");
  MSM_CHECK_ARG(static_cast<int>(fMe.size()) >= min_pairs, "calibration: ", fMe.size(), " pairs, at least ", min_pairs,
                " are needed (more poses, turned about different axes)");
  for (size_t i = 0; i < fMe.size(); ++i) {
    check_rigid(fMe[i], "calibration: pair " + std::to_string(i) + "'s fMe");
    check_rigid(cMo[i], "calibration: pair " + std::to_string(i) + "'s cMo");
  }
  double widest = 0;  // the largest rotation between two of the arm's poses
  for (size_t i = 0; i < fMe.size(); ++i)
    for (size_t j = i + 1; j < fMe.size(); ++j)
      widest =
          std::max(widest, rotation_angle(fMe[i].topLeftCorner<3, 3>().transpose() * fMe[j].topLeftCorner<3, 3>()));
  MSM_CHECK_ARG(widest >= min_rotation, "calibration: the arm's poses turn by at most ", widest * 180 / M_PI,
                " degrees between them, at least ", min_rotation * 180 / M_PI,
                " are needed (the offsets are not "
                "determined by poses that do not turn)");
  // ViSP's eye-in-hand form: "cMo" := oMc_i, "rMe" := fMe_i, "eMc" := eMo.
  std::vector<vpHomogeneousMatrix> oMc, rMe;
  for (size_t i = 0; i < fMe.size(); ++i) {
    oMc.push_back(to_visp(inverse_rigid(cMo[i])));
    rMe.push_back(to_visp(fMe[i]));
  }
  vpHomogeneousMatrix eMo;
  std::ostringstream chatter;  // vpHandEyeCalibration prints its iterations; our residuals say it
  std::streambuf* const cout = std::cout.rdbuf(chatter.rdbuf());
  int status = -1;
  try {
    status = vpHandEyeCalibration::calibrate(oMc, rMe, eMo);
  } catch (...) {
    std::cout.rdbuf(cout);
    throw;
  }
  std::cout.rdbuf(cout);
  MSM_CHECK_ARG(status == 0, "calibration: vpHandEyeCalibration failed (status ", status,
                "): the poses are degenerate");
  EyeToHandResult r;
  r.eMo = to_eigen(eMo);
  // fMc from every pair, averaged (rotation by the chordal mean, then re-orthonormalised).
  Eigen::Matrix3d Rsum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < fMe.size(); ++i) {
    const Eigen::Matrix4d fMc = fMe[i] * r.eMo * inverse_rigid(cMo[i]);
    Rsum += fMc.topLeftCorner<3, 3>();
    tsum += fMc.topRightCorner<3, 1>();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rsum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) R = svd.matrixU() * Eigen::Vector3d(1, 1, -1).asDiagonal() * svd.matrixV().transpose();
  Eigen::Matrix4d fMc = Eigen::Matrix4d::Identity();
  fMc.topLeftCorner<3, 3>() = R;
  fMc.topRightCorner<3, 1>() = tsum / static_cast<double>(fMe.size());
  r.cMf = inverse_rigid(fMc);
  double p2 = 0, a2 = 0;
  for (size_t i = 0; i < fMe.size(); ++i) {
    const Eigen::Matrix4d predicted = r.cMf * fMe[i] * r.eMo;
    const double dp = (predicted.topRightCorner<3, 1>() - cMo[i].topRightCorner<3, 1>()).norm();
    const double da = rotation_angle(predicted.topLeftCorner<3, 3>().transpose() * cMo[i].topLeftCorner<3, 3>());
    r.position_residuals.push_back(dp);
    r.rotation_residuals.push_back(da);
    p2 += dp * dp;
    a2 += da * da;
  }
  r.rms_position = std::sqrt(p2 / static_cast<double>(fMe.size()));
  r.rms_rotation = std::sqrt(a2 / static_cast<double>(fMe.size()));
  return r;
}

void read_calibration_pairs(const std::string& path, std::vector<Eigen::Matrix4d>& fMe,
                            std::vector<Eigen::Matrix4d>& cMo) {
  std::ifstream in(path);
  MSM_CHECK_ARG(in.good(), "calibration: cannot open '", path, "'");
  std::vector<double> numbers;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream ss(line);
    std::string word;
    while (ss >> word) {
      try {
        size_t used = 0;
        numbers.push_back(std::stod(word, &used));
        MSM_CHECK_ARG(used == word.size(), "");
      } catch (const std::exception&) {
        MSM_CHECK_ARG(false, "calibration: '", path, "':", line_no, ": '", word, "' is not a number");
      }
    }
  }
  MSM_CHECK_ARG(!numbers.empty() && numbers.size() % 32 == 0, "calibration: '", path, "': ", numbers.size(),
                " numbers, expected 32 per pair (fMe then cMo, 4 x 4 each)");
  fMe.clear();
  cMo.clear();
  for (size_t p = 0; p < numbers.size() / 32; ++p) {
    Eigen::Matrix4d a, b;
    for (int k = 0; k < 16; ++k) {
      a(k / 4, k % 4) = numbers[32 * p + static_cast<size_t>(k)];
      b(k / 4, k % 4) = numbers[32 * p + 16 + static_cast<size_t>(k)];
    }
    fMe.push_back(a);
    cMo.push_back(b);
  }
}

void write_transform(const Eigen::Matrix4d& M, const std::string& path, const std::string& comment) {
  std::ofstream out(path);
  MSM_CHECK_ARG(out.good(), "cannot write '", path, "'");
  out.precision(17);
  out << "# " << comment << "\n";
  for (int i = 0; i < 4; ++i) out << M(i, 0) << ' ' << M(i, 1) << ' ' << M(i, 2) << ' ' << M(i, 3) << '\n';
  MSM_CHECK_ARG(out.good(), "writing '", path, "' failed");
}

}  // namespace msm
