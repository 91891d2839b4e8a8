#include "msm/visp/texture_tracker.hpp"

#include <visp3/klt/vpKltOpencv.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "msm/core/check.hpp"

namespace msm {

namespace {

constexpr int kWindow = 11;             // KLT's window, pixels
constexpr int kLevels = 3;              // pyramid levels
constexpr double kMinSpacing = 8;       // pixels between two corners
constexpr int kInset = 5;               // new corners this far inside the region (off its silhouette), pixels
constexpr double kTopUp = 0.7;          // new corners sought below this fraction of the tracks
constexpr int kLift = 2;                // the lifting's half window (5 x 5)
constexpr float kDepthSpread = 0.003f;  // m: depths of the window farther from its median are another surface's

void configure(vpKltOpencv& k, int points) {
  k.setMaxFeatures(points);
  k.setWindowSize(kWindow);
  k.setQuality(0.01);
  k.setMinDistance(kMinSpacing);
  k.setHarrisFreeParameter(0.04);
  k.setBlockSize(5);
  k.setUseHarris(0);
  k.setPyramidLevels(kLevels);
}

/// The point of the object at pixel (u, v) of `f` (control frame), from the median depth of
/// the pixel's window; false where too few of its depths agree (a hole, a depth edge).
bool lift(const DepthFrame& f, double u, double v, Eigen::Vector3d& p) {
  const int ui = static_cast<int>(std::lround(u)), vi = static_cast<int>(std::lround(v));
  if (ui < kLift || vi < kLift || ui >= f.camera.width - kLift || vi >= f.camera.height - kLift) return false;
  float z[(2 * kLift + 1) * (2 * kLift + 1)];
  int n = 0;
  for (int dv = -kLift; dv <= kLift; ++dv)
    for (int du = -kLift; du <= kLift; ++du) {
      const float d = f.depth(vi + dv, ui + du);
      if (d > 0 && std::isfinite(d)) z[n++] = d;
    }
  constexpr int kAll = (2 * kLift + 1) * (2 * kLift + 1);
  if (n < kAll / 2) return false;
  std::nth_element(z, z + n / 2, z + n);
  const float m = z[n / 2];
  const int agree = static_cast<int>(std::count_if(z, z + n, [m](float d) { return std::abs(d - m) < kDepthSpread; }));
  if (agree < 0.6 * kAll) return false;
  p = f.camera.pose * f.camera.point(u, v, m);
  return true;
}

bool near_a_tool(const Eigen::Vector3d& p, const Eigen::Matrix3Xd& tools, double clearance) {
  for (Eigen::Index l = 0; l < tools.cols(); ++l)
    if ((p - tools.col(l)).norm() < clearance) return true;
  return false;
}

/// Where new corners may be sought in `f`: pixels whose depth lies inside [lo, hi] and off
/// the tools, eroded by kInset, less kMinSpacing around the followed corners.
cv::Mat seek_mask(const DepthFrame& f, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                  const Eigen::Matrix3Xd& tools, double clearance, const std::vector<cv::Point2f>& followed) {
  const PinholeCamera& c = f.camera;
  cv::Mat mask(c.height, c.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const float z = f.depth(v, u);
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = c.pose * c.point(u, v, z);
      if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any() || near_a_tool(p, tools, clearance))
        continue;
      mask.at<unsigned char>(v, u) = 255;
    }
  cv::erode(mask, mask, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * kInset + 1, 2 * kInset + 1)));
  for (const cv::Point2f& q : followed) cv::circle(mask, q, static_cast<int>(kMinSpacing), cv::Scalar(0), -1);
  return mask;
}

}  // namespace

struct KltSurfaceTracker::Cameras {
  std::vector<vpKltOpencv> klt;
  std::vector<bool> started;
  std::vector<cv::Mat> last;  ///< each camera's last grey image
};

namespace {

constexpr double kRoundTrip = 0.5;  // pixels: a track that does not come back within this jumped

/// The tracks of `klt` after its track() whose backward flow (this image to `last`) comes back
/// within kRoundTrip of where each started (a forward-backward check: a corner that jumped to a
/// look-alike of the texture, or slid along an edge, does not).
std::vector<bool> round_trip(const vpKltOpencv& klt, const cv::Mat& grey, const cv::Mat& last,
                             const std::vector<cv::Point2f>& before, const std::vector<long>& before_ids) {
  const std::vector<cv::Point2f> now = klt.getFeatures();
  const std::vector<long> ids = klt.getFeaturesId();
  std::vector<bool> ok(now.size(), false);
  if (now.empty()) return ok;
  vpKltOpencv back = klt;
  back.initTracking(grey, now, ids);
  back.track(last);
  const std::vector<cv::Point2f> came = back.getFeatures();
  const std::vector<long> came_ids = back.getFeaturesId();
  for (size_t i = 0, j = 0, b = 0; i < now.size(); ++i) {
    while (j < came_ids.size() && came_ids[j] != ids[i]) ++j;  // both in the order of `ids`, some lost
    while (b < before_ids.size() && before_ids[b] != ids[i]) ++b;
    if (j == came_ids.size() || b == before_ids.size()) {
      j = b = 0;  // not found in order: search from the start next time
      continue;
    }
    const cv::Point2f d = came[j] - before[b];
    ok[i] = d.x * d.x + d.y * d.y < kRoundTrip * kRoundTrip;
  }
  return ok;
}

}  // namespace

