#include "msm/visp/image_markers.hpp"

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpImage.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "marker_image.hpp"
#include "msm/core/check.hpp"

namespace msm {

void check_image_marker_options(const ImageMarkerOptions& o) {
  check_keys(o, "ImageMarkerOptions");  // each key in its declared range (perception.* in a config)
  MSM_CHECK_ARG((o.colour.array() >= 0).all() && (o.colour.array() <= 255).all() && o.colour.sum() > 0,
                "ImageMarkerOptions: colour must be RGB in [0, 255] (not black), got [", o.colour.transpose(), "]");
}

namespace detail {

void marker_image(const ColourImage& c, const ImageMarkerOptions& o, vpImage<unsigned char>& I) {
  I.resize(static_cast<unsigned>(c.height), static_cast<unsigned>(c.width));
  const double s_m = o.colour.sum();
  const double rm = o.colour.x() / s_m, gm = o.colour.y() / s_m;
  const double scale = 255.0 / (2 * o.colour_tolerance), floor3 = 3 * o.min_brightness;
  const std::uint8_t* p = c.rgb.data();
  unsigned char* out = I.bitmap;
  for (size_t i = 0, n = static_cast<size_t>(c.width) * c.height; i < n; ++i, p += 3) {
    const double s = double(p[0]) + p[1] + p[2];
    if (s <= floor3 || s <= 0) {
      out[i] = 0;
      continue;
    }
    const double dr = p[0] / s - rm, dg = p[1] / s - gm;
    const double score = 255.0 - scale * std::sqrt(dr * dr + dg * dg);
    out[i] = static_cast<unsigned char>(std::clamp(score, 0.0, 255.0));
  }
}

}  // namespace detail

namespace {

using detail::kMarkerLevel;
using detail::marker_image;

/// Median of `z` (reordered), NaN when empty.
double median(std::vector<float>& z) {
  if (z.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2);
  std::nth_element(z.begin(), mid, z.end());
  return *mid;
}

/// "Worse" states win when the cameras' reasons for a lost marker are combined.
int rank(MarkerState s) {
  switch (s) {
    case MarkerState::kOutOfView:
      return 0;
    case MarkerState::kHidden:
      return 1;
    case MarkerState::kNotFound:
      return 2;
    case MarkerState::kNoDepth:
      return 3;
    case MarkerState::kAmbiguous:
      return 4;
    default:
      return 5;
  }
}

}  // namespace

struct ImageMarkers::Trackers {
  std::vector<std::vector<vpDot2>> dots;  ///< [camera][marker]
  std::vector<std::vector<char>> active;  ///< [camera][marker]: tracked from the last frame
  std::vector<vpImage<unsigned char>> images;
  void resize(size_t cameras, size_t markers) {
    if (dots.size() == cameras && (cameras == 0 || dots[0].size() == markers)) return;
    dots.assign(cameras, std::vector<vpDot2>(markers));
    active.assign(cameras, std::vector<char>(markers, 0));
    images.resize(cameras);
  }
};

ImageMarkers::ImageMarkers(std::vector<int> nodes, ImageMarkerOptions options, MarkerCorrection correction)
    : nodes_(std::move(nodes)),
      options_(options),
      markers_(static_cast<int>(nodes_.size()), nodes_, correction),
      trackers_(std::make_unique<Trackers>()) {
  check_image_marker_options(options_);
  states_.assign(nodes_.size(), MarkerState::kOutOfView);
}

ImageMarkers::~ImageMarkers() = default;

void ImageMarkers::reset() {
  markers_.reset();
  percept_ = Percept{};
  trackers_ = std::make_unique<Trackers>();
  states_.assign(nodes_.size(), MarkerState::kOutOfView);
  pixels_.clear();
}

namespace {

/// The marker's blob in I: tracked from the last frame (`active`) unless it wandered farther
/// than `search` pixels from the predicted uv, else seeded at the marker pixel nearest the
/// predicted pixel (ui, vi) within the search window. False when there is none.
bool track_or_seed(const vpImage<unsigned char>& I, const PinholeCamera& cam, const Eigen::Vector2d& uv, int ui, int vi,
                   int search, vpDot2& dot, char& active) {
  if (active) {
    try {
      dot.track(I);
      const vpImagePoint cog = dot.getCog();
      if (std::hypot(cog.get_u() - uv.x(), cog.get_v() - uv.y()) > search) active = 0;  // wandered off
    } catch (const vpException&) {
      active = 0;
    }
  }
  if (active) return true;
  int best_u = -1, best_v = -1;
  long best = std::numeric_limits<long>::max();
  for (int v = std::max(0, vi - search); v <= std::min(cam.height - 1, vi + search); ++v)
    for (int u = std::max(0, ui - search); u <= std::min(cam.width - 1, ui + search); ++u) {
      if (I[static_cast<unsigned>(v)][static_cast<unsigned>(u)] < kMarkerLevel) continue;
      const long d = long(u - ui) * (u - ui) + long(v - vi) * (v - vi);
      if (d < best) best = d, best_u = u, best_v = v;
    }
  if (best_u < 0) return false;
  dot = vpDot2();
  dot.setGraphics(false);
  dot.setComputeMoments(false);
  dot.setEllipsoidShapePrecision(0);  // a partly hidden disc is no ellipse: judged by its area below
  dot.setSizePrecision(0);
  try {
    dot.initTracking(I, vpImagePoint(best_v, best_u), kMarkerLevel, 255);
  } catch (const vpException&) {
    return false;
  }
  active = 1;
  return true;
}

/// What a camera saw of one marker: its state, the blob's centre (pixels; NaN: no blob), and
/// when seen the lifted point and the blob's area (the fusion's weight).
struct Sighting {
  MarkerState state = MarkerState::kOutOfView;
  Eigen::Vector2d cog = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d point;
  int area = 0;
};

/// One marker in one camera: where the twin predicts it, hidden when the camera sees a surface
/// well in front of there, its blob tracked or seeded near there, then lifted: the median
/// depth of the blob's valid pixels, along the centre of gravity's ray; too small a blob is
/// occluded (or seen edge-on), a lifted point far from the prediction ambiguous.
Sighting sight(const DepthFrame& f, const vpImage<unsigned char>& I, const Eigen::Vector3d& predicted,
               const ImageMarkerOptions& o, vpDot2& dot, char& active) {
  Sighting out;
  const PinholeCamera& cam = f.camera;
  const Eigen::Vector3d pc = cam.pose.inverse() * predicted;
  const Eigen::Vector2d uv = pc.z() > 0 ? cam.project(pc) : Eigen::Vector2d::Constant(-1e9);
  const int ui = static_cast<int>(std::lround(uv.x())), vi = static_cast<int>(std::lround(uv.y()));
  if (ui < 0 || vi < 0 || ui >= cam.width || vi >= cam.height) {
    active = 0;
    return out;  // out of view
  }
  const float z_seen = f.depth(vi, ui);
  if (z_seen > 0 && z_seen < pc.z() - o.max_gap) {
    active = 0;
    out.state = MarkerState::kHidden;
    return out;
  }
  out.state = MarkerState::kNotFound;
  if (!track_or_seed(I, cam, uv, ui, vi, o.search, dot, active)) return out;
  const vpRect box = dot.getBBox();
  std::vector<float> z;
  int pixels = 0;
  for (int v = std::max(0, int(box.getTop())); v <= std::min(cam.height - 1, int(box.getBottom())); ++v)
    for (int u = std::max(0, int(box.getLeft())); u <= std::min(cam.width - 1, int(box.getRight())); ++u) {
      if (I[static_cast<unsigned>(v)][static_cast<unsigned>(u)] < kMarkerLevel) continue;
      ++pixels;
      if (f.depth(v, u) > 0) z.push_back(f.depth(v, u));
    }
  const vpImagePoint cog = dot.getCog();
  out.cog << cog.get_u(), cog.get_v();
  if (static_cast<int>(z.size()) < o.min_depth_pixels) {
    out.state = MarkerState::kNoDepth;
    return out;
  }
  const double zm = median(z);
  const double facing = M_PI * o.marker_radius * o.marker_radius * cam.px * cam.py / (zm * zm);
  if (pixels < o.min_area * facing) {  // occluded (or seen edge-on)
    active = 0;
    return out;
  }
  const Eigen::Vector3d p = cam.pose * cam.point(cog.get_u(), cog.get_v(), zm);
  if ((p - predicted).norm() > o.max_gap) {
    active = 0;
    out.state = MarkerState::kAmbiguous;
    return out;
  }
  out.point = p;
  out.area = pixels;
  out.state = MarkerState::kSeen;
  return out;
}

/// One marker's fused point over the cameras that saw it (weighted by the blobs' areas),
/// ambiguous when two of them disagree by more than fuse_tolerance; else the worst reason
/// for which it was not seen. `point` is set when seen.
MarkerState fuse(const std::vector<Sighting>& seen, double fuse_tolerance, Eigen::Ref<Eigen::Vector3d> point) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double w = 0;
  MarkerState worst = MarkerState::kOutOfView;
  for (const Sighting& s : seen) {
    if (s.state == MarkerState::kSeen) {
      sum += s.area * s.point;
      w += s.area;
    } else if (rank(s.state) > rank(worst)) {
      worst = s.state;
    }
  }
  if (!(w > 0)) return worst;
  const Eigen::Vector3d mean = sum / w;
  for (const Sighting& s : seen)
    if (s.state == MarkerState::kSeen && (s.point - mean).norm() > fuse_tolerance / 2) return MarkerState::kAmbiguous;
  point = mean;
  return MarkerState::kSeen;
}

}  // namespace

