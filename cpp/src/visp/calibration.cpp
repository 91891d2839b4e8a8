#include "msm/visp/calibration.hpp"

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoint.h>
#include <visp3/imgproc/vpImgproc.h>
#include <visp3/vision/vpHandEyeCalibration.h>
#include <visp3/vision/vpPose.h>

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "conversions.hpp"
#include "marker_image.hpp"
#include "msm/core/check.hpp"
#include "msm/model/model.hpp"
#include "tag_target.hpp"

namespace msm {

namespace {

using detail::to_eigen;
using detail::to_visp;

/// The standard output silenced in its scope, std::cout and the C stdout (file descriptor 1)
/// alike: ViSP's hand-eye calibration and planar pose print debug lines there ("Rotation and
/// translation after VVS", by printf), which msm_calibrate's own output is not.
class QuietCout {
 public:
  QuietCout() : saved_(std::cout.rdbuf(sink_.rdbuf())) {
    std::fflush(stdout);
    saved_fd_ = ::dup(1);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_fd_ >= 0 && null >= 0) ::dup2(null, 1);
    if (null >= 0) ::close(null);
  }
  ~QuietCout() {
    std::fflush(stdout);
    if (saved_fd_ >= 0) {
      ::dup2(saved_fd_, 1);
      ::close(saved_fd_);
    }
    std::cout.rdbuf(saved_);
  }
  QuietCout(const QuietCout&) = delete;
  QuietCout& operator=(const QuietCout&) = delete;

