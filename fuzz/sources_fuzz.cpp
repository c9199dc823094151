// libFuzzer target: the file sources of `t4t assist` (src/assist/sources/): replay, TUM RGB-D and
// colour/depth pairs, with their index files (frames.txt, rgb.txt, depth.txt) and their images
// (masks, 16-bit depth PNGs of any size and bit depth, colour PNG/JPEG). The first byte picks the
// layout, the rest is split into its files (see kLayouts). Opening must end in a source or a
// t4t::Error; every frame then comes back (with `error` or `depth_error` set when it is bad), never
// an exception.
#include "fuzz_util.h"
#include "t4t/assist/source.h"
#include "t4t/core/error.h"

using namespace t4t;

namespace {
struct Layout {
  const char* kind;
  std::vector<const char*> files;
};
const Layout kLayouts[] = {
    {"replay", {"frames.txt", "t/000000.png", "g/000000.png", "depth/000000.png", "rgb/000000.png",
                "t/000001.png", "g/000001.png", "depth/000001.png"}},
    {"tum", {"rgb.txt", "depth.txt", "rgb/1.png", "depth/1.png", "rgb/2.jpg", "depth/2.png", "walk.json"}},
    {"pairs", {"frames.txt", "color/a.png", "depth/a.png", "color/b.jpg", "depth/b.png"}},
    {"pairs", {"frames.txt", "a_color.png", "a_depth.png", "b_color.jpg", "b_depth.png"}},
};
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "4194304", 1);  // 4 Mpixel: a header claiming more is refused
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const Layout& layout = kLayouts[data[0] % 4];
  const auto parts = fuzz::split_parts(std::string(reinterpret_cast<const char*>(data) + 1, size - 1),
                                       layout.files.size());
  const auto dir = fuzz::fresh_dir();
  for (size_t i = 0; i < parts.size(); ++i) fuzz::put(dir / layout.files[i], parts[i]);
  if (layout.kind == std::string("replay")) {  // the folders a replay needs, even when empty
    std::filesystem::create_directories(dir / "t");
    std::filesystem::create_directories(dir / "g");
  }
  AssistSettings settings;
  std::unique_ptr<FrameSource> source;
  try {
    source = open_source(std::string(layout.kind) + ":" + dir.string(), settings);
  } catch (const Error&) {
    return 0;
  }
  (void)source->describe();
  for (int i = 0; i < 64; ++i) {
    auto frame = source->next();
    if (!frame) break;
    if (!frame->ok() && (!frame->bgr.empty() || !frame->depth_m.empty() || frame->masks))
      fuzz::bug("a failed frame still holds images: " + frame->error);
    if (!frame->depth_m.empty() && frame->depth_m.type() != CV_32FC1) fuzz::bug("depth is not CV_32FC1");
    (void)frame->size();
  }
  return 0;
}
