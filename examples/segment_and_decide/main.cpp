// segment_and_decide: loads a checkpoint, segments an image with both heads and runs the decision
// engine on it as one frame held for a whole cycle; prints the class shares it saw and what the
// assistance system says.
//   segment_and_decide CHECKPOINT.pth IMAGE [DEPTH.png (16-bit millimetres)]
#include <t4t/t4t.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::cerr << "usage: " << argv[0] << " CHECKPOINT.pth IMAGE [DEPTH.png (16-bit millimetres)]\n";
    return 2;
  }
  try {
    const cv::Mat bgr = cv::imread(argv[2], cv::IMREAD_COLOR);
    if (bgr.empty()) throw t4t::Error(std::string("cannot read the image '") + argv[2] + "'");
    cv::Mat depth_m;
    if (argc == 4) {
      const cv::Mat mm = cv::imread(argv[3], cv::IMREAD_ANYDEPTH);
      if (mm.empty() || mm.type() != CV_16UC1 || mm.size() != bgr.size())
        throw t4t::Error(std::string("'") + argv[3] + "' is not a 16-bit depth PNG of the image's size");
      mm.convertTo(depth_m, CV_32F, 1e-3);
    }
    auto model = t4t::load_segmenter(argv[1]);
    const t4t::FrameSegmentation masks = model->segment(bgr);
    const double glass = cv::countNonZero(masks.transparency) / static_cast<double>(masks.transparency.total());
    std::printf("segmented %dx%d: %.1f%% transparent (any glass class)\n", bgr.cols, bgr.rows, 100 * glass);

    t4t::Assistant assistant(t4t::AssistSettings{}, !depth_m.empty());
    const t4t::AssistSettings& s = assistant.engine().settings();
    const double cycle = std::max({s.cycle_obstacle_s, s.cycle_transparency_s, s.cycle_walkable_s, s.cycle_object_s});
    int said = 0;
    // the same frame for the longest cycle at 10 frames/s, then the end of the stream
    for (double t = 0; t <= cycle + 1e-9; t += 0.1)
      for (const t4t::Message& m : assistant.add_frame(t, masks, depth_m)) {
        std::printf("t=%.1f s: %s\n", t, assistant.text(m).c_str());
        ++said;
      }
    for (const t4t::Message& m : assistant.flush(cycle + 0.1)) {
      std::printf("end: %s\n", assistant.text(m).c_str());
      ++said;
    }
    std::printf("%d message(s)\n", said);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "segment_and_decide: error: " << e.what() << "\n";
    return 1;
  }
}
