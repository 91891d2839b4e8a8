// The AprilTag calibration target (msm/visp/calibration.hpp's TagTarget): its image drawn from
// the AprilTag library's own picture of the tag, found and measured by ViSP's detector.
#include "tag_target.hpp"

#include <visp3/core/vpConfig.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "msm/core/check.hpp"

#if defined(MSM_HAVE_APRILTAG) && defined(VISP_HAVE_APRILTAG)
#define MSM_APRILTAG_ENABLED 1
extern "C" {  // image_u8.h, which apriltag.h includes, declares its functions without C linkage
#include <apriltag.h>
#include <tag36h11.h>
}
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpPoint.h>
#include <visp3/detection/vpDetectorAprilTag.h>

#endif

namespace msm {

bool have_apriltag() {
#ifdef MSM_APRILTAG_ENABLED
  return true;
#else
  return false;
#endif
}

namespace detail {

void check_tag(const TagTarget& t) {
  MSM_CHECK_ARG(have_apriltag(),
                "TagTarget: this build has no AprilTag (Debian: libvisp-dev built with it and "
                "libapriltag-dev; scripts/setup.sh installs both)");
  check_keys(t, "TagTarget");
  MSM_CHECK_ARG(t.side >= 1.25 * t.size, "TagTarget: the plate's side ", t.side, " m leaves no white border round the ",
                t.size, " m tag (side >= 1.25 size)");
}

#ifdef MSM_APRILTAG_ENABLED

namespace {

/// The tag's picture (libapriltag's apriltag_to_image): total_width^2 cells, row-major, 0 black,
/// 255 white, its outer ring white; the black square spans the middle width_at_border cells.
struct TagCells {
  int total_width = 0, width_at_border = 0;
  std::vector<unsigned char> cells;
};

const TagCells& tag_cells(int id) {
  static std::mutex mutex;
  static std::map<int, TagCells> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(id);
  if (it != cache.end()) return it->second;
  apriltag_family_t* family = tag36h11_create();
  const uint32_t codes = family->ncodes;
  if (id < 0 || static_cast<uint32_t>(id) >= codes) {
    tag36h11_destroy(family);
    MSM_CHECK_ARG(false, "TagTarget: id ", id, " is not in tag36h11 (0-", codes - 1, ")");
  }
  image_u8_t* im = apriltag_to_image(family, id);
  TagCells t;
  t.total_width = family->total_width;
  t.width_at_border = family->width_at_border;
  t.cells.resize(static_cast<size_t>(im->width) * static_cast<size_t>(im->height));
  for (int r = 0; r < im->height; ++r)
    for (int c = 0; c < im->width; ++c) t.cells[static_cast<size_t>(r * im->width + c)] = im->buf[r * im->stride + c];
  // image_u8_destroy is not exported by Debian's libapriltag: its own two frees (buf, then the struct).
  std::free(im->buf);
  std::free(im);
  tag36h11_destroy(family);
  return cache.emplace(id, std::move(t)).first->second;
}

}  // namespace

void paint_tag(const PinholeCamera& camera, const Eigen::Matrix4d& wMo, const TagTarget& tag, ColourImage& image) {
  if (!faces(camera, wMo)) return;  // its back is plain
  const TagCells& t = tag_cells(tag.id);
  const double cell = tag.size / t.width_at_border, half = cell * t.total_width / 2;
  const Eigen::Matrix3d R = wMo.topLeftCorner<3, 3>(), Rc = camera.pose.linear();
  const Eigen::Vector3d p0 = wMo.topRightCorner<3, 1>(), n = R.col(2), o = camera.centre();
  // The pixels the tag's picture covers: its corners' bounding box.
  double u_lo = image.width, u_hi = -1, v_lo = image.height, v_hi = -1;
  for (const double x : {-half, half})
    for (const double y : {-half, half}) {
      const Eigen::Vector3d q = camera.pose.inverse() * (p0 + R * Eigen::Vector3d(x, y, 0));
      if (q.z() <= 0) return;  // behind the camera: not drawn
      const Eigen::Vector2d uv = camera.project(q);
      u_lo = std::min(u_lo, uv.x()), u_hi = std::max(u_hi, uv.x());
      v_lo = std::min(v_lo, uv.y()), v_hi = std::max(v_hi, uv.y());
    }
  constexpr int kSamples = 8;  // 4 x 4 biased the corners by a tenth of a pixel (1.6 mm in depth at 0.65 m)
  const int u0 = std::max(0, static_cast<int>(std::floor(u_lo))), u1 = std::min(image.width - 1, int(std::ceil(u_hi)));
  const int v0 = std::max(0, static_cast<int>(std::floor(v_lo))), v1 = std::min(image.height - 1, int(std::ceil(v_hi)));
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      int black = 0;
      for (int i = 0; i < kSamples; ++i)
        for (int j = 0; j < kSamples; ++j) {
          const Eigen::Vector3d d =
              Rc * camera.point(u + (j + 0.5) / kSamples - 0.5, v + (i + 0.5) / kSamples - 0.5, 1);
          const double s = n.dot(p0 - o) / n.dot(d);
          if (!(s > 0)) continue;
          const Eigen::Vector3d q = R.transpose() * (o + s * d - p0);  // on the plate, its frame
          const int col = static_cast<int>(std::floor((q.x() + half) / cell));
          // Rows go down -y: seen from +z the tag is not mirrored.
          const int row = static_cast<int>(std::floor((half - q.y()) / cell));
          if (col < 0 || row < 0 || col >= t.total_width || row >= t.total_width) continue;
          black += t.cells[static_cast<size_t>(row * t.total_width + col)] < 128;
        }
      if (black == 0) continue;
      const double keep = 1 - 0.92 * black / double(kSamples * kSamples);  // black ink reflects 8 %
      std::uint8_t* px = image.pixel(u, v);
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>(std::lround(px[c] * keep));
    }
}

Eigen::Matrix4d measure_tag_pose(const ColourImage& image, const PinholeCamera& camera, const TagTarget& tag,
                                 double* reprojection) {
  check_tag(tag);
  vpImage<unsigned char> I(static_cast<unsigned>(image.height), static_cast<unsigned>(image.width));
  // ViSP's RGBToGrey takes a non-const pointer and only reads it.
  vpImageConvert::RGBToGrey(const_cast<unsigned char*>(image.rgb.data()), I.bitmap, I.getSize());
  vpDetectorAprilTag detector(vpDetectorAprilTag::TAG_36h11);
  detector.setAprilTagNbThreads(1);
  detector.detect(I);
  const std::vector<int> ids = detector.getTagsId();
  const auto at = std::find(ids.begin(), ids.end(), tag.id);
  if (at == ids.end()) {
    std::ostringstream seen;
    for (int id : ids) seen << ' ' << id;
    throw std::runtime_error(concat("measure_target_pose: tag36h11 id ", tag.id,
                                    " not in the image (ids found:", ids.empty() ? " none" : seen.str(), ")"));
  }
  const size_t k = static_cast<size_t>(at - ids.begin());
  // Its corners (AprilTag's convention: pixel centres at half integers, ours at integers) and
  // the black square's corners in its frame, in the same order (ViSP's own pose takes them so).
  std::map<int, double> sizes;
  for (int id : ids) sizes[id] = tag.size;
  const std::vector<vpPoint> square = detector.getTagsPoints3D(ids, sizes)[k];
  const std::vector<vpImagePoint> corners = detector.getTagsCorners()[k];
  constexpr double shift = 0.5;  // 1.0 mm off at 0.65 m without it, 0.7 mm with
  Eigen::Matrix<double, 3, 4> points;
  std::array<Eigen::Vector2d, 4> uv;
  for (int c = 0; c < 4; ++c) {
    points.col(c) << square[c].get_oX(), square[c].get_oY(), square[c].get_oZ();
    uv[static_cast<size_t>(c)] = {corners[c].get_u() - shift, corners[c].get_v() - shift};
  }
  Eigen::Matrix4d cMo;
  double rms = 0;
  if (!planar_pose(points, uv, camera, cMo, rms))
    throw std::runtime_error(concat("measure_target_pose: ViSP found no pose of tag ", tag.id));
  if (reprojection) *reprojection = rms;
  return cMo;
}

#else

void paint_tag(const PinholeCamera&, const Eigen::Matrix4d&, const TagTarget& tag, ColourImage&) { check_tag(tag); }

Eigen::Matrix4d measure_tag_pose(const ColourImage&, const PinholeCamera&, const TagTarget& tag, double*) {
  check_tag(tag);
  return Eigen::Matrix4d::Identity();
}

#endif

}  // namespace detail
}  // namespace msm
