#include "msm/pcl/frames.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "msm/core/check.hpp"
#include "pcl_bridge.hpp"

namespace msm {

namespace fs = std::filesystem;

struct FrameRecorder::Index {
  std::ofstream out;
};

FrameRecorder::FrameRecorder(std::shared_ptr<Sensor> inner, std::string dir)
    : inner_(detail::not_null(std::move(inner), "sensor.record: no sensor to record")),
      dir_(std::move(dir)),
      index_(std::make_unique<Index>()) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  MSM_CHECK_ARG(!ec && fs::is_directory(dir_), "sensor.record: cannot create the folder '", dir_, "'",
                ec ? ": " + ec.message() : std::string());
  MSM_CHECK_ARG(fs::is_empty(dir_), "sensor.record: the folder '", dir_,
                "' is not empty (a recording is never overwritten)");
  index_->out.open(fs::path(dir_) / "index.txt");
  MSM_CHECK_ARG(index_->out.good(), "sensor.record: cannot write '", (fs::path(dir_) / "index.txt").string(), "'");
  index_->out.precision(17);
}

FrameRecorder::~FrameRecorder() = default;

Measurement FrameRecorder::acquire(double t) {
  Measurement m = inner_->acquire(t);
  const long k = count_++;
  std::ostream& out = index_->out;
  out << "acquisition " << k << ' ' << m.stamp << ' ' << (m.valid ? 1 : 0) << ' ' << m.frames.size() << '\n';
  for (size_t i = 0; i < m.frames.size(); ++i) {
    const DepthFrame& f = m.frames[i];
    const PinholeCamera& c = f.camera;
    pclb::Points xyz(3 * size_t(c.width) * size_t(c.height));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int v = 0; v < c.height; ++v)
      for (int u = 0; u < c.width; ++u) {
        const float z = f.depth(v, u);
        float* p = &xyz[3 * (size_t(v) * size_t(c.width) + size_t(u))];
        if (!(z > 0) || !std::isfinite(z)) {
          p[0] = p[1] = p[2] = nan;
        } else {
          const Eigen::Vector3f q = c.point(u, v, z).cast<float>();
          p[0] = q.x(), p[1] = q.y();
          p[2] = z;  // exactly the recorded depth
        }
      }
    const Eigen::Vector3f origin = c.pose.translation().cast<float>();
    const Eigen::Quaternionf rot(c.pose.linear().cast<float>());
    const float o3[3] = {origin.x(), origin.y(), origin.z()}, q4[4] = {rot.w(), rot.x(), rot.y(), rot.z()};
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06ld_cam%zu.pcd", k, i);
    const std::string path = (fs::path(dir_) / name).string();
    const bool colour = !f.colour.empty();
    if (colour && (f.colour.width != c.width || f.colour.height != c.height))
      throw std::runtime_error("sensor.record: frame " + std::to_string(i) +
                               "'s colour image is not its camera's size");
    if (!pclb::write_pcd(path, c.width, c.height, xyz, o3, q4, colour ? &f.colour.rgb : nullptr))
      throw std::runtime_error("sensor.record: cannot write '" + path + "'");
    out << "frame " << c.width << ' ' << c.height << ' ' << c.px << ' ' << c.py << ' ' << c.u0 << ' ' << c.v0;
    const Eigen::Matrix4d M = c.pose.matrix();
    for (int r = 0; r < 4; ++r)
      for (int col = 0; col < 4; ++col) out << ' ' << M(r, col);
    out << ' ' << name << (colour ? " rgb" : "") << '\n';
  }
  out.flush();
  if (!out.good())
    throw std::runtime_error("sensor.record: cannot write '" + (fs::path(dir_) / "index.txt").string() + "'");
  return m;
}

FrameReplay::FrameReplay(std::string dir) : dir_(std::move(dir)) {
  const std::string path = (fs::path(dir_) / "index.txt").string();
  std::ifstream in(path);
  MSM_CHECK_ARG(in.good(), "sensor.replay: no recording in '", dir_, "' (cannot read ", path, ")");
  std::string line;
  int number = 0;
  size_t frames_left = 0;
  const auto bad = [&](const std::string& what) {
    throw std::invalid_argument("sensor.replay: " + path + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::istringstream s(line);
    std::string kind;
    s >> kind;
    if (kind == "acquisition") {
      if (frames_left) bad("an acquisition before the frames of the last one");
      Entry e;
      long k;
      int valid;
      if (!(s >> k >> e.stamp >> valid >> frames_left)) bad("expected 'acquisition <k> <stamp> <valid> <frames>'");
      e.valid = valid != 0;
      entries_.push_back(e);
    } else if (kind == "frame") {
      if (!frames_left) bad("a frame without its acquisition");
      PinholeCamera c;
      Eigen::Matrix4d M;
      if (!(s >> c.width >> c.height >> c.px >> c.py >> c.u0 >> c.v0)) bad("expected the frame's intrinsics");
      for (int r = 0; r < 4; ++r)
        for (int col = 0; col < 4; ++col)
          if (!(s >> M(r, col))) bad("expected the frame's 16 pose values");
      std::string file, colour;
      if (!(s >> file)) bad("expected the frame's file");
      if (s >> colour && colour != "rgb") bad("expected 'rgb' or nothing after the frame's file, got '" + colour + "'");
      c.pose.matrix() = M;
      try {
        check_camera(c, "frame");
      } catch (const std::invalid_argument& e) {
        bad(e.what());
      }
      entries_.back().cameras.push_back(c);
      entries_.back().files.push_back(file);
      entries_.back().colour.push_back(colour == "rgb");
      --frames_left;
    } else {
      bad("unknown line '" + kind + "'");
    }
  }
  if (frames_left) bad("the last acquisition misses frames");
  MSM_CHECK_ARG(!entries_.empty(), "sensor.replay: '", path, "' holds no acquisition");
}

Measurement FrameReplay::acquire(double t) {
  Measurement m;
  if (next_ >= entries_.size()) {
    m.stamp = t;  // the recording is over
    return m;
  }
  const Entry& e = entries_[next_++];
  m.stamp = e.stamp;
  m.valid = e.valid;
  for (size_t i = 0; i < e.files.size(); ++i) {
    const PinholeCamera& c = e.cameras[i];
    const std::string path = (fs::path(dir_) / e.files[i]).string();
    int width = 0, height = 0;
    pclb::Points xyz;
    ColourImage colour;
    if (!pclb::read_pcd(path, width, height, xyz, e.colour[i] ? &colour.rgb : nullptr))
      throw std::runtime_error("sensor.replay: cannot read '" + path + "'");
    if (e.colour[i]) colour.width = width, colour.height = height;
    if (width != c.width || height != c.height)
      throw std::runtime_error("sensor.replay: '" + path + "' is " + std::to_string(width) + " x " +
                               std::to_string(height) + ", its index says " + std::to_string(c.width) + " x " +
                               std::to_string(c.height));
    DepthFrame f{c, DepthImage::Zero(c.height, c.width), std::move(colour)};
    for (int v = 0; v < c.height; ++v)
      for (int u = 0; u < c.width; ++u) {
        const float z = xyz[3 * (size_t(v) * size_t(width) + size_t(u)) + 2];
        if (std::isfinite(z) && z > 0) f.depth(v, u) = z;
      }
    m.frames.push_back(std::move(f));
  }
  return m;
}

}  // namespace msm