 private:
  std::ostringstream sink_;
  std::streambuf* saved_;
  int saved_fd_ = -1;
};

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

namespace {

/// The mean of rigid transforms: the rotations' chordal mean (their sum's nearest rotation),
/// the translations' mean.
Eigen::Matrix4d mean_transform(const std::vector<Eigen::Matrix4d>& M) {
  Eigen::Matrix3d Rsum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
  for (const Eigen::Matrix4d& m : M) {
    Rsum += m.topLeftCorner<3, 3>();
    tsum += m.topRightCorner<3, 1>();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rsum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) R = svd.matrixU() * Eigen::Vector3d(1, 1, -1).asDiagonal() * svd.matrixV().transpose();
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = R;
  out.topRightCorner<3, 1>() = tsum / static_cast<double>(M.size());
  return out;
}

/// Per pair, the distance and the angle between a predicted and a measured pose, and their rms.
void residuals(const std::vector<Eigen::Matrix4d>& predicted, const std::vector<Eigen::Matrix4d>& measured,
               std::vector<double>& position, std::vector<double>& rotation, double& rms_position,
               double& rms_rotation) {
  double p2 = 0, a2 = 0;
  for (size_t i = 0; i < predicted.size(); ++i) {
    const double dp = (predicted[i].topRightCorner<3, 1>() - measured[i].topRightCorner<3, 1>()).norm();
    const double da =
        rotation_angle(predicted[i].topLeftCorner<3, 3>().transpose() * measured[i].topLeftCorner<3, 3>());
    position.push_back(dp);
    rotation.push_back(da);
    p2 += dp * dp;
    a2 += da * da;
  }
  rms_position = std::sqrt(p2 / static_cast<double>(predicted.size()));
  rms_rotation = std::sqrt(a2 / static_cast<double>(predicted.size()));
}

}  // namespace

namespace {

/// ViSP's fit of the pairs `use`, fMc averaged over them, their residuals (in `use`'s order);
/// std::runtime_error when ViSP fails.
EyeToHandResult fit_pairs(const std::vector<Eigen::Matrix4d>& fMe, const std::vector<Eigen::Matrix4d>& cMo,
                          const std::vector<int>& use) {
  // ViSP's eye-in-hand form: "cMo" := oMc_i, "rMe" := fMe_i, "eMc" := eMo.
  std::vector<vpHomogeneousMatrix> oMc, rMe;
  for (int i : use) {
    oMc.push_back(to_visp(inverse_rigid(cMo[static_cast<size_t>(i)])));
    rMe.push_back(to_visp(fMe[static_cast<size_t>(i)]));
  }
  vpHomogeneousMatrix eMo;
  int status = -1;
  {
    const QuietCout quiet;  // vpHandEyeCalibration prints its iterations; our residuals say it
    status = vpHandEyeCalibration::calibrate(oMc, rMe, eMo);
  }
  if (status != 0) throw std::runtime_error(detail::concat("vpHandEyeCalibration failed (status ", status, ")"));
  EyeToHandResult r;
  r.eMo = to_eigen(eMo);
  std::vector<Eigen::Matrix4d> fMc, predicted, measured;
  for (int i : use) fMc.push_back(fMe[static_cast<size_t>(i)] * r.eMo * inverse_rigid(cMo[static_cast<size_t>(i)]));
  r.cMf = inverse_rigid(mean_transform(fMc));
  for (int i : use) {
    predicted.push_back(r.cMf * fMe[static_cast<size_t>(i)] * r.eMo);
    measured.push_back(cMo[static_cast<size_t>(i)]);
  }
  residuals(predicted, measured, r.position_residuals, r.rotation_residuals, r.rms_position, r.rms_rotation);
  return r;
}

/// When the fit of every pair failed: the best fit (lowest rms) with one pair left out, that
/// pair an outlier; refused (std::invalid_argument) when every such fit fails too.
EyeToHandResult fit_leaving_one_out(const std::vector<Eigen::Matrix4d>& fMe, const std::vector<Eigen::Matrix4d>& cMo,
                                    const std::vector<int>& use, const std::string& why) {
  EyeToHandResult best;
  best.rms_position = std::numeric_limits<double>::infinity();
  for (int left : use) {
    std::vector<int> rest;
    for (int i : use)
      if (i != left) rest.push_back(i);
    try {
      EyeToHandResult r = fit_pairs(fMe, cMo, rest);
      if (r.rms_position < best.rms_position) {
        best = r;
        best.outliers = {left};
      }
    } catch (const std::runtime_error&) {
    }
  }
  MSM_CHECK_ARG(std::isfinite(best.rms_position), "calibration: ", why,
                " with every pair and with any one left out: the poses are degenerate");
  return best;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// The pair of `use` (r's residuals in its order) farthest beyond 4 times the median
/// residual (and beyond 3 mm or 1 degree, what a good 4-dot pose at 0.6 m misses by), or -1.
int outlier(const EyeToHandResult& r, const std::vector<int>& use) {
  const double p = std::max(4 * median(r.position_residuals), 3e-3);
  const double a = std::max(4 * median(r.rotation_residuals), M_PI / 180);
  int worst = -1;
  double score = 1;
  for (size_t k = 0; k < use.size(); ++k) {
    const double s = std::max(r.position_residuals[k] / p, r.rotation_residuals[k] / a);
    if (s > score) {
      score = s;
      worst = use[k];
    }
  }
  return worst;
}

/// A pair whose pose was measured wrong (a planar target's pose flipped: 148 mm of base error
/// from one of 25 images) pulls the fit: the worst pair, while it is an outlier, is left out
/// of `use` and the rest fitted again into r, up to a quarter of the pairs.
void without_outliers(const std::vector<Eigen::Matrix4d>& fMe, const std::vector<Eigen::Matrix4d>& cMo, int min_pairs,
                      std::vector<int>& use, EyeToHandResult& r) {
  const int n = static_cast<int>(fMe.size());
  for (;;) {
    const int worst = outlier(r, use);
    if (worst < 0 || static_cast<int>(use.size()) <= min_pairs || 4 * (static_cast<int>(r.outliers.size()) + 1) > n)
      return;
    std::vector<int> rest = use;
    rest.erase(std::find(rest.begin(), rest.end(), worst));
    EyeToHandResult next;
    try {
      next = fit_pairs(fMe, cMo, rest);
    } catch (const std::runtime_error&) {
      return;
    }
    next.outliers = r.outliers;
    next.outliers.push_back(worst);
    use = rest;
    r = next;
  }
}

/// Every pair's residual against the fit r (the outliers' too), the rms over the pairs of `use`.
void every_residual(const std::vector<Eigen::Matrix4d>& fMe, const std::vector<Eigen::Matrix4d>& cMo,
                    const std::vector<int>& use, EyeToHandResult& r) {
  std::sort(r.outliers.begin(), r.outliers.end());
  std::vector<Eigen::Matrix4d> predicted;
  for (const Eigen::Matrix4d& f : fMe) predicted.push_back(r.cMf * f * r.eMo);
  r.position_residuals.clear();
  r.rotation_residuals.clear();
  residuals(predicted, cMo, r.position_residuals, r.rotation_residuals, r.rms_position, r.rms_rotation);
  double p2 = 0, a2 = 0;
  for (int i : use) {
    p2 += std::pow(r.position_residuals[static_cast<size_t>(i)], 2);
    a2 += std::pow(r.rotation_residuals[static_cast<size_t>(i)], 2);
  }
  r.rms_position = std::sqrt(p2 / static_cast<double>(use.size()));
  r.rms_rotation = std::sqrt(a2 / static_cast<double>(use.size()));
}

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
  const int n = static_cast<int>(fMe.size());
  std::vector<int> use(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) use[static_cast<size_t>(i)] = i;
  EyeToHandResult r;
  try {
    r = fit_pairs(fMe, cMo, use);
  } catch (const std::runtime_error& failed) {  // one bad pair can make ViSP's fit fail: leave each out in turn
    r = fit_leaving_one_out(fMe, cMo, use, failed.what());
    use.erase(std::find(use.begin(), use.end(), r.outliers.front()));
  }
  without_outliers(fMe, cMo, min_pairs, use, r);
  every_residual(fMe, cMo, use, r);
  return r;
}

ExtrinsicsResult camera_extrinsics(const std::vector<Eigen::Matrix4d>& aMo, const std::vector<Eigen::Matrix4d>& bMo,
                                   int min_pairs) {
  MSM_CHECK_ARG(min_pairs >= 1, "camera_extrinsics: min_pairs must be >= 1, got ", min_pairs);
  MSM_CHECK_ARG(aMo.size() == bMo.size(), "camera extrinsics: ", aMo.size(), " target poses seen by camera a, ",
                bMo.size(), " by camera b (the same instants are needed)");
  MSM_CHECK_ARG(static_cast<int>(aMo.size()) >= min_pairs, "camera extrinsics: ", aMo.size(),
                " target poses seen by both cameras, at least ", min_pairs, " needed");
  std::vector<Eigen::Matrix4d> aMb;
  for (size_t i = 0; i < aMo.size(); ++i) {
    check_rigid(aMo[i], "pair " + std::to_string(i) + "'s aMo");
    check_rigid(bMo[i], "pair " + std::to_string(i) + "'s bMo");
    aMb.push_back(aMo[i] * inverse_rigid(bMo[i]));
  }
  ExtrinsicsResult r;
  r.aMb = mean_transform(aMb);
  std::vector<Eigen::Matrix4d> predicted;
  for (const Eigen::Matrix4d& M : bMo) predicted.push_back(r.aMb * M);
  residuals(predicted, aMo, r.position_residuals, r.rotation_residuals, r.rms_position, r.rms_rotation);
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

Eigen::Matrix<double, 3, 4> DotTarget::dots() const {
  const double a = spacing / 2;
  Eigen::Matrix<double, 3, 4> d;
  d << -a, a, a, -a, -a, -a, a, a, 0, 0, 0, 0;
  return d;
}

namespace {

void check_target(const DotTarget& t) {
  check_keys(t, "DotTarget");
  MSM_CHECK_ARG(t.first_radius > t.dot_radius, "DotTarget: the first dot's radius must be the larger, got ",
                t.first_radius, " and ", t.dot_radius);
  MSM_CHECK_ARG(t.spacing > t.first_radius + t.dot_radius && t.spacing / 2 + t.first_radius < t.side / 2,
                "DotTarget: dots ", t.spacing, " m apart of radii ", t.first_radius, " and ", t.dot_radius,
                " m overlap or leave the ", t.side, " m plate");
}

}  // namespace

void detail::check_calibration_target(const CalibrationTarget& target) {
  if (const auto* dots = std::get_if<DotTarget>(&target))
    check_target(*dots);
  else
    check_tag(std::get<TagTarget>(target));
}

bool detail::faces(const PinholeCamera& camera, const Eigen::Matrix4d& wMo) {
  return wMo.block<3, 1>(0, 2).dot(camera.centre() - wMo.topRightCorner<3, 1>()) > 0;
}

namespace {

/// A blob of the target's colour: its centre of gravity (pixels) and area (pixels).
struct Blob {
  Eigen::Vector2d uv;
  double area = 0;
};

/// The blobs of marker-ness at least kMarkerLevel: ViSP's connected components, each refined
/// by a vpDot2 seeded on it (its centre of gravity and area; the component's own where vpDot2
/// refuses it). Components of fewer than `min_pixels` pixels are noise.
std::vector<Blob> colour_blobs(const vpImage<unsigned char>& I, int min_pixels) {
  vpImage<unsigned char> mask(I.getHeight(), I.getWidth(), 0);
  for (unsigned i = 0; i < I.getSize(); ++i) mask.bitmap[i] = I.bitmap[i] >= detail::kMarkerLevel ? 255 : 0;
  vpImage<int> labels;
  int count = 0;
  vp::connectedComponents(mask, labels, count, vpImageMorphology::CONNEXITY_8);
  struct Sum {
    double n = 0, u = 0, v = 0;
    unsigned seed_u = 0, seed_v = 0;
  };
  std::vector<Sum> sums(static_cast<size_t>(count) + 1);
  for (unsigned v = 0; v < I.getHeight(); ++v)
    for (unsigned u = 0; u < I.getWidth(); ++u) {
      const int l = labels[v][u];
      if (l <= 0 || l > count || !mask[v][u]) continue;
      Sum& s = sums[static_cast<size_t>(l)];
      if (s.n == 0) s.seed_u = u, s.seed_v = v;
      s.n += 1, s.u += u, s.v += v;
    }
  std::vector<Blob> out;
  for (const Sum& s : sums) {
    if (s.n < min_pixels) continue;
    Blob b{{s.u / s.n, s.v / s.n}, s.n};
    try {
      vpDot2 dot;
      dot.setGraphics(false);
      dot.initTracking(I, vpImagePoint(s.seed_v, s.seed_u), detail::kMarkerLevel, 255);
      b.uv = {dot.getCog().get_u(), dot.getCog().get_v()};
      b.area = dot.getArea();
    } catch (const vpException&) {  // the component's own moments
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace

bool detail::planar_pose(const Eigen::Matrix<double, 3, 4>& dots, const std::array<Eigen::Vector2d, 4>& uv,
                         const PinholeCamera& cam, Eigen::Matrix4d& cMo, double& rms) {
  vpPose pose;
  for (int k = 0; k < 4; ++k) {
    vpPoint P(dots(0, k), dots(1, k), dots(2, k));
    P.set_x((uv[static_cast<size_t>(k)].x() - cam.u0) / cam.px);
    P.set_y((uv[static_cast<size_t>(k)].y() - cam.v0) / cam.py);
    pose.addPoint(P);
  }
  // Four coplanar points have two poses of nearly the same reprojection error near a frontal
  // view: Dementhon's and Lagrange's starts, each refined, and the better kept.
  rms = std::numeric_limits<double>::infinity();
  for (const vpPose::vpPoseMethodType method : {vpPose::DEMENTHON_VIRTUAL_VS, vpPose::LAGRANGE_VIRTUAL_VS}) {
    vpHomogeneousMatrix M;
    bool solved = false;
    try {
      const QuietCout quiet;
      solved = pose.computePose(method, M);
    } catch (const vpException&) {
    }
    if (!solved) continue;
    const Eigen::Matrix4d candidate = to_eigen(M);
    double sum = 0;
    bool in_front = candidate.allFinite();
    for (int k = 0; k < 4 && in_front; ++k) {
      const Eigen::Vector3d q = candidate.topLeftCorner<3, 3>() * dots.col(k) + candidate.topRightCorner<3, 1>();
      in_front = q.z() > 0;
      sum += (cam.project(q) - uv[static_cast<size_t>(k)]).squaredNorm();
    }
    if (in_front && std::sqrt(sum / 4) < rms) rms = std::sqrt(sum / 4), cMo = candidate;
  }
  return std::isfinite(rms);
}

namespace {

/// The plate of side `side` alone at pose wMo, lit as the cell's objects are, with the dots of
/// `dots` (if given) on its face.
ColourImage render_plate(const PinholeCamera& camera, const Eigen::Matrix4d& wMo, double side, const DotTarget* dots) {
  const double h = side / 2;
  Eigen::Matrix3Xd rest(3, 4);
  rest << -h, h, h, -h, -h, -h, h, h, 0, 0, 0, 0;
  const Eigen::Matrix3Xd nodes = (wMo.topLeftCorner<3, 3>() * rest).colwise() + wMo.topRightCorner<3, 1>();
  Eigen::Matrix3Xi triangles(3, 2);
  triangles << 0, 0, 1, 2, 2, 3;
  const Eigen::Matrix3Xd none(3, 0);
  const RenderedView view = render_view(camera, nodes, triangles, std::nullopt, none, 0.0, 0.01, 100.0);
  SurfaceLook look;
  look.rest = rest;
  if (dots && detail::faces(camera, wMo)) {  // the dots are on the plate's face; its back is plain
    look.markers = dots->dots();
    look.marker_radii = {dots->first_radius, dots->dot_radius, dots->dot_radius, dots->dot_radius};
    look.marker_colour = dots->colour;
  }
  look.object_colour = {235, 235, 230};  // a white plate
  look.texture = 0;
  return shade(camera, view, nodes, triangles, none, look);
}

}  // namespace

ColourImage render_target(const PinholeCamera& camera, const Eigen::Matrix4d& wMo, const CalibrationTarget& target) {
  check_camera(camera, "render_target's camera");
  check_rigid(wMo, "render_target's wMo");
  detail::check_calibration_target(target);
  if (const auto* dots = std::get_if<DotTarget>(&target)) return render_plate(camera, wMo, dots->side, dots);
  const TagTarget& tag = std::get<TagTarget>(target);
  ColourImage image = render_plate(camera, wMo, tag.side, nullptr);
  detail::paint_tag(camera, wMo, tag, image);
  return image;
}

namespace {

Eigen::Matrix4d measure_dots_pose(const ColourImage& image, const PinholeCamera& camera, const DotTarget& target,
                                  double* reprojection) {
  check_target(target);
  ImageMarkerOptions o;
  o.colour = target.colour;
  vpImage<unsigned char> I;
  detail::marker_image(image, o, I);
  std::vector<Blob> blobs = colour_blobs(I, 5);
  if (blobs.size() != 4) {
    std::ostringstream areas;
    for (const Blob& b : blobs) areas << ' ' << b.area;
    throw std::runtime_error(detail::concat("measure_target_pose: ", blobs.size(),
                                            " blobs of the target's colour in the image (areas in pixels:", areas.str(),
                                            "), 4 expected"));
  }
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) { return a.area > b.area; });
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Blob& b : blobs) centre += b.uv / 4;
  const auto angle = [&](const Blob& b) {  // around the centre, from the first dot
    const Eigen::Vector2d d0 = blobs[0].uv - centre, d = b.uv - centre;
    const double a = std::atan2(d0.x() * d.y() - d0.y() * d.x(), d0.dot(d));
    return a < 0 ? a + 2 * 3.14159265358979323846 : a;
  };
  std::sort(blobs.begin() + 1, blobs.end(), [&](const Blob& a, const Blob& b) { return angle(a) < angle(b); });
  Eigen::Matrix4d best = Eigen::Matrix4d::Zero();
  double best_rms = std::numeric_limits<double>::infinity();
  for (int direction = 0; direction < 2; ++direction) {  // the two cyclic orders: one faces the camera
    std::array<Eigen::Vector2d, 4> uv;
    for (int k = 0; k < 4; ++k)
      uv[static_cast<size_t>(k)] = blobs[static_cast<size_t>(k == 0 || !direction ? k : 4 - k)].uv;
    Eigen::Matrix4d cMo;
    double rms = 0;
    if (!detail::planar_pose(target.dots(), uv, camera, cMo, rms)) continue;
    const Eigen::Vector3d normal = cMo.block<3, 1>(0, 2), at = cMo.topRightCorner<3, 1>();
    if (normal.dot(at) < 0 && rms < best_rms) best = cMo, best_rms = rms;  // its face toward the camera
  }
  if (!std::isfinite(best_rms))
    throw std::runtime_error("measure_target_pose: no pose of the four dots shows the target's face to the camera");
  if (reprojection) *reprojection = best_rms;
  return best;
}

}  // namespace

Eigen::Matrix4d measure_target_pose(const ColourImage& image, const PinholeCamera& camera,
                                    const CalibrationTarget& target, double* reprojection) {
  MSM_CHECK_ARG(image.width == camera.width && image.height == camera.height, "measure_target_pose: a ", image.width,
                " x ", image.height, " image for a ", camera.width, " x ", camera.height, " camera");
  if (const auto* tag = std::get_if<TagTarget>(&target))
    return detail::measure_tag_pose(image, camera, *tag, reprojection);
  return measure_dots_pose(image, camera, std::get<DotTarget>(target), reprojection);
}

}  // namespace msm
