#pragma once
// Frame sources of the assistance system. A source string picks one:
//   camera:N      live camera through OpenCV (colour only: the obstacle function says it is off)
//   tum:DIR       TUM RGB-D layout: DIR/rgb.txt, DIR/depth.txt ("timestamp path" lines), 16-bit PNG
//                 depth scaled by 5000; colour and depth are associated by nearest timestamp
//   pairs:DIR     DIR/color/NAME.(png|jpg) + DIR/depth/NAME.png (also colour/ or rgb/), or flat
//                 NAME_color.png + NAME_depth.png; optional DIR/frames.txt "NAME SECONDS"; depth in mm
//   video:FILE    a video file (colour only)
//   replay:DIR    masks instead of a network: DIR/t/NNNNNN.png (Trans10K-v2 ids), DIR/g/NNNNNN.png
//                 (Stanford2D3D ids), DIR/depth/NNNNNN.png (16-bit, mm), DIR/frames.txt
//                 "NNNNNN SECONDS"; optional DIR/rgb/NNNNNN.png for the view
//   realsense[:SERIAL]  an Intel RealSense camera (only when built with librealsense2)
// A frame whose colour (or masks) cannot be read comes back with `error` set: the stream goes on,
// nothing is decided from that frame, and a run of them is a fault ("camera lost"). A frame whose
// depth alone cannot be read (missing, corrupt, another size) keeps its colour: `depth_error` says
// why, and glass, path and objects still come from it (only the obstacle function waits for depth).
//
// Live sources (camera, realsense) run on their own capture thread with the newest frame winning
// (make_latest_frame_source); a camera that goes away is reopened with back-off, never the end of
// the stream. Only a file source ends.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "t4t/assist/segmenter.h"
#include "t4t/assist/settings.h"

namespace t4t {

struct Frame {
  int index = 0;           // position in the stream (0, 1, ...)
  std::string name;        // file stem or frame number, for messages
  double t = 0;            // seconds, from the source's timestamps (or its clock)
  cv::Mat bgr;             // CV_8UC3; may be empty for a replay without colour
  cv::Mat depth_m;         // CV_32FC1 metres, 0 = no measurement; empty when the source has no depth
  std::optional<FrameSegmentation> masks;  // replay only: the segmentation comes with the frame
  std::string error;       // non-empty: this frame failed (the message says why)
  std::string depth_error; // non-empty: the frame has colour but its depth could not be read
  bool heartbeat = false;  // no frame at all by time t (a stalled or lost source): error says why
  int dropped_before = 0;  // frames the capture thread replaced by this newer one (inference busy)
  double injected_delay_ms = 0;  // fault injection only ("slow"): processing time to add
  bool ok() const { return error.empty(); }
  cv::Size size() const;   // of whatever image the frame holds
};

struct SourceSpec {
  std::string kind;  // camera | tum | pairs | video | replay | realsense
  std::string arg;   // device index, folder, file or serial
};
// Throws t4t::Error listing the forms on anything else.
SourceSpec parse_source_spec(const std::string& text);

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, or nullopt at the end of the stream. Never throws for a bad frame: it returns
  // the frame with `error` set.
  virtual std::optional<Frame> next() = 0;
  virtual bool has_depth() const = 0;
  virtual bool has_masks() const { return false; }
  // Whether the frames carry the source's own timestamps (else t comes from a clock or 1/fps).
  virtual bool has_timestamps() const { return true; }
  // Raw depth units per metre this source uses (0 when it has no depth).
  virtual double depth_scale() const { return 0; }
  virtual std::string describe() const = 0;
  // Frames in the stream when known (-1: live or unknown).
  virtual int size() const { return -1; }
  // Live sources: the source's time now (the clock its frames are stamped with). nullopt: frames
  // are worked through as fast as they come, and the pipeline's clock is the frames' time.
  virtual std::optional<double> clock() const { return std::nullopt; }
};

// Runs `inner` on its own capture thread. next() gives the newest frame (the ones it replaced are
// counted in dropped_before), a heartbeat frame when none came for `heartbeat_s`, or nullopt when
// the inner stream has ended and its last frame was given. With `pace`, a recording is released at
// its own timestamps (played in real time), so a slow pipeline drops frames as with a camera.
std::unique_ptr<FrameSource> make_latest_frame_source(std::unique_ptr<FrameSource> inner, bool pace,
                                                      double heartbeat_s = 0.1);

// Fault injection, for tests and `t4t sim-bench --faults`: a comma-separated list of
// KIND:FROM-TO[:ARG] with seconds from the stream's first frame:
//   drop     two frames in three unreadable         stall   no frames at all (heartbeats only)
//   gone     every frame unreadable (source lost)   black   colour frames black
//   nodepth  frames without depth                   slow    processing takes ARG ms more (default 800)
// e.g. "stall:2-3.5,nodepth:5-7,gone:9-12". Throws t4t::Error naming the part that is wrong.
struct InjectedFault {
  std::string kind;
  double from_s = 0, to_s = 0;
  double arg = 0;
};
std::vector<InjectedFault> parse_fault_plan(const std::string& text);
std::unique_ptr<FrameSource> make_fault_injecting_source(std::unique_ptr<FrameSource> inner,
                                                         std::vector<InjectedFault> plan);

// Opens a source; throws t4t::Error when it cannot be opened at all (a folder or index file that is
// missing, a camera that does not open).
std::unique_ptr<FrameSource> open_source(const SourceSpec& spec, const AssistSettings& settings);
std::unique_ptr<FrameSource> open_source(const std::string& text, const AssistSettings& settings);

// 16-bit depth (raw units) to metres as CV_32F; 0 stays 0 ("no measurement").
cv::Mat depth_to_metres(const cv::Mat& raw16, double units_per_metre);

}  // namespace t4t