KltSurfaceTracker::KltSurfaceTracker(int points) : points_(points), cams_(std::make_unique<Cameras>()) {
  MSM_CHECK_ARG(points >= 1, "perception.texture_points must be >= 1 for a texture tracker, got ", points);
}

KltSurfaceTracker::~KltSurfaceTracker() = default;

void KltSurfaceTracker::reset() {
  cams_ = std::make_unique<Cameras>();
  dropped_.clear();
}

std::vector<SurfaceTrack> KltSurfaceTracker::update(const std::vector<DepthFrame>& frames, const Eigen::Vector3d& lo,
                                                    const Eigen::Vector3d& hi, const Eigen::Matrix3Xd& tools,
                                                    double clearance) {
  if (cams_->klt.size() != frames.size()) {  // the first frame (or another rig): start again
    cams_->klt.assign(frames.size(), vpKltOpencv());
    cams_->started.assign(frames.size(), false);
    cams_->last.assign(frames.size(), cv::Mat());
    for (vpKltOpencv& k : cams_->klt) configure(k, points_);
  }
  std::vector<SurfaceTrack> tracks;
  for (size_t k = 0; k < frames.size(); ++k) {
    const DepthFrame& f = frames[k];
    MSM_CHECK_ARG(!f.colour.empty(), "perception.texture_points: camera ", k,
                  " gives no colour image (the texture needs sensor.type rgbd)");
    MSM_CHECK_ARG(f.colour.width == f.camera.width && f.colour.height == f.camera.height,
                  "perception.texture_points: camera ", k, "'s colour image is ", f.colour.width, " x ",
                  f.colour.height, ", its depth ", f.camera.width, " x ", f.camera.height);
    cv::Mat grey;
    cv::cvtColor(cv::Mat(f.colour.height, f.colour.width, CV_8UC3, const_cast<std::uint8_t*>(f.colour.rgb.data())),
                 grey, cv::COLOR_RGB2GRAY);
    vpKltOpencv& klt = cams_->klt[k];
    std::vector<cv::Point2f> pts;
    std::vector<long> ids;
    if (cams_->started[k]) {
      const std::vector<cv::Point2f> before = klt.getFeatures();
      const std::vector<long> before_ids = klt.getFeaturesId();
      klt.track(grey);
      const std::vector<cv::Point2f> tracked = klt.getFeatures();
      const std::vector<long> tracked_ids = klt.getFeaturesId();
      const std::vector<bool> back = round_trip(klt, grey, cams_->last[k], before, before_ids);
      for (size_t i = 0; i < tracked.size(); ++i) {
        Eigen::Vector3d p;
        if (!back[i] || dropped_.count(tracked_ids[i]) || !lift(f, tracked[i].x, tracked[i].y, p) ||
            (p.array() < lo.array()).any() || (p.array() > hi.array()).any() || near_a_tool(p, tools, clearance))
          continue;  // ended
        pts.push_back(tracked[i]);
        ids.push_back(tracked_ids[i]);
        tracks.push_back({tracked_ids[i], p});
      }
    }
    if (!cams_->started[k] || static_cast<double>(pts.size()) < kTopUp * points_) {
      vpKltOpencv seek;
      configure(seek, points_ - static_cast<int>(pts.size()));
      seek.initTracking(grey, seek_mask(f, lo, hi, tools, clearance, pts));
      for (const cv::Point2f& q : seek.getFeatures()) {
        Eigen::Vector3d p;
        if (!lift(f, q.x, q.y, p)) continue;
        pts.push_back(q);
        ids.push_back(next_id_);
        tracks.push_back({next_id_++, p});
      }
      cams_->started[k] = true;
    }
    if (pts.empty()) {
      cams_->started[k] = false;  // nothing followed: seek again in the next frame
      continue;
    }
    klt.initTracking(grey, pts, ids);  // the tracks kept (and new), from this image on
    cams_->last[k] = grey;
  }
  dropped_.clear();
  return tracks;
}

}  // namespace msm
