#pragma once
/// @file Depth frames on disk: a recorder around any depth sensor (sensor.record) and a replay
/// sensor (sensor.type depth_replay), so that recorded frames, simulated or from a real
/// camera, go through the same perception. PCL's headers stay in cpp/src/pcl.
///
/// A folder holds frame_<k>_cam<i>.pcd per acquisition k and camera i (the organised cloud
/// in the camera's frame, NaN where the depth is invalid, the camera's pose as the PCD's
/// viewpoint; an RGB-D frame's as XYZRGB, its colour at every pixel, depth or not) and
/// index.txt: per acquisition a line "acquisition <k> <stamp> <valid> <frames>", then per
/// frame "frame <width> <height> <px> <py> <u0> <v0> <16 values of wMc, row-major> <file>
/// [rgb]".
#include <memory>
#include <string>
#include <vector>

#include "msm/sensor/sensor.hpp"

namespace msm {

class FrameRecorder : public Sensor {
 public:
  /// Creates `dir` (it must be empty or new) and writes index.txt as frames come.
  FrameRecorder(std::shared_ptr<Sensor> inner, std::string dir);
  ~FrameRecorder() override;
  std::string name() const override { return inner_->name() + "+record"; }
  void reset() override { inner_->reset(); }
  Measurement acquire(double t) override;

 private:
  std::shared_ptr<Sensor> inner_;
  std::string dir_;
  long count_ = 0;
  struct Index;
  std::unique_ptr<Index> index_;
};

class FrameReplay : public Sensor {
 public:
  /// Reads `dir`'s index (errors name the file and line); the frames are read as replayed.
  explicit FrameReplay(std::string dir);
  std::string name() const override { return "depth_replay"; }
  void reset() override { next_ = 0; }
  /// The next recorded acquisition, with its recorded stamp; after the last, an invalid
  /// measurement stamped t (the recording is over: the watchdog halts the tools).
  Measurement acquire(double t) override;
  size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    double stamp = 0;
    bool valid = false;
    std::vector<PinholeCamera> cameras;
    std::vector<std::string> files;
    std::vector<char> colour;  ///< per frame: an XYZRGB file
  };
  std::string dir_;
  std::vector<Entry> entries_;
  size_t next_ = 0;
};

}  // namespace msm