PerceptionStatus ImageMarkers::update(const Measurement& m, ModelTwin& twin) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int Q = static_cast<int>(nodes_.size());
  percept_.stamp = m.stamp;
  percept_.valid = false;
  percept_.twin_error = nan;
  percept_.point_states.clear();
  if (!m.valid) return PerceptionStatus::kNoData;
  MSM_CHECK_ARG(!m.frames.empty(),
                "perception.type image_markers: the sensor gives no camera frames (sensor.type rgbd)");
  for (const DepthFrame& f : m.frames)
    MSM_CHECK_ARG(!f.colour.empty(),
                  "perception.type image_markers: the sensor's frames have no colour image (sensor.type "
                  "rgbd gives them, depth does not)");
  const size_t K = m.frames.size();
  Trackers& tr = *trackers_;
  tr.resize(K, static_cast<size_t>(Q));
  const Eigen::Matrix3Xd predicted = twin.positions(nodes_);
  pixels_.assign(K, Eigen::Matrix2Xd::Constant(2, Q, nan));
  std::vector<std::vector<Sighting>> seen(static_cast<size_t>(Q), std::vector<Sighting>(K));  // per marker, camera
  for (size_t k = 0; k < K; ++k) {
    const DepthFrame& f = m.frames[k];
    const PinholeCamera& cam = f.camera;
    MSM_CHECK_ARG(f.colour.width == cam.width && f.colour.height == cam.height && f.depth.rows() == cam.height &&
                      f.depth.cols() == cam.width,
                  "perception.type image_markers: camera ", k, "'s colour (", f.colour.width, " x ", f.colour.height,
                  ") and depth (", f.depth.cols(), " x ", f.depth.rows(), ") are not registered on its ", cam.width,
                  " x ", cam.height, " image");
    vpImage<unsigned char>& I = tr.images[k];
    marker_image(f.colour, options_, I);
    for (int q = 0; q < Q; ++q) {
      seen[q][k] = sight(f, I, predicted.col(q), options_, tr.dots[k][static_cast<size_t>(q)],
                         tr.active[k][static_cast<size_t>(q)]);
      pixels_[k].col(q) = seen[q][k].cog;
    }
    // Two markers on one blob: the one predicted nearer keeps it.
    for (int a = 0; a < Q; ++a)
      for (int b = a + 1; b < Q; ++b) {
        Sighting &sa = seen[a][k], &sb = seen[b][k];
        if (sa.state != MarkerState::kSeen || sb.state != MarkerState::kSeen) continue;
        if ((pixels_[k].col(a) - pixels_[k].col(b)).norm() > 1.0) continue;
        const int lose = (sa.point - predicted.col(a)).norm() <= (sb.point - predicted.col(b)).norm() ? b : a;
        seen[lose][k].state = MarkerState::kAmbiguous;
        tr.active[k][lose] = 0;
      }
  }
  Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Constant(3, Q, nan);
  bool all = true;
  for (int q = 0; q < Q; ++q) {
    states_[static_cast<size_t>(q)] = fuse(seen[q], options_.fuse_tolerance, points.col(q));
    all = all && states_[static_cast<size_t>(q)] == MarkerState::kSeen;
  }
  std::vector<unsigned char> reported;
  for (MarkerState st : states_) reported.push_back(static_cast<unsigned char>(st));
  if (!all) {
    percept_.points = points;
    percept_.point_states = reported;
    return PerceptionStatus::kMarkerLost;
  }
  const PerceptionStatus s = markers_.update(Measurement{m.stamp, true, points, {}}, twin);
  percept_ = markers_.percept();
  percept_.point_states = reported;
  return s;
}

}  // namespace msm
